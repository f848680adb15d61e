//! Hock–Schittkowski problems with nonlinear constraints (some also with bounds and linear rows):
//! HS6, HS7, HS8, HS9, HS10, HS11, HS12, HS14, HS15, HS22, HS26, HS27, HS29, HS39, HS40, HS43,
//! HS46, HS47, HS60, HS61, HS63, HS71, HS77, HS78, HS79, HS80.
//!
//! Equalities `h(x) = 0` become rows `0 ≤ h(x) ≤ 0` and inequalities `g(x) ≥ 0` rows
//! `0 ≤ g(x) ≤ ∞`, each `g` as the collection writes it; a linear constraint (HS9, HS14, HS22,
//! HS63) is a row of [`mpc_core::LinearConstraints`] instead.
//!
//! Where the solution has a closed form it is used. Otherwise the published digits (about 7 to 10
//! significant) were refined offline with Newton's method on the KKT system of the constraints
//! active there (to the last digit of an `f64`); the digits kept here are those, and the doc
//! comment says so. The tests check every solution: feasibility, the KKT conditions, the
//! second-order necessary condition and, where the KKT matrix is regular (all but HS26 and HS46),
//! that a Newton step on the KKT system from it moves it by less than 1e-10.

use std::f64::consts::SQRT_2;

use mpc_core::DenseMatrix;

use super::{set_symmetric, HsProblem};

const INF: f64 = f64::INFINITY;

/// The problems of this file.
pub(super) fn problems() -> Vec<HsProblem> {
    vec![
        hs6(),
        hs7(),
        hs8(),
        hs9(),
        hs10(),
        hs11(),
        hs12(),
        hs14(),
        hs15(),
        hs22(),
        hs26(),
        hs27(),
        hs29(),
        hs39(),
        hs40(),
        hs43(),
        hs46(),
        hs47(),
        hs60(),
        hs61(),
        hs63(),
        hs71(),
        hs77(),
        hs78(),
        hs79(),
        hs80(),
    ]
}

/// HS6: `(1 − x₁)²` with `10(x₂ − x₁²) = 0`.
fn hs6() -> HsProblem {
    HsProblem::new(
        6,
        &[-1.2, 1.0],
        |x| (1.0 - x[0]).powi(2),
        |x, g| {
            g[0] = -2.0 * (1.0 - x[0]);
            g[1] = 0.0;
        },
    )
    .nonlinear(
        &[0.0],
        &[0.0],
        |x, c| c[0] = 10.0 * (x[1] - x[0] * x[0]),
        |x, j| {
            j.set(0, 0, -20.0 * x[0]);
            j.set(0, 1, 10.0);
        },
    )
    .constraint_hessian(|_, w, h| h.add(0, 0, -20.0 * w[0]))
    .optimum(0.0, Some(&[1.0, 1.0]))
    .hessian(|_, h| h.set(0, 0, 2.0))
}

/// HS7: `ln(1 + x₁²) − x₂` with `(1 + x₁²)² + x₂² − 4 = 0`; the solution is `(0, √3)` with value
/// `−√3`.
fn hs7() -> HsProblem {
    HsProblem::new(
        7,
        &[2.0, 2.0],
        |x| (1.0 + x[0] * x[0]).ln() - x[1],
        |x, g| {
            g[0] = 2.0 * x[0] / (1.0 + x[0] * x[0]);
            g[1] = -1.0;
        },
    )
    .nonlinear(
        &[0.0],
        &[0.0],
        |x, c| c[0] = (1.0 + x[0] * x[0]).powi(2) + x[1] * x[1] - 4.0,
        |x, j| {
            j.set(0, 0, 4.0 * x[0] * (1.0 + x[0] * x[0]));
            j.set(0, 1, 2.0 * x[1]);
        },
    )
    .constraint_hessian(|x, w, h| {
        h.add(0, 0, w[0] * (4.0 + 12.0 * x[0] * x[0]));
        h.add(1, 1, 2.0 * w[0]);
    })
    .optimum(-(3f64.sqrt()), Some(&[0.0, 3f64.sqrt()]))
    .hessian(|x, h| {
        let s = 1.0 + x[0] * x[0];
        h.set(0, 0, 2.0 * (1.0 - x[0] * x[0]) / (s * s));
    })
}

/// HS8: the constant `−1` with `x₁² + x₂² − 25 = 0`, `x₁x₂ − 9 = 0`: every feasible point is
/// optimal, and there are four, `(±a, ±9/a)` and `(±9/a, ±a)` with `a² = (25 + √301)/2`. The one
/// kept is `(a, 9/a)`, the one Newton's method on the constraints reaches from the start
/// `(2, 1)`.
fn hs8() -> HsProblem {
    let a = ((25.0 + 301f64.sqrt()) / 2.0).sqrt();
    HsProblem::new(8, &[2.0, 1.0], |_| -1.0, |_, g| g.fill(0.0))
        .nonlinear(
            &[0.0, 0.0],
            &[0.0, 0.0],
            |x, c| {
                c[0] = x[0] * x[0] + x[1] * x[1] - 25.0;
                c[1] = x[0] * x[1] - 9.0;
            },
            |x, j| {
                j.set(0, 0, 2.0 * x[0]);
                j.set(0, 1, 2.0 * x[1]);
                j.set(1, 0, x[1]);
                j.set(1, 1, x[0]);
            },
        )
        .constraint_hessian(|_, w, h| {
            h.add(0, 0, 2.0 * w[0]);
            h.add(1, 1, 2.0 * w[0]);
            h.add(0, 1, w[1]);
            h.add(1, 0, w[1]);
        })
        .optimum(-1.0, Some(&[a, 9.0 / a]))
        .hessian(|_, _| {})
}

/// HS9: `sin(πx₁/12) cos(πx₂/16)` with the linear `4x₁ − 3x₂ = 0`. The minima are
/// `(12k − 3, 16k − 4)` for every integer `k`, all with value `−½`; the one kept is `k = 0`,
/// `(−3, −4)`, the nearest to the start `(0, 0)` and the one the descent from it along the
/// constraint reaches.
fn hs9() -> HsProblem {
    use std::f64::consts::PI;
    HsProblem::new(
        9,
        &[0.0, 0.0],
        |x| (PI * x[0] / 12.0).sin() * (PI * x[1] / 16.0).cos(),
        |x, g| {
            let (a, b) = (PI * x[0] / 12.0, PI * x[1] / 16.0);
            g[0] = PI / 12.0 * a.cos() * b.cos();
            g[1] = -PI / 16.0 * a.sin() * b.sin();
        },
    )
    .rows(&[&[4.0, -3.0]], &[0.0], &[0.0])
    .optimum(-0.5, Some(&[-3.0, -4.0]))
    .hessian(|x, h| {
        let (a, b) = (PI * x[0] / 12.0, PI * x[1] / 16.0);
        h.set(0, 0, -(PI / 12.0).powi(2) * a.sin() * b.cos());
        set_symmetric(h, 0, 1, -PI * PI / 192.0 * a.cos() * b.sin());
        h.set(1, 1, -(PI / 16.0).powi(2) * a.sin() * b.cos());
    })
}

