//! How [`crate::ClarabelSqp`] writes its QP subproblems: condensed on the inputs, or in
//! multiple-shooting form with the states as variables.

use mpc_core::Problem;
use serde::{Deserialize, Serialize};

use crate::CurvatureChoice;

/// The form of [`crate::ClarabelSqp`]'s QP subproblems.
///
/// Both give the same QP: multiple shooting keeps the states `δx_k` as variables with the
/// dynamics as equality rows (Clarabel's KKT matrix is then banded), the condensed form
/// eliminates them (a dense `P` of `N·nu` columns). Multiple shooting needs the problem's
/// [`mpc_core::StageStructure`] (its stage model is the curvature, [`crate::CurvatureSource::StageModel`]),
/// and applies to problems without nonlinear constraints whose curvature choice is
/// [`CurvatureChoice::Automatic`].
///
/// # Example
/// ```
/// use mpc_solvers::{ClarabelSqpSettings, QpForm};
/// let settings = ClarabelSqpSettings::default().with_qp_form(QpForm::Condensed);
/// assert_eq!(settings.qp_form, QpForm::Condensed);
/// assert_eq!(QpForm::default(), QpForm::Automatic);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum QpForm {
    /// Multiple shooting where it applies and the horizon has at least
    /// [`QpForm::MULTIPLE_SHOOTING_MIN_STAGES`] stages; condensed otherwise.
    #[default]
    Automatic,
    /// Always condensed.
    Condensed,
    /// Multiple shooting where it applies (condensed otherwise).
    MultipleShooting,
}

impl QpForm {
    /// The shortest horizon [`QpForm::Automatic`] writes in multiple-shooting form.
    pub const MULTIPLE_SHOOTING_MIN_STAGES: usize = 16;

    /// Whether a solve of `problem` with curvature `choice` uses the multiple-shooting form.
    pub fn uses_multiple_shooting<P: Problem>(self, problem: &P, choice: CurvatureChoice) -> bool {
        let Some(stages) = problem.stage_structure() else {
            return false;
        };
        let applies = choice == CurvatureChoice::Automatic
            && problem.nonlinear_constraints().is_none()
            && stages.stage_layout().stages * stages.stage_layout().input_dimension
                == problem.dimension();
        match self {
            Self::Condensed => false,
            Self::MultipleShooting => applies,
            Self::Automatic => {
                applies && stages.stage_layout().stages >= Self::MULTIPLE_SHOOTING_MIN_STAGES
            }
        }
    }
}
