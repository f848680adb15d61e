//! Closed-loop NMPC of the planar reaching arm.
//!
//! A three-link arm starts near goal 0 but swinging fast toward goal 1. Every period the
//! controller solves the problem with [`ModeLoop`] (Algorithm 2: solve with frozen goal
//! assignments, recompute them, repeat), applies the first input and shifts the solution as the
//! next warm start. The printed modes show the predicted end-effector switching from goal 0 to
//! goal 1 as the arm swings past the bisector between the two.
//!
//! The inner solver is a small augmented-Lagrangian projected-gradient method written below: any
//! [`Solver`] works, and this one needs nothing but the problem's cost, gradient and constraints.
//!
//! Run with `cargo run -p mpc-reach --example reach --release`.

use mpc_core::{
    check_solve_arguments, CoreError, DiscreteModes, ModeLoop, ModeLoopSettings, Problem,
    SolveReport, SolveStatus, Solver, SolverSettings,
};
use mpc_reach::{Limits, ReachConfig, ReachError, Weights};

fn main() -> Result<(), ReachError> {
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
    let (mut position, mut velocity) = (vec![0.2, 0.6, 0.3], vec![2.5, 0.5, 0.0]);
    problem.set_state(&position, &velocity)?;

    let m = problem.dimension();
    let mut ws = problem.workspace();
    let mut solver = AugmentedLagrangian::default();
    let mut outer = ModeLoop::new();
    let settings = SolverSettings::default()
        .with_tolerance(1e-6)
        .with_constraint_tolerance(1e-6)
        .with_max_iterations(2000);
    let mut mu = vec![0.0; m];
    let (mut q, mut qd) = (vec![0.0; m], vec![0.0; m]);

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
        position.copy_from_slice(&q[..3]);
        velocity.copy_from_slice(&qd[..3]);
        problem.set_state(&position, &velocity)?;
        problem.shift_warm_start(&mut mu);
    }
    let tip = problem.end_effector(&position);
    let goal = problem.goals()[problem.modes()[0]];
    println!(
        "final tip ({:.3}, {:.3}) m, {:.1} mm from goal {}",
        tip[0],
        tip[1],
        1e3 * (tip[0] - goal[0]).hypot(tip[1] - goal[1]),
        problem.modes()[0],
    );
    Ok(())
}

/// Minimises `f(µ)` subject to `lo ≤ µ ≤ hi`, `l ≤ A µ + c ≤ u` by the augmented Lagrangian of the
/// linear constraints, `ψ(µ) = f(µ) + ρ/2 ‖d(A µ + c + y/ρ)‖²` with `d(z) = z − clamp(z, l, u)`,
/// minimised over the bounds by projected gradient with Armijo backtracking; then
/// `y ← ρ d(A µ + c + y/ρ)`, and `ρ` grows while the violation does not shrink.
#[derive(Default)]
struct AugmentedLagrangian {
    gradient: Vec<f64>,
    trial: Vec<f64>,
    trial_gradient: Vec<f64>,
    rows: Vec<f64>,
    multipliers: Vec<f64>,
    scratch: Vec<f64>,
}

impl AugmentedLagrangian {
    /// `ψ(x)` and `∇ψ(x)` (into `gradient`) for multipliers `y` and penalty `rho`.
    #[allow(clippy::too_many_arguments)]
    fn merit<P: Problem>(
        problem: &P,
        ws: &mut P::Workspace,
        x: &[f64],
        gradient: &mut [f64],
        rows: &mut [f64],
        scratch: &mut [f64],
        multipliers: &[f64],
        rho: f64,
    ) -> f64 {
        let mut value = problem.cost_gradient(ws, x, gradient);
        if let Some(linear) = problem.constraints().linear() {
            linear.apply(x, rows);
            for (i, z) in rows.iter_mut().enumerate() {
                let shifted = *z + multipliers[i] / rho;
                let excess = shifted - shifted.clamp(linear.lower()[i], linear.upper()[i]);
                value += 0.5 * rho * excess * excess;
                *z = rho * excess;
            }
            linear.apply_transpose(rows, scratch);
            for (g, s) in gradient.iter_mut().zip(scratch.iter()) {
                *g += s;
            }
        }
        value
    }
}