/// HS10: `x₁ − x₂` with `−3x₁² + 2x₁x₂ − x₂² + 1 ≥ 0`.
fn hs10() -> HsProblem {
    HsProblem::new(
        10,
        &[-10.0, 10.0],
        |x| x[0] - x[1],
        |_, g| {
            g[0] = 1.0;
            g[1] = -1.0;
        },
    )
    .nonlinear(
        &[0.0],
        &[INF],
        |x, c| c[0] = -3.0 * x[0] * x[0] + 2.0 * x[0] * x[1] - x[1] * x[1] + 1.0,
        |x, j| {
            j.set(0, 0, -6.0 * x[0] + 2.0 * x[1]);
            j.set(0, 1, 2.0 * x[0] - 2.0 * x[1]);
        },
    )
    .constraint_hessian(|_, w, h| {
        h.add(0, 0, -6.0 * w[0]);
        h.add(0, 1, 2.0 * w[0]);
        h.add(1, 0, 2.0 * w[0]);
        h.add(1, 1, -2.0 * w[0]);
    })
    .optimum(-1.0, Some(&[0.0, 1.0]))
    .hessian(|_, _| {})
}

/// HS11: `(x₁ − 5)² + x₂² − 25` with `−x₁² + x₂ ≥ 0`. At the solution the constraint is active
/// and `x₁` is the real root of `2x₁³ + x₁ − 5 = 0` (Cardano), `x₂ = x₁²` (printed:
/// (1.23477, 1.52466), −8.498464223).
fn hs11() -> HsProblem {
    // x³ + x/2 − 5/2 = 0: x = ∛(q + √(q² + p³)) + ∛(q − √(q² + p³)) with q = 5/4, p = 1/6.
    let root = (1.25f64 * 1.25 + (1.0f64 / 6.0).powi(3)).sqrt();
    let x1 = (1.25 + root).cbrt() + (1.25 - root).cbrt();
    let point = [x1, x1 * x1];
    let value = (x1 - 5.0).powi(2) + x1.powi(4) - 25.0;
    HsProblem::new(
        11,
        &[4.9, 0.1],
        |x| (x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0,
        |x, g| {
            g[0] = 2.0 * (x[0] - 5.0);
            g[1] = 2.0 * x[1];
        },
    )
    .nonlinear(
        &[0.0],
        &[INF],
        |x, c| c[0] = -x[0] * x[0] + x[1],
        |x, j| {
            j.set(0, 0, -2.0 * x[0]);
            j.set(0, 1, 1.0);
        },
    )
    .constraint_hessian(|_, w, h| h.add(0, 0, -2.0 * w[0]))
    .optimum(value, Some(&point))
    .hessian(|_, h| {
        h.set(0, 0, 2.0);
        h.set(1, 1, 2.0);
    })
}

/// HS12: `x₁²/2 + x₂² − x₁x₂ − 7x₁ − 7x₂` with `25 − 4x₁² − x₂² ≥ 0`.
fn hs12() -> HsProblem {
    HsProblem::new(
        12,
        &[0.0, 0.0],
        |x| 0.5 * x[0] * x[0] + x[1] * x[1] - x[0] * x[1] - 7.0 * x[0] - 7.0 * x[1],
        |x, g| {
            g[0] = x[0] - x[1] - 7.0;
            g[1] = 2.0 * x[1] - x[0] - 7.0;
        },
    )
    .nonlinear(
        &[0.0],
        &[INF],
        |x, c| c[0] = 25.0 - 4.0 * x[0] * x[0] - x[1] * x[1],
        |x, j| {
            j.set(0, 0, -8.0 * x[0]);
            j.set(0, 1, -2.0 * x[1]);
        },
    )
    .constraint_hessian(|_, w, h| {
        h.add(0, 0, -8.0 * w[0]);
        h.add(1, 1, -2.0 * w[0]);
    })
    .optimum(-30.0, Some(&[2.0, 3.0]))
    .hessian(|_, h| {
        h.set(0, 0, 1.0);
        set_symmetric(h, 0, 1, -1.0);
        h.set(1, 1, 2.0);
    })
}

/// HS14: `(x₁ − 2)² + (x₂ − 1)²` with `−x₁²/4 − x₂² + 1 ≥ 0` and the linear `x₁ − 2x₂ + 1 = 0`;
/// the solution is `((√7 − 1)/2, (√7 + 1)/4)` with value `9 − 23√7/8`.
fn hs14() -> HsProblem {
    let root7 = 7f64.sqrt();
    HsProblem::new(
        14,
        &[2.0, 2.0],
        |x| (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2),
        |x, g| {
            g[0] = 2.0 * (x[0] - 2.0);
            g[1] = 2.0 * (x[1] - 1.0);
        },
    )
    .rows(&[&[1.0, -2.0]], &[-1.0], &[-1.0])
    .nonlinear(
        &[0.0],
        &[INF],
        |x, c| c[0] = -0.25 * x[0] * x[0] - x[1] * x[1] + 1.0,
        |x, j| {
            j.set(0, 0, -0.5 * x[0]);
            j.set(0, 1, -2.0 * x[1]);
        },
    )
    .constraint_hessian(|_, w, h| {
        h.add(0, 0, -0.5 * w[0]);
        h.add(1, 1, -2.0 * w[0]);
    })
    .optimum(
        9.0 - 23.0 * root7 / 8.0,
        Some(&[(root7 - 1.0) / 2.0, (root7 + 1.0) / 4.0]),
    )
    .hessian(|_, h| {
        h.set(0, 0, 2.0);
        h.set(1, 1, 2.0);
    })
}

/// HS15: Rosenbrock's function `100(x₂ − x₁²)² + (1 − x₁)²` with `x₁x₂ − 1 ≥ 0`,
/// `x₁ + x₂² ≥ 0`, `x₁ ≤ ½`; the solution `(½, 2)` (value 306.5) is a vertex (the bound and the
/// first row active). The start `(−2, 1)` is infeasible. A second local minimum, value ≈ 360.38,
/// lies on the first row in the negative quadrant near `(−0.79212, −1.26243)`.
fn hs15() -> HsProblem {
    HsProblem::new(
        15,
        &[-2.0, 1.0],
        |x| 100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2),
        |x, g| {
            let valley = x[1] - x[0] * x[0];
            g[0] = -400.0 * x[0] * valley - 2.0 * (1.0 - x[0]);
            g[1] = 200.0 * valley;
        },
    )
    .bounds(&[-INF, -INF], &[0.5, INF])
    .nonlinear(
        &[0.0, 0.0],
        &[INF, INF],
        |x, c| {
            c[0] = x[0] * x[1] - 1.0;
            c[1] = x[0] + x[1] * x[1];
        },
        |x, j| {
            j.set(0, 0, x[1]);
            j.set(0, 1, x[0]);
            j.set(1, 0, 1.0);
            j.set(1, 1, 2.0 * x[1]);
        },
    )
    .constraint_hessian(|_, w, h| {
        h.add(0, 1, w[0]);
        h.add(1, 0, w[0]);
        h.add(1, 1, 2.0 * w[1]);
    })
    .optimum(306.5, Some(&[0.5, 2.0]))
    .hessian(|x, h| {
        h.set(0, 0, 1200.0 * x[0] * x[0] - 400.0 * x[1] + 2.0);
        set_symmetric(h, 0, 1, -400.0 * x[0]);
        h.set(1, 1, 200.0);
    })
}

