//! Run-time choice of a solver by name.

use std::fmt;
use std::str::FromStr;

use mpc_core::{CoreError, Problem, SolveReport, Solver, SolverSettings};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::{ClarabelSqp, PgSqp, RealTimeIteration};

/// The solvers of this crate, by their stable names.
///
/// # Example
/// ```
/// use mpc_solvers::SolverKind;
/// let kind: SolverKind = "clarabel-sqp".parse()?;
/// assert_eq!(kind, SolverKind::ClarabelSqp);
/// assert_eq!(kind.to_string(), "clarabel-sqp");
/// assert!("ipopt".parse::<SolverKind>().is_err());
/// # Ok::<(), mpc_solvers::UnknownSolverError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// [`PgSqp`], `"pg-sqp"`.
    PgSqp,
    /// [`ClarabelSqp`], `"clarabel-sqp"`.
    ClarabelSqp,
    /// [`RealTimeIteration`] around [`PgSqp`], `"rti"`: one Gauss-Newton iteration per solve,
    /// with a preparation phase ([`Solver::prepare`]); not a solver to convergence.
    Rti,
}

impl SolverKind {
    /// Every solver that solves to convergence, in a stable order (what a suite that expects
    /// an optimum runs).
    pub const ALL: [SolverKind; 2] = [SolverKind::PgSqp, SolverKind::ClarabelSqp];

    /// Every kind, [`SolverKind::ALL`] and the real-time iteration, in a stable order.
    pub const NAMED: [SolverKind; 3] =
        [SolverKind::PgSqp, SolverKind::ClarabelSqp, SolverKind::Rti];

    /// The stable name (`"pg-sqp"`, `"clarabel-sqp"`, `"rti"`), as accepted by [`FromStr`].
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::PgSqp => PgSqp::NAME,
            SolverKind::ClarabelSqp => ClarabelSqp::NAME,
            SolverKind::Rti => "rti",
        }
    }

    /// Whether this kind takes one iteration per solve with a preparation phase (real-time
    /// iterations) rather than solving to convergence.
    pub fn is_real_time(self) -> bool {
        self == SolverKind::Rti
    }
}

impl fmt::Display for SolverKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A solver name that [`SolverKind::from_str`] does not know.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown solver `{name}`; valid solvers: {}", valid_names())]
pub struct UnknownSolverError {
    /// The name that was given.
    pub name: String,
}

fn valid_names() -> String {
    SolverKind::NAMED
        .iter()
        .map(|kind| kind.name())
        .collect::<Vec<_>>()
        .join(", ")
}

impl FromStr for SolverKind {
    type Err = UnknownSolverError;

    /// Parses a stable name (exact, case-sensitive).
    ///
    /// # Errors
    /// [`UnknownSolverError`] naming the input and listing the valid names.
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        SolverKind::NAMED
            .into_iter()
            .find(|kind| kind.name() == name)
            .ok_or_else(|| UnknownSolverError {
                name: name.to_owned(),
            })
    }
}

/// Any solver of this crate, chosen at run time; implements [`Solver`] by dispatch.
///
/// # Example
/// ```
/// use mpc_core::Solver;
/// use mpc_solvers::{AnySolver, SolverKind};
/// for kind in SolverKind::ALL {
///     let solver = AnySolver::new(kind);
///     assert_eq!((solver.kind(), solver.name()), (kind, kind.name()));
/// }
/// ```
pub enum AnySolver {
    /// The projected-gradient SQP.
    PgSqp(PgSqp),
    /// The Clarabel-backed QP-SQP.
    ClarabelSqp(ClarabelSqp),
    /// Real-time iterations around the projected-gradient SQP (boxed: it holds a `PgSqp` and
    /// its own factors).
    Rti(Box<RealTimeIteration<PgSqp>>),
}

impl AnySolver {
    /// A solver of `kind` with its default settings.
    ///
    /// # Allocation
    /// None; buffers are sized by the first solve.
    pub fn new(kind: SolverKind) -> Self {
        match kind {
            SolverKind::PgSqp => AnySolver::PgSqp(PgSqp::new()),
            SolverKind::ClarabelSqp => AnySolver::ClarabelSqp(ClarabelSqp::new()),
            SolverKind::Rti => AnySolver::Rti(Box::new(RealTimeIteration::new(PgSqp::new()))),
        }
    }

    /// Which solver this is.
    pub fn kind(&self) -> SolverKind {
        match self {
            AnySolver::PgSqp(_) => SolverKind::PgSqp,
            AnySolver::ClarabelSqp(_) => SolverKind::ClarabelSqp,
            AnySolver::Rti(_) => SolverKind::Rti,
        }
    }
}

impl From<PgSqp> for AnySolver {
    fn from(solver: PgSqp) -> Self {
        AnySolver::PgSqp(solver)
    }
}

impl From<ClarabelSqp> for AnySolver {
    fn from(solver: ClarabelSqp) -> Self {
        AnySolver::ClarabelSqp(solver)
    }
}

impl Solver for AnySolver {
    fn name(&self) -> &'static str {
        self.kind().name()
    }

    fn solve<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> Result<SolveReport, CoreError> {
        match self {
            AnySolver::PgSqp(solver) => solver.solve(problem, workspace, mu, settings),
            AnySolver::ClarabelSqp(solver) => solver.solve(problem, workspace, mu, settings),
            AnySolver::Rti(solver) => solver.solve(problem, workspace, mu, settings),
        }
    }

    fn prepare<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
    ) -> Result<Option<std::time::Duration>, CoreError> {
        match self {
            AnySolver::Rti(solver) => Solver::prepare(solver.as_mut(), problem, workspace, mu),
            AnySolver::PgSqp(_) | AnySolver::ClarabelSqp(_) => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_test_problems::constraint_sets::cube;
    use mpc_test_problems::Quadratic;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_valid_ones() {
        for kind in SolverKind::NAMED {
            assert_eq!(kind.to_string().parse::<SolverKind>(), Ok(kind));
        }
        let error = "PG-SQP".parse::<SolverKind>().unwrap_err();
        assert_eq!(error.name, "PG-SQP");
        assert_eq!(
            error.to_string(),
            "unknown solver `PG-SQP`; valid solvers: pg-sqp, clarabel-sqp, rti"
        );
    }

    #[test]
    fn deserialises_from_kebab_case_names() {
        use serde::de::value::{Error, StrDeserializer};
        for kind in SolverKind::NAMED {
            let parsed = SolverKind::deserialize(StrDeserializer::<Error>::new(kind.name()));
            assert_eq!(parsed, Ok(kind));
        }
        assert!(SolverKind::deserialize(StrDeserializer::<Error>::new("PgSqp")).is_err());
    }

    #[test]
    fn dispatch_solves_with_the_chosen_solver() {
        let problem = Quadratic::new(cube(2, 0.0, 1.0), &[2.0, 0.5]);
        for kind in SolverKind::ALL {
            let mut solver = AnySolver::new(kind);
            let mut mu = [0.0, 0.0];
            let report = solver
                .solve(&problem, &mut (), &mut mu, &SolverSettings::default())
                .unwrap();
            assert!(report.status.is_converged(), "{kind}: {report:?}");
            assert!((mu[0] - 1.0).abs() < 1e-8 && (mu[1] - 0.5).abs() < 1e-8);
        }
        assert_eq!(AnySolver::from(PgSqp::new()).kind(), SolverKind::PgSqp);
        assert_eq!(AnySolver::from(ClarabelSqp::new()).name(), "clarabel-sqp");
    }
}
