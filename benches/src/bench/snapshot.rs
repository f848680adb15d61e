//! The OCP data of one control cycle.

/// Everything the OCP of one control cycle was solved from, as the controller set it
/// ([`ppfc::PpfcProblem::set_state`] and the warm start), plus the controller's solution.
///
/// Units: rad, rad/s, rad/s² (the horizon of `warm_start` and `solution` is the recording's).
#[derive(Debug, Clone, PartialEq)]
pub struct OcpSnapshot {
    /// The control cycle (0 is the first).
    pub cycle: usize,
    /// The measured joint positions q₀.
    pub q0: Vec<f64>,
    /// The initial joint velocity q̇₀: the controller's PPFC velocity q̇_f of the previous cycle.
    pub qdot0: Vec<f64>,
    /// The previously applied input u₀.
    pub u0: Vec<f64>,
    /// The tracked segment k₀.
    pub k0: usize,
    /// The warm start µ: the previous solution shifted by one stage.
    pub warm_start: Vec<f64>,
    /// The solution µ* the controller applied (after its fallback, if any).
    pub solution: Vec<f64>,
}
