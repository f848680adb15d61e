//! The problem's configuration: arm, horizon, weights, limits and goals, with validation.

use crate::{ReachError, ReachProblem};

/// Weights of the three cost terms (all ≥ 0).
///
/// The cost of one prediction step is
/// `goal ‖p(qᵢ) − g‖² + velocity ‖q̇ᵢ‖² + input ‖uᵢ‖²`, with the distance in m, joint velocities
/// in rad/s and inputs (joint accelerations) in rad/s².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Weight of the squared goal distance (1/m²). Default `1.0`.
    pub goal: f64,
    /// Weight of the squared joint velocities (s²/rad²). Default `0.01`.
    pub velocity: f64,
    /// Weight of the squared inputs (s⁴/rad²). Default `0.001`.
    pub input: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            goal: 1.0,
            velocity: 0.01,
            input: 0.001,
        }
    }
}

/// Per-joint limits, each vector with one entry per joint.
///
/// Infinite entries switch a side off (`f64::INFINITY` for "no upper limit"); NaN is rejected.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Lower joint position limits (rad).
    pub position_min: Vec<f64>,
    /// Upper joint position limits (rad).
    pub position_max: Vec<f64>,
    /// Joint velocity limits `|q̇| ≤ velocity_max` (rad/s).
    pub velocity_max: Vec<f64>,
    /// Input limits `|u| = |q̈| ≤ input_max` (rad/s²).
    pub input_max: Vec<f64>,
}

impl Limits {
    /// No limit at all on an arm with `joints` joints.
    pub fn unlimited(joints: usize) -> Self {
        Self::uniform(
            joints,
            [f64::NEG_INFINITY, f64::INFINITY],
            f64::INFINITY,
            f64::INFINITY,
        )
    }

    /// The same limits on every joint: positions in `position = [min, max]` (rad), velocities
    /// up to `velocity_max` (rad/s), inputs up to `input_max` (rad/s²) in magnitude.
    pub fn uniform(joints: usize, position: [f64; 2], velocity_max: f64, input_max: f64) -> Self {
        Self {
            position_min: vec![position[0]; joints],
            position_max: vec![position[1]; joints],
            velocity_max: vec![velocity_max; joints],
            input_max: vec![input_max; joints],
        }
    }
}

/// Everything that defines a [`ReachProblem`].
///
/// Build one with [`ReachConfig::new`] and the `with_*` methods (or a struct literal), then call
/// [`ReachConfig::build`]; [`ReachConfig::validate`] reports the first bad field.
///
/// # Example
/// ```
/// use mpc_reach::{Limits, ReachConfig, ReachError};
/// let config = ReachConfig::new(vec![0.5, 0.4], vec![[0.6, 0.3]])
///     .with_horizon(8)
///     .with_dt(0.05)
///     .with_limits(Limits::uniform(2, [-2.5, 2.5], 3.0, 20.0));
/// assert!(config.validate().is_ok());
/// let bad = config.clone().with_dt(0.0);
/// assert_eq!(bad.validate(), Err(ReachError::NonPositiveDt { value: 0.0 }));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ReachConfig {
    /// Link lengths `l₁ … l_N` from the base to the tip (m); `N ≥ 1`.
    pub link_lengths: Vec<f64>,
    /// Prediction horizon `hp` (steps, ≥ 1).
    pub horizon: usize,
    /// Sampling period `∆t` (s, > 0).
    pub dt: f64,
    /// Cost weights.
    pub weights: Weights,
    /// Joint position, velocity and input limits.
    pub limits: Limits,
    /// Candidate goal points `g_w` in the base frame (m); at least one.
    pub goals: Vec<[f64; 2]>,
}

impl ReachConfig {
    /// A configuration with the given arm and goals, a horizon of 10 steps of 0.05 s, default
    /// [`Weights`] and no limits.
    pub fn new(link_lengths: Vec<f64>, goals: Vec<[f64; 2]>) -> Self {
        let joints = link_lengths.len();
        Self {
            link_lengths,
            horizon: 10,
            dt: 0.05,
            weights: Weights::default(),
            limits: Limits::unlimited(joints),
            goals,
        }
    }

    /// Sets [`ReachConfig::horizon`].
    pub fn with_horizon(mut self, horizon: usize) -> Self {
        self.horizon = horizon;
        self
    }

    /// Sets [`ReachConfig::dt`] (s).
    pub fn with_dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    /// Sets [`ReachConfig::weights`].
    pub fn with_weights(mut self, weights: Weights) -> Self {
        self.weights = weights;
        self
    }

    /// Sets [`ReachConfig::limits`].
    pub fn with_limits(mut self, limits: Limits) -> Self {
        self.limits = limits;
        self
    }

