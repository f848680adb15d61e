//! The skin the simulated cell's skin guard sees: the true skin, moved with any surface shift.

use std::sync::{Arc, Mutex};

use nalgebra::Vector3;

use crate::experiment::ForearmSurface;
use ppfc_control::SkinModel;

/// A [`SkinModel`] shared between the controller's [`crate::SkinGuard`] and the closed loop,
/// which moves it with the true skin ([`crate::Plant::skin`]): in simulation the guard stands
/// for a cell whose perception of the skin is exact. A real cell's guard is only as good as its
/// skin model (a registered scan, updated when the patient moves). Cloning shares the skin.
#[derive(Debug, Clone)]
pub struct SharedSkin(Arc<Mutex<ForearmSurface>>);

impl SharedSkin {
    /// A shared skin, at first `surface`.
    pub fn new(surface: ForearmSurface) -> Self {
        Self(Arc::new(Mutex::new(surface)))
    }

    /// Moves the skin every clone sees to `surface`. No allocation.
    pub fn set(&self, surface: ForearmSurface) {
        if let Ok(mut skin) = self.0.lock() {
            *skin = surface;
        }
    }
}

impl SkinModel for SharedSkin {
    fn clearance(&self, p: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
        self.0.lock().ok()?.clearance(p)
    }
}
