//! Criterion benchmarks of the OCP layer: the reach problem hand-written and on the layer (one
//! cost + gradient, one mode-loop solve with PG-SQP, h_p 10 and 30), and the layer's examples
//! (`mpc-unicycle`, `mpc-cart-pole`) by solver × horizon: one analytic cost + gradient evaluation
//! of the assembled problem, and one full solve from the warm start a receding-horizon controller
//! had, on states recorded along a closed loop run at that horizon with PG-SQP (the plant is the
//! model's own RK4 map); at h_p 30 the unicycle also with automatic (dual-number) derivatives
//! of the same stage functions, on the same states. With the `panoc` feature, OpEn's PANOC (in
//! its augmented Lagrangian, the constraint rows as its mapping F₁) is timed beside them as the
//! peer. Before each solver's timing one line says on how many recorded states it converged and
//! its largest relative cost gap to PG-SQP there.
//!
//! Run with `cargo bench -p mpc-benches --bench ocp_examples [--features panoc]`; nothing is
//! asserted.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, BenchmarkId, Criterion};
use mpc_cart_pole::CartPole;
use mpc_core::ocp::{Automatic, OcpModel, ShootingProblem};
use mpc_core::{
    DiscreteModes, ModeLoop, ModeLoopSettings, Problem, RecedingHorizon, Solver, SolverSettings,
};
use mpc_reach::{Limits, ReachConfig, ReachOcp, Weights};
use mpc_solvers::{AnySolver, PgSqp, SolverKind};
use mpc_unicycle::{GenericUnicycle, Unicycle};

/// Closed-loop cycles recorded per horizon, and every how many cycles a state is kept.
const CYCLES: usize = 60;
const EVERY: usize = 6;

/// One recorded state: the measured x_0 (and the time, for the unicycle's reference) and the
/// controller's warm start.
struct Recorded {
    state: Vec<f64>,
    time: f64,
    warm_start: Vec<f64>,
}

/// Runs the closed loop of `problem` for [`CYCLES`] cycles, `set` applying the time and the
/// measured state, `advance` the plant; records every [`EVERY`]th cycle's state and warm start.
fn record<M: OcpModel>(
    problem: &mut ShootingProblem<M>,
    step: f64,
    set_time: impl Fn(&mut ShootingProblem<M>, f64),
    advance: impl Fn(&[f64], &[f64]) -> Vec<f64>,
) -> Vec<Recorded> {
    let mut workspace = problem.workspace();
    let mut runner = RecedingHorizon::new(PgSqp::new(), SolverSettings::default());
    let mut state = problem.initial_state().to_vec();
    let mut recorded = Vec::new();
    for cycle in 0..CYCLES {
        let time = cycle as f64 * step;
        set_time(problem, time);
        if let Err(error) = problem.set_initial_state(&state) {
            panic!("the closed loop left the valid states: {error}");
        }
        let mut warm_start = runner.solution().to_vec();
        if cycle > 0 {
            mpc_core::Shift::shift(problem, &mut warm_start);
        }
        if let Err(error) = runner.step(problem, &mut workspace) {
            panic!("cannot run the closed loop: {error}");
        }
        if cycle > 0 && cycle % EVERY == 0 {
            recorded.push(Recorded {
                state: state.clone(),
                time,
                warm_start,
            });
        }
        state = advance(&state, runner.input());
    }
    recorded
}

fn unicycle(horizon: usize) -> (ShootingProblem<Unicycle>, Vec<Recorded>) {
    let build = || {
        Unicycle::new(horizon, 0.1)
            .and_then(|u| u.shooting(&[1.0, 0.0, std::f64::consts::FRAC_PI_2]))
    };
    let mut problem = match build() {
        Ok(problem) => problem,
        Err(error) => panic!("cannot build the unicycle: {error}"),
    };
    let rk4 = problem.model().workspace();
    let plant_step = move |x: &[f64], u: &[f64]| {
        let mut next = vec![0.0; 3];
        rk4.clone()
            .step(&mpc_unicycle::Kinematics, x, u, &mut next, None);
        next
    };
    let recorded = record(
        &mut problem,
        0.1,
        |p, t| p.model_mut().set_time(t),
        plant_step,
    );
    (problem, recorded)
}

fn cart_pole(horizon: usize) -> (ShootingProblem<CartPole>, Vec<Recorded>) {
    let mut problem = match CartPole::new(horizon, 0.05).and_then(|c| c.shooting(&[0.0; 4])) {
        Ok(problem) => problem,
        Err(error) => panic!("cannot build the cart-pole: {error}"),
    };
    let rk4 = problem.model().workspace();
    let plant_step = move |x: &[f64], u: &[f64]| {
        let mut next = vec![0.0; 4];
        rk4.clone()
            .step(&mpc_cart_pole::CartPoleDynamics, x, u, &mut next, None);
        next
    };
    let recorded = record(&mut problem, 0.05, |_, _| {}, plant_step);
    (problem, recorded)
}

