//! HS-style problems (bounds and linear constraints, a published-style start and a known
//! solution) whose curvature is singular, nearly singular or indefinite, each with its exact
//! Hessian and, where the cost is a sum of squares, its Gauss-Newton residuals.
//!
//! The quadratic problems are built backwards from their solution `x*`: `f = ½xᵀHx + cᵀx` with
//! `c = g* − Hx*`, where `g* = ∇f(x*)` satisfies the KKT conditions with positive multipliers on
//! the active bounds, and the Hessian restricted to the free variables is positive definite (or,
//! for the singular ones, positive semidefinite with the solution pinned by active bounds), so
//! `x*` is the unique minimiser.
//!
//! # Example
//! ```
//! use mpc_core::Problem;
//! use mpc_test_problems::hock_schittkowski::{curvature, Offer};
//!
//! for case in curvature::all() {
//!     assert!(case.offers().contains(&Offer::ExactHessian), "{}", case.name());
//!     let point = case.optimum_point().expect("every problem has its solution");
//!     assert!(case.constraints().max_violation(point) <= 1e-12);
//! }
//! # Ok::<(), mpc_core::CoreError>(())
//! ```

use mpc_core::DenseMatrix;

use super::{set_symmetric, HsProblem};

const INF: f64 = f64::INFINITY;
const NEG_INF: f64 = f64::NEG_INFINITY;

/// The weak eigenvalue of [`near_singular`]'s quadratic: a pivot far below any sensible
/// threshold (relative to the unit scale of the matrix) but positive.
const WEAK_CURVATURE: f64 = 1e-11;

/// Problems whose exact Hessian (and Gauss-Newton matrix, where offered) is singular everywhere.
pub fn singular() -> Vec<HsProblem> {
    vec![
        singular_quadratic(),
        singular_linear_residual(),
        singular_curved_residual(),
    ]
}

/// Problems whose exact Hessian (and Gauss-Newton matrix) is positive definite but nearly
/// singular.
pub fn near_singular() -> Vec<HsProblem> {
    vec![
        near_singular_quadratic(),
        near_singular_hs3(),
        near_singular_residuals::<5>(),
        near_singular_residuals::<3>(),
    ]
}

/// Problems whose exact Hessian is indefinite: at the solution with a positive definite reduced
/// Hessian on the active constraints, or only away from the solution.
pub fn indefinite() -> Vec<HsProblem> {
    vec![indefinite_bound(), indefinite_row(), saddle_start()]
}

/// Every problem of this module.
pub fn all() -> Vec<HsProblem> {
    let mut problems = singular();
    problems.extend(near_singular());
    problems.extend(indefinite());
    problems
}

/// `H = [[1, 1], [1, 1 + η]]`, its gradient `Hx + c` with `c = (−0.5, 0.5 − 0.5η)`.
fn weak_quadratic_gradient(x: &[f64], g: &mut [f64], eta: f64) {
    g[0] = x[0] + x[1] - 0.5;
    g[1] = x[0] + (1.0 + eta) * x[1] + 0.5;
}

/// SINGULAR-Q: `½(x₁ + x₂)² − ½x₁ + ½x₂` on `[0, 1]²`: linear along `(1, −1)`, the direction
/// of the Hessian's null space; solution `(0.5, 0)` (`x₂` on its lower bound with multiplier 1).
fn singular_quadratic() -> HsProblem {
    HsProblem::new(
        0,
        &[1.0, 1.0],
        |x| 0.5 * (x[0] + x[1]).powi(2) - 0.5 * x[0] + 0.5 * x[1],
        |x, g| weak_quadratic_gradient(x, g, 0.0),
    )
    .named("SINGULAR-Q")
    .bounds(&[0.0; 2], &[1.0; 2])
    .optimum(-0.125, Some(&[0.5, 0.0]))
    .hessian(|_, h| {
        h.set(0, 0, 1.0);
        set_symmetric(h, 0, 1, 1.0);
        h.set(1, 1, 1.0);
    })
}

