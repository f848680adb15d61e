//! Outlier rejection on the external controller's feedback (the distance sensor's reading).

use serde::{Deserialize, Serialize};

use ppfc_ocp::validation::{above, count_within, setting};
use ppfc_ocp::PpfcError;

/// Settings of the [`ReadingGate`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReadingGateSettings {
    /// Largest jump (m) of a reading from the last accepted one; larger jumps are rejected as
    /// outliers. `inf` disables the gate. Default 0.5 mm: 25 times the sensor noise and more than
    /// twice what the layer-height controller can move the tool in one cycle at its 20 mm/s.
    /// Valid: (0, 1] m, or `inf`.
    pub max_jump: f64,
    /// Consecutive rejected readings, each within `max_jump` of the first of the run, after which
    /// the gate takes them as the new reference (the surface really moved). Default 25 cycles.
    /// Valid: 1..=100,000 cycles.
    pub reacquire_after: usize,
}

impl Default for ReadingGateSettings {
    fn default() -> Self {
        Self {
            max_jump: 0.5e-3,
            reacquire_after: 25,
        }
    }
}

impl ReadingGateSettings {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[reading_gate]`, the bad key and its valid range.
    pub fn validate(&self) -> Result<(), PpfcError> {
        const SECTION: &str = "reading_gate";
        if self.max_jump != f64::INFINITY {
            above(
                self.max_jump,
                (0.0, 1.0),
                "m (or inf)",
                setting(SECTION, "max_jump"),
            )?;
        }
        count_within(
            self.reacquire_after,
            1..=100_000,
            "cycles",
            setting(SECTION, "reacquire_after"),
        )
    }
}

/// What the gate did with one reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GateDecision {
    /// No finite reading arrived (a dropout, or no surface in range).
    #[default]
    Missing,
    /// The reading was passed on.
    Accepted,
    /// The reading jumped more than `max_jump` from the last accepted one and was dropped.
    Rejected,
    /// The reading ended a consistent run of rejections and became the new reference.
    Reacquired,
}

/// Rejects readings that jump more than [`ReadingGateSettings::max_jump`] from the last accepted
/// one, so a single outlier never reaches the external controller (which then holds its last
/// reading, as on a dropout). The first finite reading is accepted. A genuine step of the
/// measured quantity (e.g. the surface moved) shows as a run of mutually consistent rejected
/// readings; after `reacquire_after` of them the gate accepts the latest as the new reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadingGate {
    settings: ReadingGateSettings,
    last_accepted: Option<f64>,
    candidate: Option<(f64, usize)>,
}

impl ReadingGate {
    /// A gate with no reference yet.
    pub fn new(settings: ReadingGateSettings) -> Self {
        Self {
            settings,
            last_accepted: None,
            candidate: None,
        }
    }

    /// Filters one reading: the reading to pass on (`None` when missing or rejected) and what
    /// was done.
    pub fn filter(&mut self, reading: Option<f64>) -> (Option<f64>, GateDecision) {
        let Some(value) = reading.filter(|v| v.is_finite()) else {
            return (None, GateDecision::Missing);
        };
        let max_jump = self.settings.max_jump;
        match self.last_accepted {
            Some(last) if (value - last).abs() > max_jump => {
                let (first, streak) = match self.candidate {
                    Some((first, n)) if (value - first).abs() <= max_jump => (first, n + 1),
                    _ => (value, 1),
                };
                self.candidate = Some((first, streak));
                if streak >= self.settings.reacquire_after {
                    self.accept(value);
                    (Some(value), GateDecision::Reacquired)
                } else {
                    (None, GateDecision::Rejected)
                }
            }
            _ => {
                self.accept(value);
                (Some(value), GateDecision::Accepted)
            }
        }
    }

    fn accept(&mut self, value: f64) {
        self.last_accepted = Some(value);
        self.candidate = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_single_outliers_and_reacquires_after_a_real_step() {
        let mut gate = ReadingGate::new(ReadingGateSettings {
            max_jump: 0.5e-3,
            reacquire_after: 3,
        });
        assert_eq!(gate.filter(None), (None, GateDecision::Missing));
        assert_eq!(
            gate.filter(Some(1e-3)),
            (Some(1e-3), GateDecision::Accepted)
        );
        assert_eq!(gate.filter(Some(6e-3)), (None, GateDecision::Rejected));
        assert_eq!(gate.filter(Some(f64::NAN)), (None, GateDecision::Missing));
        assert_eq!(
            gate.filter(Some(1.1e-3)),
            (Some(1.1e-3), GateDecision::Accepted)
        );
        // Inconsistent outliers never reacquire.
        for v in [6e-3, -4e-3, 6e-3, -4e-3, 6e-3] {
            assert_eq!(gate.filter(Some(v)).1, GateDecision::Rejected);
        }
        // A real 2 mm step: two rejections, then the new reference.
        assert_eq!(gate.filter(Some(3.1e-3)).1, GateDecision::Rejected);
        assert_eq!(gate.filter(Some(3.0e-3)).1, GateDecision::Rejected);
        assert_eq!(
            gate.filter(Some(3.05e-3)),
            (Some(3.05e-3), GateDecision::Reacquired)
        );
        assert_eq!(gate.filter(Some(3.0e-3)).1, GateDecision::Accepted);
    }

    #[test]
    fn bad_settings_are_named() {
        let bad = ReadingGateSettings {
            max_jump: f64::NAN,
            ..Default::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("max_jump"));
        let bad = ReadingGateSettings {
            reacquire_after: 0,
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("reacquire_after"));
        assert!(ReadingGateSettings::default().validate().is_ok());
    }
}