/// HS22: `(x₁ − 2)² + (x₂ − 1)²` with the linear `−x₁ − x₂ + 2 ≥ 0` and `−x₁² + x₂ ≥ 0`.
fn hs22() -> HsProblem {
    HsProblem::new(
        22,
        &[2.0, 2.0],
        |x| (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2),
        |x, g| {
            g[0] = 2.0 * (x[0] - 2.0);
            g[1] = 2.0 * (x[1] - 1.0);
        },
    )
    .rows(&[&[-1.0, -1.0]], &[-2.0], &[INF])
    .nonlinear(
        &[0.0],
        &[INF],
        |x, c| c[0] = -x[0] * x[0] + x[1],
        |x, j| {
            j.set(0, 0, -2.0 * x[0]);
            j.set(0, 1, 1.0);
        },
    )
    .constraint_hessian(|_, w, h| h.add(0, 0, -2.0 * w[0]))
    .optimum(1.0, Some(&[1.0, 1.0]))
    .hessian(|_, h| {
        h.set(0, 0, 2.0);
        h.set(1, 1, 2.0);
    })
}

/// HS26: `(x₁ − x₂)² + (x₂ − x₃)⁴` with `(1 + x₂²)x₁ + x₃⁴ − 3 = 0`. The published solution
/// `(1, 1, 1)` (value 0) is degenerate (the Hessian of the Lagrangian is singular on the tangent
/// space) and not the only global one: `(a, a, a)` with `a ≈ −1.7549` the real root of
/// `a³ + 2a² + 2a + 3 = 0` also has value 0. Solvers converge slowly (the quartic term), so `x*`
/// is only reached to about the fourth root of the cost tolerance.
fn hs26() -> HsProblem {
    HsProblem::new(
        26,
        &[-2.6, 2.0, 2.0],
        |x| (x[0] - x[1]).powi(2) + (x[1] - x[2]).powi(4),
        |x, g| {
            let (a, b) = (x[0] - x[1], x[1] - x[2]);
            g[0] = 2.0 * a;
            g[1] = -2.0 * a + 4.0 * b.powi(3);
            g[2] = -4.0 * b.powi(3);
        },
    )
    .nonlinear(
        &[0.0],
        &[0.0],
        |x, c| c[0] = (1.0 + x[1] * x[1]) * x[0] + x[2].powi(4) - 3.0,
        |x, j| {
            j.set(0, 0, 1.0 + x[1] * x[1]);
            j.set(0, 1, 2.0 * x[0] * x[1]);
            j.set(0, 2, 4.0 * x[2].powi(3));
        },
    )
    .constraint_hessian(|x, w, h| {
        h.add(0, 1, 2.0 * x[1] * w[0]);
        h.add(1, 0, 2.0 * x[1] * w[0]);
        h.add(1, 1, 2.0 * x[0] * w[0]);
        h.add(2, 2, 12.0 * x[2] * x[2] * w[0]);
    })
    .optimum(0.0, Some(&[1.0, 1.0, 1.0]))
    .hessian(|x, h| {
        let b2 = 12.0 * (x[1] - x[2]).powi(2);
        h.set(0, 0, 2.0);
        set_symmetric(h, 0, 1, -2.0);
        h.set(1, 1, 2.0 + b2);
        set_symmetric(h, 1, 2, -b2);
        h.set(2, 2, b2);
    })
}

/// HS27: `0.01(x₁ − 1)² + (x₂ − x₁²)²` with `x₁ + x₃² + 1 = 0`.
fn hs27() -> HsProblem {
    HsProblem::new(
        27,
        &[2.0, 2.0, 2.0],
        |x| 0.01 * (x[0] - 1.0).powi(2) + (x[1] - x[0] * x[0]).powi(2),
        |x, g| {
            let valley = x[1] - x[0] * x[0];
            g[0] = 0.02 * (x[0] - 1.0) - 4.0 * x[0] * valley;
            g[1] = 2.0 * valley;
            g[2] = 0.0;
        },
    )
    .nonlinear(
        &[0.0],
        &[0.0],
        |x, c| c[0] = x[0] + x[2] * x[2] + 1.0,
        |x, j| {
            j.set(0, 0, 1.0);
            j.set(0, 2, 2.0 * x[2]);
        },
    )
    .constraint_hessian(|_, w, h| h.add(2, 2, 2.0 * w[0]))
    .optimum(0.04, Some(&[-1.0, 1.0, 0.0]))
    .hessian(|x, h| {
        h.set(0, 0, 0.02 - 4.0 * x[1] + 12.0 * x[0] * x[0]);
        set_symmetric(h, 0, 1, -4.0 * x[0]);
        h.set(1, 1, 2.0);
    })
}

/// HS29: `−x₁x₂x₃` with `−x₁² − 2x₂² − 4x₃² + 48 ≥ 0`. The solutions are `(4, 2√2, 2)` and the
/// three others with two signs flipped, all with value `−16√2`; the one kept, all positive, is
/// the one reached from the start `(1, 1, 1)`.
fn hs29() -> HsProblem {
    HsProblem::new(
        29,
        &[1.0, 1.0, 1.0],
        |x| -x[0] * x[1] * x[2],
        |x, g| {
            g[0] = -x[1] * x[2];
            g[1] = -x[0] * x[2];
            g[2] = -x[0] * x[1];
        },
    )
    .nonlinear(
        &[0.0],
        &[INF],
        |x, c| c[0] = -x[0] * x[0] - 2.0 * x[1] * x[1] - 4.0 * x[2] * x[2] + 48.0,
        |x, j| {
            j.set(0, 0, -2.0 * x[0]);
            j.set(0, 1, -4.0 * x[1]);
            j.set(0, 2, -8.0 * x[2]);
        },
    )
    .constraint_hessian(|_, w, h| {
        h.add(0, 0, -2.0 * w[0]);
        h.add(1, 1, -4.0 * w[0]);
        h.add(2, 2, -8.0 * w[0]);
    })
    .optimum(-16.0 * SQRT_2, Some(&[4.0, 2.0 * SQRT_2, 2.0]))
    .hessian(|x, h| {
        set_symmetric(h, 0, 1, -x[2]);
        set_symmetric(h, 0, 2, -x[1]);
        set_symmetric(h, 1, 2, -x[0]);
    })
}