/// NEAR-SINGULAR-Q: SINGULAR-Q with `η x₂²/2` added (`η` = [`WEAK_CURVATURE`]): the Hessian's
/// second Cholesky pivot is `η`; same solution.
fn near_singular_quadratic() -> HsProblem {
    HsProblem::new(
        0,
        &[1.0, 1.0],
        |x| {
            0.5 * (x[0] + x[1]).powi(2) + 0.5 * WEAK_CURVATURE * x[1] * x[1] - 0.5 * x[0]
                + 0.5 * x[1]
        },
        |x, g| weak_quadratic_gradient(x, g, WEAK_CURVATURE),
    )
    .named("NEAR-SINGULAR-Q")
    .bounds(&[0.0; 2], &[1.0; 2])
    .optimum(-0.125, Some(&[0.5, 0.0]))
    .hessian(|_, h| {
        h.set(0, 0, 1.0);
        set_symmetric(h, 0, 1, 1.0);
        h.set(1, 1, 1.0 + WEAK_CURVATURE);
    })
}

/// NEAR-SINGULAR-HS3: HS3 (`x₂ + 10⁻⁵(x₂ − x₁)²`, `x₂ ≥ 0`, start `(10, 1)`) plus `10⁻¹²x₁²`:
/// the Hessian's second pivot is about `2·10⁻¹²`, positive but negligible against the scale 1;
/// the solution is still `(0, 0)`.
fn near_singular_hs3() -> HsProblem {
    HsProblem::new(
        0,
        &[10.0, 1.0],
        |x| x[1] + 1e-5 * (x[1] - x[0]).powi(2) + 1e-12 * x[0] * x[0],
        |x, g| {
            g[0] = -2e-5 * (x[1] - x[0]) + 2e-12 * x[0];
            g[1] = 1.0 + 2e-5 * (x[1] - x[0]);
        },
    )
    .named("NEAR-SINGULAR-HS3")
    .bounds(&[NEG_INF, 0.0], &[INF, INF])
    .optimum(0.0, Some(&[0.0, 0.0]))
    .hessian(|_, h| {
        h.set(0, 0, 2e-5 + 2e-12);
        set_symmetric(h, 0, 1, -2e-5);
        h.set(1, 1, 2e-5);
    })
}

/// SINGULAR-GN: `½(x₁ + 2x₂ + 3x₃ − 7)²` on `[0, 1]³`: the Hessian (= the Gauss-Newton matrix)
/// has rank 1; the solution is the corner `(1, 1, 1)` (residual −1, multipliers 1, 2, 3).
fn singular_linear_residual() -> HsProblem {
    HsProblem::new(
        0,
        &[0.0; 3],
        |x| 0.5 * (x[0] + 2.0 * x[1] + 3.0 * x[2] - 7.0).powi(2),
        |x, g| {
            let r = x[0] + 2.0 * x[1] + 3.0 * x[2] - 7.0;
            g.copy_from_slice(&[r, 2.0 * r, 3.0 * r]);
        },
    )
    .named("SINGULAR-GN")
    .bounds(&[0.0; 3], &[1.0; 3])
    .optimum(0.5, Some(&[1.0; 3]))
    .hessian(|_, h| {
        let a = [1.0, 2.0, 3.0];
        for i in 0..3 {
            for j in 0..3 {
                h.set(i, j, a[i] * a[j]);
            }
        }
    })
    .residuals(1, 0.0, |x, r, j| {
        r[0] = x[0] + 2.0 * x[1] + 3.0 * x[2] - 7.0;
        for (col, value) in [1.0, 2.0, 3.0].into_iter().enumerate() {
            j.set(0, col, value);
        }
    })
}

/// SINGULAR-GN-CURVED: `½(x₁ + x₂² − 4)²` on `[0, 1] × [0, √2]`: one residual in two
/// variables, so the Gauss-Newton matrix is singular everywhere (and the Hessian
/// `JᵀJ + r·diag(0, 2)` indefinite at the solution `(1, √2)`, residual −1, both bounds active
/// with multipliers 1 and 2√2).
fn singular_curved_residual() -> HsProblem {
    HsProblem::new(
        0,
        &[0.0, 0.5],
        |x| 0.5 * (x[0] + x[1] * x[1] - 4.0).powi(2),
        |x, g| {
            let r = x[0] + x[1] * x[1] - 4.0;
            g[0] = r;
            g[1] = 2.0 * x[1] * r;
        },
    )
    .named("SINGULAR-GN-CURVED")
    .bounds(&[0.0; 2], &[1.0, 2f64.sqrt()])
    .optimum(0.5, Some(&[1.0, 2f64.sqrt()]))
    .hessian(|x, h| {
        let r = x[0] + x[1] * x[1] - 4.0;
        h.set(0, 0, 1.0);
        set_symmetric(h, 0, 1, 2.0 * x[1]);
        h.set(1, 1, 4.0 * x[1] * x[1] + 2.0 * r);
    })
    .residuals(1, 0.0, |x, r, j| {
        r[0] = x[0] + x[1] * x[1] - 4.0;
        j.set(0, 0, 1.0);
        j.set(0, 1, 2.0 * x[1]);
    })
}

