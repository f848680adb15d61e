//! A fault of the simulation: the true surface moves suddenly during the run.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::PpfcError;

/// From `time` on, the true surface (the one the distance sensor sees) is translated by
/// `translation`; the controller's path stays where it was (the camera estimate is stale), so only
/// the external controller's feedback sees the shift.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceShift {
    /// Time of the shift (s).
    pub time: f64,
    /// Translation of the surface (m, base frame).
    pub translation: [f64; 3],
}

impl SurfaceShift {
    /// Checks every field.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] naming the bad field.
    pub fn validate(&self) -> Result<(), PpfcError> {
        if !(self.time.is_finite() && self.time >= 0.0) {
            return Err(PpfcError::InvalidParameter {
                field: "surface_shift.time",
                reason: format!("must be finite and ≥ 0 s, got {}", self.time),
            });
        }
        if self.translation.iter().any(|v| !v.is_finite()) {
            return Err(PpfcError::InvalidParameter {
                field: "surface_shift.translation",
                reason: format!("must be finite (m), got {:?}", self.translation),
            });
        }
        Ok(())
    }

    /// The surface's translation at `time` (s): zero before the shift (m).
    pub fn offset_at(&self, time: f64) -> Vector3<f64> {
        if time >= self.time {
            Vector3::from(self.translation)
        } else {
            Vector3::zeros()
        }
    }
}