/// HS39: `−x₁` with `x₂ − x₁³ − x₃² = 0`, `x₁² − x₂ − x₄² = 0`.
fn hs39() -> HsProblem {
    HsProblem::new(
        39,
        &[2.0; 4],
        |x| -x[0],
        |_, g| {
            g.fill(0.0);
            g[0] = -1.0;
        },
    )
    .nonlinear(
        &[0.0, 0.0],
        &[0.0, 0.0],
        |x, c| {
            c[0] = x[1] - x[0].powi(3) - x[2] * x[2];
            c[1] = x[0] * x[0] - x[1] - x[3] * x[3];
        },
        |x, j| {
            j.set(0, 0, -3.0 * x[0] * x[0]);
            j.set(0, 1, 1.0);
            j.set(0, 2, -2.0 * x[2]);
            j.set(1, 0, 2.0 * x[0]);
            j.set(1, 1, -1.0);
            j.set(1, 3, -2.0 * x[3]);
        },
    )
    .constraint_hessian(|x, w, h| {
        h.add(0, 0, -6.0 * x[0] * w[0] + 2.0 * w[1]);
        h.add(2, 2, -2.0 * w[0]);
        h.add(3, 3, -2.0 * w[1]);
    })
    .optimum(-1.0, Some(&[1.0, 1.0, 0.0, 0.0]))
    .hessian(|_, _| {})
}

/// HS40: `−x₁x₂x₃x₄` with `x₁³ + x₂² − 1 = 0`, `x₁²x₄ − x₃ = 0`, `x₄² − x₂ = 0`; the solution is
/// `(2^(−1/3), 2^(−1/2), 2^(−11/12), 2^(−1/4))` with value `−¼` (and, flipping `x₃` and `x₄`
/// together, a second one; the one kept, all positive, is reached from the start).
fn hs40() -> HsProblem {
    HsProblem::new(
        40,
        &[0.8; 4],
        |x| -x[0] * x[1] * x[2] * x[3],
        |x, g| {
            g[0] = -x[1] * x[2] * x[3];
            g[1] = -x[0] * x[2] * x[3];
            g[2] = -x[0] * x[1] * x[3];
            g[3] = -x[0] * x[1] * x[2];
        },
    )
    .nonlinear(
        &[0.0; 3],
        &[0.0; 3],
        |x, c| {
            c[0] = x[0].powi(3) + x[1] * x[1] - 1.0;
            c[1] = x[0] * x[0] * x[3] - x[2];
            c[2] = x[3] * x[3] - x[1];
        },
        |x, j| {
            j.set(0, 0, 3.0 * x[0] * x[0]);
            j.set(0, 1, 2.0 * x[1]);
            j.set(1, 0, 2.0 * x[0] * x[3]);
            j.set(1, 2, -1.0);
            j.set(1, 3, x[0] * x[0]);
            j.set(2, 1, -1.0);
            j.set(2, 3, 2.0 * x[3]);
        },
    )
    .constraint_hessian(|x, w, h| {
        h.add(0, 0, 6.0 * x[0] * w[0] + 2.0 * x[3] * w[1]);
        h.add(1, 1, 2.0 * w[0]);
        h.add(0, 3, 2.0 * x[0] * w[1]);
        h.add(3, 0, 2.0 * x[0] * w[1]);
        h.add(3, 3, 2.0 * w[2]);
    })
    .optimum(
        -0.25,
        Some(&[
            2f64.powf(-1.0 / 3.0),
            2f64.powf(-0.5),
            2f64.powf(-11.0 / 12.0),
            2f64.powf(-0.25),
        ]),
    )
    .hessian(|x, h| {
        set_symmetric(h, 0, 1, -x[2] * x[3]);
        set_symmetric(h, 0, 2, -x[1] * x[3]);
        set_symmetric(h, 0, 3, -x[1] * x[2]);
        set_symmetric(h, 1, 2, -x[0] * x[3]);
        set_symmetric(h, 1, 3, -x[0] * x[2]);
        set_symmetric(h, 2, 3, -x[0] * x[1]);
    })
}

/// HS43 (Rosen–Suzuki): `x₁² + x₂² + 2x₃² + x₄² − 5x₁ − 5x₂ − 21x₃ + 7x₄` with three convex
/// quadratic inequalities; the solution `(0, 1, 2, −1)` (value −44) has the first and third
/// active.
fn hs43() -> HsProblem {
    HsProblem::new(
        43,
        &[0.0; 4],
        |x| {
            x[0] * x[0] + x[1] * x[1] + 2.0 * x[2] * x[2] + x[3] * x[3]
                - 5.0 * x[0]
                - 5.0 * x[1]
                - 21.0 * x[2]
                + 7.0 * x[3]
        },
        |x, g| {
            g[0] = 2.0 * x[0] - 5.0;
            g[1] = 2.0 * x[1] - 5.0;
            g[2] = 4.0 * x[2] - 21.0;
            g[3] = 2.0 * x[3] + 7.0;
        },
    )
    .nonlinear(
        &[0.0; 3],
        &[INF; 3],
        |x, c| {
            let (a, b, d, e) = (x[0], x[1], x[2], x[3]);
            c[0] = 8.0 - a * a - b * b - d * d - e * e - a + b - d + e;
            c[1] = 10.0 - a * a - 2.0 * b * b - d * d - 2.0 * e * e + a + e;
            c[2] = 5.0 - 2.0 * a * a - b * b - d * d - 2.0 * a + b + e;
        },
        |x, j| {
            for (col, value) in [
                -2.0 * x[0] - 1.0,
                -2.0 * x[1] + 1.0,
                -2.0 * x[2] - 1.0,
                -2.0 * x[3] + 1.0,
            ]
            .into_iter()
            .enumerate()
            {
                j.set(0, col, value);
            }
            for (col, value) in [
                -2.0 * x[0] + 1.0,
                -4.0 * x[1],
                -2.0 * x[2],
                -4.0 * x[3] + 1.0,
            ]
            .into_iter()
            .enumerate()
            {
                j.set(1, col, value);
            }
            for (col, value) in [-4.0 * x[0] - 2.0, -2.0 * x[1] + 1.0, -2.0 * x[2], 1.0]
                .into_iter()
                .enumerate()
            {
                j.set(2, col, value);
            }
        },
    )
    .constraint_hessian(|_, w, h| {
        let diagonals = [[-2.0; 4], [-2.0, -4.0, -2.0, -4.0], [-4.0, -2.0, -2.0, 0.0]];
        for (weight, diagonal) in w.iter().zip(diagonals) {
            for (i, value) in diagonal.into_iter().enumerate() {
                h.add(i, i, weight * value);
            }
        }
    })
    .optimum(-44.0, Some(&[0.0, 1.0, 2.0, -1.0]))
    .hessian(|_, h| {
        for (i, value) in [2.0, 2.0, 4.0, 2.0].into_iter().enumerate() {
            h.set(i, i, value);
        }
    })
}

