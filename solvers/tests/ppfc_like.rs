//! Regression test on a PPFC-like OCP: m = 56 joint accelerations (h_p = 8 stages × 7 joints),
//! acceleration bounds, 112 badly scaled linear rows (joint positions with entries
//! `∆t²(i − j + ½) ≈ 5e-5 … 8e-4` and velocities with entries `∆t = 0.01`), all inactive at the
//! solution, and a cost `−k_a h_p + ½‖r(µ)‖²` dominated by its constant (≈ −4.8e4) with gradient
//! entries O(1–20) — the scaling on which both SQP solvers once failed (a NumericalFailure of
//! pg-sqp, and clarabel-sqp spending its whole time limit in interior-point iterations on a
//! dense KKT system built from the explicit zeros of the prediction map).

use std::time::Duration;

use mpc_core::{
    Constraints, Curvature, CurvatureKind, DenseMatrix, GaussNewton, LinearConstraints, Problem,
    SolveReport, Solver, SolverSettings,
};
use mpc_solvers::{ClarabelSqp, ClarabelSqpSettings, PgSqp};

const HORIZON: usize = 8;
const DOF: usize = 7;
const M: usize = HORIZON * DOF;
const DT: f64 = 0.01;
const K_A: f64 = 6.0e3;
const K_V: f64 = 6.0e4;
const K_U: f64 = 0.06;
const ACCELERATION: [f64; DOF] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
const Q0: [f64; DOF] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
const V0: [f64; DOF] = [0.01, -0.02, 0.005, 0.03, -0.01, 0.02, 0.0];
const Q_LIMIT: [(f64, f64); DOF] = [
    (-2.8973, 2.8973),
    (-1.7628, 1.7628),
    (-2.8973, 2.8973),
    (-3.0718, -0.0698),
    (-2.8973, 2.8973),
    (-0.0175, 3.7525),
    (-2.8973, 2.8973),
];
const V_LIMIT: f64 = 2.175;
/// Residuals per stage and joint: velocity tracking, acceleration regularisation, and a small
/// nonlinear "orientation" term in the predicted position.
const RESIDUALS: usize = 3 * M;

/// Variable `u[i·DOF + k]`: acceleration of joint `k` over stage `i`.
struct PpfcLike {
    constraints: Constraints,
    desired_velocity: [f64; DOF],
}

impl PpfcLike {
    fn new() -> Self {
        let lower = (0..M).map(|v| -ACCELERATION[v % DOF]).collect();
        let upper = (0..M).map(|v| ACCELERATION[v % DOF]).collect();
        let mut a = DenseMatrix::zeros(2 * M, M);
        let (mut offset, mut row_lower, mut row_upper) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..HORIZON {
            for k in 0..DOF {
                let row = i * DOF + k;
                for j in 0..=i {
                    a.set(row, j * DOF + k, DT * DT * ((i - j) as f64 + 0.5));
                    a.set(M + row, j * DOF + k, DT);
                }
                offset.push(Q0[k] + (i + 1) as f64 * DT * V0[k]);
                row_lower.push(Q_LIMIT[k].0);
                row_upper.push(Q_LIMIT[k].1);
            }
        }
        for _ in 0..HORIZON {
            offset.extend_from_slice(&V0);
            row_lower.extend_from_slice(&[-V_LIMIT; DOF]);
            row_upper.extend_from_slice(&[V_LIMIT; DOF]);
        }
        let linear = LinearConstraints::new(a, offset, row_lower, row_upper).unwrap();
        let constraints = Constraints::with_bounds(lower, upper)
            .unwrap()
            .with_linear(linear)
            .unwrap();
        let mut desired_velocity = V0;
        for (k, v) in desired_velocity.iter_mut().enumerate() {
            *v += if k % 2 == 0 { 8e-3 } else { -6e-3 };
        }
        Self {
            constraints,
            desired_velocity,
        }
    }

    /// Residuals and their Jacobian (RESIDUALS × M).
    fn evaluate(&self, mu: &[f64], r: &mut [f64], jacobian: Option<&mut DenseMatrix>) {
        let (w_v, w_u, w_a) = (
            (2.0 * K_V).sqrt() * 0.5,
            (2.0 * K_U).sqrt(),
            (2.0 * K_A).sqrt(),
        );
        let mut jacobian = jacobian;
        if let Some(j) = jacobian.as_deref_mut() {
            j.fill_zero();
        }
        for k in 0..DOF {
            let (mut q, mut v) = (Q0[k], V0[k]);
            for i in 0..HORIZON {
                let u = mu[i * DOF + k];
                q += DT * v + 0.5 * DT * DT * u;
                v += DT * u;
                let row = i * DOF + k;
                let angle = q - Q0[k] - 0.01;
                r[row] = w_v * (v - self.desired_velocity[k]);
                r[M + row] = w_u * u;
                r[2 * M + row] = 0.05 * w_a * angle.sin();
                if let Some(j) = jacobian.as_deref_mut() {
                    for s in 0..=i {
                        let col = s * DOF + k;
                        j.set(row, col, w_v * DT);
                        let dq = DT * DT * ((i - s) as f64 + 0.5);
                        j.set(2 * M + row, col, 0.05 * w_a * angle.cos() * dq);
                    }
                    j.set(M + row, row, w_u);
                }
            }
        }
    }
}

