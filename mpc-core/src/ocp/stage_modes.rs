//! Discrete modes of an OCP's stages (the PPFC's segment indices K̂, a goal assignment).

use crate::ocp::OcpModel;
use crate::CoreError;

/// An [`OcpModel`] whose stage functions depend on discrete modes, frozen while a solver runs and
/// recomputed from the predicted states between solves by the mode loop
/// ([`crate::ModeLoop`], the paper's Algorithm 2). A [`crate::ocp::ShootingProblem`] of such a
/// model is a [`crate::DiscreteModes`] problem.
pub trait StageModes: OcpModel {
    /// Number of modes (e.g. one per stage).
    fn mode_count(&self) -> usize;

    /// The frozen modes the stage functions use.
    fn modes(&self) -> &[usize];

    /// Freezes a new assignment (no allocation).
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] for a wrong length, [`CoreError::InvalidMode`] for a value
    /// the model cannot use.
    fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError>;

    /// The modes the rolled-out states x_0 … x_N (nx entries each) and inputs imply, written
    /// into `modes` (no allocation).
    fn modes_for_states(&self, states: &[f64], inputs: &[f64], modes: &mut [usize]);
}
