//! Criterion benchmarks of the PPFC's OCP on states recorded along the default scenario's closed
//! loop: cost, cost + gradient (analytic, central finite differences), cost + gradient +
//! Gauss-Newton curvature (what the SQP solvers evaluate per iteration), cost + gradient + stage
//! model, the Riccati factorisation of that stage model and one solve with it (the linear
//! algebra of a PG-SQP iteration) and one full OCP solve
//! (Algorithm 2 included) for every solver, horizon and gradient; and the full solve at h_p = 8
//! with the tool-tilt cone on (α_max = 1°, a nonlinear row per stage) for every solver.
//!
//! Each benchmark cycles through the recorded states, one state per iteration. Run with
//! `cargo bench -p mpc-benches` (filter with e.g. `-- solve/pg-sqp`); nothing is asserted.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, BenchmarkId, Criterion};
use mpc_benches::bench::{BenchOptions, BenchSolver, GradientKind};
use mpc_benches::{Fixture, HorizonStates};
use mpc_core::{Curvature, DenseMatrix, DiscreteModes, ModeLoop, Problem, StageModel};
use mpc_solvers::{FiniteDifference, FiniteDifferenceScheme, Riccati};

const HORIZONS: [usize; 4] = [4, 8, 16, 32];
const STATES: usize = 16;
/// Horizon and half-angle α_max (degrees) of the tool-tilt-cone case.
const TILT_CONE_HORIZON: usize = 8;
const TILT_CONE_DEG: f64 = 1.0;

fn fixture() -> Fixture {
    match Fixture::new(&HORIZONS, STATES) {
        Ok(fixture) => fixture,
        Err(error) => panic!("cannot record the benchmark states: {error}"),
    }
}

fn tilt_cone_fixture() -> Fixture {
    let options = BenchOptions {
        tilt_cone_deg: Some(TILT_CONE_DEG),
        ..BenchOptions::default()
    };
    match Fixture::with_options(&options, &[TILT_CONE_HORIZON], STATES) {
        Ok(fixture) => fixture,
        Err(error) => panic!("cannot record the tilt-cone benchmark states: {error}"),
    }
}

fn finite_difference(states: &HorizonStates) -> Vec<FiniteDifference<ppfc::PpfcProblem>> {
    states
        .problems
        .iter()
        .map(|p| FiniteDifference::new(p.clone(), FiniteDifferenceScheme::Central))
        .collect()
}

fn evaluations(c: &mut Criterion, fixture: &Fixture) {
    let mut group = c.benchmark_group("eval");
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(2));
    for states in &fixture.horizons {
        let hp = states.horizon;
        let mut ws = states.problems[0].workspace();
        let mut gradient = vec![0.0; states.problems[0].dimension()];
        let count = states.problems.len();
        let mut i = 0;
        group.bench_function(BenchmarkId::new("cost", hp), |b| {
            b.iter(|| {
                i = (i + 1) % count;
                states.problems[i].cost(&mut ws, black_box(&states.warm_starts[i]))
            })
        });
        group.bench_function(BenchmarkId::new("cost-gradient/analytic", hp), |b| {
            b.iter(|| {
                i = (i + 1) % count;
                states.problems[i].cost_gradient(
                    &mut ws,
                    black_box(&states.warm_starts[i]),
                    &mut gradient,
                )
            })
        });
        let mut hessian = DenseMatrix::zeros(gradient.len(), gradient.len());
        group.bench_function(BenchmarkId::new("cost-gradient-curvature", hp), |b| {
            b.iter(|| {
                i = (i + 1) % count;
                states.problems[i].cost_gradient_curvature(
                    &mut ws,
                    black_box(&states.warm_starts[i]),
                    &mut gradient,
                    &mut hessian,
                )
            })
        });
        let numeric = finite_difference(states);
        let mut fd_ws = numeric[0].workspace();
        group.bench_function(
            BenchmarkId::new("cost-gradient/finite-difference", hp),
            |b| {
                b.iter(|| {
                    i = (i + 1) % count;
                    numeric[i].cost_gradient(
                        &mut fd_ws,
                        black_box(&states.warm_starts[i]),
                        &mut gradient,
                    )
                })
            },
        );
    }
    group.finish();
}

/// The stage model of every state at its warm start, with the gradient there.
fn stage_models(states: &HorizonStates) -> Vec<(StageModel, Vec<f64>)> {
    states
        .problems
        .iter()
        .zip(&states.warm_starts)
        .map(|(problem, warm_start)| {
            let stages = problem
                .stage_structure()
                .expect("the PPFC OCP has a stage structure");
            let mut model = StageModel::new(stages.stage_layout());
            let mut gradient = vec![0.0; problem.dimension()];
            stages.cost_gradient_stage_model(
                &mut problem.workspace(),
                warm_start,
                &mut gradient,
                &mut model,
            );
            (model, gradient)
        })
        .collect()
}

