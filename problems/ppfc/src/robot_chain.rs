//! Which serial chain of the scenario's robot the PPFC drives: the embedded Panda, or the links
//! of a URDF that were given, the Panda's, or found as the tree's one chain.

use std::path::PathBuf;

use mpc_kinematics::{Chain, EndChoice, KinematicsError, PANDA_BASE_LINK, PANDA_TIP_LINK};
use serde::Serialize;

use crate::scenario::RobotConfig;
use nalgebra::Isometry3;
use ppfc_ocp::{check_joint_count, PpfcError};

/// The chain a scenario's robot was reduced to, and how its links were chosen (printed by
/// `simulate` and recorded in `summary.json`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RobotChain {
    /// The URDF file; `None` for the embedded Panda.
    pub urdf: Option<PathBuf>,
    /// The base link: the frame of the path, the surface and every result.
    pub base_link: String,
    /// The tip link the print head is attached to.
    pub tip_link: String,
    /// Movable joints from base to tip.
    pub joints: usize,
    /// How the links were chosen, in words.
    pub chosen: String,
}

impl RobotChain {
    /// The chain the controller drives: [`RobotChain::load`], the `[robot]` default acceleration
    /// and jerk limits for a robot that publishes none, and the print head `tool_length` (m)
    /// along the tip link's z axis.
    ///
    /// # Errors
    /// As [`RobotChain::load`]; [`PpfcError::InvalidParameter`] naming `robot.tool_length` for a
    /// negative or non-finite length, `robot.default_acceleration_max` for invalid default
    /// limits; [`PpfcError::TooFewJoints`] / [`PpfcError::TooManyJoints`] for a chain the PPFC
    /// cannot drive.
    pub fn build(robot: &RobotConfig) -> Result<(Chain, RobotChain), PpfcError> {
        let (chain, description) = Self::load(robot)?;
        if !(robot.tool_length.is_finite() && robot.tool_length >= 0.0) {
            return Err(PpfcError::InvalidParameter {
                field: "robot.tool_length",
                reason: format!("must be finite and ≥ 0 m, got {}", robot.tool_length),
            });
        }
        check_joint_count(chain.dof())?;
        let chain = if chain.has_unknown_rate_limits() {
            chain
                .with_default_rate_limits(robot.default_acceleration_max, robot.default_jerk_max)
                .map_err(|e| PpfcError::InvalidParameter {
                    field: "robot.default_acceleration_max",
                    reason: e.to_string(),
                })?
        } else {
            chain
        };
        let chain = chain.with_tool(Isometry3::translation(0.0, 0.0, robot.tool_length));
        Ok((chain, description))
    }

    /// Loads the chain `robot` describes (identity tool, the URDF's limits) and says how its
    /// links were chosen: given in `[robot] base_link` / `tip_link`; for the embedded Panda
    /// and for a URDF with the Panda's links `panda_link0` and `panda_link8`, those; otherwise
    /// found in the URDF ([`mpc_kinematics::find_chain_ends`]: the root of the tree and the one
    /// leaf that ends its chain of movable joints).
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] naming `robot.urdf`, the file and what is wrong (a file
    /// that cannot be read or parsed, a link that does not exist, an ambiguous chain with its
    /// candidate leaves, invalid limits); naming `robot.base_link` or `robot.tip_link` for a link
    /// other than the Panda's given without a URDF.
    pub fn load(robot: &RobotConfig) -> Result<(Chain, RobotChain), PpfcError> {
        let Some(file) = &robot.urdf else {
            for (field, given, panda) in [
                ("robot.base_link", &robot.base_link, PANDA_BASE_LINK),
                ("robot.tip_link", &robot.tip_link, PANDA_TIP_LINK),
            ] {
                if let Some(link) = given.as_deref().filter(|link| *link != panda) {
                    return Err(PpfcError::InvalidParameter {
                        field,
                        reason: format!(
                            "\"{link}\" given without a URDF: the embedded Panda's chain is \
                             {PANDA_BASE_LINK} → {PANDA_TIP_LINK}; give the robot's URDF with \
                             --robot or [robot] urdf"
                        ),
                    });
                }
            }
            return Ok(Self::describe(
                Chain::panda(),
                None,
                "the embedded Panda".to_owned(),
            ));
        };
        let invalid = |e: KinematicsError| {
            let hint = match e {
                KinematicsError::AmbiguousChain { .. } => {
                    " (give it with --tip-link or [robot] tip_link)"
                }
                KinematicsError::SeveralRoots { .. } => {
                    " (give it with --base-link or [robot] base_link)"
                }
                _ => "",
            };
            PpfcError::InvalidParameter {
                field: "robot.urdf",
                reason: format!("{}: {e}{hint}", file.display()),
            }
        };
        let (base, tip) = (robot.base_link.as_deref(), robot.tip_link.as_deref());
        if base.is_none() && tip.is_none() {
            match Chain::from_urdf_file(file, PANDA_BASE_LINK, PANDA_TIP_LINK) {
                Ok(chain) => {
                    let chosen = format!(
                        "the Panda's links {PANDA_BASE_LINK} → {PANDA_TIP_LINK} (none given)"
                    );
                    return Ok(Self::describe(chain, Some(file.clone()), chosen));
                }
                Err(KinematicsError::LinkNotFound { .. }) => {}
                Err(e) => return Err(invalid(e)),
            }
        }
        let (chain, ends) = Chain::from_urdf_file_auto(file, base, tip).map_err(invalid)?;
        let chosen = match (ends.base_choice, ends.tip_choice) {
            (EndChoice::Given, EndChoice::Given) => "given".to_owned(),
            (base, tip) => format!("base {}, tip {}", choice_words(base), choice_words(tip)),
        };
        Ok(Self::describe(chain, Some(file.clone()), chosen))
    }

    fn describe(chain: Chain, urdf: Option<PathBuf>, chosen: String) -> (Chain, RobotChain) {
        let described = RobotChain {
            urdf,
            base_link: chain.base_link().to_owned(),
            tip_link: chain.tip_link().to_owned(),
            joints: chain.dof(),
            chosen,
        };
        (chain, described)
    }
}

/// How one end was chosen, in words.
fn choice_words(choice: EndChoice) -> &'static str {
    match choice {
        EndChoice::Given => "given",
        EndChoice::Root => "the root of the URDF tree",
        EndChoice::UniqueLeaf => "the only leaf ending a chain of movable joints",
    }
}

impl std::fmt::Display for RobotChain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.urdf {
            None => write!(f, "the embedded Panda")?,
            Some(file) => write!(f, "{}", file.display())?,
        }
        write!(
            f,
            ": {} → {}, {} joints ({})",
            self.base_link, self.tip_link, self.joints, self.chosen
        )
    }
}
