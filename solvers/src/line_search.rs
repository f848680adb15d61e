//! Armijo backtracking line search with safeguarded quadratic interpolation.

use mpc_core::{positive, CoreError};
use serde::{Deserialize, Serialize};

/// Constants of the Armijo backtracking line search shared by both SQP solvers.
///
/// A trial step `α` (first `α = 1`) is accepted when `φ(α) ≤ φ(0) + armijo · α · φ'(0)`;
/// otherwise the next trial is the minimiser of the quadratic interpolating `φ(0)`, `φ'(0)` and
/// `φ(α)`, clamped to `[shrink_min · α, shrink_max · α]` (a non-finite `φ(α)` gives
/// `shrink_max · α`).
///
/// Near a solution the predicted decrease `α|φ'(0)|` falls below the rounding noise of `φ`, and
/// the Armijo test then fails by noise alone; a trial is therefore also accepted when the
/// predicted decrease is below `noise_level · max(1, |φ(0)|)` and `φ` does not grow by more than
/// that amount (so `φ` is monotone up to rounding).
///
/// # Example
/// ```
/// use mpc_solvers::LineSearchSettings;
/// let settings = LineSearchSettings::default().with_armijo(1e-3).with_max_trials(20);
/// assert!(settings.validate().is_ok());
/// assert!(settings.with_shrink_max(1.5).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineSearchSettings {
    /// Sufficient-decrease constant `c₁ ∈ (0, ½)`. Default `1e-4`.
    pub armijo: f64,
    /// Smallest backtracking factor, in `(0, shrink_max]`. Default `0.1`.
    pub shrink_min: f64,
    /// Largest backtracking factor, in `[shrink_min, 1)`. Default `0.5`.
    pub shrink_max: f64,
    /// Trial steps before the search gives up (the solver then reports
    /// [`mpc_core::SolveStatus::Stalled`]). Default `40`.
    pub max_trials: usize,
    /// Relative rounding noise of the merit function, `≥ 0` (`0` disables the allowance).
    /// Default `4e-15` (≈ 18 ε).
    pub noise_level: f64,
}

impl Default for LineSearchSettings {
    fn default() -> Self {
        Self {
            armijo: 1e-4,
            shrink_min: 0.1,
            shrink_max: 0.5,
            max_trials: 40,
            noise_level: 4e-15,
        }
    }
}

impl LineSearchSettings {
    /// Sets [`LineSearchSettings::armijo`].
    pub fn with_armijo(mut self, armijo: f64) -> Self {
        self.armijo = armijo;
        self
    }

    /// Sets [`LineSearchSettings::shrink_min`].
    pub fn with_shrink_min(mut self, shrink_min: f64) -> Self {
        self.shrink_min = shrink_min;
        self
    }

    /// Sets [`LineSearchSettings::shrink_max`].
    pub fn with_shrink_max(mut self, shrink_max: f64) -> Self {
        self.shrink_max = shrink_max;
        self
    }

    /// Sets [`LineSearchSettings::max_trials`].
    pub fn with_max_trials(mut self, max_trials: usize) -> Self {
        self.max_trials = max_trials;
        self
    }

    /// Sets [`LineSearchSettings::noise_level`].
    pub fn with_noise_level(mut self, noise_level: f64) -> Self {
        self.noise_level = noise_level;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] naming the first bad field.
    pub fn validate(&self) -> Result<(), CoreError> {
        positive("line_search.armijo", self.armijo)?;
        if self.armijo >= 0.5 {
            return Err(invalid("line_search.armijo", "must be < 0.5", self.armijo));
        }
        positive("line_search.shrink_min", self.shrink_min)?;
        if !(self.shrink_max < 1.0 && self.shrink_max >= self.shrink_min) {
            return Err(invalid(
                "line_search.shrink_max",
                "must lie in [shrink_min, 1)",
                self.shrink_max,
            ));
        }
        if self.max_trials == 0 {
            return Err(CoreError::InvalidSetting {
                field: "line_search.max_trials",
                reason: "must be at least 1".into(),
            });
        }
        if !(self.noise_level.is_finite() && self.noise_level >= 0.0) {
            return Err(invalid(
                "line_search.noise_level",
                "must be finite and ≥ 0",
                self.noise_level,
            ));
        }
        Ok(())
    }
}

fn invalid(field: &'static str, rule: &str, value: f64) -> CoreError {
    CoreError::InvalidSetting {
        field,
        reason: format!("{rule}, got {value}"),
    }
}

/// How a line search ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LineSearchOutcome {
    /// `φ(step) = value` satisfies the Armijo condition; the last evaluated trial is this step.
    Accepted {
        /// The accepted step length `α`.
        step: f64,
        /// `φ(α)`.
        value: f64,
    },
    /// No trial gave sufficient decrease (some were finite).
    NoDecrease,
    /// Every trial value was non-finite.
    NonFinite,
}

/// The rounding allowance `noise_level · max(1, |value|)` of a merit value.
pub(crate) fn noise_allowance(settings: &LineSearchSettings, value: f64) -> f64 {
    settings.noise_level * value.abs().max(1.0)
}

