//! Hock–Schittkowski problems with linear inequality constraints (and bounds): HS21, HS24, HS35,
//! HS36, HS37, HS44, HS76.

use super::{set_symmetric, HsProblem};
use mpc_core::DenseMatrix;

const INF: f64 = f64::INFINITY;
const NEG_INF: f64 = f64::NEG_INFINITY;

/// The problems of this file.
pub(super) fn problems() -> Vec<HsProblem> {
    vec![hs21(), hs24(), hs35(), hs36(), hs37(), hs44(), hs76()]
}

/// HS21: `0.01x₁² + x₂² − 100` with `10x₁ − x₂ ≥ 10`, `2 ≤ x₁ ≤ 50`, `−50 ≤ x₂ ≤ 50`.
fn hs21() -> HsProblem {
    HsProblem::new(
        21,
        &[-1.0, -1.0],
        |x| 0.01 * x[0] * x[0] + x[1] * x[1] - 100.0,
        |x, g| {
            g[0] = 0.02 * x[0];
            g[1] = 2.0 * x[1];
        },
    )
    .bounds(&[2.0, -50.0], &[50.0, 50.0])
    .rows(&[&[10.0, -1.0]], &[10.0], &[INF])
    .optimum(-99.96, Some(&[2.0, 0.0]))
    .hessian(|_, h| {
        h.set(0, 0, 0.02);
        h.set(1, 1, 2.0);
    })
    .residuals(2, -100.0, |x, r, j| {
        let (a, b) = (0.02f64.sqrt(), 2f64.sqrt());
        r[0] = a * x[0];
        r[1] = b * x[1];
        j.set(0, 0, a);
        j.set(1, 1, b);
    })
}

/// HS24: `((x₁ − 3)² − 9) x₂³ / (27√3)` with `x₁/√3 − x₂ ≥ 0`, `0 ≤ x₁ + √3x₂ ≤ 6`, `x ≥ 0`.
fn hs24() -> HsProblem {
    let root3 = 3f64.sqrt();
    HsProblem::new(
        24,
        &[1.0, 0.5],
        |x| ((x[0] - 3.0).powi(2) - 9.0) * x[1].powi(3) / (27.0 * 3f64.sqrt()),
        |x, g| {
            let scale = 27.0 * 3f64.sqrt();
            g[0] = 2.0 * (x[0] - 3.0) * x[1].powi(3) / scale;
            g[1] = 3.0 * ((x[0] - 3.0).powi(2) - 9.0) * x[1] * x[1] / scale;
        },
    )
    .bounds(&[0.0; 2], &[INF; 2])
    .rows(
        &[&[1.0 / root3, -1.0], &[1.0, root3]],
        &[0.0, 0.0],
        &[INF, 6.0],
    )
    .optimum(-1.0, Some(&[3.0, root3]))
    .hessian(|x, h| {
        let scale = 27.0 * 3f64.sqrt();
        h.set(0, 0, 2.0 * x[1].powi(3) / scale);
        set_symmetric(h, 0, 1, 6.0 * (x[0] - 3.0) * x[1] * x[1] / scale);
        h.set(1, 1, 6.0 * ((x[0] - 3.0).powi(2) - 9.0) * x[1] / scale);
    })
}

/// HS35 (Beale's problem): a convex quadratic with `x₁ + x₂ + 2x₃ ≤ 3`, `x ≥ 0`.
fn hs35() -> HsProblem {
    HsProblem::new(
        35,
        &[0.5; 3],
        |x| {
            9.0 - 8.0 * x[0] - 6.0 * x[1] - 4.0 * x[2]
                + 2.0 * x[0] * x[0]
                + 2.0 * x[1] * x[1]
                + x[2] * x[2]
                + 2.0 * x[0] * x[1]
                + 2.0 * x[0] * x[2]
        },
        |x, g| {
            g[0] = -8.0 + 4.0 * x[0] + 2.0 * x[1] + 2.0 * x[2];
            g[1] = -6.0 + 4.0 * x[1] + 2.0 * x[0];
            g[2] = -4.0 + 2.0 * x[2] + 2.0 * x[0];
        },
    )
    .bounds(&[0.0; 3], &[INF; 3])
    .rows(&[&[1.0, 1.0, 2.0]], &[NEG_INF], &[3.0])
    .optimum(1.0 / 9.0, Some(&[4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]))
    .hessian(|_, h| {
        h.set(0, 0, 4.0);
        h.set(1, 1, 4.0);
        h.set(2, 2, 2.0);
        set_symmetric(h, 0, 1, 2.0);
        set_symmetric(h, 0, 2, 2.0);
    })
}

/// `−x₁x₂x₃` and its gradient, shared by HS36 and HS37.
fn negative_product(x: &[f64]) -> f64 {
    -x[0] * x[1] * x[2]
}

