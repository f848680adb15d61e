//! The problems with nonlinear constraints, checked: the published (or refined) solution is
//! feasible, attains the published value and is a KKT point with multipliers of the right sign; a
//! Newton step on the KKT system does not move it; and the gradient, the constraints' Jacobian
//! and the Hessians of the cost and of every constraint row agree with central differences, term
//! by term.

use mpc_core::{DenseMatrix, NonlinearConstraints, Problem};
use nalgebra::{DMatrix, DVector};

use super::{all, by_name, nonlinear, HsProblem, Offer};

const NAMES: [&str; 26] = [
    "HS6", "HS7", "HS8", "HS9", "HS10", "HS11", "HS12", "HS14", "HS15", "HS22", "HS26", "HS27",
    "HS29", "HS39", "HS40", "HS43", "HS46", "HS47", "HS60", "HS61", "HS63", "HS71", "HS77", "HS78",
    "HS79", "HS80",
];

/// The problems whose solution is degenerate: the Hessian of the Lagrangian is singular on the
/// tangent space of the active constraints, so the KKT matrix there is singular (their solutions
/// are exact closed forms, no refinement needed).
const DEGENERATE: [&str; 2] = ["HS26", "HS46"];

/// Tolerance for a constraint to count as active at a solution.
const ACTIVE: f64 = 1e-8;

/// The nonlinear rows of `problem` (a problem of [`nonlinear`] without them has none: HS9).
fn rows(problem: &HsProblem) -> Option<&dyn NonlinearConstraints<Workspace = ()>> {
    problem.nonlinear_constraints()
}

fn values(problem: &HsProblem, x: &[f64]) -> Vec<f64> {
    let mut values = vec![0.0; problem.constraint_count()];
    if let Some(rows) = rows(problem) {
        rows.values(&mut (), x, &mut values);
    }
    values
}

fn values_jacobian(problem: &HsProblem, x: &[f64]) -> (Vec<f64>, DenseMatrix) {
    let count = problem.constraint_count();
    let mut values = vec![0.0; count];
    let mut jacobian = DenseMatrix::zeros(count, problem.dimension());
    if let Some(rows) = rows(problem) {
        rows.values_jacobian(&mut (), x, &mut values, &mut jacobian);
    }
    (values, jacobian)
}

fn gradient(problem: &HsProblem, x: &[f64]) -> Vec<f64> {
    let mut gradient = vec![0.0; problem.dimension()];
    problem.cost_gradient(&mut (), x, &mut gradient);
    gradient
}

fn cost_hessian(problem: &HsProblem, x: &[f64]) -> DenseMatrix {
    let m = problem.dimension();
    let exact = problem
        .offering(Offer::ExactHessian)
        .unwrap_or_else(|| panic!("{}: no exact Hessian", problem.name()));
    let mut hessian = DenseMatrix::zeros(m, m);
    let mut gradient = vec![0.0; m];
    exact.curvature().expect("offered").cost_gradient_curvature(
        &mut (),
        x,
        &mut gradient,
        &mut hessian,
    );
    hessian
}

/// `Σ wᵢ ∇²gᵢ(x)` (zero for a problem without nonlinear rows).
fn weighted_hessian(problem: &HsProblem, x: &[f64], weights: &[f64]) -> DenseMatrix {
    let m = problem.dimension();
    let mut hessian = DenseMatrix::zeros(m, m);
    if let Some(rows) = rows(problem) {
        assert!(
            rows.add_weighted_hessian(&mut (), x, weights, &mut hessian),
            "{}: no constraint curvature",
            problem.name()
        );
    }
    hessian
}

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |s, v| s.max(v.abs()))
}

/// An active constraint at a point, written `c(x) ≥ 0` (or `c(x) = 0`) with gradient `normal`.
struct Active {
    label: String,
    normal: Vec<f64>,
    /// `c(x)`: zero at a point where it is exactly active.
    value: f64,
    equality: bool,
    /// The nonlinear row and the sign with which it enters `c` (`c = sign·(g − side)`).
    row: Option<(usize, f64)>,
}

