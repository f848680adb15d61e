//! Times the project's solvers on the book's `ToGoal` unicycle (disc active), cold from the
//! chapter's guess, for the peer harness `benches/peers/to_goal_peers.py`: one JSON line per
//! solver with the median wall time of `--solves` solves, the iterations, the status and the
//! cost. Usage: `to_goal_times --horizon 25 --solves 30`.

use std::time::Instant;

use clap::Parser;
use mpc_core::ocp::ShootingProblem;
use mpc_core::{Problem, SolveStatus, Solver, SolverSettings};
use mpc_solvers::{ClarabelSqp, MultipleShootingSqp, PgSqp};
use mpc_test_problems::ToGoal;

/// The command line.
#[derive(Parser)]
struct Options {
    /// Stages N.
    #[arg(long)]
    horizon: usize,
    /// Solves per solver (the median is printed).
    #[arg(long, default_value_t = 30)]
    solves: usize,
}

/// What one solver did: the median solve time (s) and the last solve's outcome.
struct Timing {
    median: f64,
    iterations: usize,
    status: SolveStatus,
    cost: f64,
}

fn median(times: &mut [f64]) -> f64 {
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Runs `solve` `solves` times; `solve` returns the seconds its solve call took and the
/// outcome (iterations, status, cost), the last of which is kept.
fn timed(solves: usize, mut solve: impl FnMut() -> (f64, usize, SolveStatus, f64)) -> Timing {
    let mut times = Vec::with_capacity(solves);
    let mut last = None;
    for _ in 0..solves {
        let (seconds, iterations, status, cost) = solve();
        times.push(seconds);
        last = Some((iterations, status, cost));
    }
    let (iterations, status, cost) = last.expect("at least one solve");
    Timing {
        median: median(&mut times),
        iterations,
        status,
        cost,
    }
}

fn single_shooting<S: Solver>(solver: &mut S, horizon: usize, solves: usize) -> Timing {
    let problem = ShootingProblem::new(ToGoal::new(horizon), &[0.0; 3]).expect("a valid model");
    let guess = ToGoal::new(horizon).chapter_guess();
    let mut workspace = problem.workspace();
    let settings = SolverSettings::default();
    timed(solves, || {
        let mut mu = guess.clone();
        let start = Instant::now();
        let report = solver
            .solve(&problem, &mut workspace, &mut mu, &settings)
            .expect("a valid set-up");
        let seconds = start.elapsed().as_secs_f64();
        (seconds, report.iterations, report.status, report.cost)
    })
}

fn multiple_shooting(horizon: usize, solves: usize) -> Timing {
    let model = ToGoal::new(horizon);
    let guess = model.chapter_guess();
    let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
    let settings = SolverSettings::default();
    timed(solves, || {
        sqp.set_guess(&guess, None).expect("a fitting guess");
        let start = Instant::now();
        let report = sqp
            .solve(&model, &[0.0; 3], &settings)
            .expect("a valid set-up");
        let seconds = start.elapsed().as_secs_f64();
        (seconds, report.iterations, report.status, report.cost)
    })
}

fn main() {
    let options = Options::parse();
    if options.horizon == 0 || options.solves == 0 {
        eprintln!("error: --horizon and --solves must be at least 1");
        std::process::exit(2);
    }
    let (n, k) = (options.horizon, options.solves);
    let timings = [
        ("pg-sqp", single_shooting(&mut PgSqp::new(), n, k)),
        (
            "clarabel-sqp",
            single_shooting(&mut ClarabelSqp::new(), n, k),
        ),
        ("multiple-shooting-sqp", multiple_shooting(n, k)),
    ];
    for (name, t) in timings {
        println!(
            "{{\"solver\": \"{name}\", \"horizon\": {n}, \"median_s\": {:e}, \"iterations\": {}, \
             \"status\": \"{}\", \"cost\": {:.9}}}",
            t.median, t.iterations, t.status, t.cost
        );
    }
}
