//! When the nozzle is too close to the skin: the simulation's contact rule.

use serde::{Deserialize, Serialize};

use crate::scenario::{setting, within};
use ppfc_ocp::PpfcError;

/// The simulated run's contact rule: the nozzle inside the true surface (penetration) or closer to
/// it along the tool axis than `min_layer_height` is a violation, recorded as an event, that stops
/// the run with a controlled stop ([`crate::StopReason::SurfaceContact`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfaceContactRule {
    /// Smallest true layer height (m) allowed once the start is settled. Default 0.2 mm: a
    /// quarter of the 0.8 mm layer height h_d, 8 times the default run's largest layer-height
    /// error after the first second. Valid: [0, 0.1] m.
    pub min_layer_height: f64,
    /// Time (s) from the start during which only penetration counts, not a small layer height,
    /// while the layer-height controller brings the nozzle from its start (at least h_d above
    /// the skin, [`crate::ExperimentSetup::start_lift`]) to h_d. Default 1 s. Valid: finite, in
    /// [0, 60] s.
    pub settle_time: f64,
}

impl Default for SurfaceContactRule {
    fn default() -> Self {
        Self {
            min_layer_height: 0.2e-3,
            settle_time: 1.0,
        }
    }
}

impl SurfaceContactRule {
    /// Depth (m) inside the surface below which a nozzle counts as on it, not in it: the
    /// numerical zero of the surface's implicit function (a path read from a file may start
    /// exactly on the skin).
    pub const PENETRATION_TOLERANCE: f64 = 1e-9;

    /// How deep (m, 0 when not inside) a nozzle whose surface implicit function is `implicit`
    /// (m, negative inside) is in the skin, [`Self::PENETRATION_TOLERANCE`] taken as zero.
    pub fn depth(implicit: f64) -> f64 {
        if implicit < -Self::PENETRATION_TOLERANCE {
            -implicit
        } else {
            0.0
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[contact]`, the bad key and its valid range.
    pub fn validate(&self) -> Result<(), PpfcError> {
        within(
            self.min_layer_height,
            (0.0, 0.1),
            "m",
            setting("contact", "min_layer_height"),
        )?;
        within(
            self.settle_time,
            (0.0, 60.0),
            "s",
            setting("contact", "settle_time"),
        )
    }

    /// The violation at time `time` (s) for a nozzle whose true layer height is `height` (m,
    /// negative inside the skin; `None` when no surface lies along the tool axis within range)
    /// and which is `inside` the skin (deeper than [`Self::PENETRATION_TOLERANCE`]) or not.
    pub fn violation(&self, time: f64, height: Option<f64>, inside: bool) -> Option<Contact> {
        if inside || height.is_some_and(|h| h < -Self::PENETRATION_TOLERANCE) {
            return Some(Contact::Penetration);
        }
        match height {
            Some(h) if time >= self.settle_time && h < self.min_layer_height => {
                Some(Contact::TooClose)
            }
            _ => None,
        }
    }
}

/// A violation of the [`SurfaceContactRule`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// The nozzle is inside the skin.
    Penetration,
    /// The nozzle is closer to the skin than the minimum layer height.
    TooClose,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn penetration_counts_at_once_and_closeness_after_settling() {
        let rule = SurfaceContactRule::default();
        assert_eq!(
            rule.violation(0.0, Some(-1e-4), false),
            Some(Contact::Penetration)
        );
        assert_eq!(rule.violation(0.0, None, true), Some(Contact::Penetration));
        assert_eq!(rule.violation(0.5, Some(0.1e-3), false), None);
        assert_eq!(
            rule.violation(1.5, Some(0.1e-3), false),
            Some(Contact::TooClose)
        );
        assert_eq!(rule.violation(1.5, Some(0.8e-3), false), None);
        assert_eq!(rule.violation(1.5, None, false), None);
        let bad = SurfaceContactRule {
            min_layer_height: f64::NAN,
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("min_layer_height"));
    }
}