/// `x₁²x₄ + sin(x₄ − x₅)` and `x₂ + x₃⁴x₄²`, the constraint functions of HS46 and HS77 (which
/// differ in the right-hand sides), minus `rhs`.
fn hs46_rows(x: &[f64], rhs: [f64; 2], c: &mut [f64]) {
    c[0] = x[0] * x[0] * x[3] + (x[3] - x[4]).sin() - rhs[0];
    c[1] = x[1] + x[2].powi(4) * x[3] * x[3] - rhs[1];
}

/// The Jacobian of [`hs46_rows`].
fn hs46_jacobian(x: &[f64], j: &mut DenseMatrix) {
    let cos = (x[3] - x[4]).cos();
    j.set(0, 0, 2.0 * x[0] * x[3]);
    j.set(0, 3, x[0] * x[0] + cos);
    j.set(0, 4, -cos);
    j.set(1, 1, 1.0);
    j.set(1, 2, 4.0 * x[2].powi(3) * x[3] * x[3]);
    j.set(1, 3, 2.0 * x[2].powi(4) * x[3]);
}

/// `Σ wᵢ ∇²gᵢ` of [`hs46_rows`].
fn hs46_weighted_hessian(x: &[f64], w: &[f64], h: &mut DenseMatrix) {
    let sin = (x[3] - x[4]).sin();
    h.add(0, 0, 2.0 * x[3] * w[0]);
    h.add(0, 3, 2.0 * x[0] * w[0]);
    h.add(3, 0, 2.0 * x[0] * w[0]);
    h.add(3, 3, -sin * w[0] + 2.0 * x[2].powi(4) * w[1]);
    h.add(3, 4, sin * w[0]);
    h.add(4, 3, sin * w[0]);
    h.add(4, 4, -sin * w[0]);
    h.add(2, 2, 12.0 * x[2] * x[2] * x[3] * x[3] * w[1]);
    h.add(2, 3, 8.0 * x[2].powi(3) * x[3] * w[1]);
    h.add(3, 2, 8.0 * x[2].powi(3) * x[3] * w[1]);
}

