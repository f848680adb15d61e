//! The book's `ToGoal` unicycle with the disc active at N = 25, 50 and 100: single-shooting
//! PG-SQP (dense condensed QPs) against multiple-shooting SQP on the Riccati interior point
//! ([`MultipleShootingSqp`]), cold from the chapter's guess (`to_goal_cold`) and warm along a
//! closed loop of 40 cycles, shifting the previous solution (`to_goal_warm`, the time of the
//! whole loop), and the multiple-shooting real-time iteration (`to_goal_rti`: preparation, one
//! cycle, and the converged solve from the same iterate). Before the timings one line per N
//! gives each solver's status, iterations and cost; ratios of means are the figures to quote.
//!
//! Run with `cargo bench -p mpc-benches --bench to_goal_shooting`; nothing is asserted.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mpc_core::ocp::{OcpModel, ShootingProblem};
use mpc_core::{Problem, Solver, SolverSettings};
use mpc_solvers::{MultipleShootingSqp, PgSqp};
use mpc_test_problems::ToGoal;

const ORIGIN: [f64; 3] = [0.0, 0.0, 0.0];

fn cold_solves(c: &mut Criterion) {
    let settings = SolverSettings::default();
    let mut group = c.benchmark_group("to_goal_cold");
    for horizon in [25, 50, 100] {
        let model = ToGoal::new(horizon);
        let guess = model.chapter_guess();
        let problem = ShootingProblem::new(ToGoal::new(horizon), &ORIGIN).expect("valid model");
        let mut workspace = problem.workspace();
        let mut pg = PgSqp::new();
        let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
        let mut mu = guess.clone();
        let pg_report = pg
            .solve(&problem, &mut workspace, &mut mu, &settings)
            .expect("valid set-up");
        sqp.set_guess(&guess, None).expect("fitting guess");
        let ms_report = sqp.solve(&model, &ORIGIN, &settings).expect("valid set-up");
        println!(
            "N = {horizon}: pg-sqp {} in {} iterations, cost {:.6}; multiple shooting {} in {} \
             iterations ({} QP iterations), cost {:.6}",
            pg_report.status,
            pg_report.iterations,
            pg_report.cost,
            ms_report.status,
            ms_report.iterations,
            ms_report.qp_iterations,
            ms_report.cost
        );
        group.bench_function(BenchmarkId::new("pg-sqp", horizon), |b| {
            b.iter(|| {
                mu.copy_from_slice(&guess);
                black_box(pg.solve(&problem, &mut workspace, &mut mu, &settings))
            })
        });
        group.bench_function(BenchmarkId::new("multiple-shooting", horizon), |b| {
            b.iter(|| {
                sqp.set_guess(&guess, None).expect("fitting guess");
                black_box(sqp.solve(&model, &ORIGIN, &settings))
            })
        });
    }
    group.finish();
}

/// Cycles of the warm closed loop.
const CYCLES: usize = 40;

/// One closed loop of [`CYCLES`] cycles with PG-SQP on the single-shooting problem (the warm
/// start shifted by one stage, the last input repeated); returns the non-converged cycles.
fn pg_loop(
    problem: &mut ShootingProblem<ToGoal>,
    guess: &[f64],
    settings: &SolverSettings,
) -> usize {
    let mut workspace = problem.workspace();
    let mut plant = problem.model().workspace();
    let mut pg = PgSqp::new();
    let mut mu = guess.to_vec();
    let mut state = ORIGIN.to_vec();
    let mut next = [0.0; 3];
    let mut missed = 0;
    for _ in 0..CYCLES {
        problem.set_initial_state(&state).expect("a finite state");
        let report = pg
            .solve(problem, &mut workspace, &mut mu, settings)
            .expect("valid set-up");
        missed += usize::from(!report.status.is_converged());
        problem
            .model()
            .dynamics(&mut plant, 0, &state, &mu[..2], &mut next, None);
        state.copy_from_slice(&next);
        mu.copy_within(2.., 0);
        let last = mu.len() - 2;
        mu.copy_within(last - 2..last, last);
    }
    missed
}