/// Registers the evaluation and solve benchmarks of `name` at `horizon`.
fn bench_example<M: OcpModel>(
    c: &mut Criterion,
    name: &str,
    horizon: usize,
    mut problem: ShootingProblem<M>,
    recorded: &[Recorded],
    set_time: impl Fn(&mut ShootingProblem<M>, f64),
) {
    let mut workspace = problem.workspace();
    let mut gradient = vec![0.0; problem.dimension()];
    let mut group = c.benchmark_group(format!("{name}/eval"));
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(1));
    group.bench_function(BenchmarkId::new("cost-gradient", horizon), |b| {
        b.iter(|| {
            black_box(problem.cost_gradient(
                &mut workspace,
                black_box(&recorded[0].warm_start),
                &mut gradient,
            ))
        })
    });
    group.finish();

    let mut group = c.benchmark_group(format!("{name}/solve"));
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    let reference = solve_recorded(&mut problem, &mut workspace, recorded, &set_time, || {
        AnySolver::new(SolverKind::PgSqp)
    });
    for kind in [SolverKind::PgSqp, SolverKind::ClarabelSqp] {
        let solver = || AnySolver::new(kind);
        let label = kind.to_string();
        let outcome = solve_recorded(&mut problem, &mut workspace, recorded, &set_time, solver);
        print_agreement(name, horizon, &label, &outcome, &reference);
        bench_solver(
            &mut group,
            &label,
            horizon,
            &mut problem,
            recorded,
            &set_time,
            solver,
        );
    }
    #[cfg(feature = "panoc")]
    {
        let solver = mpc_benches::bench::PanocSolver::new;
        let outcome = solve_recorded(&mut problem, &mut workspace, recorded, &set_time, solver);
        print_agreement(name, horizon, "panoc", &outcome, &reference);
        bench_solver(
            &mut group,
            "panoc",
            horizon,
            &mut problem,
            recorded,
            &set_time,
            solver,
        );
    }
    group.finish();
}

/// Each recorded state solved once by a fresh solver from `make`: (converged, cost) per state.
fn solve_recorded<M: OcpModel, S: Solver>(
    problem: &mut ShootingProblem<M>,
    workspace: &mut <ShootingProblem<M> as Problem>::Workspace,
    recorded: &[Recorded],
    set_time: &impl Fn(&mut ShootingProblem<M>, f64),
    make: impl Fn() -> S,
) -> Vec<(bool, f64)> {
    let mut solver = make();
    recorded
        .iter()
        .map(|state| {
            set_time(problem, state.time);
            if let Err(error) = problem.set_initial_state(&state.state) {
                panic!("recorded state rejected: {error}");
            }
            let mut mu = state.warm_start.clone();
            match solver.solve(problem, workspace, &mut mu, &SolverSettings::default()) {
                Ok(report) => (
                    report.status.is_converged() && report.max_violation <= 1e-6,
                    report.cost,
                ),
                Err(_) => (false, f64::NAN),
            }
        })
        .collect()
}

/// Prints how many recorded states `label` solved (converged, violation ≤ 1e-6) and its largest
/// relative cost gap to PG-SQP on them, so the times below are read with what they bought.
fn print_agreement(
    name: &str,
    horizon: usize,
    label: &str,
    outcome: &[(bool, f64)],
    reference: &[(bool, f64)],
) {
    let solved = outcome.iter().filter(|(ok, _)| *ok).count();
    let gap = outcome
        .iter()
        .zip(reference)
        .filter(|((ok, _), (reference_ok, _))| *ok && *reference_ok)
        .map(|((_, cost), (_, reference))| (cost - reference) / reference.abs().max(1.0))
        .fold(0.0_f64, |largest, gap| largest.max(gap.abs()));
    println!(
        "{name} h_p {horizon} {label}: {solved}/{} states converged, largest cost gap to pg-sqp {gap:.1e}",
        outcome.len()
    );
}

/// One solve per timed iteration, cycling over the recorded states, by a fresh solver from
/// `make` per sample.
fn bench_solver<M: OcpModel, S: Solver>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    label: &str,
    horizon: usize,
    problem: &mut ShootingProblem<M>,
    recorded: &[Recorded],
    set_time: &impl Fn(&mut ShootingProblem<M>, f64),
    make: impl Fn() -> S,
) {
    let mut workspace = problem.workspace();
    group.bench_function(BenchmarkId::new(label, horizon), |b| {
        b.iter_custom(|iterations| {
            let mut solver = make();
            let mut total = Duration::ZERO;
            for k in 0..iterations {
                let state = &recorded[k as usize % recorded.len()];
                set_time(problem, state.time);
                if let Err(error) = problem.set_initial_state(&state.state) {
                    panic!("recorded state rejected: {error}");
                }
                let mut mu = state.warm_start.clone();
                let start = Instant::now();
                let report = solver.solve(
                    &*problem,
                    &mut workspace,
                    &mut mu,
                    &SolverSettings::default(),
                );
                total += start.elapsed();
                black_box(report.ok());
            }
            total
        })
    });
}