impl Solver for AugmentedLagrangian {
    fn name(&self) -> &'static str {
        "augmented-lagrangian-pg"
    }

    fn solve<P: Problem>(
        &mut self,
        problem: &P,
        ws: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> Result<SolveReport, CoreError> {
        check_solve_arguments(problem, mu, settings)?;
        let set = problem.constraints();
        let (m, rows) = (mu.len(), set.linear_rows());
        for buffer in [
            &mut self.gradient,
            &mut self.trial,
            &mut self.trial_gradient,
        ] {
            buffer.resize(m, 0.0);
        }
        self.scratch.resize(m, 0.0);
        self.rows.resize(rows, 0.0);
        self.multipliers.clear();
        self.multipliers.resize(rows, 0.0);

        let mut report = SolveReport::new(SolveStatus::IterationLimit);
        set.project_onto_bounds(mu);
        let (mut rho, mut step, mut last_violation) = (10.0, 1.0, f64::INFINITY);
        let (mut inner, mut stationary) = (0, false);
        for _ in 0..30 {
            let mut value = Self::merit(
                problem,
                ws,
                mu,
                &mut self.gradient,
                &mut self.rows,
                &mut self.scratch,
                &self.multipliers,
                rho,
            );
            report.gradient_evaluations += 1;
            stationary = false;
            while inner < settings.max_iterations && !stationary {
                inner += 1;
                let trial_value = loop {
                    for ((t, x), g) in self.trial.iter_mut().zip(&*mu).zip(&self.gradient) {
                        *t = x - step * g;
                    }
                    set.project_onto_bounds(&mut self.trial);
                    let moved: f64 = self
                        .trial
                        .iter()
                        .zip(&*mu)
                        .map(|(t, x)| (t - x).powi(2))
                        .sum();
                    let trial_value = Self::merit(
                        problem,
                        ws,
                        &self.trial,
                        &mut self.trial_gradient,
                        &mut self.rows,
                        &mut self.scratch,
                        &self.multipliers,
                        rho,
                    );
                    report.gradient_evaluations += 1;
                    if trial_value <= value - 1e-4 * moved / step || step < 1e-14 {
                        break trial_value;
                    }
                    step *= 0.5;
                };
                // Projected-gradient residual ‖µ − P(µ − ∇ψ)‖∞, measured with the accepted step.
                let residual = self
                    .trial
                    .iter()
                    .zip(&*mu)
                    .map(|(t, x)| (t - x).abs())
                    .fold(0.0, f64::max)
                    / step;
                mu.copy_from_slice(&self.trial);
                std::mem::swap(&mut self.gradient, &mut self.trial_gradient);
                value = trial_value;
                step *= 2.0;
                report.optimality = residual;
                stationary = residual < settings.tolerance;
            }
            // Multiplier update y ← ρ d(A µ + c + y/ρ).
            if let Some(linear) = set.linear() {
                linear.apply(mu, &mut self.rows);
                for (i, z) in self.rows.iter().enumerate() {
                    let shifted = z + self.multipliers[i] / rho;
                    self.multipliers[i] =
                        rho * (shifted - shifted.clamp(linear.lower()[i], linear.upper()[i]));
                }
            }
            let violation = set.max_violation(mu);
            if violation <= settings.constraint_tolerance && stationary {
                break;
            }
            if inner >= settings.max_iterations {
                break;
            }
            if violation > 0.25 * last_violation {
                rho = (10.0 * rho).min(1e8);
            }
            last_violation = violation;
        }
        report.iterations = inner;
        report.cost = problem.cost(ws, mu);
        report.cost_evaluations += 1;
        report.max_violation = set.max_violation(mu);
        if stationary && report.max_violation <= settings.constraint_tolerance {
            report.status = SolveStatus::Converged;
        }
        Ok(report)
    }
}