/// The same closed loop with [`MultipleShootingSqp`], states and inputs shifted.
fn ms_loop(
    model: &ToGoal,
    sqp: &mut MultipleShootingSqp<ToGoal>,
    guess: &[f64],
    settings: &SolverSettings,
) -> usize {
    sqp.set_guess(guess, None).expect("fitting guess");
    let mut plant = model.workspace();
    let mut state = ORIGIN.to_vec();
    let mut next = [0.0; 3];
    let mut missed = 0;
    for _ in 0..CYCLES {
        let report = sqp.solve(model, &state, settings).expect("valid set-up");
        missed += usize::from(!report.status.is_converged());
        model.dynamics(&mut plant, 0, &state, &sqp.inputs()[..2], &mut next, None);
        state.copy_from_slice(&next);
        sqp.shift();
    }
    missed
}

fn warm_loops(c: &mut Criterion) {
    let settings = SolverSettings::default();
    let mut group = c.benchmark_group("to_goal_warm");
    group.sample_size(10);
    for horizon in [25, 50, 100] {
        let model = ToGoal::new(horizon);
        let guess = model.chapter_guess();
        let mut problem = ShootingProblem::new(ToGoal::new(horizon), &ORIGIN).expect("valid model");
        let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
        println!(
            "N = {horizon}, {CYCLES} cycles: pg-sqp missed convergence in {}, multiple shooting in {}",
            pg_loop(&mut problem, &guess, &settings),
            ms_loop(&model, &mut sqp, &guess, &settings)
        );
        group.bench_function(BenchmarkId::new("pg-sqp", horizon), |b| {
            b.iter(|| black_box(pg_loop(&mut problem, &guess, &settings)))
        });
        group.bench_function(BenchmarkId::new("multiple-shooting", horizon), |b| {
            b.iter(|| black_box(ms_loop(&model, &mut sqp, &guess, &settings)))
        });
    }
    group.finish();
}

/// Real-time iterations of [`MultipleShootingSqp`] at the iterate and state of cycle 10 of the
/// converged closed loop: the preparation alone, and one whole cycle (preparation + feedback);
/// the feedback is their difference.
fn real_time_iterations(c: &mut Criterion) {
    let settings = SolverSettings::default();
    let mut group = c.benchmark_group("to_goal_rti");
    for horizon in [25, 50, 100] {
        let model = ToGoal::new(horizon);
        let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
        sqp.set_guess(&model.chapter_guess(), None)
            .expect("fitting guess");
        let mut plant = model.workspace();
        let (mut state, mut next) = (ORIGIN.to_vec(), [0.0; 3]);
        for _ in 0..10 {
            sqp.solve(&model, &state, &settings).expect("valid set-up");
            model.dynamics(&mut plant, 0, &state, &sqp.inputs()[..2], &mut next, None);
            state.copy_from_slice(&next);
            sqp.shift();
        }
        let (states, inputs) = (sqp.states().to_vec(), sqp.inputs().to_vec());
        group.bench_function(BenchmarkId::new("preparation", horizon), |b| {
            b.iter(|| {
                sqp.set_guess(&inputs, Some(&states))
                    .expect("fitting guess");
                black_box(sqp.prepare(&model).expect("valid set-up"))
            })
        });
        group.bench_function(BenchmarkId::new("cycle", horizon), |b| {
            b.iter(|| {
                sqp.set_guess(&inputs, Some(&states))
                    .expect("fitting guess");
                sqp.prepare(&model).expect("valid set-up");
                black_box(sqp.feedback(&state).expect("valid set-up"))
            })
        });
        group.bench_function(BenchmarkId::new("converged-solve", horizon), |b| {
            b.iter(|| {
                sqp.set_guess(&inputs, Some(&states))
                    .expect("fitting guess");
                black_box(sqp.solve(&model, &state, &settings).expect("valid set-up"))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, cold_solves, warm_loops, real_time_iterations);
criterion_main!(benches);
