//! A fault of the simulation: the true surface moves suddenly during the run.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::scenario::{setting, within};
use ppfc_ocp::PpfcError;

/// From `time` on, the true surface (the one the distance sensor sees) is translated by
/// `translation`; the controller's path stays where it was (the camera estimate is stale), so only
/// the external controller's feedback sees the shift.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceShift {
    /// Time of the shift (s). Valid: [0, 10⁶] s (the longest run).
    pub time: f64,
    /// Translation of the surface (m, base frame). Valid: each component in [−1, 1] m.
    #[serde(deserialize_with = "crate::exact_array::numbers")]
    pub translation: [f64; 3],
}

impl SurfaceShift {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[surface_shift]`, the bad key and its valid range.
    pub fn validate(&self) -> Result<(), PpfcError> {
        const SECTION: &str = "surface_shift";
        within(self.time, (0.0, 1e6), "s", setting(SECTION, "time"))?;
        for v in self.translation {
            within(v, (-1.0, 1.0), "m", setting(SECTION, "translation"))?;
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
