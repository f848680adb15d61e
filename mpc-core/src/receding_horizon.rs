//! The generic receding-horizon loop every MPC user writes again.

use std::time::{Duration, Instant};

use crate::{
    CoreError, CycleReport, DiscreteModes, ModeLoop, ModeLoopReport, ModeLoopSettings,
    RunStatistics, Shift, SolveReport, Solver, SolverSettings,
};

/// Runs a solver once per control cycle: the previous solution shifted by one cycle is the warm
/// start ([`Shift`]), the solve runs within the settings' time budget (through the mode loop,
/// the paper's Algorithm 2, for a problem with [`DiscreteModes`]), and a solve that cannot be
/// applied — not usable, not finite, or violating the constraints beyond the settings'
/// `constraint_tolerance` (as the solve reports it, and the bounds and linear rows checked
/// again) and more than the fallback would — is replaced by the fallback: the shifted previous
/// solution, projected onto the bounds. The bounds are hard: a solve beyond them is never
/// applied. A solve stopped early with a small violation of its linear or nonlinear rows is
/// still applied when the fallback violates them more (the fallback's nonlinear rows are
/// evaluated only then). [`RecedingHorizon::input`] is then the input to apply; each cycle's
/// [`CycleReport`] is returned and totalled in [`RunStatistics`].
///
/// The caller sets the measured state (and any changing data) on the problem before each
/// [`RecedingHorizon::step`]. No allocation after the first cycle.
///
/// # Example
/// ```
/// use mpc_core::{Constraints, Problem, RecedingHorizon, Shift, SolveReport, SolveStatus, Solver, SolverSettings, CoreError};
/// /// Two inputs that should equal a target; the runner applies the first.
/// struct Track { constraints: Constraints, target: f64 }
/// impl Problem for Track {
///     type Workspace = ();
///     fn dimension(&self) -> usize { 2 }
///     fn workspace(&self) {}
///     fn constraints(&self) -> &Constraints { &self.constraints }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { mu.iter().map(|u| 0.5 * (u - self.target).powi(2)).sum() }
///     fn cost_gradient(&self, w: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
///         for (g, u) in g.iter_mut().zip(mu) { *g = u - self.target; }
///         self.cost(w, mu)
///     }
/// }
/// impl Shift for Track { fn input_dimension(&self) -> usize { 1 } }
/// # struct Exact;
/// # impl Solver for Exact {
/// #     fn name(&self) -> &'static str { "exact" }
/// #     fn solve<P: Problem>(&mut self, p: &P, w: &mut P::Workspace, mu: &mut [f64], _: &SolverSettings) -> Result<SolveReport, CoreError> {
/// #         let mut g = vec![0.0; mu.len()];
/// #         p.cost_gradient(w, mu, &mut g);
/// #         for (m, g) in mu.iter_mut().zip(&g) { *m -= g; }
/// #         let mut r = SolveReport::new(SolveStatus::Converged);
/// #         r.cost = p.cost(w, mu); r.max_violation = 0.0;
/// #         Ok(r)
/// #     }
/// # }
/// let mut problem = Track { constraints: Constraints::with_bounds(vec![-1.0; 2], vec![1.0; 2])?, target: 0.5 };
/// let mut runner = RecedingHorizon::new(Exact, SolverSettings::default());
/// let cycle = runner.step(&problem, &mut ())?;
/// assert!(!cycle.fell_back && runner.input() == [0.5]);
/// problem.target = 3.0; // beyond the bound: the exact step leaves the box, so it is not applied
/// let cycle = runner.step(&problem, &mut ())?;
/// assert!(cycle.fell_back && runner.input() == [0.5]);
/// assert_eq!(runner.statistics().fallbacks, 1);
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
#[derive(Debug)]
pub struct RecedingHorizon<S> {
    solver: S,
    settings: SolverSettings,
    loop_settings: ModeLoopSettings,
    mode_loop: ModeLoop,
    solution: Vec<f64>,
    warm_start: Vec<f64>,
    row_values: Vec<f64>,
    modes: Vec<usize>,
    started: bool,
    input_len: usize,
    statistics: RunStatistics,
    idle_limit: Option<usize>,
}

