//! Hock–Schittkowski problems with bounds only: HS1, HS3, HS4, HS5, HS38, HS45, HS110.

use std::f64::consts::PI;

use super::{set_symmetric, HsProblem};

const INF: f64 = f64::INFINITY;

/// The problems of this file.
pub(super) fn problems() -> Vec<HsProblem> {
    vec![hs1(), hs3(), hs4(), hs5(), hs38(), hs45(), hs110()]
}

/// HS1: Rosenbrock's function with `x₂ ≥ −1.5` (inactive at the solution).
fn hs1() -> HsProblem {
    HsProblem::new(
        1,
        &[-2.0, 1.0],
        |x| 100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2),
        |x, g| {
            let valley = x[1] - x[0] * x[0];
            g[0] = -400.0 * x[0] * valley - 2.0 * (1.0 - x[0]);
            g[1] = 200.0 * valley;
        },
    )
    .bounds(&[-INF, -1.5], &[INF, INF])
    .optimum(0.0, Some(&[1.0, 1.0]))
    .hessian(|x, h| {
        h.set(0, 0, 1200.0 * x[0] * x[0] - 400.0 * x[1] + 2.0);
        set_symmetric(h, 0, 1, -400.0 * x[0]);
        h.set(1, 1, 200.0);
    })
    .residuals(2, 0.0, |x, r, j| {
        let root = 200f64.sqrt();
        r[0] = root * (x[1] - x[0] * x[0]);
        r[1] = 2f64.sqrt() * (1.0 - x[0]);
        j.set(0, 0, -2.0 * root * x[0]);
        j.set(0, 1, root);
        j.set(1, 0, -(2f64.sqrt()));
    })
}

/// HS3: `x₂ + 10⁻⁵ (x₂ − x₁)²` with `x₂ ≥ 0`.
fn hs3() -> HsProblem {
    HsProblem::new(
        3,
        &[10.0, 1.0],
        |x| x[1] + 1e-5 * (x[1] - x[0]).powi(2),
        |x, g| {
            g[0] = -2e-5 * (x[1] - x[0]);
            g[1] = 1.0 + 2e-5 * (x[1] - x[0]);
        },
    )
    .bounds(&[-INF, 0.0], &[INF, INF])
    .optimum(0.0, Some(&[0.0, 0.0]))
    .hessian(|_, h| {
        h.set(0, 0, 2e-5);
        set_symmetric(h, 0, 1, -2e-5);
        h.set(1, 1, 2e-5);
    })
}

/// HS4: `(x₁ + 1)³/3 + x₂` with `x₁ ≥ 1`, `x₂ ≥ 0`.
fn hs4() -> HsProblem {
    HsProblem::new(
        4,
        &[1.125, 0.125],
        |x| (x[0] + 1.0).powi(3) / 3.0 + x[1],
        |x, g| {
            g[0] = (x[0] + 1.0).powi(2);
            g[1] = 1.0;
        },
    )
    .bounds(&[1.0, 0.0], &[INF, INF])
    .optimum(8.0 / 3.0, Some(&[1.0, 0.0]))
    .hessian(|x, h| h.set(0, 0, 2.0 * (x[0] + 1.0)))
}

/// HS5: `sin(x₁ + x₂) + (x₁ − x₂)² − 1.5x₁ + 2.5x₂ + 1` on `[−1.5, 4] × [−3, 3]`.
fn hs5() -> HsProblem {
    HsProblem::new(
        5,
        &[0.0, 0.0],
        |x| (x[0] + x[1]).sin() + (x[0] - x[1]).powi(2) - 1.5 * x[0] + 2.5 * x[1] + 1.0,
        |x, g| {
            let c = (x[0] + x[1]).cos();
            g[0] = c + 2.0 * (x[0] - x[1]) - 1.5;
            g[1] = c - 2.0 * (x[0] - x[1]) + 2.5;
        },
    )
    .bounds(&[-1.5, -3.0], &[4.0, 3.0])
    .optimum(
        -0.75f64.sqrt() - PI / 3.0,
        Some(&[0.5 - PI / 3.0, -0.5 - PI / 3.0]),
    )
    .hessian(|x, h| {
        let s = (x[0] + x[1]).sin();
        h.set(0, 0, 2.0 - s);
        set_symmetric(h, 0, 1, -2.0 - s);
        h.set(1, 1, 2.0 - s);
    })
}

