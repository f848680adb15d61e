//! Multiple-shooting SQP on the book's `ToGoal` unicycle (the disc active): the same optimum as
//! single-shooting PG-SQP, convergence from zero inputs at N = 25, 50, 100, and a closed loop.

use mpc_core::ocp::{OcpDimensions, OcpModel, ShootingProblem, StageJacobians};
use mpc_core::{Problem, SolveStatus, Solver, SolverSettings};
use mpc_solvers::{
    check_constraint_jacobian, check_gauss_newton, check_gradient, GradientCheckOptions,
    MultipleShootingSqp, PgSqp,
};
use mpc_test_problems::ToGoal;

const ORIGIN: [f64; 3] = [0.0, 0.0, 0.0];

/// The copy of the book's model in `mpc-test-problems` has the derivatives the book checks:
/// gradient, Gauss-Newton Jacobian and path-row Jacobian against finite differences.
#[test]
fn the_models_derivatives_match_finite_differences() {
    let problem = ShootingProblem::new(ToGoal::new(25), &ORIGIN).expect("valid model");
    let mut workspace = problem.workspace();
    let mu: Vec<f64> = (0..50)
        .map(|i| 0.5 + 0.4 * (0.3 * i as f64).sin())
        .collect();
    let options = GradientCheckOptions::default();
    let gradient = check_gradient(&problem, &mut workspace, &mu, &options).expect("valid");
    assert!(gradient.passed, "{gradient:?}");
    let residuals = check_gauss_newton(&problem, &mut workspace, &mu, &options)
        .expect("valid")
        .expect("residuals");
    assert!(residuals.passed, "{residuals:?}");
    let rows = check_constraint_jacobian(&problem, &mut workspace, &mu, &options)
        .expect("valid")
        .expect("rows");
    assert!(rows.passed, "{rows:?}");
}

/// From the chapter's guess, multiple shooting goes round the disc on the other side and ends at
/// a lower local minimum than single-shooting PG-SQP does; PG-SQP started there stays there.
#[test]
fn the_optimum_is_a_single_shooting_pg_sqp_optimum() {
    let model = ToGoal::new(25);
    let guess = model.chapter_guess();
    let settings = SolverSettings::default();
    let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
    sqp.set_guess(&guess, None).expect("fitting guess");
    let report = sqp.solve(&model, &ORIGIN, &settings).expect("valid set-up");
    assert!(report.status.is_converged(), "{report:?}");

    let problem = ShootingProblem::new(ToGoal::new(25), &ORIGIN).expect("valid model");
    let mut chapter = guess;
    let from_guess = PgSqp::new()
        .solve(&problem, &mut problem.workspace(), &mut chapter, &settings)
        .expect("valid set-up");
    assert!(from_guess.status.is_converged());
    assert!(
        report.cost < from_guess.cost,
        "{} vs {}",
        report.cost,
        from_guess.cost
    );
    let mut mu = sqp.inputs().to_vec();
    let pg = PgSqp::new()
        .solve(&problem, &mut problem.workspace(), &mut mu, &settings)
        .expect("valid set-up");
    assert!(pg.status.is_converged());
    let gap = mu
        .iter()
        .zip(sqp.inputs())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(gap < 1e-5, "the inputs differ by {gap:e}");
    assert!(
        (report.cost - pg.cost).abs() <= 1e-8 * pg.cost,
        "{} vs {}",
        report.cost,
        pg.cost
    );
    // The disc is active, and the states are the rollout of the inputs.
    let closest = sqp.states()[3..]
        .chunks(3)
        .map(|x| ((x[0] - 1.0).powi(2) + (x[1] - 0.05).powi(2)).sqrt())
        .fold(f64::INFINITY, f64::min);
    assert!((closest - 0.3).abs() < 1e-6, "closest approach {closest}");
    assert!(report.infeasibility <= settings.constraint_tolerance);
}

/// From the chapter's guess at N = 100 the heading, which no cost weighs, left a cost-to-go
/// block that is only semidefinite, which the Riccati factorisation once refused.
#[test]
fn the_chapters_guess_converges_at_every_horizon() {
    for horizon in [25, 50, 100] {
        let model = ToGoal::new(horizon);
        let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
        sqp.set_guess(&model.chapter_guess(), None)
            .expect("fitting guess");
        let report = sqp
            .solve(&model, &ORIGIN, &SolverSettings::default())
            .expect("valid set-up");
        assert!(report.status.is_converged(), "N = {horizon}: {report:?}");
    }
}