impl<S: Solver> RecedingHorizon<S> {
    /// A runner solving with `solver` under `settings` (its `time_limit` is the per-cycle
    /// budget), with the default mode-loop settings.
    pub fn new(solver: S, settings: SolverSettings) -> Self {
        Self {
            solver,
            settings,
            loop_settings: ModeLoopSettings::default(),
            mode_loop: ModeLoop::new(),
            solution: Vec::new(),
            warm_start: Vec::new(),
            row_values: Vec::new(),
            modes: Vec::new(),
            started: false,
            input_len: 0,
            statistics: RunStatistics::default(),
            idle_limit: Some(Self::DEFAULT_IDLE_LIMIT),
        }
    }

    /// Default of [`RecedingHorizon::with_idle_limit`]: 25 cycles in a row without progress.
    pub const DEFAULT_IDLE_LIMIT: usize = 25;

    /// The same runner stopping a loop that makes no progress: once `limit` cycles in a row have
    /// each fallen back or applied a solve that took no iteration ([`CycleReport::idle`]), the
    /// step returns [`CoreError::NoProgress`] (its input is still the fallback's, within the
    /// bounds). A cycle with progress never returns it, so `Some(0)` acts as `Some(1)`. `None`
    /// never stops (a caller with its own stop rule). Default [`Self::DEFAULT_IDLE_LIMIT`].
    pub fn with_idle_limit(mut self, limit: Option<usize>) -> Self {
        self.idle_limit = limit;
        self
    }

    /// The same runner with the mode-loop settings of [`RecedingHorizon::step_with_modes`].
    pub fn with_mode_loop(mut self, loop_settings: ModeLoopSettings) -> Self {
        self.loop_settings = loop_settings;
        self
    }

    /// The solver, e.g. to read its multipliers.
    pub fn solver(&self) -> &S {
        &self.solver
    }

    /// The solver, e.g. to change its settings.
    pub fn solver_mut(&mut self) -> &mut S {
        &mut self.solver
    }