/// HS46: `(x₁ − x₂)² + (x₃ − 1)² + (x₄ − 1)⁴ + (x₅ − 1)⁶` with `x₁²x₄ + sin(x₄ − x₅) − 1 = 0`,
/// `x₂ + x₃⁴x₄² − 2 = 0`. The solution `(1, 1, 1, 1, 1)` (value 0, the unique zero of the cost on
/// the constraints) is degenerate: the quartic and sextic terms leave the Hessian of the
/// Lagrangian singular there, so solvers reach `x*` only to about the sixth root of their cost
/// tolerance.
fn hs46() -> HsProblem {
    HsProblem::new(
        46,
        &[0.5 * SQRT_2, 1.75, 0.5, 2.0, 2.0],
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
    .nonlinear(
        &[0.0; 2],
        &[0.0; 2],
        |x, c| hs46_rows(x, [1.0, 2.0], c),
        hs46_jacobian,
    )
    .constraint_hessian(hs46_weighted_hessian)
    .optimum(0.0, Some(&[1.0; 5]))
    .hessian(|x, h| {
        h.set(0, 0, 2.0);
        set_symmetric(h, 0, 1, -2.0);
        h.set(1, 1, 2.0);
        h.set(2, 2, 2.0);
        h.set(3, 3, 12.0 * (x[3] - 1.0).powi(2));
        h.set(4, 4, 30.0 * (x[4] - 1.0).powi(4));
    })
}

/// `x₁ + x₂² + x₃³`, `x₂ − x₃² + x₄` and `x₁x₅`, the constraint functions of HS47 and HS79
/// (which differ in the right-hand sides), minus `rhs`.
fn hs47_rows(x: &[f64], rhs: [f64; 3], c: &mut [f64]) {
    c[0] = x[0] + x[1] * x[1] + x[2].powi(3) - rhs[0];
    c[1] = x[1] - x[2] * x[2] + x[3] - rhs[1];
    c[2] = x[0] * x[4] - rhs[2];
}

/// The Jacobian of [`hs47_rows`].
fn hs47_jacobian(x: &[f64], j: &mut DenseMatrix) {
    j.set(0, 0, 1.0);
    j.set(0, 1, 2.0 * x[1]);
    j.set(0, 2, 3.0 * x[2] * x[2]);
    j.set(1, 1, 1.0);
    j.set(1, 2, -2.0 * x[2]);
    j.set(1, 3, 1.0);
    j.set(2, 0, x[4]);
    j.set(2, 4, x[0]);
}

/// `Σ wᵢ ∇²gᵢ` of [`hs47_rows`].
fn hs47_weighted_hessian(x: &[f64], w: &[f64], h: &mut DenseMatrix) {
    h.add(1, 1, 2.0 * w[0]);
    h.add(2, 2, 6.0 * x[2] * w[0] - 2.0 * w[1]);
    h.add(0, 4, w[2]);
    h.add(4, 0, w[2]);
}

/// HS47: `(x₁ − x₂)² + (x₂ − x₃)³ + (x₃ − x₄)⁴ + (x₄ − x₅)⁴` with `x₁ + x₂² + x₃³ − 3 = 0`,
/// `x₂ − x₃² + x₄ − 1 = 0`, `x₁x₅ − 1 = 0`.
///
/// The published solution `(1, 1, 1, 1, 1)` with value 0 is a KKT point (zero multipliers) but
/// not a minimum: along the feasible curve through it with `x₂ = 1 + s`, `x₃ = 1 − s` the cost is
/// `8s³ + O(s⁴)`, negative for `s < 0`. The solution kept is the local minimum below it,
/// value ≈ −0.0267142, which a quasi-Newton descent on the cost with `x₁, x₄, x₅` eliminated
/// reaches from the standard start; found offline that way and refined with Newton's method on
/// the KKT system (not published).
fn hs47() -> HsProblem {
    HsProblem::new(
        47,
        &[2.0, SQRT_2, -1.0, 2.0 - SQRT_2, 0.5],
        |x| {
            (x[0] - x[1]).powi(2)
                + (x[1] - x[2]).powi(3)
                + (x[2] - x[3]).powi(4)
                + (x[3] - x[4]).powi(4)
        },
        |x, g| {
            let (a, b, c, d) = (x[0] - x[1], x[1] - x[2], x[2] - x[3], x[3] - x[4]);
            g[0] = 2.0 * a;
            g[1] = -2.0 * a + 3.0 * b * b;
            g[2] = -3.0 * b * b + 4.0 * c.powi(3);
            g[3] = -4.0 * c.powi(3) + 4.0 * d.powi(3);
            g[4] = -4.0 * d.powi(3);
        },
    )
    .nonlinear(
        &[0.0; 3],
        &[0.0; 3],
        |x, c| hs47_rows(x, [3.0, 1.0, 1.0], c),
        hs47_jacobian,
    )
    .constraint_hessian(hs47_weighted_hessian)
    .optimum(
        -0.026714182693940918,
        Some(&[
            0.6770043948666404,
            0.7260894726520322,
            1.2154912142370975,
            1.7513294192355413,
            1.477095285617732,
        ]),
    )
    .hessian(|x, h| {
        let (b, c, d) = (x[1] - x[2], x[2] - x[3], x[3] - x[4]);
        let (c2, d2) = (12.0 * c * c, 12.0 * d * d);
        h.set(0, 0, 2.0);
        set_symmetric(h, 0, 1, -2.0);
        h.set(1, 1, 2.0 + 6.0 * b);
        set_symmetric(h, 1, 2, -6.0 * b);
        h.set(2, 2, 6.0 * b + c2);
        set_symmetric(h, 2, 3, -c2);
        h.set(3, 3, c2 + d2);
        set_symmetric(h, 3, 4, -d2);
        h.set(4, 4, d2);
    })
}

/// HS60: `(x₁ − 1)² + (x₁ − x₂)² + (x₂ − x₃)⁴` with `x₁(1 + x₂²) + x₃⁴ − 4 − 3√2 = 0`,
/// `−10 ≤ x ≤ 10`. Solution refined from the published (1.104859024, 1.196674194, 1.535262257),
/// 0.03256820025.
fn hs60() -> HsProblem {
    HsProblem::new(
        60,
        &[2.0; 3],
        |x| (x[0] - 1.0).powi(2) + (x[0] - x[1]).powi(2) + (x[1] - x[2]).powi(4),
        |x, g| {
            let (a, b) = (x[0] - x[1], x[1] - x[2]);
            g[0] = 2.0 * (x[0] - 1.0) + 2.0 * a;
            g[1] = -2.0 * a + 4.0 * b.powi(3);
            g[2] = -4.0 * b.powi(3);
        },
    )
    .bounds(&[-10.0; 3], &[10.0; 3])
    .nonlinear(
        &[0.0],
        &[0.0],
        |x, c| c[0] = x[0] * (1.0 + x[1] * x[1]) + x[2].powi(4) - 4.0 - 3.0 * SQRT_2,
        |x, j| {
            j.set(0, 0, 1.0 + x[1] * x[1]);
            j.set(0, 1, 2.0 * x[0] * x[1]);
            j.set(0, 2, 4.0 * x[2].powi(3));
        },
    )
    .constraint_hessian(|x, w, h| {
        h.add(0, 1, 2.0 * x[1] * w[0]);
        h.add(1, 0, 2.0 * x[1] * w[0]);
        h.add(1, 1, 2.0 * x[0] * w[0]);
        h.add(2, 2, 12.0 * x[2] * x[2] * w[0]);
    })
    .optimum(
        0.03256820025506984,
        Some(&[1.1048590197333166, 1.1966741822882572, 1.535262260325326]),
    )
    .hessian(|x, h| {
        let b2 = 12.0 * (x[1] - x[2]).powi(2);
        h.set(0, 0, 4.0);
        set_symmetric(h, 0, 1, -2.0);
        h.set(1, 1, 2.0 + b2);
        set_symmetric(h, 1, 2, -b2);
        h.set(2, 2, b2);
    })
}

/// HS61: `4x₁² + 2x₂² + 2x₃² − 33x₁ + 16x₂ − 24x₃` with `3x₁ − 2x₂² − 7 = 0`,
/// `4x₁ − x₃² − 11 = 0`. Solution refined from the published (5.326770157, −2.118998639,
/// 3.210464239), −143.6461422.
fn hs61() -> HsProblem {
    HsProblem::new(
        61,
        &[0.0; 3],
        |x| {
            4.0 * x[0] * x[0] + 2.0 * x[1] * x[1] + 2.0 * x[2] * x[2] - 33.0 * x[0] + 16.0 * x[1]
                - 24.0 * x[2]
        },
        |x, g| {
            g[0] = 8.0 * x[0] - 33.0;
            g[1] = 4.0 * x[1] + 16.0;
            g[2] = 4.0 * x[2] - 24.0;
        },
    )
    .nonlinear(
        &[0.0; 2],
        &[0.0; 2],
        |x, c| {
            c[0] = 3.0 * x[0] - 2.0 * x[1] * x[1] - 7.0;
            c[1] = 4.0 * x[0] - x[2] * x[2] - 11.0;
        },
        |x, j| {
            j.set(0, 0, 3.0);
            j.set(0, 1, -4.0 * x[1]);
            j.set(1, 0, 4.0);
            j.set(1, 2, -2.0 * x[2]);
        },
    )
    .constraint_hessian(|_, w, h| {
        h.add(1, 1, -4.0 * w[0]);
        h.add(2, 2, -2.0 * w[1]);
    })
    .optimum(
        -143.64614219778025,
        Some(&[5.326770135563928, -2.118998632218976, 3.2104642253505506]),
    )
    .hessian(|_, h| {
        h.set(0, 0, 8.0);
        h.set(1, 1, 4.0);
        h.set(2, 2, 4.0);
    })
}

/// HS63: `1000 − x₁² − 2x₂² − x₃² − x₁x₂ − x₁x₃` with the linear `8x₁ + 14x₂ + 7x₃ − 56 = 0`,
/// `x₁² + x₂² + x₃² − 25 = 0`, `x ≥ 0`. Solution refined from the published (3.512118414,
/// 0.2169881741, 3.552174034), 961.7151721, whose digits are off by up to 3e-6 (the published
/// point misses the linear row by 1.3e-8).
fn hs63() -> HsProblem {
    HsProblem::new(
        63,
        &[2.0; 3],
        |x| 1000.0 - x[0] * x[0] - 2.0 * x[1] * x[1] - x[2] * x[2] - x[0] * x[1] - x[0] * x[2],
        |x, g| {
            g[0] = -2.0 * x[0] - x[1] - x[2];
            g[1] = -4.0 * x[1] - x[0];
            g[2] = -2.0 * x[2] - x[0];
        },
    )
    .bounds(&[0.0; 3], &[INF; 3])
    .rows(&[&[8.0, 14.0, 7.0]], &[56.0], &[56.0])
    .nonlinear(
        &[0.0],
        &[0.0],
        |x, c| c[0] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] - 25.0,
        |x, j| {
            for (col, xi) in x.iter().enumerate() {
                j.set(0, col, 2.0 * xi);
            }
        },
    )
    .constraint_hessian(|_, w, h| {
        for i in 0..3 {
            h.add(i, i, 2.0 * w[0]);
        }
    })
    .optimum(
        961.7151721300521,
        Some(&[3.51212134187472, 0.2169879415152233, 3.5521711548270165]),
    )
    .hessian(|_, h| {
        h.set(0, 0, -2.0);
        h.set(1, 1, -4.0);
        h.set(2, 2, -2.0);
        set_symmetric(h, 0, 1, -1.0);
        set_symmetric(h, 0, 2, -1.0);
    })
}

