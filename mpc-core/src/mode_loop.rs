//! The paper's Algorithm 2: solve with frozen discrete modes, recompute them, repeat.

use std::time::{Duration, Instant};

use crate::{CoreError, DiscreteModes, SolveReport, SolveStatus, Solver, SolverSettings};

/// Why the mode loop stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModeLoopStop {
    /// The modes implied by the solution equal the modes it was solved with.
    ModesStable,
    /// `‖µ* − µ_p‖ < ε` (Algorithm 2, line 5).
    StepBelowTolerance,
    /// The modes returned to an earlier assignment (the printed algorithm would cycle forever);
    /// the best iterate is returned.
    CycleDetected,
    /// The outer iteration cap was reached; the best iterate is returned.
    IterationCap,
    /// The inner solver returned an unusable iterate; the best usable iterate is returned.
    SolverFailed,
    /// The wall-time budget ran out; the best iterate is returned.
    TimeLimit,
}

/// Settings of the mode loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeLoopSettings {
    /// ε of Algorithm 2: stop when `‖µ* − µ_p‖₂ < ε`. Default `1e-9`.
    pub step_tolerance: f64,
    /// Maximum number of outer iterations (inner solves). Default `10`.
    pub max_outer_iterations: usize,
}

impl Default for ModeLoopSettings {
    fn default() -> Self {
        Self {
            step_tolerance: 1e-9,
            max_outer_iterations: 10,
        }
    }
}

impl ModeLoopSettings {
    /// Sets [`ModeLoopSettings::step_tolerance`].
    pub fn with_step_tolerance(mut self, step_tolerance: f64) -> Self {
        self.step_tolerance = step_tolerance;
        self
    }

    /// Sets [`ModeLoopSettings::max_outer_iterations`].
    pub fn with_max_outer_iterations(mut self, max_outer_iterations: usize) -> Self {
        self.max_outer_iterations = max_outer_iterations;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] naming the bad field.
    pub fn validate(&self) -> Result<(), CoreError> {
        crate::settings::positive("step_tolerance", self.step_tolerance)?;
        if self.max_outer_iterations == 0 {
            return Err(CoreError::InvalidSetting {
                field: "max_outer_iterations",
                reason: "must be at least 1".into(),
            });
        }
        Ok(())
    }
}

/// The report of a mode loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeLoopReport {
    /// Why the loop stopped.
    pub stop: ModeLoopStop,
    /// Inner solves run.
    pub outer_iterations: usize,
    /// Report of the inner solve whose iterate was returned; when no solve was usable, the last
    /// solve's status with the cost and violation of the returned warm start.
    pub solve: SolveReport,
    /// Inner iterations summed over every solve.
    pub total_iterations: usize,
    /// Cost-only evaluations summed over every solve.
    pub total_cost_evaluations: usize,
    /// Gradient evaluations summed over every solve.
    pub total_gradient_evaluations: usize,
    /// Wall time of the whole loop.
    pub elapsed: Duration,
}