/// NEAR-SINGULAR-GN-1e-`D`: `½(x₁ + x₂ − 2)² + ½ε²(x₁² + x₂²)` with `ε = 10^−D` and
/// `x ≥ (1, 2)`: the Gauss-Newton matrix (= the Hessian) has eigenvalues `2 + ε²` and `ε²`; the
/// solution is the corner `(1, 2)` (multipliers `1 + ε²`, `1 + 2ε²`) with value `½ + 5ε²/2`.
fn near_singular_residuals<const D: i32>() -> HsProblem {
    let epsilon = 10f64.powi(-D);
    HsProblem::new(
        0,
        &[3.0, 4.0],
        |x| weak_residual_cost(x, 10f64.powi(-D)),
        |x, g| weak_residual_gradient(x, g, 10f64.powi(-D)),
    )
    .named(&format!("NEAR-SINGULAR-GN-1e-{D}"))
    .bounds(&[1.0, 2.0], &[INF; 2])
    .optimum(0.5 + 2.5 * epsilon * epsilon, Some(&[1.0, 2.0]))
    .hessian(|_, h| weak_residual_hessian(h, 10f64.powi(-D)))
    .residuals(3, 0.0, |x, r, j| weak_residuals(x, r, j, 10f64.powi(-D)))
}

fn weak_residual_cost(x: &[f64], epsilon: f64) -> f64 {
    0.5 * (x[0] + x[1] - 2.0).powi(2) + 0.5 * epsilon * epsilon * (x[0] * x[0] + x[1] * x[1])
}

fn weak_residual_gradient(x: &[f64], g: &mut [f64], epsilon: f64) {
    let r = x[0] + x[1] - 2.0;
    g[0] = r + epsilon * epsilon * x[0];
    g[1] = r + epsilon * epsilon * x[1];
}

fn weak_residual_hessian(h: &mut DenseMatrix, epsilon: f64) {
    h.set(0, 0, 1.0 + epsilon * epsilon);
    set_symmetric(h, 0, 1, 1.0);
    h.set(1, 1, 1.0 + epsilon * epsilon);
}

fn weak_residuals(x: &[f64], r: &mut [f64], j: &mut DenseMatrix, epsilon: f64) {
    r.copy_from_slice(&[x[0] + x[1] - 2.0, epsilon * x[0], epsilon * x[1]]);
    j.set(0, 0, 1.0);
    j.set(0, 1, 1.0);
    j.set(1, 0, epsilon);
    j.set(2, 1, epsilon);
}

/// INDEFINITE-BOUND: `(x₁ − 1)² + (x₁ − 1)⁴ + x₁x₂ − 10x₂² + 20x₂` with `0 ≤ x₂ ≤ 1`: the
/// Hessian `[[2 + 12(x₁ − 1)², 1], [1, −20]]` is indefinite everywhere; at the solution `(1, 0)`
/// the bound on `x₂` is active (multiplier 21) and the reduced Hessian is `2`.
fn indefinite_bound() -> HsProblem {
    HsProblem::new(
        0,
        &[3.0, 0.9],
        |x| {
            (x[0] - 1.0).powi(2) + (x[0] - 1.0).powi(4) + x[0] * x[1] - 10.0 * x[1] * x[1]
                + 20.0 * x[1]
        },
        |x, g| {
            g[0] = 2.0 * (x[0] - 1.0) + 4.0 * (x[0] - 1.0).powi(3) + x[1];
            g[1] = x[0] - 20.0 * x[1] + 20.0;
        },
    )
    .named("INDEFINITE-BOUND")
    .bounds(&[NEG_INF, 0.0], &[INF, 1.0])
    .optimum(0.0, Some(&[1.0, 0.0]))
    .hessian(|x, h| {
        h.set(0, 0, 2.0 + 12.0 * (x[0] - 1.0).powi(2));
        set_symmetric(h, 0, 1, 1.0);
        h.set(1, 1, -20.0);
    })
}