/// The constraints active at `x` within `tolerance` (relative to the side's magnitude, at least
/// 1): bounds, linear rows and nonlinear rows, an equality once, a two-sided row on the side it
/// touches.
fn active_set(problem: &HsProblem, x: &[f64], tolerance: f64) -> Vec<Active> {
    let m = problem.dimension();
    let near = |value: f64, side: f64| {
        side.is_finite() && (value - side).abs() <= tolerance * side.abs().max(1.0)
    };
    let unit = |i: usize, sign: f64| -> Vec<f64> {
        (0..m).map(|k| if k == i { sign } else { 0.0 }).collect()
    };
    let mut active = Vec::new();
    let mut push =
        |label: String, g: f64, lower: f64, upper: f64, normal: Vec<f64>, row: Option<usize>| {
            if lower == upper {
                if near(g, lower) {
                    let row = row.map(|r| (r, 1.0));
                    active.push(Active {
                        label,
                        normal,
                        value: g - lower,
                        equality: true,
                        row,
                    });
                }
            } else if near(g, lower) {
                let row = row.map(|r| (r, 1.0));
                active.push(Active {
                    label: format!("{label} (lower)"),
                    normal,
                    value: g - lower,
                    equality: false,
                    row,
                });
            } else if near(g, upper) {
                let row = row.map(|r| (r, -1.0));
                active.push(Active {
                    label: format!("{label} (upper)"),
                    normal: normal.iter().map(|v| -v).collect(),
                    value: upper - g,
                    equality: false,
                    row,
                });
            }
        };
    let constraints = problem.constraints();
    for (i, &xi) in x.iter().enumerate() {
        let (lower, upper) = (constraints.lower()[i], constraints.upper()[i]);
        push(
            format!("bound x{}", i + 1),
            xi,
            lower,
            upper,
            unit(i, 1.0),
            None,
        );
    }
    if let Some(linear) = constraints.linear() {
        for row in 0..linear.rows() {
            let value = linear.matrix().row_dot(row, x) + linear.offset()[row];
            let normal = (0..m).map(|k| linear.matrix().get(row, k)).collect();
            let (lower, upper) = (linear.lower()[row], linear.upper()[row]);
            push(
                format!("linear row {row}"),
                value,
                lower,
                upper,
                normal,
                None,
            );
        }
    }
    if let Some(nonlinear_rows) = rows(problem) {
        let (values, jacobian) = values_jacobian(problem, x);
        for (row, value) in values.into_iter().enumerate() {
            let normal = (0..m).map(|k| jacobian.get(row, k)).collect();
            let (lower, upper) = (nonlinear_rows.lower()[row], nonlinear_rows.upper()[row]);
            push(
                format!("nonlinear row {row}"),
                value,
                lower,
                upper,
                normal,
                Some(row),
            );
        }
    }
    active
}

/// The least-squares multipliers `λ` of `∇f(x) ≈ Σ λⱼ nⱼ` over the active constraints.
fn multipliers(gradient: &[f64], active: &[Active]) -> Vec<f64> {
    if active.is_empty() {
        return Vec::new();
    }
    let m = gradient.len();
    let normals = DMatrix::from_fn(m, active.len(), |i, j| active[j].normal[i]);
    let solution = normals
        .svd(true, true)
        .solve(&DVector::from_column_slice(gradient), 1e-13)
        .expect("the SVD has both factors");
    solution.iter().copied().collect()
}

/// One Newton step on the KKT system `∇f − Σ λⱼ nⱼ = 0`, `c_active(x) = 0` from `x` with the
/// least-squares multipliers; `None` when the KKT matrix is singular.
fn newton_step(problem: &HsProblem, x: &[f64], active: &[Active]) -> Option<Vec<f64>> {
    let (m, k) = (problem.dimension(), active.len());
    let gradient = gradient(problem, x);
    // The same constraints, evaluated at x (an infinite tolerance finds every side).
    let current: Vec<Active> = active_set(problem, x, f64::INFINITY)
        .into_iter()
        .filter(|a| active.iter().any(|b| b.label == a.label))
        .collect();
    assert_eq!(
        current.len(),
        k,
        "{}: the active set changed",
        problem.name()
    );
    let lambda = multipliers(&gradient, &current);
    let lagrangian = lagrangian_hessian(problem, x, &current);
    let kkt = DMatrix::from_fn(m + k, m + k, |i, j| match (i < m, j < m) {
        (true, true) => lagrangian.get(i, j),
        (true, false) => -current[j - m].normal[i],
        (false, true) => current[i - m].normal[j],
        (false, false) => 0.0,
    });
    let mut residual = DVector::zeros(m + k);
    for i in 0..m {
        let combination: f64 = current
            .iter()
            .zip(&lambda)
            .map(|(a, l)| a.normal[i] * l)
            .sum();
        residual[i] = -(gradient[i] - combination);
    }
    for (j, constraint) in current.iter().enumerate() {
        residual[m + j] = -constraint.value;
    }
    let svd = kkt.clone().svd(false, false);
    let largest = svd.singular_values.max();
    if svd.singular_values.min() <= 1e-9 * largest.max(1.0) {
        return None;
    }
    let step = kkt.lu().solve(&residual)?;
    Some((0..m).map(|i| step[i]).collect())
}

