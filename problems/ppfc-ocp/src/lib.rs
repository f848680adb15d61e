//! # ppfc-ocp
//!
//! The decoupled predictive path following controller (PPFC) of Santos, Cuau, Poignet and
//! Zemiti, "Decoupled Model Predictive Control for Path Following on Complex Surfaces": a
//! manipulator follows a path on a surface with 5 DoFs under MPC while an external controller
//! owns the translation along the tool axis n.
//!
//! - [`DesiredPath`]: P_d, N_d with the per-segment data of eqs. (5)–(11) and Algorithm 1;
//! - [`PpfcProblem`]: the OCP (14) as an [`mpc_core::Problem`] with the analytic gradient of
//!   Section IV-B (corrected per the errata), Gauss-Newton residuals and curvature, named cost
//!   terms, and the segment indices K̂ as discrete modes for Algorithm 2
//!   ([`mpc_core::ModeLoop`]);
//! - [`PpfcParameters`]: Table I.
//!
//! This crate is the OCP alone (dependencies: `mpc-core`, `mpc-kinematics`, nalgebra); the Fig. 4
//! control scheme, the simulated experiment and the CLI are in `ppfc`, which re-exports it.
//!
//! Units: SI (m, rad, s); every vector is in the robot's base frame.
//!
//! # Example
//! ```
//! use std::sync::Arc;
//! use mpc_core::Problem;
//! use mpc_kinematics::{Chain, PANDA_READY};
//! use nalgebra::Vector3;
//! use ppfc_ocp::{DesiredPath, PpfcParameters, PpfcProblem};
//!
//! let chain = Chain::panda();
//! let mut ws = chain.workspace();
//! chain.update(&PANDA_READY, &mut ws)?;
//! let start = *ws.position();
//! let normal = -ws.tool_axis();
//! let points = (0..20).map(|i| start + Vector3::new(0.0, 5e-4 * i as f64, 0.0)).collect();
//! let path = Arc::new(DesiredPath::new(points, vec![normal; 20])?);
//! let mut problem = PpfcProblem::new(chain, path, PpfcParameters::default())?;
//! problem.set_state(&PANDA_READY, &[0.0; 7], &[0.0; 7], 0)?;
//! let mut pws = problem.workspace();
//! let mut gradient = vec![0.0; problem.dimension()];
//! let cost = problem.cost_gradient(&mut pws, &vec![0.0; 56], &mut gradient);
//! assert!(cost.is_finite());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

mod cost_term;
mod error;
mod experiment_error;
mod parameters;
mod path;
mod path_csv;
mod path_progress;
mod position_cache;
mod prediction;
mod problem;
mod rotation;
mod tilt_cone;
pub mod validation;
mod workspace;

pub use cost_term::{CostTerm, TermMask};
pub use error::{PathError, PpfcError};
pub use experiment_error::ExperimentError;
pub use parameters::PpfcParameters;
pub use path::{DesiredPath, PathValidation, Segment, DUPLICATE_DISTANCE};
pub use path_csv::MAX_CSV_BYTES;
pub use path_progress::{PathProgress, PathProgressSettings, ProgressUpdate};
pub use prediction::Prediction;
pub use problem::{check_joint_count, PpfcProblem, MAX_JOINTS, MAX_VARIABLES};
pub use rotation::rotate;
pub use workspace::PpfcWorkspace;