/// The stage-model evaluation and the Riccati recursion of PG-SQP's step, per horizon.
fn riccati(c: &mut Criterion, fixture: &Fixture) {
    let mut group = c.benchmark_group("riccati");
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(2));
    for states in &fixture.horizons {
        let hp = states.horizon;
        let problem = &states.problems[0];
        let stages = problem
            .stage_structure()
            .expect("the PPFC OCP has a stage structure");
        let (a, b) = (stages.state_transition(), stages.input_matrix());
        let models = stage_models(states);
        let count = models.len();
        let mut ws = problem.workspace();
        let mut scratch = StageModel::new(stages.stage_layout());
        let mut gradient = vec![0.0; problem.dimension()];
        let mut i = 0;
        group.bench_function(BenchmarkId::new("cost-gradient-stage-model", hp), |bench| {
            bench.iter(|| {
                i = (i + 1) % count;
                stages.cost_gradient_stage_model(
                    &mut ws,
                    black_box(&states.warm_starts[i]),
                    &mut gradient,
                    &mut scratch,
                )
            })
        });
        let mut factors = Riccati::new();
        group.bench_function(BenchmarkId::new("factor", hp), |bench| {
            bench.iter(|| {
                i = (i + 1) % count;
                factors.factor(a, b, black_box(&models[i].0), 1e-9)
            })
        });
        let mut step = vec![0.0; problem.dimension()];
        assert!(factors.factor(a, b, &models[0].0, 1e-9));
        group.bench_function(BenchmarkId::new("solve", hp), |bench| {
            bench.iter(|| {
                i = (i + 1) % count;
                factors.solve(black_box(&models[i].1), &mut step);
            })
        });
    }
    group.finish();
}

/// Times full solves of `problems` from their warm starts, one state per iteration; only the
/// Algorithm 2 loop is timed.
fn time_solves<P: DiscreteModes>(
    problems: &mut [P],
    warm_starts: &[Vec<f64>],
    solver: BenchSolver,
    horizon: usize,
    fixture: &Fixture,
    iterations: u64,
) -> Duration {
    let mut ws = problems[0].workspace();
    let mut instance = match solver.instance(horizon) {
        Ok(instance) => instance,
        Err(error) => panic!("cannot set up {solver}: {error}"),
    };
    let mut mode_loop = ModeLoop::new();
    let mut mu = warm_starts[0].clone();
    let mut total = Duration::ZERO;
    for k in 0..iterations {
        let i = k as usize % problems.len();
        mu.copy_from_slice(&warm_starts[i]);
        let start = Instant::now();
        let report = mode_loop.run(
            &mut problems[i],
            &mut ws,
            &mut instance,
            &mut mu,
            &fixture.settings,
            &fixture.loop_settings,
        );
        total += start.elapsed();
        black_box(report.ok());
    }
    total
}

/// Registers the benchmark `id`: full solves of `problems` (one per recorded state of `states`)
/// by `solver`.
fn bench_solves<P: DiscreteModes>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    id: BenchmarkId,
    mut problems: Vec<P>,
    states: &HorizonStates,
    solver: BenchSolver,
    fixture: &Fixture,
) {
    group.bench_function(id, |b| {
        b.iter_custom(|n| {
            time_solves(
                &mut problems,
                &states.warm_starts,
                solver,
                states.horizon,
                fixture,
                n,
            )
        })
    });
}

fn solves(c: &mut Criterion, fixture: &Fixture) {
    let mut group = c.benchmark_group("solve");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    for states in &fixture.horizons {
        let hp = states.horizon;
        for &solver in BenchSolver::ALL {
            for gradient in GradientKind::ALL {
                let id = BenchmarkId::new(format!("{solver}/{gradient}"), hp);
                match gradient {
                    GradientKind::Analytic => bench_solves(
                        &mut group,
                        id,
                        states.problems.clone(),
                        states,
                        solver,
                        fixture,
                    ),
                    GradientKind::FiniteDifference => bench_solves(
                        &mut group,
                        id,
                        finite_difference(states),
                        states,
                        solver,
                        fixture,
                    ),
                }
            }
        }
    }
    group.finish();
}

/// Full solves with the tool-tilt cone on (a nonlinear row per stage), analytic gradients.
fn tilt_cone_solves(c: &mut Criterion, fixture: &Fixture) {
    let mut group = c.benchmark_group("solve-tilt-cone");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    for states in &fixture.horizons {
        for &solver in BenchSolver::ALL {
            let id = BenchmarkId::new(
                format!("{solver}/{}", GradientKind::Analytic),
                states.horizon,
            );
            bench_solves(
                &mut group,
                id,
                states.problems.clone(),
                states,
                solver,
                fixture,
            );
        }
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    let fixture = fixture();
    evaluations(c, &fixture);
    riccati(c, &fixture);
    solves(c, &fixture);
    tilt_cone_solves(c, &tilt_cone_fixture());
}

criterion_group!(ppfc_ocp, benches);
criterion_main!(ppfc_ocp);