    /// Sets the warm start of the next cycle (instead of the shifted solution; e.g. before the
    /// first cycle, whose default is zero projected onto the bounds). One of another length than
    /// the problem's dimension is replaced by that default at the next step.
    ///
    /// # Errors
    /// [`CoreError::NonFinite`] naming the first entry of `mu` that is NaN or infinite; the warm
    /// start is then unchanged.
    pub fn set_warm_start(&mut self, mu: &[f64]) -> Result<(), CoreError> {
        if let Some((index, &value)) = mu.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(CoreError::NonFinite {
                what: "warm start",
                index,
                value,
            });
        }
        self.solution.clear();
        self.solution.extend_from_slice(mu);
        self.started = false;
        Ok(())
    }

    /// Restarts the warm start from zero (projected onto the bounds at the next step), e.g. after
    /// cycles in which the caller sent a command of its own and the last solution no longer
    /// describes the motion. No allocation.
    pub fn restart(&mut self) {
        self.solution.fill(0.0);
        self.started = false;
    }

    /// The applied solution of the last cycle (µ); after [`RecedingHorizon::prepare_next`], the
    /// next cycle's shifted warm start.
    pub fn solution(&self) -> &[f64] {
        &self.solution
    }

    /// The input to apply: the head of the last cycle's solution (empty before the first cycle).
    pub fn input(&self) -> &[f64] {
        &self.solution[..self.input_len.min(self.solution.len())]
    }

    /// Totals over the cycles so far.
    pub fn statistics(&self) -> &RunStatistics {
        &self.statistics
    }

    /// One cycle of a problem without modes.
    ///
    /// # Errors
    /// Set-up mistakes the solver reports (a warm start of the wrong size, invalid settings).
    /// The solution is then the fallback, as after a solve that cannot be applied, so
    /// [`RecedingHorizon::input`] still gives an input within the bounds; the cycle is not counted
    /// in the statistics. [`CoreError::NoProgress`] when this cycle reaches the idle limit
    /// ([`RecedingHorizon::with_idle_limit`]): the cycle is counted and its input applies, but the
    /// loop should stop.
    pub fn step<P: Shift>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
    ) -> Result<CycleReport, CoreError> {
        self.prepare(problem);
        let start = Instant::now();
        let outcome = self
            .solver
            .solve(problem, workspace, &mut self.solution, &self.settings);
        match outcome {
            Ok(report) => {
                let iterations = report.iterations;
                let cycle = self.finish(problem, workspace, report, iterations, None, start);
                self.check_progress(cycle)
            }
            Err(error) => {
                self.fall_back(problem);
                Err(error)
            }
        }
    }

    /// One cycle of a problem with discrete modes, through the mode loop.
    ///
    /// # Errors
    /// As [`RecedingHorizon::step`], and the mode loop's set-up errors.
    pub fn step_with_modes<P: Shift + DiscreteModes>(
        &mut self,
        problem: &mut P,
        workspace: &mut P::Workspace,
    ) -> Result<CycleReport, CoreError> {
        self.prepare(problem);
        let start = Instant::now();
        let outcome = self.mode_loop.run(
            problem,
            workspace,
            &mut self.solver,
            &mut self.solution,
            &self.settings,
            &self.loop_settings,
        );
        match outcome {
            Ok(report) => {
                let iterations = report.total_iterations;
                let solve = report.solve;
                let cycle = self.finish(problem, workspace, solve, iterations, Some(report), start);
                self.check_progress(cycle)
            }
            Err(error) => {
                self.fall_back(problem);
                Err(error)
            }
        }
    }

    /// The preparation phase of a real-time iteration scheme, run after the last cycle's input
    /// was sent and with the problem's data set to a prediction of the next measurement: shifts
    /// the solution into the next cycle's warm start now (the next [`RecedingHorizon::step`]
    /// does not shift again) and hands it to [`Solver::prepare`]. Returns the preparation's wall
    /// time, `None` for a solver without a preparation phase.
    ///
    /// # Errors
    /// The solver's set-up errors.
    pub fn prepare_next<P: Shift>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
    ) -> Result<Option<Duration>, CoreError> {
        self.shift_now(problem);
        self.solver.prepare(problem, workspace, &self.solution)
    }

    /// [`RecedingHorizon::prepare_next`] for a problem with discrete modes: the modes of the
    /// shifted solution's prediction are set on the problem before the preparation (the modes a
    /// real-time iteration linearises with; [`DiscreteModes::modes`] reads them back). Follow it
    /// with [`RecedingHorizon::step`] on those modes: the mode loop of
    /// [`RecedingHorizon::step_with_modes`] would change them under the prepared factors.
    ///
    /// # Errors
    /// As [`RecedingHorizon::prepare_next`], and the problem's mode errors.
    pub fn prepare_next_with_modes<P: Shift + DiscreteModes>(
        &mut self,
        problem: &mut P,
        workspace: &mut P::Workspace,
    ) -> Result<Option<Duration>, CoreError> {
        self.shift_now(problem);
        self.modes.clear();
        self.modes.resize(problem.mode_count(), 0);
        problem.modes_for(workspace, &self.solution, &mut self.modes);
        problem.set_modes(&self.modes)?;
        self.solver.prepare(problem, workspace, &self.solution)
    }

    /// Shifts the solution (sized and zero before the first cycle) and projects it onto the
    /// bounds; the next step then starts from it without shifting again.
    fn shift_now<P: Shift>(&mut self, problem: &P) {
        let m = problem.dimension();
        if self.solution.len() != m {
            self.solution.clear();
            self.solution.resize(m, 0.0);
        } else if self.started {
            problem.shift(&mut self.solution);
        }
        zero_non_finite(&mut self.solution);
        problem
            .constraints()
            .project_onto_bounds(&mut self.solution);
        self.started = false;
    }

    /// Shifts the last solution into the warm start (or sizes the first one) and keeps a copy
    /// for the fallback.
    fn prepare<P: Shift>(&mut self, problem: &P) {
        let m = problem.dimension();
        if self.solution.len() != m {
            self.solution.clear();
            self.solution.resize(m, 0.0);
            self.started = false;
        }
        if self.started {
            problem.shift(&mut self.solution);
        }
        zero_non_finite(&mut self.solution);
        problem
            .constraints()
            .project_onto_bounds(&mut self.solution);
        self.warm_start.clear();
        self.warm_start.extend_from_slice(&self.solution);
        self.input_len = problem.input_dimension();
        self.started = true;
    }

    fn finish<P: Shift>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        report: SolveReport,
        iterations: usize,
        mode_loop: Option<ModeLoopReport>,
        start: Instant,
    ) -> CycleReport {
        let solve_time = start.elapsed();
        let tolerance = self.settings.constraint_tolerance;
        // The bounds are hard (the fallback always meets them); a row violation is accepted
        // when the fallback's is larger.
        let constraints = problem.constraints();
        let usable = report.status.is_regular_stop()
            && self.solution.iter().all(|v| v.is_finite())
            && constraints.bound_violation(&self.solution) <= tolerance;
        let violation = report
            .max_violation
            .max(constraints.max_violation(&self.solution));
        let applicable = usable
            && (violation <= tolerance || violation <= self.fallback_violation(problem, workspace));
        if !applicable {
            self.fall_back(problem);
        }
        let cycle = CycleReport {
            status: report.status,
            fell_back: !applicable,
            solve_time,
            iterations,
            cost: if applicable { report.cost } else { f64::NAN },
            max_violation: report.max_violation,
            mode_loop,
        };
        self.statistics.record(&cycle);
        cycle
    }

    /// `cycle`, or [`CoreError::NoProgress`] once the idle limit is reached.
    fn check_progress(&self, cycle: CycleReport) -> Result<CycleReport, CoreError> {
        let idle = self.statistics.idle_in_a_row;
        match self.idle_limit {
            Some(limit) if idle > 0 && idle >= limit => Err(CoreError::NoProgress {
                cycles: idle,
                status: cycle.status,
            }),
            _ => Ok(cycle),
        }
    }

    /// The largest constraint violation of the fallback (bounds, linear and nonlinear rows).
    fn fallback_violation<P: Shift>(&mut self, problem: &P, workspace: &mut P::Workspace) -> f64 {
        let mut violation = problem.constraints().max_violation(&self.warm_start);
        if let Some(rows) = problem.nonlinear_constraints() {
            self.row_values.resize(rows.constraint_count(), 0.0);
            rows.values(workspace, &self.warm_start, &mut self.row_values);
            violation = violation.max(rows.max_violation(&self.row_values));
        }
        violation
    }

    /// Replaces the solution by the shifted previous one, projected onto the bounds.
    fn fall_back<P: Shift>(&mut self, problem: &P) {
        self.solution.copy_from_slice(&self.warm_start);
        problem
            .constraints()
            .project_onto_bounds(&mut self.solution);
    }
}