#[test]
fn the_nonlinear_part_is_complete_and_consistent() {
    let problems = nonlinear();
    let names: Vec<&str> = problems.iter().map(HsProblem::name).collect();
    assert_eq!(names, NAMES);
    let linear_names: Vec<String> = all().iter().map(|p| p.name().to_owned()).collect();
    for problem in &problems {
        let name = problem.name();
        let m = problem.dimension();
        assert_eq!(problem.start().len(), m, "{name}");
        assert_eq!(problem.constraints().dimension(), m, "{name}");
        assert_eq!(name, format!("HS{}", problem.number()));
        assert!(problem.optimum_value().is_finite(), "{name}");
        assert_eq!(problem.optimum_point().map(<[f64]>::len), Some(m), "{name}");
        assert_eq!(by_name(name).unwrap().number(), problem.number());
        assert!(
            !linear_names.iter().any(|n| n == name),
            "{name} is in all()"
        );
        assert!(problem.offers().contains(&Offer::ExactHessian), "{name}");
        assert_eq!(
            problem.has_nonlinear_constraints(),
            name != "HS9",
            "{name}: only HS9 has no nonlinear rows"
        );
        if let Some(rows) = rows(problem) {
            let p = rows.constraint_count();
            assert!(p > 0, "{name}");
            assert_eq!((rows.lower().len(), rows.upper().len()), (p, p), "{name}");
            assert!(rows.row_name(0).is_none());
            // Every offer keeps the rows (only the cost's curvature source changes).
            for offer in problem.offers() {
                let offered = problem.offering(offer).unwrap();
                assert_eq!(
                    offered
                        .nonlinear_constraints()
                        .map(|r| r.constraint_count()),
                    Some(p),
                    "{name} {offer:?}"
                );
            }
        }
    }
}

#[test]
fn problems_without_nonlinear_rows_offer_none() {
    for problem in all().into_iter().chain(by_name("HS9")) {
        assert!(
            problem.nonlinear_constraints().is_none(),
            "{}",
            problem.name()
        );
        assert!(!problem.has_nonlinear_constraints());
        // The capability itself, called directly, is empty and offers no curvature.
        assert_eq!(problem.constraint_count(), 0);
        assert!(problem.lower().is_empty() && problem.upper().is_empty());
        let m = problem.dimension();
        let mut hessian = DenseMatrix::zeros(m, m);
        let x = problem.start().to_vec();
        assert!(!problem.add_weighted_hessian(&mut (), &x, &[], &mut hessian));
        assert!(hessian.as_slice().iter().all(|h| *h == 0.0));
    }
}

#[test]
fn published_solutions_are_feasible_and_attain_the_published_values() {
    for problem in nonlinear() {
        let name = problem.name();
        let point = problem.optimum_point().unwrap();
        let f = problem.cost(&mut (), point);
        let expected = problem.optimum_value();
        assert!(
            (f - expected).abs() <= 1e-10 * expected.abs().max(1.0),
            "{name}: f(x*) = {f:e}, published {expected:e}"
        );
        let violation = problem.constraints().max_violation(point);
        assert!(
            violation <= 1e-12,
            "{name}: bound/linear violation {violation:e}"
        );
        if let Some(rows) = rows(&problem) {
            let violation = rows.max_violation(&values(&problem, point));
            assert!(
                violation <= 1e-8,
                "{name}: nonlinear violation {violation:e}"
            );
        }
    }
}

