//! Hock–Schittkowski problems with linear equality constraints (some with bounds): HS28, HS41,
//! HS48, HS49, HS50, HS51, HS52, HS53.

use super::{set_symmetric, HsProblem};

/// The problems of this file.
pub(super) fn problems() -> Vec<HsProblem> {
    vec![
        hs28(),
        hs41(),
        hs48(),
        hs49(),
        hs50(),
        hs51(),
        hs52(),
        hs53(),
    ]
}

/// HS28: `(x₁ + x₂)² + (x₂ + x₃)²` with `x₁ + 2x₂ + 3x₃ = 1`.
fn hs28() -> HsProblem {
    HsProblem::new(
        28,
        &[-4.0, 1.0, 1.0],
        |x| (x[0] + x[1]).powi(2) + (x[1] + x[2]).powi(2),
        |x, g| {
            let (a, b) = (x[0] + x[1], x[1] + x[2]);
            g[0] = 2.0 * a;
            g[1] = 2.0 * (a + b);
            g[2] = 2.0 * b;
        },
    )
    .rows(&[&[1.0, 2.0, 3.0]], &[1.0], &[1.0])
    .optimum(0.0, Some(&[0.5, -0.5, 0.5]))
    .hessian(|_, h| {
        h.set(0, 0, 2.0);
        h.set(1, 1, 4.0);
        h.set(2, 2, 2.0);
        set_symmetric(h, 0, 1, 2.0);
        set_symmetric(h, 1, 2, 2.0);
    })
    .residuals(2, 0.0, |x, r, j| {
        let root = 2f64.sqrt();
        r[0] = root * (x[0] + x[1]);
        r[1] = root * (x[1] + x[2]);
        j.set(0, 0, root);
        j.set(0, 1, root);
        j.set(1, 1, root);
        j.set(1, 2, root);
    })
}

/// HS41: `2 − x₁x₂x₃` with `x₁ + 2x₂ + 2x₃ − x₄ = 0`, `0 ≤ x ≤ (1, 1, 1, 2)`.
fn hs41() -> HsProblem {
    HsProblem::new(
        41,
        &[2.0; 4],
        |x| 2.0 - x[0] * x[1] * x[2],
        |x, g| {
            g[0] = -x[1] * x[2];
            g[1] = -x[0] * x[2];
            g[2] = -x[0] * x[1];
            g[3] = 0.0;
        },
    )
    .bounds(&[0.0; 4], &[1.0, 1.0, 1.0, 2.0])
    .rows(&[&[1.0, 2.0, 2.0, -1.0]], &[0.0], &[0.0])
    .optimum(52.0 / 27.0, Some(&[2.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 2.0]))
    .hessian(|x, h| {
        set_symmetric(h, 0, 1, -x[2]);
        set_symmetric(h, 0, 2, -x[1]);
        set_symmetric(h, 1, 2, -x[0]);
    })
}

/// HS48: `(x₁ − 1)² + (x₂ − x₃)² + (x₄ − x₅)²` with `Σxᵢ = 5`, `x₃ − 2(x₄ + x₅) = −3`.
fn hs48() -> HsProblem {
    HsProblem::new(
        48,
        &[3.0, 5.0, -3.0, 2.0, -2.0],
        |x| (x[0] - 1.0).powi(2) + (x[1] - x[2]).powi(2) + (x[3] - x[4]).powi(2),
        |x, g| {
            g[0] = 2.0 * (x[0] - 1.0);
            g[1] = 2.0 * (x[1] - x[2]);
            g[2] = -g[1];
            g[3] = 2.0 * (x[3] - x[4]);
            g[4] = -g[3];
        },
    )
    .rows(
        &[&[1.0; 5], &[0.0, 0.0, 1.0, -2.0, -2.0]],
        &[5.0, -3.0],
        &[5.0, -3.0],
    )
    .optimum(0.0, Some(&[1.0; 5]))
}

/// HS49: `(x₁ − x₂)² + (x₃ − 1)² + (x₄ − 1)⁴ + (x₅ − 1)⁶` with `x₁ + x₂ + x₃ + 4x₄ = 7`,
/// `x₃ + 5x₅ = 6`.
fn hs49() -> HsProblem {
    HsProblem::new(
        49,
        &[10.0, 7.0, 2.0, -3.0, 0.8],
        |x| {
            (x[0] - x[1]).powi(2)
                + (x[2] - 1.0).powi(2)
                + (x[3] - 1.0).powi(4)
                + (x[4] - 1.0).powi(6)
        },
        |x, g| {
            g[0] = 2.0 * (x[0] - x[1]);
            g[1] = -g[0];
            g[2] = 2.0 * (x[2] - 1.0);
            g[3] = 4.0 * (x[3] - 1.0).powi(3);
            g[4] = 6.0 * (x[4] - 1.0).powi(5);
        },
    )
    .rows(
        &[&[1.0, 1.0, 1.0, 4.0, 0.0], &[0.0, 0.0, 1.0, 0.0, 5.0]],
        &[7.0, 6.0],
        &[7.0, 6.0],
    )
    .optimum(0.0, Some(&[1.0; 5]))
}