/// Algorithm 2 of the paper, for any [`DiscreteModes`] problem and any [`Solver`], with a guard
/// against cycling.
///
/// Each outer iteration recomputes the modes from the current µ (line 3), stops if they equal the
/// modes the current µ was solved with, detects a return to any earlier assignment, freezes them
/// and solves (line 4), and stops when `‖µ* − µ_p‖ < ε` (line 5) or at the iteration cap. On a
/// cycle, the cap, a time-out or a failed solve it returns the best (lowest-cost, the latest among
/// equals) usable iterate and leaves the problem frozen at that iterate's modes.
///
/// # Allocation
/// Buffers grow on the first run of a given size and are reused afterwards.
///
/// # Example
/// ```
/// use mpc_core::{ModeLoop, ModeLoopSettings, ModeLoopStop, SolverSettings};
/// # use mpc_core::{Constraints, CoreError, DiscreteModes, Problem, Solver, SolveReport, SolveStatus};
/// # /// f(µ) = (µ − t_k)² with frozen mode k; the mode of µ is ⌊µ⌋ (clamped to 0..=2).
/// # struct Steps { c: Constraints, mode: [usize; 1] }
/// # impl Problem for Steps {
/// #     type Workspace = ();
/// #     fn dimension(&self) -> usize { 1 }
/// #     fn workspace(&self) {}
/// #     fn constraints(&self) -> &Constraints { &self.c }
/// #     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { (mu[0] - [1.5, 2.5, 2.7][self.mode[0]]).powi(2) }
/// #     fn cost_gradient(&self, w: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
/// #         g[0] = 2.0 * (mu[0] - [1.5, 2.5, 2.7][self.mode[0]]); self.cost(w, mu) }
/// # }
/// # impl DiscreteModes for Steps {
/// #     fn mode_count(&self) -> usize { 1 }
/// #     fn modes(&self) -> &[usize] { &self.mode }
/// #     fn set_modes(&mut self, m: &[usize]) -> Result<(), CoreError> { self.mode[0] = m[0]; Ok(()) }
/// #     fn modes_for(&self, _: &mut (), mu: &[f64], m: &mut [usize]) { m[0] = mu[0].floor().clamp(0.0, 2.0) as usize; }
/// # }
/// # /// One Newton step solves the frozen quadratic exactly.
/// # struct Newton;
/// # impl Solver for Newton {
/// #     fn name(&self) -> &'static str { "newton" }
/// #     fn solve<P: Problem>(&mut self, p: &P, w: &mut P::Workspace, mu: &mut [f64], _: &SolverSettings) -> Result<SolveReport, CoreError> {
/// #         let mut g = [0.0]; p.cost_gradient(w, mu, &mut g); mu[0] -= g[0] / 2.0;
/// #         let mut r = SolveReport::new(SolveStatus::Converged); r.cost = p.cost(w, mu); r.max_violation = 0.0; Ok(r)
/// #     }
/// # }
/// // `Steps` is a piecewise problem whose targets move with its mode; `Newton` solves it exactly.
/// let mut problem = Steps { c: Constraints::unconstrained(1), mode: [0] };
/// let mut mu = [0.5];
/// let mut outer = ModeLoop::new();
/// let report = outer.run(&mut problem, &mut (), &mut Newton, &mut mu,
///                        &SolverSettings::default(), &ModeLoopSettings::default())?;
/// assert_eq!(report.stop, ModeLoopStop::ModesStable);
/// assert_eq!((mu[0], problem.modes()[0], report.outer_iterations), (2.7, 2, 3));
/// # Ok::<(), CoreError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct ModeLoop {
    history: Vec<usize>,
    candidate: Vec<usize>,
    previous_mu: Vec<f64>,
    best_mu: Vec<f64>,
    best_modes: Vec<usize>,
    nonlinear_values: Vec<f64>,
}

impl ModeLoop {
    /// An empty mode loop; buffers are sized on the first run.
    pub fn new() -> Self {
        Self::default()
    }

