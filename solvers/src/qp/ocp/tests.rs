//! The Riccati interior point against the dense dual active-set QP on the same QP written in the
//! full space (inputs and states as variables, the dynamics as equality rows): random stage-wise
//! QPs, degenerate ones, an infeasible one, a non-convex one, and bad data.
// The full-space matrices are built entry by entry: index loops read as the formulas do.
#![allow(clippy::needless_range_loop)]

use mpc_core::{Constraints, DenseMatrix, LinearConstraints};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::cholesky::DenseCholesky;
use crate::dual_active_set_qp::{DualActiveSetQp, QpHessian};

/// The complementarity the comparisons stop at: an active side with multiplier λ is then within
/// about `1e-14 / λ` of its bound.
const COMPLEMENTARITY: f64 = 1e-14;

/// Settings tight enough for a comparison to 1e-9 (the residual tolerance is HPIPM's default:
/// on a random QP the multipliers of several nearly dependent active sides are not more accurate
/// than that once the barrier terms reach `λ/t ≈ 1e14`).
fn tight() -> OcpQpIpmSettings {
    OcpQpIpmSettings {
        tolerance: 1e-10,
        complementarity_tolerance: COMPLEMENTARITY,
        max_iterations: 100,
        ..OcpQpIpmSettings::default()
    }
}

/// The full-space form `min ½ zᵀHz + gᵀz` over `z = [u_0, x_1, u_1, …, u_{N−1}, x_N]`.
struct FullSpace {
    hessian: DenseMatrix,
    gradient: Vec<f64>,
    constraints: Constraints,
    /// Dynamics rows first (N · nx), then the general rows in stage order.
    jacobian: DenseMatrix,
}

fn input_index(k: usize, nx: usize, nu: usize) -> usize {
    k * (nu + nx)
}

fn state_index(k: usize, nx: usize, nu: usize) -> usize {
    (k - 1) * (nu + nx) + nu
}

fn full_space(qp: &OcpQp) -> FullSpace {
    let d = qp.dimensions();
    let (n, nx, nu) = (d.horizon, d.state, d.input);
    let size = n * (nx + nu);
    let x0 = qp.initial_state();
    let mut hessian = DenseMatrix::zeros(size, size);
    let mut gradient = vec![0.0; size];
    let (mut lower, mut upper) = (vec![f64::NEG_INFINITY; size], vec![f64::INFINITY; size]);
    let general: usize = d.rows.iter().sum();
    let mut jacobian = DenseMatrix::zeros(n * nx + general, size);
    let (mut row_lower, mut row_upper) = (Vec::new(), Vec::new());
    for k in 0..=n {
        let stage = qp.stage(k);
        let ui = (k < n).then(|| input_index(k, nx, nu));
        let xi = (k > 0).then(|| state_index(k, nx, nu));
        if let Some(ui) = ui {
            for c in 0..nu {
                for r in 0..nu {
                    hessian.add(ui + r, ui + c, stage.r_matrix[c * nu + r]);
                }
                gradient[ui + c] += stage.r_vector[c];
                lower[ui + c] = stage.u_lower[c];
                upper[ui + c] = stage.u_upper[c];
                for j in 0..nx {
                    let s = stage.s_matrix[j * nu + c];
                    match xi {
                        Some(xi) => {
                            hessian.add(ui + c, xi + j, s);
                            hessian.add(xi + j, ui + c, s);
                        }
                        None => gradient[ui + c] += s * x0[j],
                    }
                }
            }
        }
        if let Some(xi) = xi {
            for c in 0..nx {
                for r in 0..nx {
                    hessian.add(xi + r, xi + c, stage.q_matrix[c * nx + r]);
                }
                gradient[xi + c] += stage.q_vector[c];
                lower[xi + c] = stage.x_lower[c];
                upper[xi + c] = stage.x_upper[c];
            }
        }
        if k < n {
            let ui = ui.unwrap_or(0);
            for i in 0..nx {
                let row = k * nx + i;
                let mut side = stage.gap[i];
                jacobian.set(row, state_index(k + 1, nx, nu) + i, -1.0);
                for j in 0..nu {
                    jacobian.set(row, ui + j, stage.b_matrix[j * nx + i]);
                }
                for j in 0..nx {
                    let a = stage.a_matrix[j * nx + i];
                    match xi {
                        Some(xi) => jacobian.set(row, xi + j, a),
                        None => side += a * x0[j],
                    }
                }
                row_lower.push(-side);
                row_upper.push(-side);
            }
        }
    }
    let mut row = n * nx;
    for k in 0..=n {
        let stage = qp.stage(k);
        let ng = stage.rows();
        for i in 0..ng {
            let mut offset = 0.0;
            for j in 0..nx {
                let c = stage.c_matrix[j * ng + i];
                if k == 0 {
                    offset += c * x0[j];
                } else {
                    jacobian.set(row, state_index(k, nx, nu) + j, c);
                }
            }
            if k < n {
                for j in 0..nu {
                    jacobian.set(row, input_index(k, nx, nu) + j, stage.d_matrix[j * ng + i]);
                }
            }
            row_lower.push(stage.g_lower[i] - offset);
            row_upper.push(stage.g_upper[i] - offset);
            row += 1;
        }
    }
    let linear = LinearConstraints::new(
        jacobian.clone(),
        vec![0.0; jacobian.rows()],
        row_lower,
        row_upper,
    )
    .expect("valid rows");
    let constraints = Constraints::with_bounds(lower, upper)
        .expect("valid bounds")
        .with_linear(linear)
        .expect("fitting rows");
    FullSpace {
        hessian,
        gradient,
        constraints,
        jacobian,
    }
}