#[test]
fn zero_inputs_converge_at_every_horizon_within_forty_iterations() {
    for horizon in [25, 50, 100] {
        let model = ToGoal::new(horizon);
        let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
        let report = sqp
            .solve(&model, &ORIGIN, &SolverSettings::default())
            .expect("valid set-up");
        assert!(report.status.is_converged(), "N = {horizon}: {report:?}");
        assert!(report.iterations <= 40, "N = {horizon}: {report:?}");
    }
}

/// A closed loop of 40 cycles from the chapter's guess, shifting the iterate between cycles.
/// Every cycle's solve ends feasible and near-optimal and the plant keeps out of the disc and
/// reaches the goal. Not yet every cycle `Converged`: without a second-order correction the ℓ1
/// line search stalls in some cycles at stationarity 1e-8 … 2e-7 (the Maratos effect, recorded
/// in issue #31's note), which this test bounds.
#[test]
fn a_closed_loop_stays_feasible_and_out_of_the_disc() {
    let model = ToGoal::new(25);
    let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
    sqp.set_guess(&model.chapter_guess(), None)
        .expect("fitting guess");
    let mut workspace = model.workspace();
    let mut state = ORIGIN.to_vec();
    let mut next = vec![0.0; 3];
    let settings = SolverSettings::default();
    for cycle in 0..40 {
        let report = sqp.solve(&model, &state, &settings).expect("valid set-up");
        let near_optimal = report.status.is_converged()
            || (report.status == SolveStatus::Stalled && report.stationarity <= 1e-6);
        assert!(near_optimal, "cycle {cycle}: {report:?}");
        assert!(
            report.infeasibility <= settings.constraint_tolerance,
            "cycle {cycle}"
        );
        model.dynamics(
            &mut workspace,
            0,
            &state,
            &sqp.inputs()[..2],
            &mut next,
            None,
        );
        state.copy_from_slice(&next);
        let distance = ((state[0] - 1.0).powi(2) + (state[1] - 0.05).powi(2)).sqrt();
        assert!(distance >= 0.3 - 1e-6, "cycle {cycle}: {distance}");
        sqp.shift();
    }
    assert!(
        (state[0] - 2.0).abs() < 0.05 && state[1].abs() < 0.05,
        "{state:?}"
    );
}

#[test]
fn set_up_mistakes_are_errors() {
    let model = ToGoal::new(5);
    let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
    assert!(sqp.set_guess(&[0.0; 3], None).is_err());
    assert!(sqp.set_guess(&[0.0; 10], Some(&[0.0; 4])).is_err());
    assert!(sqp.set_guess(&[f64::NAN; 10], None).is_err());
    let settings = SolverSettings::default();
    assert!(sqp.solve(&model, &[0.0, 0.0], &settings).is_err());
    assert!(sqp
        .solve(&model, &[0.0, f64::INFINITY, 0.0], &settings)
        .is_err());
    // A model of another horizon than the solver's.
    assert!(sqp.solve(&ToGoal::new(6), &[0.0; 3], &settings).is_err());
    // Bounds of the wrong length, refused at construction.
    assert!(MultipleShootingSqp::new(&Altered::short_bounds()).is_err());
}

/// NaN at the start ends the solve as a numerical failure; NaN only beyond p_x = 0.05 m stops the
/// line search short of that region: the iterate stays finite.
#[test]
fn a_model_that_returns_nan_never_yields_a_non_finite_iterate() {
    let settings = SolverSettings::default();
    let everywhere = Altered::poisoned(f64::NEG_INFINITY);
    let mut sqp = MultipleShootingSqp::new(&everywhere).expect("sizes");
    let report = sqp
        .solve(&everywhere, &ORIGIN, &settings)
        .expect("a valid set-up");
    assert_eq!(report.status, SolveStatus::NumericalFailure, "{report:?}");

    let beyond = Altered::poisoned(0.05);
    let mut sqp = MultipleShootingSqp::new(&beyond).expect("sizes");
    let report = sqp
        .solve(&beyond, &ORIGIN, &settings)
        .expect("a valid set-up");
    assert!(!report.status.is_converged(), "{report:?}");
    assert!(sqp
        .inputs()
        .iter()
        .chain(sqp.states())
        .all(|v| v.is_finite()));
    // The residuals see x_0 … x_{N−1}; those stay where they are finite.
    assert!(sqp.states().chunks(3).take(5).all(|x| x[0] <= 0.05));
}

/// `ToGoal` (N = 5, without terminal cost and disc) with input bounds of one entry instead of
/// two, or with residuals that turn NaN once p_x passes `poison_beyond` (m).
struct Altered {
    inner: ToGoal,
    short_bounds: bool,
    poison_beyond: f64,
}

impl Altered {
    fn short_bounds() -> Self {
        Self {
            inner: ToGoal::new(5),
            short_bounds: true,
            poison_beyond: f64::INFINITY,
        }
    }

