//! Closed-loop NMPC of the planar reaching arm.
//!
//! A three-link arm starts near goal 0 but swinging fast toward goal 1. Every period the
//! controller solves the problem with [`ModeLoop`] (Algorithm 2: solve with frozen goal
//! assignments, recompute them, repeat), applies the first input to the plant and shifts the
//! solution as the next warm start. The printed modes (one digit per prediction step) show the
//! predicted end-effector switching from goal 0 to goal 1 as the arm swings past the bisector
//! between the two; the velocity limit of 3 rad/s is active during the swing.
//!
//! Run with `cargo run -p mpc-reach --release --example reach [-- pg-sqp | clarabel-sqp]`.

use std::error::Error;

use mpc_core::{DiscreteModes, ModeLoop, ModeLoopSettings, Problem, SolverSettings};
use mpc_reach::{Limits, ReachConfig, Weights};
use mpc_solvers::{AnySolver, SolverKind};

fn main() -> Result<(), Box<dyn Error>> {
    let kind: SolverKind = std::env::args()
        .nth(1)
        .as_deref()
        .unwrap_or("pg-sqp")
        .parse()?;

    // Three links (m), two grasp points (m, base frame), 10 steps of 50 ms.
    let config = ReachConfig::new(vec![0.5, 0.4, 0.3], vec![[0.75, 0.8], [-0.8, 0.6]])
        .with_horizon(10)
        .with_dt(0.05)
        .with_weights(Weights {
            goal: 10.0,
            velocity: 0.05,
            input: 0.001,
        })
        .with_limits(Limits::uniform(3, [-2.8, 2.8], 3.0, 8.0));
    let mut problem = config.build()?;
    let joints = problem.joints();
    let (mut position, mut velocity) = (vec![0.2, 0.6, 0.3], vec![2.5, 0.5, 0.0]);
    problem.set_state(&position, &velocity)?;

    // Everything that allocates happens once, before the loop.
    let m = problem.dimension();
    let mut ws = problem.workspace();
    let mut solver = AnySolver::new(kind);
    let mut outer = ModeLoop::new();
    let settings = SolverSettings::default().with_tolerance(1e-6);
    let mut mu = vec![0.0; m];
    let (mut q, mut qd) = (vec![0.0; m], vec![0.0; m]);

    println!("solver {kind}");
    println!("step  t [s]  tip x [m]  tip y [m]  modes       outer  cost       violation  solve");
    for step in 0..40 {
        let report = outer.run(
            &mut problem,
            &mut ws,
            &mut solver,
            &mut mu,
            &settings,
            &ModeLoopSettings::default(),
        )?;
        let tip = problem.end_effector(&position);
        let modes: String = problem.modes().iter().map(|k| k.to_string()).collect();
        println!(
            "{step:>4}  {:>5.2}  {:>9.3}  {:>9.3}  {modes}  {:>5}  {:<9.3e}  {:<9.1e}  {}, {:?}",
            step as f64 * problem.dt(),
            tip[0],
            tip[1],
            report.outer_iterations,
            report.solve.cost,
            report.solve.max_violation,
            report.solve.status,
            report.stop,
        );
        // The plant is the prediction model: apply u₁ and measure the new state.
        problem.predict(&mu, &mut q, &mut qd);
        position.copy_from_slice(&q[..joints]);
        velocity.copy_from_slice(&qd[..joints]);
        problem.set_state(&position, &velocity)?;
        problem.shift_warm_start(&mut mu);
    }

    let tip = problem.end_effector(&position);
    let goal = problem.modes()[0];
    let [gx, gy] = problem.goals()[goal];
    println!(
        "final tip ({:.3}, {:.3}) m, {:.1} mm from goal {goal}",
        tip[0],
        tip[1],
        1e3 * (tip[0] - gx).hypot(tip[1] - gy),
    );
    Ok(())
}