/// The dense QP's solution in the full space.
fn dense_solution(full: &FullSpace) -> Vec<f64> {
    let size = full.gradient.len();
    let rows = full.jacobian.rows();
    let mut cholesky = DenseCholesky::new();
    cholesky.resize(size);
    assert!(cholesky.factor(full.hessian.as_slice(), 0.0, 1e-14));
    let mut qp = DualActiveSetQp::new();
    qp.resize(size, rows);
    qp.configure(1e-13, 10_000);
    qp.load_matrix(full.constraints.linear());
    qp.load_shifted(&full.constraints, &vec![0.0; size]);
    qp.solve(QpHessian::Factored(&cholesky), &full.gradient)
        .expect("the dense QP solves");
    qp.solution().to_vec()
}

/// The IPM's solution in the full space's order.
fn stacked(solution: &OcpQpSolution, n: usize, nx: usize, nu: usize) -> Vec<f64> {
    let mut z = vec![0.0; n * (nx + nu)];
    for k in 0..n {
        z[input_index(k, nx, nu)..][..nu].copy_from_slice(solution.input(k));
        z[state_index(k + 1, nx, nu)..][..nx].copy_from_slice(solution.state(k + 1));
    }
    z
}

/// `‖H z + g + Jᵀ[π; ν_rows] + ν_bounds‖∞`: the stationarity of the full-space Lagrangian with
/// the IPM's own multipliers, in the sign convention [`OcpQpSolution`] states.
fn full_space_stationarity(
    full: &FullSpace,
    solution: &OcpQpSolution,
    n: usize,
    nx: usize,
    nu: usize,
) -> f64 {
    let z = stacked(solution, n, nx, nu);
    let mut residual = full.gradient.clone();
    let mut hz = vec![0.0; z.len()];
    full.hessian.mul_vec(&z, &mut hz);
    let mut multipliers = solution.dynamics_multipliers.clone();
    multipliers.extend_from_slice(&solution.row_multipliers);
    let mut jt = vec![0.0; z.len()];
    full.jacobian.mul_transpose_vec(&multipliers, &mut jt);
    for k in 0..n {
        for j in 0..nu {
            residual[input_index(k, nx, nu) + j] += solution.input_bound_multipliers[k * nu + j];
        }
        for j in 0..nx {
            residual[state_index(k + 1, nx, nu) + j] +=
                solution.state_bound_multipliers[(k + 1) * nx + j];
        }
    }
    residual
        .iter()
        .zip(&hz)
        .zip(&jt)
        .map(|((r, h), j)| (r + h + j).abs())
        .fold(0.0, f64::max)
}