/// The KKT conditions at `x` with the least-squares multipliers of the constraints active within
/// [`ACTIVE`]: the largest stationarity residual `|∂f/∂xᵢ − Σ λⱼ ∂cⱼ/∂xᵢ| / max(1, ‖∇f‖∞)` with
/// its variable, and the most negative multiplier of an active inequality (relative to the same
/// scale) with its constraint.
fn kkt(problem: &HsProblem, x: &[f64]) -> ((f64, usize), (f64, String)) {
    let gradient = gradient(problem, x);
    let active = active_set(problem, x, ACTIVE);
    let lambda = multipliers(&gradient, &active);
    let scale = max_abs(&gradient).max(1.0);
    let mut stationarity = (0.0, 0);
    for (i, g) in gradient.iter().enumerate() {
        let combination: f64 = active
            .iter()
            .zip(&lambda)
            .map(|(a, l)| a.normal[i] * l)
            .sum();
        let residual = (g - combination).abs() / scale;
        if residual > stationarity.0 {
            stationarity = (residual, i);
        }
    }
    let mut sign = (0.0, String::new());
    for (constraint, l) in active.iter().zip(&lambda) {
        if !constraint.equality && l / scale < sign.0 {
            sign = (l / scale, constraint.label.clone());
        }
    }
    (stationarity, sign)
}

#[test]
fn published_solutions_are_kkt_points() {
    for problem in nonlinear() {
        let name = problem.name();
        let point = problem.optimum_point().unwrap();
        let ((residual, variable), (multiplier, constraint)) = kkt(&problem, point);
        assert!(
            residual <= 1e-7,
            "{name}: stationarity residual {residual:e} in x{}",
            variable + 1
        );
        assert!(
            multiplier >= -1e-7,
            "{name}: the active inequality {constraint} has the multiplier {multiplier:e}"
        );
    }
}

#[test]
fn the_kkt_test_rejects_wrong_points() {
    // HS12 on its constraint at (0, 5), not optimal: stationarity fails.
    let ((residual, _), _) = kkt(&by_name("HS12").unwrap(), &[0.0, 5.0]);
    assert!(residual > 1e-2, "HS12: residual {residual:e}");
    // HS10 at (0, −1): stationary, but the active inequality's multiplier is −½ (a maximum).
    let ((residual, _), (multiplier, _)) = kkt(&by_name("HS10").unwrap(), &[0.0, -1.0]);
    assert!(
        residual <= 1e-12 && multiplier < -0.1,
        "HS10: {residual:e}, {multiplier:e}"
    );
    // HS43 at its start, inside: the gradient itself.
    let ((residual, _), _) = kkt(&by_name("HS43").unwrap(), &[0.0; 4]);
    assert!(residual > 0.5, "HS43: residual {residual:e}");
}

/// The Hessian of the Lagrangian `∇²f − Σ λⱼ ∇²cⱼ` at `x` for the least-squares multipliers of
/// the active constraints.
fn lagrangian_hessian(problem: &HsProblem, x: &[f64], active: &[Active]) -> DenseMatrix {
    let lambda = multipliers(&gradient(problem, x), active);
    let mut weights = vec![0.0; problem.constraint_count()];
    for (constraint, l) in active.iter().zip(&lambda) {
        if let Some((row, sign)) = constraint.row {
            weights[row] -= sign * l;
        }
    }
    let m = problem.dimension();
    let mut hessian = cost_hessian(problem, x);
    if rows(problem).is_some() {
        let curvature = weighted_hessian(problem, x, &weights);
        for i in 0..m {
            for j in 0..m {
                hessian.add(i, j, curvature.get(i, j));
            }
        }
    }
    hessian
}

/// Second-order necessary condition: the Hessian of the Lagrangian is positive semidefinite on
/// the null space of the active constraints' gradients (so no solution is a saddle point seen
/// at second order).
#[test]
fn published_solutions_have_a_positive_semidefinite_reduced_hessian() {
    for problem in nonlinear() {
        let name = problem.name();
        let point = problem.optimum_point().unwrap();
        let m = problem.dimension();
        let active = active_set(&problem, point, ACTIVE);
        let hessian = lagrangian_hessian(&problem, point, &active);
        let h = DMatrix::from_fn(m, m, |i, j| hessian.get(i, j));
        // The projector onto the null space: I − A⁺A.
        let projector = if active.is_empty() {
            DMatrix::identity(m, m)
        } else {
            let a = DMatrix::from_fn(active.len(), m, |r, k| active[r].normal[k]);
            let pseudo_inverse = a.clone().pseudo_inverse(1e-12).expect("SVD");
            DMatrix::identity(m, m) - pseudo_inverse * a
        };
        let reduced = &projector * h * &projector;
        let reduced = (&reduced + reduced.transpose()) * 0.5;
        let smallest = reduced.symmetric_eigenvalues().min();
        let scale = max_abs(hessian.as_slice()).max(1.0);
        assert!(
            smallest >= -1e-8 * scale,
            "{name}: reduced Hessian eigenvalue {smallest:e}"
        );
    }
}

