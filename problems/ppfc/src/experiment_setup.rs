//! Building the simulated experiment from a scenario: robot, surface, path and start.

use std::sync::Arc;

use mpc_kinematics::Chain;
use nalgebra::Vector3;

use crate::experiment::{apply_to_path, ForearmSurface};
use crate::initial_configuration::{place_tool_from_seeds, start_seeds};
use crate::robot_chain::RobotChain;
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
    /// `run.start_offset`, with the tool axis along the first normal: of the configurations
    /// reached from the robot's start seeds ([`start_seeds`](crate::start_seeds)), the one
    /// farthest from its joint limits.
    pub start: Vec<f64>,
}

impl ExperimentSetup {
    /// Validates `config` and builds the set-up.
    ///
    /// # Errors
    /// Any invalid section, robot, path or surface, named; an unreachable first path point.
    pub fn new(config: &ScenarioConfig) -> Result<Self, PpfcError> {
        config.validate()?;
        let robot = &config.robot;
        let (chain, _) = RobotChain::build(robot)?;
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
        let nozzle = path.points()[0] + lateral * config.run.start_offset;
        let start =
            place_tool_from_seeds(&chain, &start_seeds(&chain), &nozzle, &path.normals()[0])?;
        Ok(Self {
            chain,
            surface,
            path: Arc::new(path),
            start,
        })
    }
}