    /// Runs Algorithm 2 from the warm start in `mu`, writing the returned iterate into `mu`.
    ///
    /// `settings.time_limit`, when set, bounds the whole loop: each inner solve gets what is left.
    ///
    /// # Errors
    /// Set-up mistakes: invalid settings, a `mu` of the wrong length, or an error from the solver's
    /// own argument checks or from [`DiscreteModes::set_modes`].
    pub fn run<P, S>(
        &mut self,
        problem: &mut P,
        workspace: &mut P::Workspace,
        solver: &mut S,
        mu: &mut [f64],
        settings: &SolverSettings,
        loop_settings: &ModeLoopSettings,
    ) -> Result<ModeLoopReport, CoreError>
    where
        P: DiscreteModes,
        S: Solver,
    {
        let start = Instant::now();
        loop_settings.validate()?;
        crate::check_solve_arguments(&*problem, mu, settings)?;
        let modes = problem.mode_count();
        self.history.clear();
        self.history
            .reserve(modes * loop_settings.max_outer_iterations);
        self.candidate.resize(modes, 0);
        self.best_modes.resize(modes, 0);
        self.previous_mu.clear();
        self.previous_mu.extend_from_slice(mu);
        self.best_mu.clear();
        self.best_mu.extend_from_slice(mu);

        let mut best: Option<SolveReport> = None;
        let mut last = SolveReport::new(SolveStatus::IterationLimit);
        let mut totals = (0, 0, 0);
        let mut outer = 0;
        let stop = loop {
            problem.modes_for(workspace, mu, &mut self.candidate);
            if outer > 0 {
                if self.candidate == problem.modes() {
                    break ModeLoopStop::ModesStable;
                }
                if self
                    .history
                    .chunks(modes.max(1))
                    .any(|seen| seen == self.candidate)
                {
                    break ModeLoopStop::CycleDetected;
                }
            }
            if outer == loop_settings.max_outer_iterations {
                break ModeLoopStop::IterationCap;
            }
            let mut inner = *settings;
            if let Some(limit) = settings.time_limit {
                match limit.checked_sub(start.elapsed()) {
                    Some(left) if !left.is_zero() => inner.time_limit = Some(left),
                    _ => break ModeLoopStop::TimeLimit,
                }
            }
            self.history.extend_from_slice(&self.candidate);
            problem.set_modes(&self.candidate)?;
            last = solver.solve(&*problem, workspace, mu, &inner)?;
            outer += 1;
            totals.0 += last.iterations;
            totals.1 += last.cost_evaluations;
            totals.2 += last.gradient_evaluations;
            if !last.status.is_regular_stop() {
                break ModeLoopStop::SolverFailed;
            }
            if best.is_none_or(|b| last.cost <= b.cost) {
                best = Some(last);
                self.best_mu.copy_from_slice(mu);
                self.best_modes.copy_from_slice(&self.candidate);
            }
            if last.status == SolveStatus::TimeLimit {
                break ModeLoopStop::TimeLimit;
            }
            let step = mu
                .iter()
                .zip(&self.previous_mu)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            if step < loop_settings.step_tolerance {
                break ModeLoopStop::StepBelowTolerance;
            }
            self.previous_mu.copy_from_slice(mu);
        };

        let returns_last = matches!(
            stop,
            ModeLoopStop::ModesStable | ModeLoopStop::StepBelowTolerance
        );
        let solve = if returns_last {
            last
        } else if let Some(best) = best {
            mu.copy_from_slice(&self.best_mu);
            problem.set_modes(&self.best_modes)?;
            best
        } else {
            // No usable solve at all: hand back the warm start with the failing status, and
            // report the cost and violation (bounds, linear and nonlinear rows) of what is
            // handed back.
            mu.copy_from_slice(&self.best_mu);
            let mut max_violation = problem.constraints().max_violation(mu);
            if let Some(rows) = problem.nonlinear_constraints() {
                self.nonlinear_values.resize(rows.constraint_count(), 0.0);
                rows.values(workspace, mu, &mut self.nonlinear_values);
                max_violation = max_violation.max(rows.max_violation(&self.nonlinear_values));
            }
            SolveReport {
                cost: problem.cost(workspace, mu),
                max_violation,
                ..last
            }
        };
        Ok(ModeLoopReport {
            stop,
            outer_iterations: outer,
            solve,
            total_iterations: totals.0,
            total_cost_evaluations: totals.1,
            total_gradient_evaluations: totals.2,
            elapsed: start.elapsed(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Constraints, DenseMatrix, NonlinearConstraints, Problem};

    /// f(µ) = (µ − targets[k])² for frozen mode k; the mode of µ is ⌊µ⌋ clamped to the targets.
    struct Piecewise {
        constraints: Constraints,
        targets: Vec<f64>,
        mode: [usize; 1],
        /// Sides of the optional nonlinear row `µ² ≤ c` (empty: no row).
        ceiling: (Vec<f64>, Vec<f64>),
    }

    impl Piecewise {
        fn new(targets: &[f64]) -> Self {
            Self {
                constraints: Constraints::unconstrained(1),
                targets: targets.to_vec(),
                mode: [0],
                ceiling: (Vec::new(), Vec::new()),
            }
        }

        fn with_ceiling(mut self, c: f64) -> Self {
            self.ceiling = (vec![f64::NEG_INFINITY], vec![c]);
            self
        }
    }

    impl NonlinearConstraints for Piecewise {
        type Workspace = ();
        fn constraint_count(&self) -> usize {
            self.ceiling.0.len()
        }
        fn lower(&self) -> &[f64] {
            &self.ceiling.0
        }
        fn upper(&self) -> &[f64] {
            &self.ceiling.1
        }
        fn values(&self, _: &mut (), mu: &[f64], values: &mut [f64]) {
            values[0] = mu[0] * mu[0];
        }
        fn values_jacobian(&self, ws: &mut (), mu: &[f64], v: &mut [f64], j: &mut DenseMatrix) {
            self.values(ws, mu, v);
            j.set(0, 0, 2.0 * mu[0]);
        }
    }

    impl Problem for Piecewise {
        type Workspace = ();
        fn dimension(&self) -> usize {
            1
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.constraints
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            (mu[0] - self.targets[self.mode[0]]).powi(2)
        }
        fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
            g[0] = 2.0 * (mu[0] - self.targets[self.mode[0]]);
            self.cost(ws, mu)
        }
        fn nonlinear_constraints(&self) -> Option<&dyn NonlinearConstraints<Workspace = ()>> {
            (!self.ceiling.0.is_empty()).then_some(self as _)
        }
    }

    impl DiscreteModes for Piecewise {
        fn mode_count(&self) -> usize {
            1
        }
        fn modes(&self) -> &[usize] {
            &self.mode
        }
        fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError> {
            if modes[0] >= self.targets.len() {
                return Err(CoreError::InvalidMode {
                    index: 0,
                    value: modes[0],
                    reason: "no such piece".into(),
                });
            }
            self.mode[0] = modes[0];
            Ok(())
        }
        fn modes_for(&self, _: &mut (), mu: &[f64], modes: &mut [usize]) {
            modes[0] = mu[0].floor().clamp(0.0, (self.targets.len() - 1) as f64) as usize;
        }
    }

    /// Exact minimiser of a frozen 1-D quadratic with curvature 2, with an optional status.
    struct Newton {
        status: SolveStatus,
        solves: usize,
    }

    impl Solver for Newton {
        fn name(&self) -> &'static str {
            "newton"
        }
        fn solve<P: Problem>(
            &mut self,
            problem: &P,
            ws: &mut P::Workspace,
            mu: &mut [f64],
            _: &SolverSettings,
        ) -> Result<SolveReport, CoreError> {
            self.solves += 1;
            let mut g = [0.0];
            problem.cost_gradient(ws, mu, &mut g);
            if self.status.is_regular_stop() {
                mu[0] -= g[0] / 2.0;
            }
            let mut report = SolveReport::new(self.status);
            report.cost = problem.cost(ws, mu);
            report.iterations = 1;
            Ok(report)
        }
    }

    fn run(problem: &mut Piecewise, mu: &mut [f64], cap: usize) -> (ModeLoopReport, Newton) {
        let mut solver = Newton {
            status: SolveStatus::Converged,
            solves: 0,
        };
        let report = ModeLoop::new()
            .run(
                problem,
                &mut (),
                &mut solver,
                mu,
                &SolverSettings::default(),
                &ModeLoopSettings::default().with_max_outer_iterations(cap),
            )
            .unwrap();
        (report, solver)
    }

    #[test]
    fn modes_switch_until_stable() {
        let mut problem = Piecewise::new(&[1.5, 2.5, 2.7]);
        let mut mu = [0.2];
        let (report, solver) = run(&mut problem, &mut mu, 10);
        assert_eq!(report.stop, ModeLoopStop::ModesStable);
        assert_eq!(mu, [2.7]);
        assert_eq!(problem.modes(), &[2]);
        assert_eq!((report.outer_iterations, solver.solves), (3, 3));
        assert_eq!(report.total_iterations, 3);
    }

    #[test]
    fn a_two_cycle_is_detected_and_the_best_iterate_returned() {
        // Mode 0 pulls µ to 1.6 (mode 1), mode 1 pulls it to 0.5 (mode 0): the printed algorithm
        // alternates forever.
        let mut problem = Piecewise::new(&[1.6, 0.5]);
        let mut mu = [0.2];
        let (report, _) = run(&mut problem, &mut mu, 50);
        assert_eq!(report.stop, ModeLoopStop::CycleDetected);
        assert_eq!(report.outer_iterations, 2);
        // Both solves reach cost 0 under their own mode; of equal costs the latest is kept.
        assert_eq!(mu, [0.5]);
        assert_eq!(problem.modes(), &[1]);
    }

    #[test]
    fn a_long_cycle_is_detected() {
        // 0 → 1 → 2 → 0: returns to the first assignment after three solves.
        let mut problem = Piecewise::new(&[1.5, 2.5, 0.5]);
        let mut mu = [0.0];
        let (report, _) = run(&mut problem, &mut mu, 50);
        assert_eq!(report.stop, ModeLoopStop::CycleDetected);
        assert_eq!(report.outer_iterations, 3);
    }

    #[test]
    fn the_cap_stops_a_loop_that_keeps_moving() {
        let targets: Vec<f64> = (0..20).map(|k| k as f64 + 1.5).collect();
        let mut problem = Piecewise::new(&targets);
        let mut mu = [0.0];
        let (report, solver) = run(&mut problem, &mut mu, 4);
        assert_eq!(report.stop, ModeLoopStop::IterationCap);
        assert_eq!((report.outer_iterations, solver.solves), (4, 4));
        assert_eq!(mu, [4.5]);
    }

    #[test]
    fn a_step_below_epsilon_stops_the_loop() {
        // Start at the optimum of its own mode: the solve does not move µ.
        let mut problem = Piecewise::new(&[0.5, 2.5]);
        let mut mu = [0.5];
        let (report, _) = run(&mut problem, &mut mu, 10);
        assert_eq!(report.stop, ModeLoopStop::StepBelowTolerance);
        assert_eq!(report.outer_iterations, 1);
    }

    /// The mode loop with a solver whose every solve fails.
    fn run_failing(problem: &mut Piecewise, mu: &mut [f64]) -> ModeLoopReport {
        let mut solver = Newton {
            status: SolveStatus::NumericalFailure,
            solves: 0,
        };
        ModeLoop::new()
            .run(
                problem,
                &mut (),
                &mut solver,
                mu,
                &SolverSettings::default(),
                &ModeLoopSettings::default(),
            )
            .unwrap()
    }

    #[test]
    fn a_failing_solver_hands_back_the_warm_start() {
        let mut problem = Piecewise::new(&[1.5, 2.5]);
        let mut mu = [0.25];
        let report = run_failing(&mut problem, &mut mu);
        assert_eq!(report.stop, ModeLoopStop::SolverFailed);
        assert_eq!(report.solve.status, SolveStatus::NumericalFailure);
        assert_eq!(mu, [0.25]);
        // The cost reported is the warm start's, under the modes it was last frozen at.
        assert_eq!(report.solve.cost, (0.25f64 - 1.5).powi(2));
    }

    #[test]
    fn the_warm_start_handed_back_reports_its_nonlinear_violation() {
        // µ = 3 breaks the row µ² ≤ 1 by 8; no bound or linear row is violated.
        let mut problem = Piecewise::new(&[1.5, 2.5]).with_ceiling(1.0);
        let mut mu = [3.0];
        let report = run_failing(&mut problem, &mut mu);
        assert_eq!(report.stop, ModeLoopStop::SolverFailed);
        assert_eq!(mu, [3.0]);
        assert_eq!(report.solve.max_violation, 8.0);
    }

    #[test]
    fn set_up_mistakes_are_errors() {
        let mut problem = Piecewise::new(&[1.5]);
        let mut solver = Newton {
            status: SolveStatus::Converged,
            solves: 0,
        };
        let mut mu = [0.0, 1.0];
        let err = ModeLoop::new()
            .run(
                &mut problem,
                &mut (),
                &mut solver,
                &mut mu,
                &SolverSettings::default(),
                &ModeLoopSettings::default(),
            )
            .unwrap_err();
        assert!(matches!(
            err,
            CoreError::DimensionMismatch {
                expected: 1,
                found: 2,
                ..
            }
        ));
        let err = ModeLoopSettings::default()
            .with_max_outer_iterations(0)
            .validate()
            .unwrap_err();
        assert!(err.to_string().contains("max_outer_iterations"));
    }
}