/// The stored solutions are accurate to far better than 1e-8: a Newton step on the KKT system of
/// the active constraints does not move them (for the non-degenerate ones, where that system is
/// regular).
#[test]
fn a_newton_step_on_the_kkt_system_does_not_move_the_solutions() {
    for problem in nonlinear() {
        let name = problem.name();
        let point = problem.optimum_point().unwrap();
        let active = active_set(&problem, point, ACTIVE);
        let step = newton_step(&problem, point, &active);
        if DEGENERATE.contains(&name) {
            assert!(step.is_none(), "{name}: expected a singular KKT matrix");
            continue;
        }
        let step = step.unwrap_or_else(|| panic!("{name}: singular KKT matrix"));
        let size = max_abs(&step) / max_abs(point).max(1.0);
        assert!(size <= 1e-10, "{name}: Newton step {step:?}");
    }
}

/// The points of the derivative checks: the start, the solution and two points between them and
/// off the line (fixed offsets).
fn check_points(problem: &HsProblem) -> Vec<Vec<f64>> {
    let start = problem.start();
    let solution = problem.optimum_point().unwrap();
    let mut points = vec![start.to_vec(), solution.to_vec()];
    for (t, offset) in [(0.3, 0.17), (0.7, -0.11)] {
        points.push(
            start
                .iter()
                .zip(solution)
                .enumerate()
                .map(|(i, (s, x))| s + t * (x - s) + offset * (1.0 + i as f64).sin())
                .collect(),
        );
    }
    points
}

/// Central-difference step for variable `j` at `x`.
fn step(x: &[f64], j: usize) -> f64 {
    1e-5 * x[j].abs().max(1.0)
}

fn shifted(x: &[f64], j: usize, delta: f64) -> Vec<f64> {
    let mut y = x.to_vec();
    y[j] += delta;
    y
}

/// `|analytic − fd|` within `1e-6 (1 + |analytic|)` plus the rounding of `scale` over the step.
fn assert_close(analytic: f64, fd: f64, scale: f64, what: impl FnOnce() -> String) {
    let tolerance = 1e-6 * (1.0 + analytic.abs()) + 1e-9 * scale;
    assert!(
        (analytic - fd).abs() <= tolerance,
        "{}: analytic {analytic:e}, central difference {fd:e}",
        what()
    );
}

#[test]
fn gradients_match_central_differences() {
    for problem in nonlinear() {
        for (p, x) in check_points(&problem).iter().enumerate() {
            let g = gradient(&problem, x);
            let scale = problem.cost(&mut (), x).abs() / step(x, 0);
            for (j, &gj) in g.iter().enumerate() {
                let h = step(x, j);
                let fd = (problem.cost(&mut (), &shifted(x, j, h))
                    - problem.cost(&mut (), &shifted(x, j, -h)))
                    / (2.0 * h);
                assert_close(gj, fd, scale, || {
                    format!("{} point {p}: ∂f/∂x{}", problem.name(), j + 1)
                });
            }
        }
    }
}

#[test]
fn constraint_jacobians_match_central_differences() {
    for problem in nonlinear().iter().filter(|p| p.has_nonlinear_constraints()) {
        for (p, x) in check_points(problem).iter().enumerate() {
            let (v, jacobian) = values_jacobian(problem, x);
            assert_eq!(v, values(problem, x), "{}: values differ", problem.name());
            let scale = max_abs(&v) / step(x, 0);
            for j in 0..problem.dimension() {
                let h = step(x, j);
                let (plus, minus) = (
                    values(problem, &shifted(x, j, h)),
                    values(problem, &shifted(x, j, -h)),
                );
                for row in 0..v.len() {
                    let fd = (plus[row] - minus[row]) / (2.0 * h);
                    assert_close(jacobian.get(row, j), fd, scale, || {
                        format!(
                            "{} point {p}: ∂g{row}/∂x{} (row {row}, variable x{})",
                            problem.name(),
                            j + 1,
                            j + 1
                        )
                    });
                }
            }
        }
    }
}

