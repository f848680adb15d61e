//! The unicycle on the OCP layer: derivatives of the assembled problem against finite
//! differences, both solvers at the same optimum, and a closed loop that goes around the
//! obstacle.

use mpc_core::ocp::{OcpDimensions, OcpModel, Rk4, ShootingProblem, StageJacobians};
use mpc_core::{DenseMatrix, Problem, RecedingHorizon, Solver, SolverSettings};
use mpc_solvers::{
    check_constraint_jacobian, check_derivatives, check_gauss_newton, check_gradient, ClarabelSqp,
    DerivativeSuite, GradientCheckOptions, PgSqp,
};
use mpc_unicycle::{Kinematics, Unicycle};

const HORIZON: usize = 30;
const STEP: f64 = 0.1;

fn problem() -> ShootingProblem<Unicycle> {
    Unicycle::new(HORIZON, STEP)
        .and_then(|u| u.shooting(&[1.0, 0.0, std::f64::consts::FRAC_PI_2]))
        .expect("valid OCP")
}

/// Deterministic inputs within the bounds, varied per stage.
fn inputs(seed: f64) -> Vec<f64> {
    (0..HORIZON)
        .flat_map(|k| {
            let t = k as f64 + seed;
            [0.75 + 0.5 * (0.7 * t).sin(), 1.5 * (0.3 * t + seed).cos()]
        })
        .collect()
}

#[test]
fn unicycle_derivatives_match_finite_differences() {
    let problem = problem();
    let mut workspace = problem.workspace();
    let options = GradientCheckOptions::default();
    for seed in [0.0, 0.37, 1.9] {
        let mu = inputs(seed);
        let gradient = check_gradient(&problem, &mut workspace, &mu, &options).unwrap();
        assert!(gradient.passed, "{gradient}");
        let gauss_newton = check_gauss_newton(&problem, &mut workspace, &mu, &options)
            .unwrap()
            .expect("offers Gauss-Newton residuals");
        assert!(gauss_newton.passed, "{gauss_newton}");
        let rows = check_constraint_jacobian(&problem, &mut workspace, &mu, &options)
            .unwrap()
            .expect("has the obstacle rows");
        assert!(rows.passed, "{rows}");
    }
}

#[test]
fn unicycle_solvers_reach_the_same_optimum() {
    // From the circle's point at t = 1.5 s, heading along it: the horizon's reference runs
    // through the obstacle, so the optimum has an active obstacle row.
    let mut problem = problem();
    problem.model_mut().set_time(1.5);
    let [px, py] = problem.model().reference_at(1.5);
    problem
        .set_initial_state(&[px, py, 0.75 + std::f64::consts::FRAC_PI_2])
        .unwrap();
    let settings = SolverSettings::default()
        .with_tolerance(1e-8)
        .with_max_iterations(200);
    let start: Vec<f64> = (0..HORIZON).flat_map(|_| [0.5, 0.5]).collect();
    let mut pg_mu = start.clone();
    let pg = PgSqp::new()
        .solve(&problem, &mut problem.workspace(), &mut pg_mu, &settings)
        .unwrap();
    let mut clarabel_mu = start;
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
    assert!(pg.max_violation <= 1e-8 && clarabel.max_violation <= 1e-8);
    let gap = pg_mu
        .iter()
        .zip(&clarabel_mu)
        .fold(0.0_f64, |g, (a, b)| g.max((a - b).abs()));
    assert!(gap < 1e-6, "the optima differ by {gap}");
    assert!((pg.cost - clarabel.cost).abs() <= 1e-8 * pg.cost.max(1.0));
    let rows = problem.nonlinear_constraints().expect("obstacle rows");
    let mut values = vec![0.0; rows.constraint_count()];
    rows.values(&mut problem.workspace(), &pg_mu, &mut values);
    let (_, radius) = problem.model().obstacle();
    let active = values
        .iter()
        .filter(|&&h| h < radius * radius + 1e-6)
        .count();
    assert!(active > 0, "the obstacle binds: {values:?}");
}