/// A random strictly convex stage-wise QP whose bounds and rows hold at a random trajectory
/// (so it is feasible); about a third of the sides are infinite, and the cost pulls the optimum
/// against many of them.
fn random_qp(rng: &mut ChaCha8Rng, n: usize, nx: usize, nu: usize, ng: usize) -> OcpQp {
    let mut qp = OcpQp::new(OcpQpDimensions::uniform(n, nx, nu, ng, ng.min(nx))).expect("sizes");
    let mut x: Vec<f64> = (0..nx).map(|_| rng.random_range(-1.0..1.0)).collect();
    qp.initial_state_mut().copy_from_slice(&x);
    for k in 0..=n {
        let input = if k < n { nu } else { 0 };
        let size = input + nx;
        let mut factor = vec![0.0; size * size];
        for v in factor.iter_mut() {
            *v = rng.random_range(-1.0..1.0);
        }
        let stage = qp.stage_mut(k);
        // M = F Fᵀ + 0.1 I, split into R (inputs first), S, Q.
        let mut m = vec![0.0; size * size];
        for c in 0..size {
            for r in 0..size {
                m[c * size + r] = (0..size)
                    .map(|l| factor[l * size + r] * factor[l * size + c])
                    .sum::<f64>()
                    + if r == c { 0.1 } else { 0.0 };
            }
        }
        for c in 0..input {
            for r in 0..input {
                stage.r_matrix[c * input + r] = m[c * size + r];
            }
            for j in 0..nx {
                stage.s_matrix[j * input + c] = m[(input + j) * size + c];
            }
        }
        for c in 0..nx {
            for r in 0..nx {
                stage.q_matrix[c * nx + r] = m[(input + c) * size + input + r];
            }
        }
        for v in stage.q_vector.iter_mut().chain(stage.r_vector.iter_mut()) {
            *v = rng.random_range(-5.0..5.0);
        }
        let u: Vec<f64> = (0..input).map(|_| rng.random_range(-1.0..1.0)).collect();
        let side = |rng: &mut ChaCha8Rng, value: f64| -> (f64, f64) {
            let lower = if rng.random_range(0.0..1.0) < 0.33 {
                f64::NEG_INFINITY
            } else {
                value - rng.random_range(0.0..0.5)
            };
            let upper = if rng.random_range(0.0..1.0) < 0.33 {
                f64::INFINITY
            } else {
                value + rng.random_range(0.0..0.5)
            };
            (lower, upper)
        };
        for i in 0..input {
            (stage.u_lower[i], stage.u_upper[i]) = side(rng, u[i]);
        }
        if k > 0 {
            for i in 0..nx {
                (stage.x_lower[i], stage.x_upper[i]) = side(rng, x[i]);
            }
        }
        let rows = stage.rows();
        for v in stage.c_matrix.iter_mut().chain(stage.d_matrix.iter_mut()) {
            *v = rng.random_range(-1.0..1.0);
        }
        for i in 0..rows {
            let value: f64 = (0..nx)
                .map(|j| stage.c_matrix[j * rows + i] * x[j])
                .sum::<f64>()
                + (0..input)
                    .map(|j| stage.d_matrix[j * rows + i] * u[j])
                    .sum::<f64>();
            (stage.g_lower[i], stage.g_upper[i]) = side(rng, value);
        }
        if k < n {
            for v in stage
                .a_matrix
                .iter_mut()
                .chain(stage.b_matrix.iter_mut())
                .chain(stage.gap.iter_mut())
            {
                *v = rng.random_range(-0.6..0.6);
            }
            let mut next = stage.gap.clone();
            for i in 0..nx {
                next[i] += (0..nx)
                    .map(|j| stage.a_matrix[j * nx + i] * x[j])
                    .sum::<f64>()
                    + (0..input)
                        .map(|j| stage.b_matrix[j * nx + i] * u[j])
                        .sum::<f64>();
            }
            x = next;
        }
    }
    qp
}