fn negative_product_gradient(x: &[f64], g: &mut [f64]) {
    g[0] = -x[1] * x[2];
    g[1] = -x[0] * x[2];
    g[2] = -x[0] * x[1];
}

/// The Hessian of `−x₁x₂x₃` (zero diagonal: indefinite wherever it is not zero).
fn negative_product_hessian(x: &[f64], h: &mut DenseMatrix) {
    set_symmetric(h, 0, 1, -x[2]);
    set_symmetric(h, 0, 2, -x[1]);
    set_symmetric(h, 1, 2, -x[0]);
}

/// HS36: `−x₁x₂x₃` with `x₁ + 2x₂ + 2x₃ ≤ 72`, `0 ≤ x ≤ (20, 11, 42)`.
fn hs36() -> HsProblem {
    HsProblem::new(36, &[10.0; 3], negative_product, negative_product_gradient)
        .bounds(&[0.0; 3], &[20.0, 11.0, 42.0])
        .rows(&[&[1.0, 2.0, 2.0]], &[NEG_INF], &[72.0])
        .optimum(-3300.0, Some(&[20.0, 11.0, 15.0]))
        .hessian(negative_product_hessian)
}

/// HS37: `−x₁x₂x₃` with `0 ≤ x₁ + 2x₂ + 2x₃ ≤ 72`, `0 ≤ x ≤ 42`.
fn hs37() -> HsProblem {
    HsProblem::new(37, &[10.0; 3], negative_product, negative_product_gradient)
        .bounds(&[0.0; 3], &[42.0; 3])
        .rows(&[&[1.0, 2.0, 2.0]], &[0.0], &[72.0])
        .optimum(-3456.0, Some(&[24.0, 12.0, 12.0]))
        .hessian(negative_product_hessian)
}

/// HS44: an indefinite quadratic with six linear inequalities and `x ≥ 0`.
fn hs44() -> HsProblem {
    HsProblem::new(
        44,
        &[0.0; 4],
        |x| x[0] - x[1] - x[2] - x[0] * x[2] + x[0] * x[3] + x[1] * x[2] - x[1] * x[3],
        |x, g| {
            g[0] = 1.0 - x[2] + x[3];
            g[1] = -1.0 + x[2] - x[3];
            g[2] = -1.0 - x[0] + x[1];
            g[3] = x[0] - x[1];
        },
    )
    .bounds(&[0.0; 4], &[INF; 4])
    .rows(
        &[
            &[1.0, 2.0, 0.0, 0.0],
            &[4.0, 1.0, 0.0, 0.0],
            &[3.0, 4.0, 0.0, 0.0],
            &[0.0, 0.0, 2.0, 1.0],
            &[0.0, 0.0, 1.0, 2.0],
            &[0.0, 0.0, 1.0, 1.0],
        ],
        &[NEG_INF; 6],
        &[8.0, 12.0, 12.0, 8.0, 8.0, 5.0],
    )
    .optimum(-15.0, Some(&[0.0, 3.0, 0.0, 4.0]))
    .hessian(|_, h| {
        set_symmetric(h, 0, 2, -1.0);
        set_symmetric(h, 0, 3, 1.0);
        set_symmetric(h, 1, 2, 1.0);
        set_symmetric(h, 1, 3, -1.0);
    })
}

/// HS76: a convex quadratic with three linear inequalities and `x ≥ 0`; the solution is
/// `(3, 23, 0, 6)/11` with value `−103/22` (printed: −4.681818181).
fn hs76() -> HsProblem {
    HsProblem::new(
        76,
        &[0.5; 4],
        |x| {
            x[0] * x[0] + 0.5 * x[1] * x[1] + x[2] * x[2] + 0.5 * x[3] * x[3] - x[0] * x[2]
                + x[2] * x[3]
                - x[0]
                - 3.0 * x[1]
                + x[2]
                - x[3]
        },
        |x, g| {
            g[0] = 2.0 * x[0] - x[2] - 1.0;
            g[1] = x[1] - 3.0;
            g[2] = 2.0 * x[2] - x[0] + x[3] + 1.0;
            g[3] = x[3] + x[2] - 1.0;
        },
    )
    .bounds(&[0.0; 4], &[INF; 4])
    .rows(
        &[
            &[1.0, 2.0, 1.0, 1.0],
            &[3.0, 1.0, 2.0, -1.0],
            &[0.0, 1.0, 4.0, 0.0],
        ],
        &[NEG_INF, NEG_INF, 1.5],
        &[5.0, 4.0, INF],
    )
    .optimum(
        -103.0 / 22.0,
        Some(&[3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0]),
    )
    .hessian(|_, h| {
        for (i, value) in [2.0, 1.0, 2.0, 1.0].into_iter().enumerate() {
            h.set(i, i, value);
        }
        set_symmetric(h, 0, 2, -1.0);
        set_symmetric(h, 2, 3, 1.0);
    })
}
