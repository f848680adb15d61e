//! Building the simulated experiment from a scenario: robot, surface, path and start.

use std::sync::Arc;

use mpc_kinematics::Chain;
use nalgebra::Vector3;

use crate::experiment::{apply_to_path, ForearmSurface};
use crate::initial_configuration::{place_tool_from_seeds, start_seeds};
use crate::robot_chain::RobotChain;
use crate::start_approach::approach_from_above;
use crate::{DesiredPath, PathError, ScenarioConfig};
use ppfc_ocp::PpfcError;

/// What a scenario describes before anything runs (SI units, base frame).
#[derive(Debug, Clone)]
pub struct ExperimentSetup {
    /// The robot chain with the print head as its tool.
    pub chain: Chain,
    /// The true skin surface (what the distance sensor sees).
    pub surface: ForearmSurface,
    /// The path handed to the controller: the raster generated on the camera's estimate of the
    /// surface (the true raster moved by the calibration error), or the `run.path_csv` file.
    pub path: Arc<DesiredPath>,
    /// Joint positions (rad) putting the nozzle on the first path point, shifted sideways by
    /// `run.start_offset` and lifted clear of the skin (`start_lift`), with the tool axis along
    /// the first normal: of the configurations reached from the robot's start seeds
    /// ([`start_seeds`](crate::start_seeds)), the one farthest from its joint limits.
    pub start: Vec<f64>,
    /// How far (m) the start was lifted off that point along the skin's outward normal so that
    /// the nozzle starts clear of the true skin (0 when the point already was): the approach
    /// from above that ends where a sensor-guided approach would stop, at
    /// max(h_d, 2 × `[contact] min_layer_height`) above the skin.
    pub start_lift: f64,
}

/// Refuses a joint whose position range is too narrow for the limit stage to keep it
/// `position_margin` (rad or m) inside both ends, naming the robot file and the joint.
fn check_joint_ranges(
    chain: &Chain,
    config: &ScenarioConfig,
    position_margin: f64,
) -> Result<(), PpfcError> {
    let limits = chain.limits();
    let ranges = limits.position_min.iter().zip(&limits.position_max);
    for (name, (lo, hi)) in chain.joint_names().iter().zip(ranges) {
        let width = hi - lo;
        if width < 2.0 * position_margin {
            let file = config.robot.urdf.as_ref().map_or_else(
                || "the embedded Panda".to_owned(),
                |f| f.display().to_string(),
            );
            return Err(PpfcError::InvalidParameter {
                field: "robot.urdf",
                reason: format!(
                    "{file}: joint `{name}` has a position range of {width:.3e} (from {lo} to \
                     {hi}), narrower than twice the {position_margin:e} margin the limit stage \
                     keeps inside each end for the encoder noise: widen the joint's <limit> or \
                     make it fixed"
                ),
            });
        }
    }
    Ok(())
}

impl ExperimentSetup {
    /// Validates `config` and builds the set-up.
    ///
    /// # Errors
    /// Any invalid section, robot, path or surface, named; an unreachable first path point; a
    /// first path point deeper in the skin than [`crate::MAX_START_LIFT`].
    pub fn new(config: &ScenarioConfig) -> Result<Self, PpfcError> {
        config.validate()?;
        let robot = &config.robot;
        let (chain, _) = RobotChain::build(robot)?;
        check_joint_ranges(
            &chain,
            config,
            config.controller_settings()?.position_margin,
        )?;
        let surface = ForearmSurface::new(&config.surface)?;
        let path = match &config.run.path_csv {
            Some(file) => DesiredPath::from_csv_file(file).map_err(|e| match e {
                PathError::Io { .. }
                | PathError::Csv { .. }
                | PathError::CsvValue { .. }
                | PathError::CsvTooFewPoints { .. } => PpfcError::Path(e),
                other => PpfcError::InvalidParameter {
                    field: "run.path_csv",
                    reason: format!("{}: {other}", file.display()),
                },
            })?,
            None => {
                let print = config.raster.generate(&surface)?;
                apply_to_path(&print.path, &config.calibration.transform()?)?
            }
        };
        let first = path.segment(0);
        let lateral = first
            .direction
            .cross(&path.normals()[0])
            .try_normalize(1e-12)
            .unwrap_or_else(Vector3::zeros);
        let on_path = path.points()[0] + lateral * config.run.start_offset;
        let clearance = config
            .layer_height
            .desired_height
            .max(2.0 * config.contact.min_layer_height);
        let (nozzle, start_lift) = approach_from_above(&surface, &on_path, clearance)?;
        // The inverse kinematics reaches `nozzle` to 1e-9 m or fails, so the start keeps the
        // approach's clearance.
        let start =
            place_tool_from_seeds(&chain, &start_seeds(&chain), &nozzle, &path.normals()[0])?;
        Ok(Self {
            chain,
            surface,
            path: Arc::new(path),
            start,
            start_lift,
        })
    }
}
