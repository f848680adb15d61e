//! When the closed loop gives up: the stop rule and its progress monitor.

use serde::{Deserialize, Serialize};

use crate::error::PpfcError;
use crate::scenario::{above, count_within, setting, within};

/// When the run stops with a controlled stop (brake to rest within the joint limits) instead of
/// following the path: no path progress of at least `min_progress` for `no_progress_time`, or
/// `max_consecutive_fallbacks` unusable solves in a row, or the end of `[run] max_duration`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StopRule {
    /// Time without progress after which the run stops (s). Default 2 s (12 mm of path at ṗ_d).
    /// Valid: (0, 3600] s.
    pub no_progress_time: f64,
    /// Arc length that counts as progress (m). Default 0.1 mm. Valid: [0, 1] m.
    pub min_progress: f64,
    /// Consecutive solver fallbacks after which the run stops. Default 25 (0.25 s at 10 ms).
    /// Valid: 1..=1,000,000.
    pub max_consecutive_fallbacks: usize,
}

impl Default for StopRule {
    fn default() -> Self {
        Self {
            no_progress_time: 2.0,
            min_progress: 1e-4,
            max_consecutive_fallbacks: 25,
        }
    }
}

impl StopRule {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[stop_rule]`, the bad key and its valid range.
    pub fn validate(&self) -> Result<(), PpfcError> {
        const SECTION: &str = "stop_rule";
        above(
            self.no_progress_time,
            (0.0, 3600.0),
            "s",
            setting(SECTION, "no_progress_time"),
        )?;
        within(
            self.min_progress,
            (0.0, 1.0),
            "m",
            setting(SECTION, "min_progress"),
        )?;
        count_within(
            self.max_consecutive_fallbacks,
            1..=1_000_000,
            "cycles",
            setting(SECTION, "max_consecutive_fallbacks"),
        )
    }
}

/// Why a run was stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// No path progress for [`StopRule::no_progress_time`].
    NoProgress,
    /// [`StopRule::max_consecutive_fallbacks`] fallbacks in a row.
    RepeatedFallbacks,
    /// `[run] max_duration` ran out before the end of the path.
    MaxDuration,
    /// The measured joint positions were implausible (not finite, beyond a joint's range, or a
    /// jump no joint can make in one period): the sensing chain cannot be trusted.
    ImplausibleMeasurement,
    /// The nozzle came closer to the skin than the minimum layer height, or entered it.
    SurfaceContact,
}

impl StopReason {
    /// The reason's name (snake case, as in `summary.json`).
    pub fn name(self) -> &'static str {
        match self {
            StopReason::NoProgress => "no_progress",
            StopReason::RepeatedFallbacks => "repeated_fallbacks",
            StopReason::MaxDuration => "max_duration",
            StopReason::ImplausibleMeasurement => "implausible_measurement",
            StopReason::SurfaceContact => "surface_contact",
        }
    }
}

/// Applies a [`StopRule`] cycle by cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressMonitor {
    rule: StopRule,
    reference: Option<(f64, f64)>,
    fallbacks_in_row: usize,
}

impl ProgressMonitor {
    /// A monitor that has seen nothing yet.
    pub fn new(rule: StopRule) -> Self {
        Self {
            rule,
            reference: None,
            fallbacks_in_row: 0,
        }
    }

    /// Feeds one cycle: its time (s), the arc length reached (m) and whether the solve fell back.
    /// Returns the reason to stop, if any.
    pub fn update(&mut self, time: f64, arc_length: f64, fallback: bool) -> Option<StopReason> {
        self.fallbacks_in_row = if fallback {
            self.fallbacks_in_row + 1
        } else {
            0
        };
        if self.fallbacks_in_row >= self.rule.max_consecutive_fallbacks {
            return Some(StopReason::RepeatedFallbacks);
        }
        match self.reference {
            Some((arc, _)) if arc_length < arc + self.rule.min_progress.max(f64::MIN_POSITIVE) => {}
            _ => self.reference = Some((arc_length, time)),
        }
        let since = self.reference.map_or(time, |(_, t)| t);
        (time - since >= self.rule.no_progress_time).then_some(StopReason::NoProgress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stops_without_progress_or_after_repeated_fallbacks() {
        let rule = StopRule {
            no_progress_time: 1.0,
            min_progress: 1e-4,
            max_consecutive_fallbacks: 3,
        };
        let mut monitor = ProgressMonitor::new(rule);
        for i in 0..100 {
            let t = i as f64 * 0.01;
            assert_eq!(monitor.update(t, t * 6e-3, false), None);
        }
        // Creeping below min_progress: stops one second after the last real progress.
        let mut stopped = None;
        for i in 100..300 {
            let t = i as f64 * 0.01;
            if let Some(reason) = monitor.update(t, 0.594e-2 + (t - 1.0) * 1e-6, false) {
                stopped = Some((i, reason));
                break;
            }
        }
        assert!(
            matches!(stopped, Some((i, StopReason::NoProgress)) if (196..=200).contains(&i)),
            "{stopped:?}"
        );
        let mut monitor = ProgressMonitor::new(rule);
        assert_eq!(monitor.update(0.0, 0.0, true), None);
        assert_eq!(monitor.update(0.01, 1.0, true), None);
        assert_eq!(
            monitor.update(0.02, 2.0, true),
            Some(StopReason::RepeatedFallbacks)
        );
        assert!(StopRule::default().validate().is_ok());
        let bad = StopRule {
            no_progress_time: 0.0,
            ..StopRule::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("no_progress_time"));
    }
}