#[test]
fn cost_hessians_match_central_differences_of_the_gradient() {
    for problem in nonlinear() {
        for (p, x) in check_points(&problem).iter().enumerate() {
            let hessian = cost_hessian(&problem, x);
            let scale = max_abs(&gradient(&problem, x)) / step(x, 0);
            for j in 0..problem.dimension() {
                let h = step(x, j);
                let (plus, minus) = (
                    gradient(&problem, &shifted(x, j, h)),
                    gradient(&problem, &shifted(x, j, -h)),
                );
                for i in 0..problem.dimension() {
                    let fd = (plus[i] - minus[i]) / (2.0 * h);
                    assert_close(hessian.get(i, j), fd, scale, || {
                        format!("{} point {p}: ∂²f/∂x{}∂x{}", problem.name(), i + 1, j + 1)
                    });
                }
            }
        }
    }
}

#[test]
fn constraint_hessians_match_central_differences_of_the_jacobian() {
    for problem in nonlinear().iter().filter(|p| p.has_nonlinear_constraints()) {
        let count = problem.constraint_count();
        for (p, x) in check_points(problem).iter().enumerate() {
            let (_, jacobian) = values_jacobian(problem, x);
            let scale = max_abs(jacobian.as_slice()) / step(x, 0);
            for row in 0..count {
                let mut weights = vec![0.0; count];
                weights[row] = 1.0;
                let hessian = weighted_hessian(problem, x, &weights);
                for j in 0..problem.dimension() {
                    let h = step(x, j);
                    let (_, plus) = values_jacobian(problem, &shifted(x, j, h));
                    let (_, minus) = values_jacobian(problem, &shifted(x, j, -h));
                    for i in 0..problem.dimension() {
                        let fd = (plus.get(row, i) - minus.get(row, i)) / (2.0 * h);
                        assert_close(hessian.get(i, j), fd, scale, || {
                            format!(
                                "{} point {p}: ∂²g{row}/∂x{}∂x{} (row {row})",
                                problem.name(),
                                i + 1,
                                j + 1
                            )
                        });
                    }
                }
            }
        }
    }
}

#[test]
fn the_constraint_hessian_adds_the_weighted_sum() {
    for problem in nonlinear().iter().filter(|p| p.has_nonlinear_constraints()) {
        let (m, count) = (problem.dimension(), problem.constraint_count());
        let x = &check_points(problem)[2];
        let weights: Vec<f64> = (0..count).map(|r| 0.5 - 1.3 * r as f64).collect();
        let mut expected = DenseMatrix::zeros(m, m);
        for (row, w) in weights.iter().enumerate() {
            let mut unit = vec![0.0; count];
            unit[row] = 1.0;
            let single = weighted_hessian(problem, x, &unit);
            for i in 0..m {
                for j in 0..m {
                    expected.add(i, j, w * single.get(i, j));
                }
            }
        }
        // Added to a matrix of ones, not written over it.
        let mut hessian = DenseMatrix::zeros(m, m);
        hessian.as_mut_slice().fill(1.0);
        assert!(problem.add_weighted_hessian(&mut (), x, &weights, &mut hessian));
        for i in 0..m {
            for j in 0..m {
                let (got, want) = (hessian.get(i, j), 1.0 + expected.get(i, j));
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{}: entry ({i}, {j}) {got} != {want}",
                    problem.name()
                );
            }
        }
    }
}

#[test]
fn wrong_lengths_give_nan() {
    let problem = by_name("HS71").unwrap();
    let mut values = [0.0; 2];
    problem.values(&mut (), &[1.0; 3], &mut values);
    assert!(values.iter().all(|v| v.is_nan()));
    let mut jacobian = DenseMatrix::zeros(2, 3);
    problem.values_jacobian(&mut (), &[1.0; 4], &mut values, &mut jacobian);
    assert!(values.iter().all(|v| v.is_nan()));
    assert!(jacobian.as_slice().iter().all(|v| v.is_nan()));
    let mut hessian = DenseMatrix::zeros(4, 4);
    assert!(problem.add_weighted_hessian(&mut (), &[1.0; 4], &[1.0], &mut hessian));
    assert!(hessian.as_slice().iter().all(|v| v.is_nan()));
}
