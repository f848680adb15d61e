//! The cart-pole on the OCP layer: its dynamics' Jacobians and the assembled derivatives against
//! finite differences, both solvers at the same optimum, and a closed-loop swing-up within the
//! force and cart-position bounds.

use mpc_cart_pole::{CartPole, CartPoleDynamics};
use mpc_core::ocp::{ContinuousDynamics, Rk4, ShootingProblem, StageJacobians};
use mpc_core::{DenseMatrix, Problem, RecedingHorizon, Solver, SolverSettings};
use mpc_solvers::{
    check_constraint_jacobian, check_gauss_newton, check_gradient, ClarabelSqp,
    GradientCheckOptions, PgSqp,
};

const HORIZON: usize = 40;
const STEP: f64 = 0.05;

fn problem(x0: &[f64]) -> ShootingProblem<CartPole> {
    CartPole::new(HORIZON, STEP)
        .and_then(|c| c.shooting(x0))
        .expect("valid OCP")
}

#[test]
fn cart_pole_dynamics_jacobians_match_finite_differences() {
    let h = 1e-6;
    for x in [
        [0.1, 0.3, -0.2, 1.5],
        [-0.5, 2.8, 0.7, -3.0],
        [0.0, 0.0, 0.0, 0.0],
    ] {
        let u = [2.5];
        let (mut a, mut b) = (DenseMatrix::zeros(4, 4), DenseMatrix::zeros(4, 1));
        let mut f = [0.0; 4];
        CartPoleDynamics.derivative(
            &x,
            &u,
            &mut f,
            Some(StageJacobians {
                state: &mut a,
                input: &mut b,
            }),
        );
        for col in 0..5 {
            let (mut xp, mut xm, mut up, mut um) = (x, x, u, u);
            if col < 4 {
                xp[col] += h;
                xm[col] -= h;
            } else {
                up[0] += h;
                um[0] -= h;
            }
            let (mut fp, mut fm) = ([0.0; 4], [0.0; 4]);
            CartPoleDynamics.derivative(&xp, &up, &mut fp, None);
            CartPoleDynamics.derivative(&xm, &um, &mut fm, None);
            for row in 0..4 {
                let numeric = (fp[row] - fm[row]) / (2.0 * h);
                let analytic = if col < 4 {
                    a.get(row, col)
                } else {
                    b.get(row, 0)
                };
                assert!(
                    (numeric - analytic).abs() < 1e-6 * numeric.abs().max(1.0),
                    "x {x:?}: ∂F{row}/∂{col}: {analytic} vs {numeric}"
                );
            }
        }
    }
}

#[test]
fn cart_pole_derivatives_match_finite_differences() {
    let problem = problem(&[0.2, 0.4, -0.3, 0.8]);
    let mut workspace = problem.workspace();
    let options = GradientCheckOptions::default();
    for seed in [0.0, 0.7, 2.3] {
        let mu: Vec<f64> = (0..HORIZON)
            .map(|k| 8.0 * (0.4 * k as f64 + seed).sin())
            .collect();
        let gradient = check_gradient(&problem, &mut workspace, &mu, &options).unwrap();
        assert!(gradient.passed, "{gradient}");
        let gauss_newton = check_gauss_newton(&problem, &mut workspace, &mu, &options)
            .unwrap()
            .expect("offers Gauss-Newton residuals");
        assert!(gauss_newton.passed, "{gauss_newton}");
        let rows = check_constraint_jacobian(&problem, &mut workspace, &mu, &options)
            .unwrap()
            .expect("the cart-position rows");
        assert!(rows.passed, "{rows}");
    }
}