/// The reach problem at horizon `horizon`, hand-written and on the OCP layer, from the same
/// state: one cost + gradient each, and one mode-loop solve with PG-SQP from zero inputs.
fn reach(c: &mut Criterion, horizon: usize) {
    let config = || {
        ReachConfig::new(vec![0.5, 0.4, 0.3], vec![[0.75, 0.8], [-0.8, 0.6]])
            .with_horizon(horizon)
            .with_dt(0.05)
            .with_weights(Weights {
                goal: 10.0,
                velocity: 0.05,
                input: 0.001,
            })
            .with_limits(Limits::uniform(3, [-2.8, 2.8], 3.0, 8.0))
    };
    let (q, qd) = ([0.2, 0.6, 0.3], [2.5, 0.5, 0.0]);
    let mut hand = match config().build() {
        Ok(problem) => problem,
        Err(error) => panic!("cannot build reach: {error}"),
    };
    if let Err(error) = hand.set_state(&q, &qd) {
        panic!("cannot set the reach state: {error}");
    }
    let layer = match ReachOcp::new(config()).map(|m| m.shooting(&q, &qd)) {
        Ok(Ok(problem)) => problem,
        Ok(Err(error)) => panic!("cannot build reach on the layer: {error}"),
        Err(error) => panic!("cannot build reach on the layer: {error}"),
    };
    let mu: Vec<f64> = (0..hand.dimension())
        .map(|i| (0.7 * i as f64).sin())
        .collect();
    let mut group = c.benchmark_group("reach/eval");
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(1));
    bench_evaluation(&mut group, "hand-written", horizon, &hand, &mu);
    bench_evaluation(&mut group, "layer", horizon, &layer, &mu);
    group.finish();
    let mut group = c.benchmark_group("reach/solve-pg-sqp");
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    bench_mode_loop(&mut group, "hand-written", horizon, hand);
    bench_mode_loop(&mut group, "layer", horizon, layer);
    group.finish();
}

fn bench_evaluation<P: Problem>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    horizon: usize,
    problem: &P,
    mu: &[f64],
) {
    let mut workspace = problem.workspace();
    let mut gradient = vec![0.0; mu.len()];
    group.bench_function(BenchmarkId::new(name, horizon), |b| {
        b.iter(|| black_box(problem.cost_gradient(&mut workspace, black_box(mu), &mut gradient)))
    });
}

fn bench_mode_loop<P: DiscreteModes>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    horizon: usize,
    mut problem: P,
) {
    let mut workspace = problem.workspace();
    let initial_modes = problem.modes().to_vec();
    let mut solver = PgSqp::new();
    let mut mode_loop = ModeLoop::new();
    let mut mu = vec![0.0; problem.dimension()];
    group.bench_function(BenchmarkId::new(name, horizon), |b| {
        b.iter(|| {
            mu.fill(0.0);
            if let Err(error) = problem.set_modes(&initial_modes) {
                panic!("cannot reset the modes: {error}");
            }
            black_box(
                mode_loop
                    .run(
                        &mut problem,
                        &mut workspace,
                        &mut solver,
                        &mut mu,
                        &SolverSettings::default(),
                        &ModeLoopSettings::default(),
                    )
                    .ok(),
            )
        })
    });
}

fn benches(c: &mut Criterion) {
    for horizon in [10, 30] {
        reach(c, horizon);
    }
    for horizon in [10, 30, 50] {
        let (problem, recorded) = unicycle(horizon);
        if horizon == 30 {
            // The same OCP with automatic derivatives, on the same recorded states.
            let automatic = Unicycle::new(horizon, 0.1).and_then(|u| {
                ShootingProblem::new(Automatic::new(GenericUnicycle(u)), problem.initial_state())
            });
            match automatic {
                Ok(automatic) => bench_example(
                    c,
                    "unicycle-automatic",
                    horizon,
                    automatic,
                    &recorded,
                    |p, t| p.model_mut().model_mut().0.set_time(t),
                ),
                Err(error) => panic!("cannot build the automatic unicycle: {error}"),
            }
        }
        bench_example(c, "unicycle", horizon, problem, &recorded, |p, t| {
            p.model_mut().set_time(t)
        });
    }
    for horizon in [20, 40] {
        let (problem, recorded) = cart_pole(horizon);
        bench_example(c, "cart-pole", horizon, problem, &recorded, |_, _| {});
    }
}

criterion_group!(ocp_examples, benches);
criterion_main!(ocp_examples);