/// HS71: `x₁x₄(x₁ + x₂ + x₃) + x₃` with `x₁x₂x₃x₄ − 25 ≥ 0`, `x₁² + x₂² + x₃² + x₄² − 40 = 0`,
/// `1 ≤ x ≤ 5`. Solution refined from the published (1, 4.742994, 3.8211503, 1.3794082),
/// 17.0140173, whose `x₂` is off by 6e-6 (4.7429996…).
fn hs71() -> HsProblem {
    HsProblem::new(
        71,
        &[1.0, 5.0, 5.0, 1.0],
        |x| x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
        |x, g| {
            g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
            g[1] = x[0] * x[3];
            g[2] = x[0] * x[3] + 1.0;
            g[3] = x[0] * (x[0] + x[1] + x[2]);
        },
    )
    .bounds(&[1.0; 4], &[5.0; 4])
    .nonlinear(
        &[0.0, 0.0],
        &[INF, 0.0],
        |x, c| {
            c[0] = x[0] * x[1] * x[2] * x[3] - 25.0;
            c[1] = x.iter().map(|xi| xi * xi).sum::<f64>() - 40.0;
        },
        |x, j| {
            j.set(0, 0, x[1] * x[2] * x[3]);
            j.set(0, 1, x[0] * x[2] * x[3]);
            j.set(0, 2, x[0] * x[1] * x[3]);
            j.set(0, 3, x[0] * x[1] * x[2]);
            for (col, xi) in x.iter().enumerate() {
                j.set(1, col, 2.0 * xi);
            }
        },
    )
    .constraint_hessian(|x, w, h| {
        add_product_hessian(x, w[0], h);
        for i in 0..4 {
            h.add(i, i, 2.0 * w[1]);
        }
    })
    .optimum(
        17.0140172891563,
        Some(&[
            1.0,
            4.742999637264417,
            3.8211499841848737,
            1.3794082931726723,
        ]),
    )
    .hessian(|x, h| {
        h.set(0, 0, 2.0 * x[3]);
        set_symmetric(h, 0, 1, x[3]);
        set_symmetric(h, 0, 2, x[3]);
        set_symmetric(h, 0, 3, 2.0 * x[0] + x[1] + x[2]);
        set_symmetric(h, 1, 3, x[0]);
        set_symmetric(h, 2, 3, x[0]);
    })
}

/// HS77: `(x₁ − 1)² + (x₁ − x₂)² + (x₃ − 1)² + (x₄ − 1)⁴ + (x₅ − 1)⁶` with
/// `x₁²x₄ + sin(x₄ − x₅) − 2√2 = 0`, `x₂ + x₃⁴x₄² − 8 − √2 = 0`. Solution refined from the
/// published (1.166172, 1.182111, 1.380257, 1.506036, 0.6109203), 0.24150513.
fn hs77() -> HsProblem {
    HsProblem::new(
        77,
        &[2.0; 5],
        |x| {
            (x[0] - 1.0).powi(2)
                + (x[0] - x[1]).powi(2)
                + (x[2] - 1.0).powi(2)
                + (x[3] - 1.0).powi(4)
                + (x[4] - 1.0).powi(6)
        },
        |x, g| {
            g[0] = 2.0 * (x[0] - 1.0) + 2.0 * (x[0] - x[1]);
            g[1] = -2.0 * (x[0] - x[1]);
            g[2] = 2.0 * (x[2] - 1.0);
            g[3] = 4.0 * (x[3] - 1.0).powi(3);
            g[4] = 6.0 * (x[4] - 1.0).powi(5);
        },
    )
    .nonlinear(
        &[0.0; 2],
        &[0.0; 2],
        |x, c| hs46_rows(x, [2.0 * SQRT_2, 8.0 + SQRT_2], c),
        hs46_jacobian,
    )
    .constraint_hessian(hs46_weighted_hessian)
    .optimum(
        0.24150512879017869,
        Some(&[
            1.1661721897092985,
            1.1821113888027044,
            1.3802570431454597,
            1.5060362736230457,
            0.6109201960430908,
        ]),
    )
    .hessian(|x, h| {
        h.set(0, 0, 4.0);
        set_symmetric(h, 0, 1, -2.0);
        h.set(1, 1, 2.0);
        h.set(2, 2, 2.0);
        h.set(3, 3, 12.0 * (x[3] - 1.0).powi(2));
        h.set(4, 4, 30.0 * (x[4] - 1.0).powi(4));
    })
}

/// The product `x₁x₂⋯xₙ` (of every entry of `x`).
fn product(x: &[f64]) -> f64 {
    x.iter().product()
}

/// The gradient of [`product`]: entry `i` is the product of the others (no division, so exact at
/// zeros).
fn product_gradient(x: &[f64], g: &mut [f64]) {
    for (i, gi) in g.iter_mut().enumerate() {
        *gi = x
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != i)
            .map(|(_, xk)| xk)
            .product();
    }
}

/// Adds `weight ∇²(x₁x₂⋯xₙ)` to `h`: entry `(i, j)`, `i ≠ j`, is the product of the others.
fn add_product_hessian(x: &[f64], weight: f64, h: &mut DenseMatrix) {
    for i in 0..x.len() {
        for j in 0..x.len() {
            if i != j {
                let others: f64 = x
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != i && *k != j)
                    .map(|(_, xk)| xk)
                    .product();
                h.add(i, j, weight * others);
            }
        }
    }
}

/// `Σxᵢ² − 10`, `x₂x₃ − 5x₄x₅` and `x₁³ + x₂³ + 1`, the constraints of HS78 and HS80.
fn hs78_rows(x: &[f64], c: &mut [f64]) {
    c[0] = x.iter().map(|xi| xi * xi).sum::<f64>() - 10.0;
    c[1] = x[1] * x[2] - 5.0 * x[3] * x[4];
    c[2] = x[0].powi(3) + x[1].powi(3) + 1.0;
}

