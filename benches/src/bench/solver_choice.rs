//! The solvers a benchmark compares, by name, and their run-time dispatch.

use std::fmt;
use std::str::FromStr;

use mpc_core::{CoreError, Problem, SolveReport, Solver, SolverSettings};
use mpc_solvers::{AnySolver, ClarabelSqp, ClarabelSqpSettings, PgSqp, PgSqpSettings, SolverKind};
use serde::{Deserialize, Serialize};

use crate::bench::BenchError;
#[cfg(feature = "panoc")]
use crate::bench::PanocSolver;

/// A benchmarked solver: the SQP solvers of `mpc-solvers` and, with the `panoc` feature, OpEn's
/// PANOC.
///
/// # Example
/// ```
/// use mpc_benches::bench::BenchSolver;
/// let solver: BenchSolver = "clarabel-sqp".parse()?;
/// assert_eq!(solver, BenchSolver::ClarabelSqp);
/// assert_eq!(BenchSolver::PgSqp.to_string(), "pg-sqp");
/// assert!("ipopt".parse::<BenchSolver>().is_err());
/// # Ok::<(), mpc_benches::bench::BenchError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BenchSolver {
    /// [`mpc_solvers::PgSqp`], `"pg-sqp"` (Riccati steps on the PPFC's stage structure).
    PgSqp,
    /// [`mpc_solvers::PgSqp`] with [`PgSqpSettings::stage_structure`] off, `"pg-sqp-dense"`:
    /// every QP dense (condensed curvature, Cholesky, dual active set).
    PgSqpDense,
    /// [`mpc_solvers::ClarabelSqp`], `"clarabel-sqp"` (default settings: unconstrained steps,
    /// QPs in multiple-shooting form on the PPFC's stage structure from
    /// [`mpc_solvers::QpForm::MULTIPLE_SHOOTING_MIN_STAGES`] stages).
    ClarabelSqp,
    /// [`mpc_solvers::ClarabelSqp`] without unconstrained steps, `"clarabel-sqp-ipm"`: Clarabel's
    /// interior point solves every QP, in the form [`mpc_solvers::QpForm::Automatic`] picks (condensed below
    /// [`mpc_solvers::QpForm::MULTIPLE_SHOOTING_MIN_STAGES`] stages, multiple shooting from there) — the cost
    /// of the QPs whose constraints are active.
    ClarabelSqpIpm,
    /// [`mpc_solvers::RealTimeIteration`] around PG-SQP, `"rti"`: one Gauss-Newton iteration
    /// from the warm start on the modes of its prediction, timed as its two phases (the
    /// preparation, then the feedback at the same state).
    Rti,
    /// `PanocSolver` (OpEn's PANOC inside its augmented Lagrangian method), `"panoc"`.
    #[cfg(feature = "panoc")]
    Panoc,
}