    fn poisoned(poison_beyond: f64) -> Self {
        Self {
            inner: ToGoal::new(5),
            short_bounds: false,
            poison_beyond,
        }
    }
}

impl OcpModel for Altered {
    type Workspace = <ToGoal as OcpModel>::Workspace;

    fn dimensions(&self) -> OcpDimensions {
        OcpDimensions {
            terminal_residuals: 0,
            path_constraints: 0,
            ..self.inner.dimensions()
        }
    }

    fn workspace(&self) -> Self::Workspace {
        self.inner.workspace()
    }

    fn dynamics(
        &self,
        w: &mut Self::Workspace,
        k: usize,
        x: &[f64],
        u: &[f64],
        next: &mut [f64],
        j: Option<StageJacobians<'_>>,
    ) {
        self.inner.dynamics(w, k, x, u, next, j)
    }

    fn stage_residuals(
        &self,
        w: &mut Self::Workspace,
        k: usize,
        x: &[f64],
        u: &[f64],
        r: &mut [f64],
        j: Option<StageJacobians<'_>>,
    ) {
        self.inner.stage_residuals(w, k, x, u, r, j);
        if x[0] > self.poison_beyond {
            r[0] = f64::NAN;
        }
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        if self.short_bounds {
            (&[0.0], &[1.0])
        } else {
            self.inner.input_bounds()
        }
    }
}

/// Real-time iterations with the disc: per cycle one preparation (linearise at the shifted
/// iterate) and one feedback (one QP at the measured x_0, the full step). Warm-started from a
/// converged first solve, the loop keeps out of the disc (to 1e-6 m), reaches the goal, and its
/// closed-loop cost is within 1e-5 (relative) of the converged loop's (measured: 4.9e-9).
#[test]
fn real_time_iterations_follow_the_converged_loop() {
    let model = ToGoal::new(25);
    let settings = SolverSettings::default();
    let mut plant = model.workspace();
    let mut next = vec![0.0; 3];
    let mut costs = [0.0; 2];
    for (rti, cost) in [false, true].into_iter().zip(costs.iter_mut()) {
        let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
        sqp.set_guess(&model.chapter_guess(), None)
            .expect("fitting guess");
        let first = sqp.solve(&model, &ORIGIN, &settings).expect("valid set-up");
        assert!(first.status.is_converged(), "{first:?}");
        let mut state = ORIGIN.to_vec();
        for cycle in 0..40 {
            if rti {
                if cycle > 0 {
                    sqp.prepare(&model).expect("valid set-up");
                    let report = sqp.feedback(&state).expect("valid set-up");
                    assert_eq!(report.iterations, 1, "cycle {cycle}: {report:?}");
                    assert!(report.status.is_regular_stop(), "cycle {cycle}: {report:?}");
                }
            } else if cycle > 0 {
                sqp.solve(&model, &state, &settings).expect("valid set-up");
            }
            let u = &sqp.inputs()[..2];
            *cost += 4.5 * ((state[0] - 2.0).powi(2) + state[1].powi(2))
                + 0.125 * (u[0] * u[0] + u[1] * u[1]);
            model.dynamics(&mut plant, 0, &state, u, &mut next, None);
            state.copy_from_slice(&next);
            let distance = ((state[0] - 1.0).powi(2) + (state[1] - 0.05).powi(2)).sqrt();
            assert!(
                distance >= 0.3 - 1e-6,
                "rti {rti}, cycle {cycle}: {distance}"
            );
            sqp.shift();
        }
        assert!(
            (state[0] - 2.0).abs() < 0.05 && state[1].abs() < 0.05,
            "rti {rti}: {state:?}"
        );
    }
    let gap = (costs[1] - costs[0]).abs() / costs[0];
    assert!(gap <= 1e-5, "closed-loop costs {costs:?}: {gap:e} apart");
}

#[test]
fn a_feedback_without_a_preparation_moves_nothing() {
    let model = ToGoal::new(5);
    let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
    let report = sqp.feedback(&ORIGIN).expect("valid set-up");
    assert_eq!(report.status, SolveStatus::NumericalFailure);
    assert!(sqp.inputs().iter().all(|u| *u == 0.0));
    sqp.prepare(&model).expect("valid set-up");
    sqp.solve(&model, &ORIGIN, &SolverSettings::default())
        .expect("valid set-up");
    // The solve used the QP: the preparation before it no longer holds.
    assert_eq!(
        sqp.feedback(&ORIGIN).expect("valid set-up").status,
        SolveStatus::NumericalFailure
    );
    assert!(sqp.feedback(&[0.0; 2]).is_err());
}