#[test]
fn cart_pole_solvers_reach_the_same_optimum() {
    // Upright but tilted by 0.14 rad: the optimum runs the cart to its bound (an active state
    // row); both solvers stop at the same inputs.
    let problem = problem(&[0.0, 3.0, 0.0, 0.0]);
    let settings = SolverSettings::default()
        .with_tolerance(1e-8)
        .with_max_iterations(300);
    let mut pg_mu = vec![0.0; HORIZON];
    let pg = PgSqp::new()
        .solve(&problem, &mut problem.workspace(), &mut pg_mu, &settings)
        .unwrap();
    let mut clarabel_mu = vec![0.0; HORIZON];
    let clarabel = ClarabelSqp::new()
        .solve(
            &problem,
            &mut problem.workspace(),
            &mut clarabel_mu,
            &settings,
        )
        .unwrap();
    assert!(pg.status.is_converged(), "{pg:?}");
    assert!(clarabel.status.is_converged(), "{clarabel:?}");
    let gap = pg_mu
        .iter()
        .zip(&clarabel_mu)
        .fold(0.0_f64, |g, (a, b)| g.max((a - b).abs()));
    assert!(gap < 1e-6, "the optima differ by {gap} N");
    let mut workspace = problem.workspace();
    problem.rollout(&mut workspace, &pg_mu, false);
    let farthest = workspace
        .states()
        .chunks(4)
        .fold(0.0_f64, |p, x| p.max(x[0].abs()));
    assert!(
        (farthest - problem.model().cart_limit()).abs() < 1e-8,
        "cart at most {farthest} m"
    );
}

#[test]
fn cart_pole_clarabel_sqp_converges_where_its_steps_fall_below_its_qp_tolerance() {
    // Near upright and moving: the Gauss-Newton matrix reaches ~1e7 against a gradient of ~0.1,
    // so the last steps are below the interior-point QPs' 1e-10 tolerance; Clarabel-SQP tightens
    // it and reaches PG-SQP's optimum (it stopped at the iteration limit 2e-5 away before).
    let problem = problem(&[0.5, 3.0, 0.6, 0.2]);
    let settings = SolverSettings::default().with_max_iterations(300);
    let mut pg_mu = vec![0.0; HORIZON];
    let pg = PgSqp::new()
        .solve(&problem, &mut problem.workspace(), &mut pg_mu, &settings)
        .unwrap();
    let mut clarabel_mu = vec![0.0; HORIZON];
    let clarabel = ClarabelSqp::new()
        .solve(
            &problem,
            &mut problem.workspace(),
            &mut clarabel_mu,
            &settings,
        )
        .unwrap();
    assert!(
        pg.status.is_converged() && clarabel.status.is_converged(),
        "{pg:?}\n{clarabel:?}"
    );
    let gap = pg_mu
        .iter()
        .zip(&clarabel_mu)
        .fold(0.0_f64, |g, (a, b)| g.max((a - b).abs()));
    assert!(gap < 1e-6, "the optima differ by {gap} N");
}

#[test]
fn cart_pole_swings_up_within_its_bounds() {
    // From hanging at rest: the runner swings the pole up and holds it, the cart within 1 m.
    let mut problem = problem(&[0.0, 0.0, 0.0, 0.0]);
    let mut workspace = problem.workspace();
    let mut plant = Rk4::new(4, 1, STEP).unwrap();
    let settings = SolverSettings::default().with_max_iterations(50);
    let mut runner = RecedingHorizon::new(PgSqp::new(), settings);
    let mut state = [0.0; 4];
    let limit = problem.model().cart_limit();
    let mut upright_since = None;
    for cycle in 0..160 {
        problem.set_initial_state(&state).unwrap();
        let report = runner.step(&problem, &mut workspace).unwrap();
        assert!(!report.fell_back, "cycle {cycle}: {report:?}");
        assert!(runner.input()[0].abs() <= 10.0 + 1e-9);
        let mut next = [0.0; 4];
        plant.step(&CartPoleDynamics, &state, runner.input(), &mut next, None);
        state = next;
        assert!(
            state[0].abs() <= limit + 1e-6,
            "cycle {cycle}: cart at {} m",
            state[0]
        );
        if (state[1] - std::f64::consts::PI).abs() < 0.05 {
            upright_since.get_or_insert(cycle);
        } else {
            upright_since = None;
        }
    }
    let since = upright_since.expect("the pole ends upright");
    assert!(since < 120, "upright from cycle {since} on");
}