/// Replaces every entry that is not finite by 0 (a problem's `shift` may leave one): the warm
/// start, and so the fallback and the input, stay finite.
fn zero_non_finite(mu: &mut [f64]) {
    for m in mu.iter_mut().filter(|m| !m.is_finite()) {
        *m = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::RecedingHorizon;
    use crate::{
        Constraints, CoreError, Problem, Shift, SolveReport, SolveStatus, Solver, SolverSettings,
    };

    /// Two inputs in [−1, 1] that should equal `target`.
    struct Track {
        constraints: Constraints,
        target: f64,
    }

    impl Problem for Track {
        type Workspace = ();
        fn dimension(&self) -> usize {
            2
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.constraints
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            mu.iter().map(|u| 0.5 * (u - self.target).powi(2)).sum()
        }
        fn cost_gradient(&self, w: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
            for (g, u) in gradient.iter_mut().zip(mu) {
                *g = u - self.target;
            }
            self.cost(w, mu)
        }
    }

    impl Shift for Track {
        fn input_dimension(&self) -> usize {
            1
        }
    }

    /// Writes `output` into µ, then fails with a set-up error when `fail` is set.
    struct Scripted {
        output: [f64; 2],
        fail: bool,
    }

    /// A solver that ends every solve with `status` after `iterations` iterations, µ unchanged.
    struct Idle {
        status: SolveStatus,
        iterations: usize,
    }

    impl Solver for Idle {
        fn name(&self) -> &'static str {
            "idle"
        }
        fn solve<P: Problem>(
            &mut self,
            _: &P,
            _: &mut P::Workspace,
            _: &mut [f64],
            settings: &SolverSettings,
        ) -> Result<SolveReport, CoreError> {
            let mut report = SolveReport::new(self.status);
            report.cost = 0.0;
            report.max_violation = 0.0;
            report.iterations = self.iterations;
            report.constraint_tolerance = settings.constraint_tolerance;
            Ok(report)
        }
    }

    #[test]
    fn a_loop_without_progress_stops_with_a_reason_and_unconverged_cycles_are_counted() {
        // Issue #30 item 7: every cycle a time limit after 0 iterations, applied without a word.
        let problem = track();
        let idle = Idle {
            status: SolveStatus::TimeLimit,
            iterations: 0,
        };
        let mut runner = RecedingHorizon::new(idle, SolverSettings::default());
        for cycle in 1..RecedingHorizon::<Idle>::DEFAULT_IDLE_LIMIT {
            let report = runner.step(&problem, &mut ()).unwrap();
            assert!(report.idle() && report.applied_unconverged(), "{cycle}");
            assert_eq!(runner.statistics().idle_in_a_row, cycle);
        }
        let error = runner.step(&problem, &mut ()).unwrap_err();
        assert_eq!(
            error,
            CoreError::NoProgress {
                cycles: 25,
                status: SolveStatus::TimeLimit
            }
        );
        assert!(error
            .to_string()
            .contains("no progress for 25 control cycles"));
        let statistics = *runner.statistics();
        assert_eq!((statistics.idle, statistics.applied_unconverged), (25, 25));
        assert!(runner.input().iter().all(|u| u.is_finite()));
        // Iterations that do not converge are progress, but are counted; the idle run restarts.
        runner.solver_mut().iterations = 3;
        let report = runner.step(&problem, &mut ()).unwrap();
        assert!(!report.idle() && report.applied_unconverged());
        assert_eq!(runner.statistics().idle_in_a_row, 0);
        assert_eq!(runner.statistics().applied_unconverged, 26);
        // A limit of 0 stops at the first idle cycle only, not at one with progress.
        let mut eager = RecedingHorizon::new(
            Idle {
                status: SolveStatus::Converged,
                iterations: 2,
            },
            SolverSettings::default(),
        )
        .with_idle_limit(Some(0));
        eager.step(&problem, &mut ()).unwrap();
        eager.solver_mut().iterations = 0;
        assert!(eager.step(&problem, &mut ()).is_err());
        // Without a limit the runner goes on.
        let mut patient = RecedingHorizon::new(
            Idle {
                status: SolveStatus::TimeLimit,
                iterations: 0,
            },
            SolverSettings::default(),
        )
        .with_idle_limit(None);
        for _ in 0..100 {
            patient.step(&problem, &mut ()).unwrap();
        }
    }

    impl Solver for Scripted {
        fn name(&self) -> &'static str {
            "scripted"
        }
        fn solve<P: Problem>(
            &mut self,
            _: &P,
            _: &mut P::Workspace,
            mu: &mut [f64],
            _: &SolverSettings,
        ) -> Result<SolveReport, CoreError> {
            mu.copy_from_slice(&self.output);
            if self.fail {
                return Err(CoreError::InvalidSetting {
                    field: "scripted",
                    reason: "asked to fail".to_owned(),
                });
            }
            let mut report = SolveReport::new(SolveStatus::Converged);
            report.max_violation = 0.0;
            Ok(report)
        }
    }

    fn track() -> Track {
        Track {
            constraints: Constraints::with_bounds(vec![-1.0; 2], vec![1.0; 2]).unwrap(),
            target: 0.0,
        }
    }

    #[test]
    fn a_solver_error_leaves_the_shifted_previous_solution_projected() {
        let problem = track();
        let solver = Scripted {
            output: [0.25, 0.75],
            fail: false,
        };
        let mut runner = RecedingHorizon::new(solver, SolverSettings::default());
        runner.step(&problem, &mut ()).unwrap();
        assert_eq!(runner.solution(), [0.25, 0.75]);
        let solver = runner.solver_mut();
        solver.output = [f64::NAN, 9.0];
        solver.fail = true;
        assert!(runner.step(&problem, &mut ()).is_err());
        // Shifted: [0.75, 0.75]; the solver's NaN output is gone.
        assert_eq!(runner.solution(), [0.75, 0.75]);
        assert_eq!(runner.input(), [0.75]);
        assert_eq!(runner.statistics().cycles, 1);
    }

    #[test]
    fn a_non_finite_warm_start_is_refused_and_the_input_stays_finite() {
        // Issue #30 item 4: a NaN warm start made every later input NaN, for good.
        let problem = track();
        let solver = Scripted {
            output: [f64::NAN, f64::NAN],
            fail: true,
        };
        let mut runner = RecedingHorizon::new(solver, SolverSettings::default());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let error = runner.set_warm_start(&[0.5, bad]).unwrap_err();
            assert!(error.to_string().contains("warm start[1]"), "{error}");
        }
        for _ in 0..3 {
            assert!(runner.step(&problem, &mut ()).is_err());
            assert!(runner
                .input()
                .iter()
                .all(|u| u.is_finite() && u.abs() <= 1.0));
        }
        // A solve that succeeds after the failures is applied.
        let solver = runner.solver_mut();
        (solver.output, solver.fail) = ([0.25, 0.5], false);
        runner.step(&problem, &mut ()).unwrap();
        assert_eq!(runner.input(), [0.25]);
    }

    #[test]
    fn a_violating_solve_is_applied_only_when_the_fallback_violates_more() {
        // Bounds [−1, 1] and the row µ₀ + µ₁ ≥ 3, which no point within the bounds meets.
        let row = crate::LinearConstraints::new(
            crate::DenseMatrix::from_rows(&[&[1.0, 1.0]], 2).unwrap(),
            vec![0.0],
            vec![3.0],
            vec![f64::INFINITY],
        )
        .unwrap();
        let problem = Track {
            constraints: Constraints::with_bounds(vec![-1.0; 2], vec![1.0; 2])
                .unwrap()
                .with_linear(row)
                .unwrap(),
            target: 0.0,
        };
        let solver = Scripted {
            output: [1.0, 1.0],
            fail: false,
        };
        let mut runner = RecedingHorizon::new(solver, SolverSettings::default());
        runner.set_warm_start(&[0.0, 0.0]).unwrap();
        // The solve leaves the row short by 1, the zero fallback by 3: the solve is applied.
        let cycle = runner.step(&problem, &mut ()).unwrap();
        assert!(!cycle.fell_back, "{cycle:?}");
        assert_eq!(runner.solution(), [1.0, 1.0]);
        // Now the solve leaves the bounds (by 0.5, less than the fallback's row violation of 1):
        // the bounds are hard, so it is rejected.
        runner.solver_mut().output = [1.5, 1.5];
        let cycle = runner.step(&problem, &mut ()).unwrap();
        assert!(cycle.fell_back, "{cycle:?}");
        assert_eq!(runner.solution(), [1.0, 1.0]);
    }

    #[test]
    fn restart_starts_the_next_cycle_from_zero_without_a_shift() {
        let mut problem = track();
        let solver = Scripted {
            output: [0.5, -0.5],
            fail: false,
        };
        let mut runner = RecedingHorizon::new(solver, SolverSettings::default());
        runner.step(&problem, &mut ()).unwrap();
        runner.restart();
        assert_eq!(runner.solution(), [0.0, 0.0]);
        // A fallback now is the zero warm start, projected onto bounds that exclude zero.
        problem.constraints = Constraints::with_bounds(vec![0.5; 2], vec![1.0; 2]).unwrap();
        runner.solver_mut().output = [3.0, 3.0];
        let cycle = runner.step(&problem, &mut ()).unwrap();
        assert!(cycle.fell_back && cycle.cost.is_nan(), "{cycle:?}");
        assert_eq!(runner.solution(), [0.5, 0.5]);
        assert!(cycle.mode_loop.is_none());
    }
}