/// HS50: `(x₁ − x₂)² + (x₂ − x₃)² + (x₃ − x₄)⁴ + (x₄ − x₅)²` with three equalities
/// `xᵢ + 2xᵢ₊₁ + 3xᵢ₊₂ = 6`.
fn hs50() -> HsProblem {
    HsProblem::new(
        50,
        &[35.0, -31.0, 11.0, 5.0, -5.0],
        |x| {
            (x[0] - x[1]).powi(2)
                + (x[1] - x[2]).powi(2)
                + (x[2] - x[3]).powi(4)
                + (x[3] - x[4]).powi(2)
        },
        |x, g| {
            let (a, b, c, d) = (x[0] - x[1], x[1] - x[2], x[2] - x[3], x[3] - x[4]);
            g[0] = 2.0 * a;
            g[1] = -2.0 * a + 2.0 * b;
            g[2] = -2.0 * b + 4.0 * c.powi(3);
            g[3] = -4.0 * c.powi(3) + 2.0 * d;
            g[4] = -2.0 * d;
        },
    )
    .rows(
        &[
            &[1.0, 2.0, 3.0, 0.0, 0.0],
            &[0.0, 1.0, 2.0, 3.0, 0.0],
            &[0.0, 0.0, 1.0, 2.0, 3.0],
        ],
        &[6.0; 3],
        &[6.0; 3],
    )
    .optimum(0.0, Some(&[1.0; 5]))
}

/// `(x₁ − x₂)² + (x₂ + x₃ − 2)² + (x₄ − 1)² + (x₅ − 1)²`, the cost of HS51 and HS53.
fn hs51_cost(x: &[f64]) -> f64 {
    (x[0] - x[1]).powi(2)
        + (x[1] + x[2] - 2.0).powi(2)
        + (x[3] - 1.0).powi(2)
        + (x[4] - 1.0).powi(2)
}

fn hs51_gradient(x: &[f64], g: &mut [f64]) {
    let (a, b) = (x[0] - x[1], x[1] + x[2] - 2.0);
    g[0] = 2.0 * a;
    g[1] = -2.0 * a + 2.0 * b;
    g[2] = 2.0 * b;
    g[3] = 2.0 * (x[3] - 1.0);
    g[4] = 2.0 * (x[4] - 1.0);
}

/// HS51: with `x₁ + 3x₂ = 4`, `x₃ + x₄ − 2x₅ = 0`, `x₂ − x₅ = 0`.
fn hs51() -> HsProblem {
    HsProblem::new(51, &[2.5, 0.5, 2.0, -1.0, 0.5], hs51_cost, hs51_gradient)
        .rows(&hs52_rows(), &[4.0, 0.0, 0.0], &[4.0, 0.0, 0.0])
        .optimum(0.0, Some(&[1.0; 5]))
}

/// The rows of HS51, HS52 and HS53 (only the right-hand side of the first differs).
fn hs52_rows() -> [&'static [f64]; 3] {
    [
        &[1.0, 3.0, 0.0, 0.0, 0.0],
        &[0.0, 0.0, 1.0, 1.0, -2.0],
        &[0.0, 1.0, 0.0, 0.0, -1.0],
    ]
}

/// HS52: `(4x₁ − x₂)² + (x₂ + x₃ − 2)² + (x₄ − 1)² + (x₅ − 1)²` with `x₁ + 3x₂ = 0`,
/// `x₃ + x₄ − 2x₅ = 0`, `x₂ − x₅ = 0`; solution `(−33, 11, 180, −158, 11)/349`, value `1859/349`.
fn hs52() -> HsProblem {
    HsProblem::new(
        52,
        &[2.0; 5],
        |x| {
            (4.0 * x[0] - x[1]).powi(2)
                + (x[1] + x[2] - 2.0).powi(2)
                + (x[3] - 1.0).powi(2)
                + (x[4] - 1.0).powi(2)
        },
        |x, g| {
            let (a, b) = (4.0 * x[0] - x[1], x[1] + x[2] - 2.0);
            g[0] = 8.0 * a;
            g[1] = -2.0 * a + 2.0 * b;
            g[2] = 2.0 * b;
            g[3] = 2.0 * (x[3] - 1.0);
            g[4] = 2.0 * (x[4] - 1.0);
        },
    )
    .rows(&hs52_rows(), &[0.0; 3], &[0.0; 3])
    .optimum(
        1859.0 / 349.0,
        Some(&[
            -33.0 / 349.0,
            11.0 / 349.0,
            180.0 / 349.0,
            -158.0 / 349.0,
            11.0 / 349.0,
        ]),
    )
}

/// HS53: the cost of HS51 with the constraints of HS52 and `−10 ≤ x ≤ 10`; solution
/// `(−33, 11, 27, −5, 11)/43`, value `176/43`.
fn hs53() -> HsProblem {
    HsProblem::new(53, &[2.0; 5], hs51_cost, hs51_gradient)
        .bounds(&[-10.0; 5], &[10.0; 5])
        .rows(&hs52_rows(), &[0.0; 3], &[0.0; 3])
        .optimum(
            176.0 / 43.0,
            Some(&[
                -33.0 / 43.0,
                11.0 / 43.0,
                27.0 / 43.0,
                -5.0 / 43.0,
                11.0 / 43.0,
            ]),
        )
}
