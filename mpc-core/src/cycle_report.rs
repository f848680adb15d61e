//! What one receding-horizon cycle did, and the totals over a run.

use std::time::Duration;

use crate::{ModeLoopReport, SolveStatus};

/// One control cycle of a [`crate::RecedingHorizon`] runner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleReport {
    /// How the solve ended.
    pub status: SolveStatus,
    /// Whether the solve was not applied (not usable, not finite, beyond the bounds, or
    /// violating the rows beyond the settings' `constraint_tolerance` and more than the fallback)
    /// and the shifted previous solution was used.
    pub fell_back: bool,
    /// Wall time of the solve (mode loop included).
    pub solve_time: Duration,
    /// Solver iterations (summed over the mode loop's passes).
    pub iterations: usize,
    /// Cost of the applied solution as the solve reported it (NaN after a fallback).
    pub cost: f64,
    /// Constraint violation the solve reported.
    pub max_violation: f64,
    /// The mode loop's report (why it stopped, its passes and evaluations) of a
    /// [`crate::RecedingHorizon::step_with_modes`] cycle; `None` for a problem without modes.
    pub mode_loop: Option<ModeLoopReport>,
}

impl CycleReport {
    /// Whether the applied solution is a solve that did not converge (an iteration or time
    /// limit, a stall): applied, but not an optimum.
    pub fn applied_unconverged(&self) -> bool {
        !self.fell_back && !self.status.is_converged()
    }

    /// Whether the cycle made no progress: it fell back, or its solve took no iteration.
    pub fn idle(&self) -> bool {
        self.fell_back || self.iterations == 0
    }
}

/// Totals over the cycles of a [`crate::RecedingHorizon`] run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunStatistics {
    /// Cycles run.
    pub cycles: usize,
    /// Cycles whose solve converged.
    pub converged: usize,
    /// Cycles that fell back to the shifted previous solution.
    pub fallbacks: usize,
    /// Cycles that applied a solve that did not converge ([`CycleReport::applied_unconverged`]).
    pub applied_unconverged: usize,
    /// Cycles without progress ([`CycleReport::idle`]).
    pub idle: usize,
    /// Cycles without progress in a row, up to the last one (0 after a cycle with progress).
    pub idle_in_a_row: usize,
    /// Solver iterations over all cycles.
    pub iterations: usize,
    /// Total solve wall time.
    pub total_solve_time: Duration,
    /// Longest solve.
    pub max_solve_time: Duration,
}

impl RunStatistics {
    /// Adds a cycle.
    pub fn record(&mut self, cycle: &CycleReport) {
        self.cycles += 1;
        self.converged += usize::from(cycle.status.is_converged());
        self.fallbacks += usize::from(cycle.fell_back);
        self.applied_unconverged += usize::from(cycle.applied_unconverged());
        self.idle += usize::from(cycle.idle());
        self.idle_in_a_row = if cycle.idle() {
            self.idle_in_a_row + 1
        } else {
            0
        };
        self.iterations += cycle.iterations;
        self.total_solve_time += cycle.solve_time;
        self.max_solve_time = self.max_solve_time.max(cycle.solve_time);
    }

    /// Mean solve wall time (zero before the first cycle).
    pub fn mean_solve_time(&self) -> Duration {
        match u32::try_from(self.cycles) {
            Ok(0) | Err(_) => Duration::ZERO,
            Ok(cycles) => self.total_solve_time / cycles,
        }
    }
}
