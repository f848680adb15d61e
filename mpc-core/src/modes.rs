//! Discrete mode variables: integers that stay frozen while a continuous solver runs.

use crate::{CoreError, Problem};

/// A problem whose cost depends on discrete modes (in the PPFC, the segment index k̂ᵢ of every
/// prediction step), frozen during a solve and recomputed from µ between solves.
///
/// Mode loops such as [`crate::ModeLoop`] (the paper's Algorithm 2) drive any solver through this
/// trait.
pub trait DiscreteModes: Problem {
    /// Number of mode variables.
    fn mode_count(&self) -> usize;

    /// The frozen modes the cost currently uses.
    fn modes(&self) -> &[usize];

    /// Freezes a new mode assignment (no allocation).
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] for a wrong length, [`CoreError::InvalidMode`] for a value
    /// the problem cannot use.
    fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError>;

    /// The modes µ implies (in the PPFC: Algorithm 1 on the predicted tool positions), written into
    /// `modes` (`mode_count` entries). No allocation.
    fn modes_for(&self, workspace: &mut Self::Workspace, mu: &[f64], modes: &mut [usize]);
}