/// INDEFINITE-ROW: `‖x‖² − 3(x₁x₂ + x₁x₃ + x₂x₃) + ¼Σ(xᵢ − 1)⁴` with `x₁ + x₂ + x₃ ≤ 3`: the
/// Hessian is `5I − 3·11ᵀ` plus the quartic's, with eigenvalue −4 along `(1, 1, 1)` at the
/// solution `(1, 1, 1)`, where the row is active (multiplier 4) and the reduced Hessian on the
/// plane is `5I`.
fn indefinite_row() -> HsProblem {
    HsProblem::new(
        0,
        &[0.5, 0.0, 2.0],
        |x| {
            let square: f64 = x.iter().map(|v| v * v).sum();
            let pairs = x[0] * x[1] + x[0] * x[2] + x[1] * x[2];
            let quartic: f64 = x.iter().map(|v| 0.25 * (v - 1.0).powi(4)).sum();
            square - 3.0 * pairs + quartic
        },
        |x, g| {
            let sum: f64 = x.iter().sum();
            for (g, v) in g.iter_mut().zip(x) {
                *g = 2.0 * v - 3.0 * (sum - v) + (v - 1.0).powi(3);
            }
        },
    )
    .named("INDEFINITE-ROW")
    .rows(&[&[1.0; 3]], &[NEG_INF], &[3.0])
    .optimum(-6.0, Some(&[1.0; 3]))
    .hessian(|x, h| {
        for (i, v) in x.iter().enumerate() {
            h.set(i, i, 2.0 + 3.0 * (v - 1.0).powi(2));
            for j in i + 1..3 {
                set_symmetric(h, i, j, -3.0);
            }
        }
    })
}

/// SADDLE-START: `¼x₁⁴ − ½x₁² + ½x₂² + ¼x₁²x₂²`, unconstrained, from `(0.01, 1)` next to the
/// saddle at the origin, where the Hessian is indefinite (`H₁₁ ≈ −0.5`); it is positive definite
/// near the minimiser `(1, 0)` (value −¼) that the start leads to.
fn saddle_start() -> HsProblem {
    HsProblem::new(
        0,
        &[0.01, 1.0],
        |x| {
            0.25 * x[0].powi(4) - 0.5 * x[0] * x[0]
                + 0.5 * x[1] * x[1]
                + 0.25 * x[0] * x[0] * x[1] * x[1]
        },
        |x, g| {
            g[0] = x[0].powi(3) - x[0] + 0.5 * x[0] * x[1] * x[1];
            g[1] = x[1] + 0.5 * x[0] * x[0] * x[1];
        },
    )
    .named("SADDLE-START")
    .optimum(-0.25, Some(&[1.0, 0.0]))
    .hessian(|x, h| {
        h.set(0, 0, 3.0 * x[0] * x[0] - 1.0 + 0.5 * x[1] * x[1]);
        set_symmetric(h, 0, 1, x[0] * x[1]);
        h.set(1, 1, 1.0 + 0.5 * x[0] * x[0]);
    })
}

#[cfg(test)]
mod tests {
    use mpc_core::Problem;
    use mpc_solvers::{check_curvature, check_gauss_newton, check_gradient, GradientCheckOptions};

    use super::*;
    use crate::hock_schittkowski::Offer;

    #[test]
    fn derivatives_match_finite_differences_at_the_start_and_the_solution() {
        let options = GradientCheckOptions::default();
        for case in all() {
            let point = case.optimum_point().unwrap().to_vec();
            for x in [case.start().to_vec(), point] {
                let gradient = check_gradient(&case, &mut (), &x, &options).unwrap();
                assert!(gradient.passed, "{}: {gradient}", case.name());
                let exact = case.offering(Offer::ExactHessian).unwrap();
                let hessian = check_curvature(&exact, &mut (), &x, &options)
                    .unwrap()
                    .unwrap();
                assert!(hessian.passed, "{}: {hessian}", case.name());
                if let Some(residuals) = case.offering(Offer::GaussNewton) {
                    let report = check_gauss_newton(&residuals, &mut (), &x, &options)
                        .unwrap()
                        .unwrap();
                    assert!(report.passed, "{}: {report}", case.name());
                }
            }
        }
    }

    #[test]
    fn solutions_are_feasible_and_attain_their_values() {
        for case in all() {
            let point = case.optimum_point().unwrap();
            assert!(case.constraints().max_violation(point) <= 1e-12);
            let value = case.cost(&mut (), point);
            assert!(
                (value - case.optimum_value()).abs() <= 1e-12,
                "{}: {value} against {}",
                case.name(),
                case.optimum_value()
            );
            assert_eq!(case.dimension(), case.start().len());
        }
    }
}