impl BenchSolver {
    /// Every solver compiled in, in a stable order.
    #[cfg(feature = "panoc")]
    pub const ALL: &'static [BenchSolver] = &[
        BenchSolver::PgSqp,
        BenchSolver::PgSqpDense,
        BenchSolver::ClarabelSqp,
        BenchSolver::ClarabelSqpIpm,
        BenchSolver::Rti,
        BenchSolver::Panoc,
    ];

    /// Every solver compiled in, in a stable order.
    #[cfg(not(feature = "panoc"))]
    pub const ALL: &'static [BenchSolver] = &[
        BenchSolver::PgSqp,
        BenchSolver::PgSqpDense,
        BenchSolver::ClarabelSqp,
        BenchSolver::ClarabelSqpIpm,
        BenchSolver::Rti,
    ];

    /// The stable name.
    pub fn name(self) -> &'static str {
        match self {
            BenchSolver::PgSqp => SolverKind::PgSqp.name(),
            BenchSolver::PgSqpDense => "pg-sqp-dense",
            BenchSolver::ClarabelSqp => SolverKind::ClarabelSqp.name(),
            BenchSolver::ClarabelSqpIpm => "clarabel-sqp-ipm",
            BenchSolver::Rti => SolverKind::Rti.name(),
            #[cfg(feature = "panoc")]
            BenchSolver::Panoc => PanocSolver::NAME,
        }
    }

    /// A fresh solver of this kind with its default settings (for PANOC, those of
    /// `PanocSettings::for_horizon`).
    ///
    /// # Errors
    /// [`BenchError::Core`] when the solver's settings do not validate.
    #[cfg_attr(not(feature = "panoc"), allow(unused_variables))]
    pub fn instance(self, horizon: usize) -> Result<BenchSolverInstance, BenchError> {
        Ok(match self {
            BenchSolver::PgSqp => {
                BenchSolverInstance::Sqp(Box::new(AnySolver::new(SolverKind::PgSqp)))
            }
            BenchSolver::PgSqpDense => {
                let dense = PgSqpSettings::default().with_stage_structure(false);
                BenchSolverInstance::Sqp(Box::new(AnySolver::PgSqp(PgSqp::with_settings(dense)?)))
            }
            BenchSolver::ClarabelSqp => {
                BenchSolverInstance::Sqp(Box::new(AnySolver::new(SolverKind::ClarabelSqp)))
            }
            BenchSolver::ClarabelSqpIpm => {
                let every_qp = ClarabelSqpSettings::default().with_unconstrained_steps(false);
                BenchSolverInstance::Sqp(Box::new(AnySolver::ClarabelSqp(
                    ClarabelSqp::with_settings(every_qp)?,
                )))
            }
            BenchSolver::Rti => BenchSolverInstance::Sqp(Box::new(AnySolver::new(SolverKind::Rti))),
            #[cfg(feature = "panoc")]
            BenchSolver::Panoc => {
                BenchSolverInstance::Panoc(Box::new(PanocSolver::for_horizon(horizon)))
            }
        })
    }
}

impl fmt::Display for BenchSolver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for BenchSolver {
    type Err = BenchError;

    /// Parses a stable name (exact, case-sensitive).
    ///
    /// # Errors
    /// [`BenchError::InvalidOption`] listing the solvers compiled in.
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        BenchSolver::ALL
            .iter()
            .copied()
            .find(|solver| solver.name() == name)
            .ok_or_else(|| BenchError::InvalidOption {
                option: "solvers",
                reason: format!(
                    "unknown solver `{name}`; valid: {}",
                    BenchSolver::ALL
                        .iter()
                        .map(|s| s.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }
}

/// A solver of any [`BenchSolver`] kind; implements [`Solver`] by dispatch.
pub enum BenchSolverInstance {
    /// One of the SQP solvers.
    Sqp(Box<AnySolver>),
    /// OpEn's PANOC.
    #[cfg(feature = "panoc")]
    Panoc(Box<PanocSolver>),
}

impl Solver for BenchSolverInstance {
    fn name(&self) -> &'static str {
        match self {
            BenchSolverInstance::Sqp(solver) => solver.name(),
            #[cfg(feature = "panoc")]
            BenchSolverInstance::Panoc(solver) => solver.name(),
        }
    }

    fn solve<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> Result<SolveReport, CoreError> {
        match self {
            BenchSolverInstance::Sqp(solver) => solver.solve(problem, workspace, mu, settings),
            #[cfg(feature = "panoc")]
            BenchSolverInstance::Panoc(solver) => solver.solve(problem, workspace, mu, settings),
        }
    }

    fn prepare<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
    ) -> Result<Option<std::time::Duration>, CoreError> {
        match self {
            BenchSolverInstance::Sqp(solver) => solver.prepare(problem, workspace, mu),
            #[cfg(feature = "panoc")]
            BenchSolverInstance::Panoc(_) => Ok(None),
        }
    }
}
