//! The OCP layer's stage structure: the time-varying Riccati recursion on the Gauss-Newton stage
//! model of a nonlinear ShootingProblem gives the dense Gauss-Newton step, and PG-SQP with the
//! Riccati steps reaches the optimum it reaches with dense QPs.

use mpc_core::ocp::{
    ContinuousDynamics, OcpDimensions, OcpModel, Rk4, ShootingProblem, StageJacobians,
};
use mpc_core::{DenseMatrix, GaussNewton, Problem, Solver, SolverSettings, StageModel};
use mpc_solvers::{PgSqp, PgSqpSettings, Riccati};
use nalgebra::{DMatrix, DVector};

/// A pendulum `θ̈ = −(g/l) sin θ − c θ̇ + u` (rad, rad/s; u in rad/s²).
struct Pendulum;

impl ContinuousDynamics for Pendulum {
    fn derivative(&self, x: &[f64], u: &[f64], dx: &mut [f64], j: Option<StageJacobians<'_>>) {
        dx[0] = x[1];
        dx[1] = -19.62 * x[0].sin() - 0.1 * x[1] + u[0];
        if let Some(j) = j {
            j.state.fill_zero();
            j.state.set(0, 1, 1.0);
            j.state.set(1, 0, -19.62 * x[0].cos());
            j.state.set(1, 1, -0.1);
            j.input.fill_zero();
            j.input.set(1, 0, 1.0);
        }
    }
}

/// Swing the pendulum to θ = 1 rad over `horizon` steps of 0.05 s, |u| ≤ 50.
struct Swing {
    horizon: usize,
    bounds: ([f64; 1], [f64; 1]),
}

impl OcpModel for Swing {
    type Workspace = Rk4;
    fn dimensions(&self) -> OcpDimensions {
        OcpDimensions {
            horizon: self.horizon,
            state: 2,
            input: 1,
            stage_residuals: 3,
            terminal_residuals: 2,
            path_constraints: 0,
        }
    }
    fn workspace(&self) -> Rk4 {
        Rk4::new(2, 1, 0.05).expect("positive step")
    }
    fn dynamics(
        &self,
        rk4: &mut Rk4,
        _: usize,
        x: &[f64],
        u: &[f64],
        next: &mut [f64],
        j: Option<StageJacobians<'_>>,
    ) {
        rk4.step(&Pendulum, x, u, next, j);
    }
    fn stage_residuals(
        &self,
        _: &mut Rk4,
        _: usize,
        x: &[f64],
        u: &[f64],
        r: &mut [f64],
        j: Option<StageJacobians<'_>>,
    ) {
        r.copy_from_slice(&[3.0 * (x[0] - 1.0), 0.5 * x[1], 0.1 * u[0]]);
        if let Some(j) = j {
            j.state.fill_zero();
            j.state.set(0, 0, 3.0);
            j.state.set(1, 1, 0.5);
            j.input.fill_zero();
            j.input.set(2, 0, 0.1);
        }
    }
    fn terminal_residuals(
        &self,
        _: &mut Rk4,
        x: &[f64],
        r: &mut [f64],
        j: Option<&mut DenseMatrix>,
    ) {
        r.copy_from_slice(&[10.0 * (x[0] - 1.0), 2.0 * x[1]]);
        if let Some(j) = j {
            j.fill_zero();
            j.set(0, 0, 10.0);
            j.set(1, 1, 2.0);
        }
    }
    fn input_bounds(&self) -> (&[f64], &[f64]) {
        (&self.bounds.0, &self.bounds.1)
    }
}

fn problem(horizon: usize) -> ShootingProblem<Swing> {
    let model = Swing {
        horizon,
        bounds: ([-50.0], [50.0]),
    };
    ShootingProblem::new(model, &[0.2, -0.5]).expect("valid OCP")
}

#[test]
fn the_time_varying_riccati_step_is_the_dense_gauss_newton_step() {
    let horizon = 25;
    let problem = problem(horizon);
    let mut workspace = problem.workspace();
    let mu: Vec<f64> = (0..horizon).map(|k| 8.0 * (0.4 * k as f64).sin()).collect();
    let stages = problem.stage_structure().expect("offers a stage structure");
    assert!(stages.time_varying());
    let mut model = StageModel::with_dynamics(stages.stage_layout());
    let mut gradient = vec![0.0; horizon];
    stages.cost_gradient_stage_model(&mut workspace, &mu, &mut gradient, &mut model);
    let shift = 1e-6;
    let mut riccati = Riccati::new();
    assert!(riccati.factor(
        stages.state_transition(),
        stages.input_matrix(),
        &model,
        shift
    ));
    let mut step = vec![0.0; horizon];
    riccati.solve(&gradient, &mut step);

    let residual_count = problem.residual_count();
    let (mut residuals, mut jacobian) = (
        vec![0.0; residual_count],
        DenseMatrix::zeros(residual_count, horizon),
    );
    problem.residuals(&mut workspace, &mu, &mut residuals, &mut jacobian);
    let j = DMatrix::from_column_slice(residual_count, horizon, jacobian.as_slice());
    let h = j.transpose() * &j + DMatrix::identity(horizon, horizon) * shift;
    let dense = h
        .cholesky()
        .expect("positive definite")
        .solve(&(-DVector::from_column_slice(&gradient)));
    let scale = dense.amax();
    for (k, (a, b)) in step.iter().zip(dense.iter()).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * scale,
            "stage {k}: Riccati {a}, dense {b}"
        );
    }
}

#[test]
fn pg_sqp_takes_riccati_steps_on_the_layer_to_the_dense_optimum() {
    let problem = problem(30);
    let settings = SolverSettings::default().with_tolerance(1e-10);
    let mut riccati = PgSqp::new();
    let mut mu = vec![0.0; 30];
    let report = riccati
        .solve(&problem, &mut problem.workspace(), &mut mu, &settings)
        .unwrap();
    assert!(report.status.is_converged(), "{report:?}");
    assert!(riccati.used_stage_structure());
    assert!(
        riccati.dense_qps() < report.iterations,
        "{} dense QPs in {} iterations",
        riccati.dense_qps(),
        report.iterations
    );

    let mut dense = PgSqp::with_settings(PgSqpSettings {
        stage_structure: false,
        ..PgSqpSettings::default()
    })
    .unwrap();
    let mut reference = vec![0.0; 30];
    let other = dense
        .solve(
            &problem,
            &mut problem.workspace(),
            &mut reference,
            &settings,
        )
        .unwrap();
    assert!(
        other.status.is_converged() && !dense.used_stage_structure(),
        "{other:?}"
    );
    let gap = mu
        .iter()
        .zip(&reference)
        .fold(0.0_f64, |g, (a, b)| g.max((a - b).abs()));
    assert!(gap < 1e-7, "Riccati and dense optima differ by {gap}");
}