fn solve(qp: &OcpQp) -> (OcpQpReport, OcpQpSolution) {
    let mut ipm = OcpQpIpm::new(tight()).expect("valid settings");
    let mut solution = OcpQpSolution::new(qp.dimensions());
    let report = ipm.solve(qp, &mut solution).expect("valid data");
    (report, solution)
}

/// `½ zᵀHz + gᵀz`.
fn full_cost(full: &FullSpace, z: &[f64]) -> f64 {
    let mut hz = vec![0.0; z.len()];
    full.hessian.mul_vec(z, &mut hz);
    z.iter()
        .zip(&hz)
        .zip(&full.gradient)
        .map(|((z, h), g)| 0.5 * z * h + g * z)
        .sum()
}

/// Solves `qp` with the IPM and the dense QP; asserts the same solution to `primal` (entry-wise)
/// and the same cost to 1e-10 relative, and that the IPM's multipliers make the full-space
/// Lagrangian stationary.
fn assert_matches_dense_to(qp: &OcpQp, what: &str, primal: f64) -> OcpQpReport {
    let d = qp.dimensions().clone();
    let (report, solution) = solve(qp);
    assert!(
        matches!(
            report.status,
            OcpQpStatus::Solved | OcpQpStatus::AccuracyLimit
        ),
        "{what}: {report:?}"
    );
    let full = full_space(qp);
    let reference = dense_solution(&full);
    let ours = stacked(&solution, d.horizon, d.state, d.input);
    let gap = ours
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(gap <= primal, "{what}: the solutions differ by {gap:e}");
    let (cost, reference_cost) = (full_cost(&full, &ours), full_cost(&full, &reference));
    assert!(
        (cost - reference_cost).abs() <= 1e-10 * reference_cost.abs().max(1.0),
        "{what}: cost {cost} against {reference_cost}"
    );
    let stationarity = full_space_stationarity(&full, &solution, d.horizon, d.state, d.input);
    assert!(
        stationarity <= 1e-7,
        "{what}: the multipliers leave {stationarity:e}"
    );
    assert_eq!(solution.state(0), qp.initial_state());
    report
}

fn assert_matches_dense(qp: &OcpQp, what: &str) -> OcpQpReport {
    assert_matches_dense_to(qp, what, 1e-9)
}

#[test]
fn random_stage_wise_qps_match_the_dense_qp() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut most_iterations = 0;
    for case in 0..60 {
        let (n, nx, nu, ng) = (
            rng.random_range(1..12),
            rng.random_range(1..5),
            rng.random_range(1..4),
            rng.random_range(0..3),
        );
        let qp = random_qp(&mut rng, n, nx, nu, ng);
        let report = assert_matches_dense(
            &qp,
            &format!("case {case} (N {n}, nx {nx}, nu {nu}, ng {ng})"),
        );
        most_iterations = most_iterations.max(report.iterations);
    }
    assert!(most_iterations <= 40, "took {most_iterations} iterations");
}

