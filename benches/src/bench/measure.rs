//! Timing the solves of one (solver, horizon, gradient) configuration.

use std::time::Instant;

use mpc_core::{DiscreteModes, ModeLoop, ModeLoopSettings, Solver, SolverSettings};
use mpc_solvers::{FiniteDifference, FiniteDifferenceScheme};

use crate::bench::{BenchError, BenchSolver, GradientKind, HorizonCase, StateRecording};
use ppfc::PpfcProblem;

/// What one benchmarked solve produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOutcome {
    /// Wall time of the whole Algorithm 2 loop (µs).
    pub time_us: f64,
    /// Solver iterations summed over the loop's inner solves.
    pub iterations: usize,
    /// Inner solves of the loop (Algorithm 2 passes).
    pub passes: usize,
    /// Whether the returned solve converged.
    pub converged: bool,
    /// The OCP's cost at the returned µ, under the modes Algorithm 1 assigns to it
    /// ([`HorizonCase::cost_at`]).
    pub cost: f64,
    /// Largest constraint violation at the returned µ.
    pub violation: f64,
    /// With real-time iterations, the preparation phase's wall time (µs); `time_us` is then the
    /// feedback phase's.
    pub preparation_us: Option<f64>,
}

/// Solves every state of `case` with `solver` on `gradient` gradients through
/// [`ModeLoop`] (Algorithm 2), from the case's warm starts, and times each solve.
///
/// One solver and one mode loop serve every state, as in the controller; an untimed solve of the
/// first state precedes the timed ones (solvers size their buffers on their first solve). Only
/// the loop itself is timed: setting the state and evaluating the outcome are not.
///
/// # Errors
/// Set-up errors of a solve (dimensions, settings).
pub fn solve_states(
    recording: &StateRecording,
    case: &mut HorizonCase,
    solver: BenchSolver,
    gradient: GradientKind,
    settings: &SolverSettings,
    loop_settings: &ModeLoopSettings,
) -> Result<Vec<SolveOutcome>, BenchError> {
    let timed = {
        let case = &*case;
        let run = Runner {
            recording,
            case,
            solver,
            settings,
            loop_settings,
        };
        match gradient {
            GradientKind::Analytic => run.all(case.problem().clone(), identity),
            GradientKind::FiniteDifference => run.all(
                FiniteDifference::new(case.problem().clone(), FiniteDifferenceScheme::Central),
                FiniteDifference::inner_mut,
            ),
        }?
    };
    timed
        .into_iter()
        .enumerate()
        .map(|(i, (mu, partial))| {
            Ok(SolveOutcome {
                cost: case.cost_at(recording, i, &mu)?,
                violation: case.violation_at(recording, i, &mu)?,
                ..partial
            })
        })
        .collect()
}

fn identity(problem: &mut PpfcProblem) -> &mut PpfcProblem {
    problem
}

struct Runner<'a> {
    recording: &'a StateRecording,
    case: &'a HorizonCase,
    solver: BenchSolver,
    settings: &'a SolverSettings,
    loop_settings: &'a ModeLoopSettings,
}

impl Runner<'_> {
    /// Solves every state; returns each returned µ with its timing (cost and violation unset).
    fn all<P: DiscreteModes>(
        &self,
        mut problem: P,
        ppfc: impl Fn(&mut P) -> &mut PpfcProblem,
    ) -> Result<Vec<(Vec<f64>, SolveOutcome)>, BenchError> {
        let mut workspace = problem.workspace();
        let mut solver = self.solver.instance(self.case.horizon())?;
        let mut mode_loop = ModeLoop::new();
        let mut mu = vec![0.0; problem.dimension()];
        let mut modes = vec![0; problem.mode_count()];
        let mut outcomes = Vec::with_capacity(self.case.len());
        for i in (0..self.case.len()).take(1).chain(0..self.case.len()) {
            self.case.set_state(self.recording, ppfc(&mut problem), i)?;
            mu.copy_from_slice(self.case.warm_start(i));
            let outcome = if self.solver == BenchSolver::Rti {
                // The modes of the warm start's prediction, then the two phases at this state.
                problem.modes_for(&mut workspace, &mu, &mut modes);
                problem.set_modes(&modes)?;
                let start = Instant::now();
                solver.prepare(&problem, &mut workspace, &mu)?;
                let preparation_us = start.elapsed().as_secs_f64() * 1e6;
                let start = Instant::now();
                let report = solver.solve(&problem, &mut workspace, &mut mu, self.settings)?;
                SolveOutcome {
                    time_us: start.elapsed().as_secs_f64() * 1e6,
                    iterations: report.iterations,
                    passes: 1,
                    converged: report.status.is_converged(),
                    cost: f64::NAN,
                    violation: f64::NAN,
                    preparation_us: Some(preparation_us),
                }
            } else {
                let start = Instant::now();
                let report = mode_loop.run(
                    &mut problem,
                    &mut workspace,
                    &mut solver,
                    &mut mu,
                    self.settings,
                    self.loop_settings,
                )?;
                SolveOutcome {
                    time_us: start.elapsed().as_secs_f64() * 1e6,
                    iterations: report.total_iterations,
                    passes: report.outer_iterations,
                    converged: report.solve.status.is_converged(),
                    cost: f64::NAN,
                    violation: f64::NAN,
                    preparation_us: None,
                }
            };
            outcomes.push((mu.clone(), outcome));
        }
        if !outcomes.is_empty() {
            outcomes.remove(0);
        }
        Ok(outcomes)
    }
}