#[test]
fn unicycle_closed_loop_goes_around_the_obstacle() {
    // 12 s of the circle (the obstacle sits a quarter turn ahead, at t ≈ 3.1 s) under the
    // receding-horizon runner: the plant is the same RK4 kinematics; the first input of each
    // solve is applied.
    let mut problem = problem();
    let mut workspace = problem.workspace();
    let mut plant = Rk4::new(3, 2, STEP).unwrap();
    let settings = SolverSettings::default().with_max_iterations(100);
    let mut runner = RecedingHorizon::new(PgSqp::new(), settings);
    runner
        .set_warm_start(&(0..HORIZON).flat_map(|_| [0.5, 0.5]).collect::<Vec<_>>())
        .unwrap();
    let mut state = problem.initial_state().to_vec();
    let (centre, radius) = problem.model().obstacle();
    let mut closest = f64::INFINITY;
    let cycles = 120;
    for cycle in 0..cycles {
        problem.model_mut().set_time(cycle as f64 * STEP);
        problem.set_initial_state(&state).unwrap();
        let report = runner.step(&problem, &mut workspace).unwrap();
        assert!(!report.fell_back, "cycle {cycle}: {report:?}");
        assert!(report.max_violation <= 1e-6, "cycle {cycle}: {report:?}");
        let mut next = [0.0; 3];
        plant.step(&Kinematics, &state, runner.input(), &mut next, None);
        state.copy_from_slice(&next);
        let distance = ((state[0] - centre[0]).powi(2) + (state[1] - centre[1]).powi(2)).sqrt();
        closest = closest.min(distance);
    }
    assert_eq!(runner.statistics().cycles, cycles);
    assert!(
        closest >= radius - 1e-6,
        "came within {closest} m of the obstacle's centre"
    );
    assert!(
        closest < radius + 0.05,
        "the detour hugs the obstacle: {closest} m"
    );
    let goal = problem.model().reference_at(cycles as f64 * STEP);
    let error = ((state[0] - goal[0]).powi(2) + (state[1] - goal[1]).powi(2)).sqrt();
    assert!(
        error < 0.05,
        "back on the circle after the obstacle: {error} m off"
    );
}

/// The unicycle with a wrong `∂f/∂u` entry (row 0, column 0: `∂p_x⁺/∂v` scaled by 1.5), to
/// check what the derivative suite reports from outside the project.
struct WrongSpeedJacobian(Unicycle);

impl OcpModel for WrongSpeedJacobian {
    type Workspace = Rk4;
    fn dimensions(&self) -> OcpDimensions {
        self.0.dimensions()
    }
    fn workspace(&self) -> Rk4 {
        self.0.workspace()
    }
    fn dynamics(
        &self,
        ws: &mut Rk4,
        k: usize,
        x: &[f64],
        u: &[f64],
        next: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        match jacobians {
            Some(j) => {
                self.0.dynamics(
                    ws,
                    k,
                    x,
                    u,
                    next,
                    Some(StageJacobians {
                        state: &mut *j.state,
                        input: &mut *j.input,
                    }),
                );
                let wrong = 1.5 * j.input.get(0, 0);
                j.input.set(0, 0, wrong);
            }
            None => self.0.dynamics(ws, k, x, u, next, None),
        }
    }
    fn stage_residuals(
        &self,
        ws: &mut Rk4,
        k: usize,
        x: &[f64],
        u: &[f64],
        r: &mut [f64],
        j: Option<StageJacobians<'_>>,
    ) {
        self.0.stage_residuals(ws, k, x, u, r, j);
    }
    fn terminal_residuals(
        &self,
        ws: &mut Rk4,
        x: &[f64],
        r: &mut [f64],
        j: Option<&mut DenseMatrix>,
    ) {
        self.0.terminal_residuals(ws, x, r, j);
    }
    fn path_constraints(
        &self,
        ws: &mut Rk4,
        k: usize,
        x: &[f64],
        u: &[f64],
        h: &mut [f64],
        j: Option<StageJacobians<'_>>,
    ) {
        self.0.path_constraints(ws, k, x, u, h, j);
    }
    fn path_bounds(&self) -> (&[f64], &[f64]) {
        self.0.path_bounds()
    }
    fn input_bounds(&self) -> (&[f64], &[f64]) {
        self.0.input_bounds()
    }
}

#[test]
fn unicycle_suite_from_outside_lists_every_failing_component_by_stage() {
    let suite = DerivativeSuite::default()
        .with_samples(3)
        .with_input_dimension(2);
    let centre: Vec<f64> = (0..8).flat_map(|_| [0.75, 0.0]).collect();

    let right = Unicycle::new(8, STEP)
        .unwrap()
        .shooting(&[1.0, 0.0, 1.2])
        .unwrap();
    let report = check_derivatives(&right, &mut right.workspace(), &centre, &suite).unwrap();
    assert!(report.passed(), "{report}");

    let wrong = ShootingProblem::new(
        WrongSpeedJacobian(Unicycle::new(8, STEP).unwrap()),
        &[1.0, 0.0, 1.2],
    )
    .unwrap();
    let report = check_derivatives(&wrong, &mut wrong.workspace(), &centre, &suite).unwrap();
    assert_eq!(report.failures.len(), 3, "{report}");
    let failure = &report.failures[0];
    // The wrong entry moves p_x of every later stage: every speed input but the last one
    // (whose p_x⁺ only the terminal cost sees through x_N) is reported, not only the worst.
    let speeds: Vec<_> = failure
        .gradient_components
        .iter()
        .filter(|c| c.stage.is_some_and(|(_, input)| input == 0))
        .collect();
    assert!(speeds.len() >= 6, "{failure}");
    assert!(failure.constraint_entries.len() > 1, "{failure}");
    let (_, name, column) = &failure.constraint_entries[0];
    assert!(
        name.as_deref()
            .is_some_and(|n| n.starts_with("path constraint 0, stage")),
        "{failure}"
    );
    assert!(column.stage.is_some(), "{failure}");
    assert!(
        report.to_string().contains("(stage 0, input 0)"),
        "{report}"
    );
}