impl Problem for PpfcLike {
    type Workspace = ();
    fn dimension(&self) -> usize {
        M
    }
    fn workspace(&self) {}
    fn constraints(&self) -> &Constraints {
        &self.constraints
    }
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        let mut r = vec![0.0; RESIDUALS];
        self.evaluate(mu, &mut r, None);
        self.cost_offset() + 0.5 * r.iter().map(|x| x * x).sum::<f64>()
    }
    fn cost_gradient(&self, _: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        let mut r = vec![0.0; RESIDUALS];
        let mut j = DenseMatrix::zeros(RESIDUALS, M);
        self.evaluate(mu, &mut r, Some(&mut j));
        j.mul_transpose_vec(&r, gradient);
        self.cost_offset() + 0.5 * r.iter().map(|x| x * x).sum::<f64>()
    }
    fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> {
        Some(self)
    }
    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
        Some(self)
    }
}

impl Curvature for PpfcLike {
    type Workspace = ();
    fn curvature_kind(&self) -> CurvatureKind {
        CurvatureKind::PositiveSemidefinite
    }
    fn cost_gradient_curvature(
        &self,
        _: &mut (),
        mu: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64 {
        let mut r = vec![0.0; RESIDUALS];
        let mut j = DenseMatrix::zeros(RESIDUALS, M);
        self.evaluate(mu, &mut r, Some(&mut j));
        j.mul_transpose_vec(&r, gradient);
        for a in 0..M {
            for b in 0..M {
                let value = (0..RESIDUALS).map(|t| j.get(t, a) * j.get(t, b)).sum();
                hessian.set(a, b, value);
            }
        }
        self.cost_offset() + 0.5 * r.iter().map(|x| x * x).sum::<f64>()
    }
}

impl GaussNewton for PpfcLike {
    type Workspace = ();
    fn residual_count(&self) -> usize {
        RESIDUALS
    }
    fn cost_offset(&self) -> f64 {
        -K_A * HORIZON as f64
    }
    fn residuals(&self, _: &mut (), mu: &[f64], r: &mut [f64], j: &mut DenseMatrix) {
        self.evaluate(mu, r, Some(j));
    }
}

fn solve<S: Solver>(
    solver: &mut S,
    start: &[f64],
    settings: &SolverSettings,
) -> (Vec<f64>, SolveReport) {
    let problem = PpfcLike::new();
    let mut mu = start.to_vec();
    let report = solver.solve(&problem, &mut (), &mut mu, settings).unwrap();
    assert!(
        report.status.is_converged(),
        "{}: {report:?}",
        solver.name()
    );
    assert!(report.max_violation <= 1e-9, "{report:?}");
    (mu, report)
}

fn starts() -> [Vec<f64>; 3] {
    let rest = vec![0.0; M];
    let bounds = (0..M)
        .map(|v| if (v / DOF) % 2 == 0 { 1.0 } else { -1.0 } * ACCELERATION[v % DOF])
        .collect();
    let small = (0..M).map(|v| 0.3 * ((v as f64) * 0.7).sin()).collect();
    [rest, bounds, small]
}

#[test]
fn both_solvers_find_the_same_optimum_of_a_ppfc_like_ocp() {
    let problem = PpfcLike::new();
    let mut gradient = vec![0.0; M];
    let cost = problem.cost_gradient(&mut (), &[0.0; M], &mut gradient);
    let largest = gradient.iter().fold(0.0_f64, |m, g| m.max(g.abs()));
    assert!((-4.9e4..-4.7e4).contains(&cost) && (1.0..50.0).contains(&largest));

    let settings = SolverSettings::default().with_tolerance(1e-9);
    let shift = K_A * HORIZON as f64;
    for start in starts() {
        let (mu_pg, pg) = solve(&mut PgSqp::new(), &start, &settings);
        let (mu_cl, cl) = solve(&mut ClarabelSqp::new(), &start, &settings);
        assert!(
            ((pg.cost + shift) - (cl.cost + shift)).abs()
                <= 1e-6 * (pg.cost + shift).abs().max(1e-3),
            "pg-sqp {} vs clarabel-sqp {}",
            pg.cost,
            cl.cost
        );
        let gap = mu_pg
            .iter()
            .zip(&mu_cl)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-5, "solutions differ by {gap}");
        assert!(pg.iterations <= 10 && cl.iterations <= 10, "{pg:?} {cl:?}");
        // Every linear row and bound is inactive at the optimum.
        let set = problem.constraints();
        let mut rows = vec![0.0; 2 * M];
        set.linear().unwrap().apply(&mu_pg, &mut rows);
        for (r, value) in rows.iter().enumerate() {
            let (l, u) = (
                set.linear().unwrap().lower()[r],
                set.linear().unwrap().upper()[r],
            );
            assert!(*value > l + 1e-3 && *value < u - 1e-3, "row {r} active");
        }
        for (v, m) in mu_pg.iter().enumerate() {
            assert!(m.abs() < ACCELERATION[v % DOF] - 1e-3, "bound {v} active");
        }
    }
}

#[test]
fn clarabel_sqp_converges_well_within_a_real_time_limit() {
    // With a dense A pattern (explicit zeros kept) one interior-point iteration took ≈ 0.7 ms and
    // the solve hit an 8 ms limit before its first step; the sparse pattern takes well under that.
    let settings = SolverSettings::default()
        .with_tolerance(1e-6)
        .with_time_limit(Some(Duration::from_millis(200)));
    let every_qp = ClarabelSqpSettings::default().with_unconstrained_steps(false);
    let mut solver = ClarabelSqp::with_settings(every_qp).unwrap();
    for start in starts() {
        let (_, report) = solve(&mut solver, &start, &settings);
        assert!(report.iterations >= 1, "{report:?}");
        assert!(solver.interior_point_solves() >= 1);
    }
    assert_eq!(solver.qp_setups(), 1, "the solver is reused across solves");
}
