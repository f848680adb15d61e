//! How the benchmarked solver gets its gradients.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::bench::BenchError;

/// The gradient a benchmarked solve uses.
///
/// # Example
/// ```
/// use mpc_benches::bench::GradientKind;
/// let kind: GradientKind = "finite-difference".parse()?;
/// assert_eq!(kind, GradientKind::FiniteDifference);
/// assert_eq!(GradientKind::Analytic.to_string(), "analytic");
/// # Ok::<(), mpc_benches::bench::BenchError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GradientKind {
    /// The problem's analytic gradient and its Gauss-Newton curvature.
    Analytic,
    /// Central differences of the cost ([`mpc_solvers::FiniteDifference`]); no curvature, so the
    /// SQP solvers fall back to BFGS.
    FiniteDifference,
}

impl GradientKind {
    /// Both kinds, analytic first.
    pub const ALL: [GradientKind; 2] = [GradientKind::Analytic, GradientKind::FiniteDifference];

    /// The stable name (`"analytic"`, `"finite-difference"`).
    pub fn name(self) -> &'static str {
        match self {
            GradientKind::Analytic => "analytic",
            GradientKind::FiniteDifference => "finite-difference",
        }
    }
}

impl fmt::Display for GradientKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for GradientKind {
    type Err = BenchError;

    /// Parses a stable name.
    ///
    /// # Errors
    /// [`BenchError::InvalidOption`] listing the valid names.
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        GradientKind::ALL
            .into_iter()
            .find(|kind| kind.name() == name)
            .ok_or_else(|| BenchError::InvalidOption {
                option: "gradients",
                reason: format!("unknown gradient `{name}`; valid: analytic, finite-difference"),
            })
    }
}