/// A warm start from the last solve reaches the changed QP's solution as accurately as a cold
/// start does (within 1e-9 of the dense QP, or within twice the cold start's error where a side
/// with a small multiplier keeps both further away). On these random QPs at this tolerance it
/// saves no iterations (its fallback to a cold start costs some); its gain is in an SQP, where
/// the subproblems' active sides persist (see `OcpQpIpmSettings::warm_start`).
#[test]
fn a_warm_start_reaches_the_cold_solution_of_a_changed_qp() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut warm = OcpQpIpm::new(OcpQpIpmSettings {
        warm_start: true,
        ..tight()
    })
    .expect("valid settings");
    for case in 0..20 {
        let mut qp = random_qp(&mut rng, 10, 3, 2, 1);
        let mut solution = OcpQpSolution::new(qp.dimensions());
        warm.solve(&qp, &mut solution).expect("valid data");
        // The next SQP subproblem: the same sides, slightly moved linear terms.
        for k in 0..=10 {
            for v in qp.stage_mut(k).q_vector.iter_mut() {
                *v *= 1.01;
            }
        }
        let report = warm.solve(&qp, &mut solution).expect("valid data");
        assert!(
            matches!(
                report.status,
                OcpQpStatus::Solved | OcpQpStatus::AccuracyLimit
            ),
            "case {case}: {report:?}"
        );
        let (_, cold_solution) = solve(&qp);
        let d = qp.dimensions();
        let reference = dense_solution(&full_space(&qp));
        let gap = |solution: &OcpQpSolution| {
            stacked(solution, d.horizon, d.state, d.input)
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        let (warm_gap, cold_gap) = (gap(&solution), gap(&cold_solution));
        assert!(
            warm_gap <= 1e-9_f64.max(2.0 * cold_gap),
            "case {case}: the warm solution is {warm_gap:e} from the dense one, the cold {cold_gap:e}"
        );
    }
}

#[test]
fn a_qp_without_inequalities_is_one_newton_step() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut qp = random_qp(&mut rng, 8, 3, 2, 0);
    for k in 0..=8 {
        let stage = qp.stage_mut(k);
        stage.u_lower.fill(f64::NEG_INFINITY);
        stage.u_upper.fill(f64::INFINITY);
        stage.x_lower.fill(f64::NEG_INFINITY);
        stage.x_upper.fill(f64::INFINITY);
    }
    let report = assert_matches_dense(&qp, "no inequalities");
    assert_eq!(report.iterations, 1);
}

#[test]
fn degenerate_qps_match_the_dense_qp() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    // A duplicated active row, an input fixed by equal bounds, and a bound active at the
    // unconstrained optimum (zero multiplier: weakly active).
    let mut qp = random_qp(&mut rng, 6, 2, 2, 2);
    for k in 0..6 {
        let stage = qp.stage_mut(k);
        for j in 0..2 {
            stage.c_matrix[j * 2 + 1] = stage.c_matrix[j * 2];
        }
        for j in 0..2 {
            stage.d_matrix[j * 2 + 1] = stage.d_matrix[j * 2];
        }
        stage.g_upper[0] = f64::INFINITY;
        stage.g_lower[1] = stage.g_lower[0];
        stage.g_upper[1] = stage.g_upper[0];
        if k == 2 {
            (stage.u_lower[1], stage.u_upper[1]) = (0.25, 0.25);
        }
    }
    assert_matches_dense(&qp, "duplicated rows and a fixed input");

    let mut free = random_qp(&mut rng, 5, 2, 1, 0);
    for k in 0..=5 {
        let stage = free.stage_mut(k);
        stage.u_lower.fill(f64::NEG_INFINITY);
        stage.u_upper.fill(f64::INFINITY);
        stage.x_lower.fill(f64::NEG_INFINITY);
        stage.x_upper.fill(f64::INFINITY);
    }
    let (_, unconstrained) = solve(&free);
    let weak = unconstrained.input(3)[0];
    free.stage_mut(3).u_upper[0] = weak;
    // Without strict complementarity an interior point's error falls like √µ, not µ/λ: the
    // weakly active entry is within about √(1e-14) = 1e-7 of the bound; the cost to 1e-10.
    assert_matches_dense_to(
        &free,
        "a weakly active bound",
        10.0 * COMPLEMENTARITY.sqrt(),
    );
}