/// The Jacobian of [`hs78_rows`].
fn hs78_jacobian(x: &[f64], j: &mut DenseMatrix) {
    for (col, xi) in x.iter().enumerate() {
        j.set(0, col, 2.0 * xi);
    }
    j.set(1, 1, x[2]);
    j.set(1, 2, x[1]);
    j.set(1, 3, -5.0 * x[4]);
    j.set(1, 4, -5.0 * x[3]);
    j.set(2, 0, 3.0 * x[0] * x[0]);
    j.set(2, 1, 3.0 * x[1] * x[1]);
}

/// `Σ wᵢ ∇²gᵢ` of [`hs78_rows`].
fn hs78_weighted_hessian(x: &[f64], w: &[f64], h: &mut DenseMatrix) {
    for i in 0..5 {
        h.add(i, i, 2.0 * w[0]);
    }
    h.add(1, 2, w[1]);
    h.add(2, 1, w[1]);
    h.add(3, 4, -5.0 * w[1]);
    h.add(4, 3, -5.0 * w[1]);
    h.add(0, 0, 6.0 * x[0] * w[2]);
    h.add(1, 1, 6.0 * x[1] * w[2]);
}

/// The solution of HS78 and HS80, refined from HS78's published (−1.717142, 1.595708, 1.827248,
/// −0.7636429, −0.7636435): exactly, `x₄ = x₅`.
const HS78_SOLUTION: [f64; 5] = [
    -1.7171435703943823,
    1.5957096901835544,
    1.8272457529271946,
    -0.7636430781841304,
    -0.7636430781841304,
];

/// HS78: `x₁x₂x₃x₄x₅` with `Σxᵢ² − 10 = 0`, `x₂x₃ − 5x₄x₅ = 0`, `x₁³ + x₂³ + 1 = 0`. Solution
/// refined from the published (−1.717142, 1.595708, 1.827248, −0.7636429, −0.7636435),
/// −2.91970041 ([`HS78_SOLUTION`]).
fn hs78() -> HsProblem {
    HsProblem::new(78, &[-2.0, 1.5, 2.0, -1.0, -1.0], product, product_gradient)
        .nonlinear(&[0.0; 3], &[0.0; 3], hs78_rows, hs78_jacobian)
        .constraint_hessian(hs78_weighted_hessian)
        .optimum(-2.919700408963679, Some(&HS78_SOLUTION))
        .hessian(|x, h| add_product_hessian(x, 1.0, h))
}

/// HS79: `(x₁ − 1)² + (x₁ − x₂)² + (x₂ − x₃)² + (x₃ − x₄)⁴ + (x₄ − x₅)⁴` with
/// `x₁ + x₂² + x₃³ − 2 − 3√2 = 0`, `x₂ − x₃² + x₄ + 2 − 2√2 = 0`, `x₁x₅ − 2 = 0`. Solution
/// refined from the published (1.191127, 1.362603, 1.472818, 1.635017, 1.679081), 0.0787768209.
fn hs79() -> HsProblem {
    HsProblem::new(
        79,
        &[2.0; 5],
        |x| {
            (x[0] - 1.0).powi(2)
                + (x[0] - x[1]).powi(2)
                + (x[1] - x[2]).powi(2)
                + (x[2] - x[3]).powi(4)
                + (x[3] - x[4]).powi(4)
        },
        |x, g| {
            let (a, b, c, d) = (x[0] - x[1], x[1] - x[2], x[2] - x[3], x[3] - x[4]);
            g[0] = 2.0 * (x[0] - 1.0) + 2.0 * a;
            g[1] = -2.0 * a + 2.0 * b;
            g[2] = -2.0 * b + 4.0 * c.powi(3);
            g[3] = -4.0 * c.powi(3) + 4.0 * d.powi(3);
            g[4] = -4.0 * d.powi(3);
        },
    )
    .nonlinear(
        &[0.0; 3],
        &[0.0; 3],
        |x, c| hs47_rows(x, [2.0 + 3.0 * SQRT_2, -2.0 + 2.0 * SQRT_2, 2.0], c),
        hs47_jacobian,
    )
    .constraint_hessian(hs47_weighted_hessian)
    .optimum(
        0.07877682087105692,
        Some(&[
            1.1911274563110514,
            1.3626031649617423,
            1.4728179315120877,
            1.6350166191679931,
            1.6790814361664075,
        ]),
    )
    .hessian(|x, h| {
        let (c, d) = (x[2] - x[3], x[3] - x[4]);
        let (c2, d2) = (12.0 * c * c, 12.0 * d * d);
        h.set(0, 0, 4.0);
        set_symmetric(h, 0, 1, -2.0);
        h.set(1, 1, 4.0);
        set_symmetric(h, 1, 2, -2.0);
        h.set(2, 2, 2.0 + c2);
        set_symmetric(h, 2, 3, -c2);
        h.set(3, 3, c2 + d2);
        set_symmetric(h, 3, 4, -d2);
        h.set(4, 4, d2);
    })
}

/// HS80: `exp(x₁x₂x₃x₄x₅)` with the constraints of HS78 and `|x₁|, |x₂| ≤ 2.3`,
/// `|x₃|, |x₄|, |x₅| ≤ 3.2` (inactive at the solution, which is HS78's, [`HS78_SOLUTION`]). The
/// published value 0.0539498478 is kept to the refined digits; the published solution
/// (−1.717142, 1.159571, 1.827248, −0.7636474, −0.7636390) has a misprinted `x₂` (1.595709…).
fn hs80() -> HsProblem {
    HsProblem::new(
        80,
        &[-2.0, 2.0, 2.0, -1.0, -1.0],
        |x| product(x).exp(),
        |x, g| {
            product_gradient(x, g);
            let scale = product(x).exp();
            g.iter_mut().for_each(|gi| *gi *= scale);
        },
    )
    .bounds(&[-2.3, -2.3, -3.2, -3.2, -3.2], &[2.3, 2.3, 3.2, 3.2, 3.2])
    .nonlinear(&[0.0; 3], &[0.0; 3], hs78_rows, hs78_jacobian)
    .constraint_hessian(hs78_weighted_hessian)
    .optimum(0.05394984777027203, Some(&HS78_SOLUTION))
    .hessian(|x, h| {
        let scale = product(x).exp();
        let mut g = [0.0; 5];
        product_gradient(x, &mut g);
        add_product_hessian(x, scale, h);
        for i in 0..5 {
            for j in 0..5 {
                h.add(i, j, scale * g[i] * g[j]);
            }
        }
    })
}