/// Backtracks from `α = 1` on `φ` with `φ(0) = value` and `φ'(0) = slope` (negative, or at most
/// the rounding allowance); `trial(α)` evaluates `φ(α)`.
pub(crate) fn backtrack(
    settings: &LineSearchSettings,
    value: f64,
    slope: f64,
    trial: impl FnMut(f64) -> f64,
) -> LineSearchOutcome {
    backtrack_within(settings, value, slope, 0.0, trial)
}

/// [`backtrack`] with `extra` (`≥ 0`, in the units of `φ`) added to the rounding allowance: the
/// noise a merit function carries from an inexact subproblem (an interior-point QP's constraint
/// values are only accurate to its tolerance).
pub(crate) fn backtrack_within(
    settings: &LineSearchSettings,
    value: f64,
    slope: f64,
    extra: f64,
    mut trial: impl FnMut(f64) -> f64,
) -> LineSearchOutcome {
    let mut step = 1.0;
    let mut any_finite = false;
    let allowance = noise_allowance(settings, value) + extra;
    for _ in 0..settings.max_trials {
        let trial_value = trial(step);
        if trial_value.is_finite() {
            any_finite = true;
            let within_noise = -slope * step <= allowance && trial_value <= value + allowance;
            if trial_value <= value + settings.armijo * step * slope || within_noise {
                return LineSearchOutcome::Accepted {
                    step,
                    value: trial_value,
                };
            }
            let curvature = trial_value - value - slope * step;
            let interpolated = if curvature > 0.0 {
                -slope * step * step / (2.0 * curvature)
            } else {
                settings.shrink_max * step
            };
            step = interpolated.clamp(settings.shrink_min * step, settings.shrink_max * step);
        } else {
            step *= settings.shrink_max;
        }
    }
    if any_finite {
        LineSearchOutcome::NoDecrease
    } else {
        LineSearchOutcome::NonFinite
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_the_full_step_on_a_good_model() {
        // φ(α) = (1 − α)², φ'(0) = −2.
        let outcome = backtrack(&LineSearchSettings::default(), 1.0, -2.0, |a| {
            (1.0 - a).powi(2)
        });
        assert_eq!(
            outcome,
            LineSearchOutcome::Accepted {
                step: 1.0,
                value: 0.0
            }
        );
    }

    #[test]
    fn interpolates_on_an_overlong_step() {
        // φ(α) = (1 − 10α)², minimiser α = 0.1; the quadratic model is exact.
        let outcome = backtrack(&LineSearchSettings::default(), 1.0, -20.0, |a| {
            (1.0 - 10.0 * a).powi(2)
        });
        match outcome {
            LineSearchOutcome::Accepted { step, value } => {
                assert!((step - 0.1).abs() < 1e-12 && value < 1e-20);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn reports_non_finite_and_no_decrease() {
        let settings = LineSearchSettings::default().with_max_trials(5);
        assert_eq!(
            backtrack(&settings, 1.0, -1.0, |_| f64::NAN),
            LineSearchOutcome::NonFinite
        );
        assert_eq!(
            backtrack(&settings, 1.0, -1.0, |_| 2.0),
            LineSearchOutcome::NoDecrease
        );
    }

    #[test]
    fn backs_off_from_a_non_finite_region() {
        let outcome = backtrack(&LineSearchSettings::default(), 1.0, -1.0, |a| {
            if a > 0.3 {
                f64::INFINITY
            } else {
                1.0 - a
            }
        });
        assert_eq!(
            outcome,
            LineSearchOutcome::Accepted {
                step: 0.25,
                value: 0.75
            }
        );
    }

    #[test]
    fn accepts_noise_level_changes_when_the_predicted_decrease_is_below_rounding() {
        let settings = LineSearchSettings::default();
        // Predicted decrease 1e-20 on φ = 10: a rounding-level increase is accepted...
        assert!(matches!(
            backtrack(&settings, 10.0, -1e-20, |_| 10.0 + 1e-14),
            LineSearchOutcome::Accepted { step, .. } if step == 1.0
        ));
        // ...a real one is not, and neither is any increase without the allowance.
        assert_eq!(
            backtrack(&settings.with_max_trials(3), 10.0, -1e-20, |_| 10.0 + 1e-12),
            LineSearchOutcome::NoDecrease
        );
        assert_eq!(
            backtrack(
                &settings.with_noise_level(0.0).with_max_trials(3),
                10.0,
                -1e-20,
                |_| 10.0 + 1e-14
            ),
            LineSearchOutcome::NoDecrease
        );
    }

    #[test]
    fn validation_names_the_field() {
        assert!(LineSearchSettings::default()
            .with_noise_level(-1.0)
            .validate()
            .is_err());
        let bad = LineSearchSettings::default().with_shrink_min(0.0);
        assert!(matches!(
            bad.validate(),
            Err(CoreError::InvalidSetting {
                field: "line_search.shrink_min",
                ..
            })
        ));
        assert!(LineSearchSettings::default()
            .with_armijo(0.5)
            .validate()
            .is_err());
        assert!(LineSearchSettings::default()
            .with_max_trials(0)
            .validate()
            .is_err());
    }
}