#[test]
fn an_infeasible_qp_is_named_infeasible() {
    // x_1 = x_0 + u_0 with x_0 = 0, |u_0| ≤ 0.1 and x_1 ≥ 1: no feasible point.
    let mut qp = OcpQp::new(OcpQpDimensions::uniform(1, 1, 1, 0, 0)).expect("sizes");
    let stage = qp.stage_mut(0);
    (stage.r_matrix[0], stage.a_matrix[0], stage.b_matrix[0]) = (1.0, 1.0, 1.0);
    (stage.u_lower[0], stage.u_upper[0]) = (-0.1, 0.1);
    let terminal = qp.stage_mut(1);
    terminal.q_matrix[0] = 1.0;
    terminal.x_lower[0] = 1.0;
    let (report, _) = solve(&qp);
    assert_eq!(report.status, OcpQpStatus::Infeasible, "{report:?}");
}

#[test]
fn a_qp_not_convex_in_an_input_names_the_stage() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut qp = random_qp(&mut rng, 4, 2, 1, 0);
    for k in 0..=4 {
        let stage = qp.stage_mut(k);
        stage.u_lower.fill(f64::NEG_INFINITY);
        stage.u_upper.fill(f64::INFINITY);
        stage.x_lower.fill(f64::NEG_INFINITY);
        stage.x_upper.fill(f64::INFINITY);
    }
    // u_2 has no cost and moves nothing: R̄_2 = 0.
    let stage = qp.stage_mut(2);
    stage.r_matrix.fill(0.0);
    stage.s_matrix.fill(0.0);
    stage.b_matrix.fill(0.0);
    let (report, _) = solve(&qp);
    assert_eq!(
        report.status,
        OcpQpStatus::NotConvex { stage: 2 },
        "{report:?}"
    );
}

#[test]
fn bad_data_are_refused_naming_the_stage_and_the_block() {
    let mut qp = OcpQp::new(OcpQpDimensions::uniform(3, 2, 1, 1, 0)).expect("sizes");
    let mut ipm = OcpQpIpm::new(tight()).expect("valid settings");
    let mut solution = OcpQpSolution::new(qp.dimensions());
    qp.stage_mut(1).q_matrix[2] = f64::NAN;
    let error = ipm
        .solve(&qp, &mut solution)
        .expect_err("NaN in Q")
        .to_string();
    assert!(
        error.contains("stage 1") && error.contains("Q[2]"),
        "{error}"
    );
    qp.stage_mut(1).q_matrix[2] = 0.0;
    qp.stage_mut(2).gap.push(0.0);
    let error = ipm
        .solve(&qp, &mut solution)
        .expect_err("a long gap")
        .to_string();
    assert!(
        error.contains("stage 2") && error.contains("b has 3"),
        "{error}"
    );
    qp.stage_mut(2).gap.pop();
    (qp.stage_mut(0).g_lower[0], qp.stage_mut(0).g_upper[0]) = (1.0, 0.0);
    let error = ipm
        .solve(&qp, &mut solution)
        .expect_err("an empty row")
        .to_string();
    assert!(
        error.contains("stage 0") && error.contains("g_lower[0]"),
        "{error}"
    );
    let short = OcpQpSolution::new(&OcpQpDimensions::uniform(2, 2, 1, 1, 0));
    (qp.stage_mut(0).g_lower[0], qp.stage_mut(0).g_upper[0]) = (0.0, 1.0);
    let error = ipm
        .solve(&qp, &mut short.clone())
        .expect_err("a short solution")
        .to_string();
    assert!(error.contains("solution states"), "{error}");
    assert!(OcpQp::new(OcpQpDimensions::uniform(0, 2, 1, 0, 0)).is_err());
    assert!(OcpQpIpm::new(OcpQpIpmSettings {
        tolerance: f64::NAN,
        ..tight()
    })
    .is_err());
}