#[test]
fn unicycle_automatic_derivatives_equal_the_hand_written_ones() {
    use mpc_core::ocp::Automatic;
    use mpc_core::GaussNewton;
    use mpc_unicycle::GenericUnicycle;

    let x0 = [1.0, 0.0, std::f64::consts::FRAC_PI_2];
    let hand = problem();
    let automatic = ShootingProblem::new(
        Automatic::new(GenericUnicycle(Unicycle::new(HORIZON, STEP).unwrap())),
        &x0,
    )
    .unwrap();
    let (mut hw, mut aw) = (hand.workspace(), automatic.workspace());
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(1.0);
    for seed in [0.0, 0.37, 1.9] {
        let mu = inputs(seed);
        let (mut gh, mut ga) = (vec![0.0; mu.len()], vec![0.0; mu.len()]);
        let (ch, ca) = (
            hand.cost_gradient(&mut hw, &mu, &mut gh),
            automatic.cost_gradient(&mut aw, &mu, &mut ga),
        );
        assert!(close(ch, ca), "cost {ch} vs {ca}");
        assert!(
            gh.iter().zip(&ga).all(|(a, b)| close(*a, *b)),
            "{gh:?}\n{ga:?}"
        );

        let r = hand.residual_count();
        let (mut rh, mut ra) = (vec![0.0; r], vec![0.0; r]);
        let (mut jh, mut ja) = (
            DenseMatrix::zeros(r, mu.len()),
            DenseMatrix::zeros(r, mu.len()),
        );
        hand.residuals(&mut hw, &mu, &mut rh, &mut jh);
        automatic.residuals(&mut aw, &mu, &mut ra, &mut ja);
        assert!(jh
            .as_slice()
            .iter()
            .zip(ja.as_slice())
            .all(|(a, b)| close(*a, *b)));

        let (rows_h, rows_a) = (
            hand.nonlinear_constraints().unwrap(),
            automatic.nonlinear_constraints().unwrap(),
        );
        let p = rows_h.constraint_count();
        let (mut vh, mut va) = (vec![0.0; p], vec![0.0; p]);
        let (mut jh, mut ja) = (
            DenseMatrix::zeros(p, mu.len()),
            DenseMatrix::zeros(p, mu.len()),
        );
        rows_h.values_jacobian(&mut hw, &mu, &mut vh, &mut jh);
        rows_a.values_jacobian(&mut aw, &mu, &mut va, &mut ja);
        assert!(vh.iter().zip(&va).all(|(a, b)| close(*a, *b)));
        assert!(jh
            .as_slice()
            .iter()
            .zip(ja.as_slice())
            .all(|(a, b)| close(*a, *b)));
    }
    let suite = DerivativeSuite::default()
        .with_samples(10)
        .with_input_dimension(2);
    let centre: Vec<f64> = (0..HORIZON).flat_map(|_| [0.75, 0.0]).collect();
    let report = check_derivatives(&automatic, &mut aw, &centre, &suite).unwrap();
    assert!(report.passed(), "{report}");
}

#[test]
fn unicycle_gradient_check_names_every_stage_beyond_64_terms() {
    // Horizon 70: 71 cost terms, more than a TermSelection can name; each is still checked.
    let problem = Unicycle::new(70, 0.05)
        .and_then(|u| u.shooting(&[1.0, 0.0, std::f64::consts::FRAC_PI_2]))
        .unwrap();
    let mu: Vec<f64> = (0..70)
        .flat_map(|k| [0.6 + 0.2 * (0.3 * k as f64).sin(), 0.4])
        .collect();
    let report = check_gradient(
        &problem,
        &mut problem.workspace(),
        &mu,
        &GradientCheckOptions::default(),
    )
    .unwrap();
    assert!(report.passed, "{report}");
    assert_eq!(report.terms.len(), 71);
    assert_eq!(report.terms[70].name, "terminal");
    assert!(report.terms.iter().all(|t| t.passed));
    assert!(report.term_sum.is_some_and(|s| s.passed));
}
