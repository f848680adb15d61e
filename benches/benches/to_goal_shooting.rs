//! The book's `ToGoal` unicycle with the disc active, cold from the chapter's guess, at N = 25,
//! 50 and 100: single-shooting PG-SQP (dense condensed QPs) against multiple-shooting SQP on
//! the Riccati interior point ([`MultipleShootingSqp`]). Before the timings one line per N gives
//! each solver's status, iterations and cost; the ratio of the two means is the figure to quote.
//!
//! Run with `cargo bench -p mpc-benches --bench to_goal_shooting`; nothing is asserted.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mpc_core::ocp::ShootingProblem;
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

criterion_group!(benches, cold_solves);
criterion_main!(benches);