/// HS38: Colville's function (Wood's function) on `[−10, 10]⁴`.
fn hs38() -> HsProblem {
    HsProblem::new(
        38,
        &[-3.0, -1.0, -3.0, -1.0],
        |x| {
            100.0 * (x[1] - x[0] * x[0]).powi(2)
                + (1.0 - x[0]).powi(2)
                + 90.0 * (x[3] - x[2] * x[2]).powi(2)
                + (1.0 - x[2]).powi(2)
                + 10.1 * ((x[1] - 1.0).powi(2) + (x[3] - 1.0).powi(2))
                + 19.8 * (x[1] - 1.0) * (x[3] - 1.0)
        },
        |x, g| {
            let (first, second) = (x[1] - x[0] * x[0], x[3] - x[2] * x[2]);
            g[0] = -400.0 * x[0] * first - 2.0 * (1.0 - x[0]);
            g[1] = 200.0 * first + 20.2 * (x[1] - 1.0) + 19.8 * (x[3] - 1.0);
            g[2] = -360.0 * x[2] * second - 2.0 * (1.0 - x[2]);
            g[3] = 180.0 * second + 20.2 * (x[3] - 1.0) + 19.8 * (x[1] - 1.0);
        },
    )
    .bounds(&[-10.0; 4], &[10.0; 4])
    .optimum(0.0, Some(&[1.0; 4]))
}

/// HS45: `2 − x₁x₂x₃x₄x₅/120` with `0 ≤ xᵢ ≤ i`.
fn hs45() -> HsProblem {
    HsProblem::new(
        45,
        &[2.0; 5],
        |x| 2.0 - x.iter().product::<f64>() / 120.0,
        |x, g| {
            for (i, gi) in g.iter_mut().enumerate() {
                let others: f64 = x
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, v)| v)
                    .product();
                *gi = -others / 120.0;
            }
        },
    )
    .bounds(&[0.0; 5], &[1.0, 2.0, 3.0, 4.0, 5.0])
    .optimum(1.0, Some(&[1.0, 2.0, 3.0, 4.0, 5.0]))
    .hessian(|x, h| {
        for i in 0..5 {
            for j in i + 1..5 {
                let others: f64 = (0..5)
                    .filter(|k| *k != i && *k != j)
                    .map(|k| x[k])
                    .product();
                set_symmetric(h, i, j, -others / 120.0);
            }
        }
    })
}

/// HS110: `Σ (ln(xᵢ − 2))² + (ln(10 − xᵢ))² − (Π xᵢ)^0.2` on `[2.001, 9.999]¹⁰`. The solution
/// is symmetric, `xᵢ = 9.350265833069384` (the root of the one-dimensional stationarity
/// condition, computed to machine precision), with value `−45.778469707446` (printed:
/// −45.77846971).
fn hs110() -> HsProblem {
    HsProblem::new(
        110,
        &[9.0; 10],
        |x| {
            let logs: f64 = x
                .iter()
                .map(|v| (v - 2.0).ln().powi(2) + (10.0 - v).ln().powi(2))
                .sum();
            logs - x.iter().product::<f64>().powf(0.2)
        },
        |x, g| {
            let root = x.iter().product::<f64>().powf(0.2);
            for (gi, v) in g.iter_mut().zip(x) {
                *gi = 2.0 * (v - 2.0).ln() / (v - 2.0)
                    - 2.0 * (10.0 - v).ln() / (10.0 - v)
                    - 0.2 * root / v;
            }
        },
    )
    .bounds(&[2.001; 10], &[9.999; 10])
    .optimum(-45.778469707446, Some(&[9.350265833069384; 10]))
}