    /// Number of joints `N`.
    pub fn joints(&self) -> usize {
        self.link_lengths.len()
    }

    /// Checks every field, in declaration order.
    ///
    /// # Errors
    /// The first problem found: [`ReachError::NoLinks`], [`ReachError::NonPositiveLinkLength`],
    /// [`ReachError::ZeroHorizon`], [`ReachError::NonPositiveDt`],
    /// [`ReachError::NegativeWeight`], [`ReachError::WrongLength`], [`ReachError::EmptyLimit`],
    /// [`ReachError::NoGoals`], or [`ReachError::NonFinite`] for a NaN anywhere or an infinite
    /// length, period, weight or goal.
    pub fn validate(&self) -> Result<(), ReachError> {
        if self.link_lengths.is_empty() {
            return Err(ReachError::NoLinks);
        }
        for (index, &value) in self.link_lengths.iter().enumerate() {
            finite(|| format!("link_lengths[{index}]"), value)?;
            if value <= 0.0 {
                return Err(ReachError::NonPositiveLinkLength { index, value });
            }
        }
        if self.horizon == 0 {
            return Err(ReachError::ZeroHorizon);
        }
        finite(|| "dt".into(), self.dt)?;
        if self.dt <= 0.0 {
            return Err(ReachError::NonPositiveDt { value: self.dt });
        }
        let w = &self.weights;
        for (field, value) in [
            ("weights.goal", w.goal),
            ("weights.velocity", w.velocity),
            ("weights.input", w.input),
        ] {
            finite(|| field.into(), value)?;
            if value < 0.0 {
                return Err(ReachError::NegativeWeight { field, value });
            }
        }
        self.validate_limits()?;
        validate_goals(&self.goals)
    }

    /// Validates and builds the problem (at rest at q = 0, see [`ReachProblem::new`]).
    ///
    /// # Errors
    /// As [`ReachConfig::validate`].
    pub fn build(self) -> Result<ReachProblem, ReachError> {
        ReachProblem::new(self)
    }

    fn validate_limits(&self) -> Result<(), ReachError> {
        let limits = &self.limits;
        let joints = self.joints();
        for (field, values) in [
            ("limits.position_min", &limits.position_min),
            ("limits.position_max", &limits.position_max),
            ("limits.velocity_max", &limits.velocity_max),
            ("limits.input_max", &limits.input_max),
        ] {
            if values.len() != joints {
                return Err(ReachError::WrongLength {
                    field,
                    expected: joints,
                    found: values.len(),
                });
            }
            if let Some(joint) = values.iter().position(|v| v.is_nan()) {
                return Err(ReachError::NonFinite {
                    field: format!("{field}[{joint}]"),
                    value: f64::NAN,
                });
            }
        }
        for joint in 0..joints {
            let max = limits.velocity_max[joint];
            let input = limits.input_max[joint];
            for (field, lower, upper) in [
                (
                    "limits.position",
                    limits.position_min[joint],
                    limits.position_max[joint],
                ),
                ("limits.velocity_max", -max, max),
                ("limits.input_max", -input, input),
            ] {
                // An interval such as [+∞, +∞] holds no finite value either.
                if lower > upper || lower == f64::INFINITY || upper == f64::NEG_INFINITY {
                    return Err(ReachError::EmptyLimit {
                        field,
                        joint,
                        lower,
                        upper,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Checks a goal assignment: one mode per prediction step (`horizon`), each naming one of
/// `goals` goals.
pub(crate) fn check_goal_modes(
    modes: &[usize],
    horizon: usize,
    goals: usize,
) -> Result<(), mpc_core::CoreError> {
    if modes.len() != horizon {
        return Err(mpc_core::CoreError::DimensionMismatch {
            what: "modes",
            expected: horizon,
            found: modes.len(),
        });
    }
    if let Some(index) = modes.iter().position(|&k| k >= goals) {
        return Err(mpc_core::CoreError::InvalidMode {
            index,
            value: modes[index],
            reason: format!("there are only {goals} goals"),
        });
    }
    Ok(())
}

/// Checks that there is at least one goal and that every coordinate is finite.
pub(crate) fn validate_goals(goals: &[[f64; 2]]) -> Result<(), ReachError> {
    if goals.is_empty() {
        return Err(ReachError::NoGoals);
    }
    for (index, goal) in goals.iter().enumerate() {
        for &value in goal {
            finite(|| format!("goals[{index}]"), value)?;
        }
    }
    Ok(())
}

/// `Ok` for a finite value, otherwise [`ReachError::NonFinite`] naming the field.
pub(crate) fn finite(field: impl FnOnce() -> String, value: f64) -> Result<(), ReachError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ReachError::NonFinite {
            field: field(),
            value,
        })
    }
}
