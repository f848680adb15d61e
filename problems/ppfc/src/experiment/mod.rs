//! The simulated bioprinting experiment of Section V: its geometry, sensing and evaluation.
//!
//! - [`ForearmSurface`]: the skin, a forearm-like cylinder with a Gaussian bump;
//! - [`RasterConfig`]: the raster print path on it ([`PrintPath`], a [`crate::DesiredPath`]
//!   with normals into the surface);
//! - [`CalibrationError`]: the camera-to-base calibration error, a seeded rigid transform that
//!   moves the true surface (and its path) to the camera's estimate;
//! - [`DistanceSensor`]: the nozzle-to-skin distance along the tool axis, with noise and
//!   dropouts;
//! - [`icp`] and [`PolylineDistance`]: registration of the printed path onto the desired one
//!   (Besl & McKay) and exact point-to-polyline distances;
//! - [`ErrorStatistics`], [`percentile`]: the metrics of Table II.
//!
//! Units: SI (m, rad); every vector is in the robot's base frame.

mod calibration;
mod checks;
mod distance_sensor;
mod print_path;
mod registration;
mod statistics;
mod surface;

pub use calibration::{apply_to_path, CalibrationError};
pub use distance_sensor::{DistanceSensor, DistanceSensorConfig};
pub use ppfc_ocp::ExperimentError;
pub use print_path::{PrintPath, RasterConfig};
pub use registration::{icp, IcpResult, PolylineDistance, PolylineQuery};
pub use statistics::{percentile, ErrorStatistics};
pub use surface::{ForearmSurface, SurfaceConfig, DEFAULT_RAY_RANGE, MAX_RAY_RANGE};
