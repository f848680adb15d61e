//! When the closed loop gives up: the stop rule and its progress monitor.

use serde::{Deserialize, Serialize};

use ppfc_ocp::validation::{above, count_within, setting, within};
use ppfc_ocp::PpfcError;
use ppfc_ocp::PpfcParameters;

/// When the run stops with a controlled stop (brake to rest within the joint limits) instead of
/// following the path: no path progress of at least `min_progress` for `no_progress_time`,
/// `max_consecutive_fallbacks` unusable solves in a row, the tool farther than
/// `max_lateral_distance` from the path for `path_lost_time`, or the end of `[run] max_duration`.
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
    /// Lateral distance d (11) of the measured tool position to the tracked segment's plane
    /// beyond which the tool has left the path (m). Default 3 mm: three raster lines of the
    /// default scenario (its h_p = 8 run stays within 1.26 mm). Valid: (0, 1] m.
    pub max_lateral_distance: f64,
    /// How long the lateral distance must stay beyond `max_lateral_distance` before the run
    /// stops (s). Default 0.1 s. Valid: [0, 3600] s.
    pub path_lost_time: f64,
}

impl Default for StopRule {
    fn default() -> Self {
        Self {
            no_progress_time: 2.0,
            min_progress: 1e-4,
            max_consecutive_fallbacks: 25,
            max_lateral_distance: 3e-3,
            path_lost_time: 0.1,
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
        )?;
        above(
            self.max_lateral_distance,
            (0.0, 1.0),
            "m",
            setting(SECTION, "max_lateral_distance"),
        )?;
        within(
            self.path_lost_time,
            (0.0, 3600.0),
            "s",
            setting(SECTION, "path_lost_time"),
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
    /// The tool stayed farther than [`StopRule::max_lateral_distance`] from the path for
    /// [`StopRule::path_lost_time`]: the controller, with its horizon and gains, does not follow
    /// this path (see [`StopReason::explanation`]).
    PathLost,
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
            StopReason::PathLost => "path_lost",
        }
    }

    /// What the reason means for a user of a run with these OCP parameters, and what to change.
    pub fn explanation(self, parameters: &PpfcParameters) -> String {
        let (horizon, dt) = (parameters.horizon, parameters.dt);
        match self {
            StopReason::NoProgress => {
                "the tool stopped advancing along the path (a limit, an unreachable pose or a \
                 local minimum)"
                    .to_owned()
            }
            StopReason::RepeatedFallbacks => {
                "the solver gave no usable solution for many cycles in a row".to_owned()
            }
            StopReason::MaxDuration => "[run] max_duration ran out".to_owned(),
            StopReason::ImplausibleMeasurement => {
                "a joint reading no robot can produce: the sensing chain cannot be trusted"
                    .to_owned()
            }
            StopReason::SurfaceContact => {
                "the nozzle came closer to the skin than [contact] min_layer_height".to_owned()
            }
            StopReason::PathLost => {
                let leverage =
                    parameters.k_d * (1..=horizon).map(|i| (i as f64 * dt).powi(2)).sum::<f64>();
                let mut text = String::from(
                    "the tool left the path ([stop_rule] max_lateral_distance): the path leaves \
                     what the robot can reach or follow at this speed, or the controller's horizon \
                     and gains do not hold the tool on it",
                );
                if horizon < SHORTEST_FOLLOWING_HORIZON {
                    text.push_str(&format!(
                        ". h_p = {horizon} is short: over h_p·∆t = {:.0} ms the accelerations move \
                         the predicted positions by ∝ t², so k_d d² weighs a lateral velocity by \
                         only k_d·Σt_i² = {leverage:.0} s²/m² against k_q̇‖q̇‖² = {}‖q̇‖² \
                         (with Table I's gains h_p = 4 and 5 leave the default raster, h_p ≥ {} \
                         follows it): lengthen the horizon or raise k_d",
                        horizon as f64 * dt * 1e3,
                        parameters.k_qdot,
                        SHORTEST_FOLLOWING_HORIZON,
                    ));
                }
                text
            }
        }
    }
}

/// The shortest horizon that follows the default raster with Table I's gains (measured: h_p = 4
/// and 5 leave it, 6 completes it with 0.70 mm positioning RMS).
const SHORTEST_FOLLOWING_HORIZON: usize = 6;

/// Applies a [`StopRule`] cycle by cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressMonitor {
    rule: StopRule,
    reference: Option<(f64, f64)>,
    fallbacks_in_row: usize,
    /// Whether the tool has been on the path (within the rule's lateral distance) yet: a start
    /// away from the path is an approach, not a loss.
    reached_path: bool,
    /// When the lateral distance last went beyond the rule's maximum (s), while it stays there.
    lost_since: Option<f64>,
}

impl ProgressMonitor {
    /// A monitor that has seen nothing yet.
    pub fn new(rule: StopRule) -> Self {
        Self {
            rule,
            reference: None,
            fallbacks_in_row: 0,
            reached_path: false,
            lost_since: None,
        }
    }

    /// Feeds one cycle: its time (s), the arc length reached (m), the lateral distance d (11) of
    /// the tool to the tracked segment's plane (m; NaN counts as beyond any limit; a loss counts
    /// only once the tool has been within the limit) and whether the solve fell back. Returns
    /// the reason to stop, if any.
    pub fn update(
        &mut self,
        time: f64,
        arc_length: f64,
        lateral_distance: f64,
        fallback: bool,
    ) -> Option<StopReason> {
        self.fallbacks_in_row = if fallback {
            self.fallbacks_in_row + 1
        } else {
            0
        };
        if self.fallbacks_in_row >= self.rule.max_consecutive_fallbacks {
            return Some(StopReason::RepeatedFallbacks);
        }
        let on_path = lateral_distance.abs() <= self.rule.max_lateral_distance;
        self.reached_path |= on_path;
        let lost = self.reached_path && !on_path;
        self.lost_since = if lost {
            self.lost_since.or(Some(time))
        } else {
            None
        };
        if self
            .lost_since
            .is_some_and(|since| time - since >= self.rule.path_lost_time)
        {
            return Some(StopReason::PathLost);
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
            ..StopRule::default()
        };
        let mut monitor = ProgressMonitor::new(rule);
        for i in 0..100 {
            let t = i as f64 * 0.01;
            assert_eq!(monitor.update(t, t * 6e-3, 0.0, false), None);
        }
        // Creeping below min_progress: stops one second after the last real progress.
        let mut stopped = None;
        for i in 100..300 {
            let t = i as f64 * 0.01;
            if let Some(reason) = monitor.update(t, 0.594e-2 + (t - 1.0) * 1e-6, 0.0, false) {
                stopped = Some((i, reason));
                break;
            }
        }
        assert!(
            matches!(stopped, Some((i, StopReason::NoProgress)) if (196..=200).contains(&i)),
            "{stopped:?}"
        );
        let mut monitor = ProgressMonitor::new(rule);
        assert_eq!(monitor.update(0.0, 0.0, 0.0, true), None);
        assert_eq!(monitor.update(0.01, 1.0, 0.0, true), None);
        assert_eq!(
            monitor.update(0.02, 2.0, 0.0, true),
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

    #[test]
    fn stops_when_the_tool_stays_off_the_path() {
        let rule = StopRule::default();
        let mut monitor = ProgressMonitor::new(rule);
        let mut stopped = None;
        for i in 0..100 {
            let t = i as f64 * 0.01;
            // Beyond 3 mm for 0.05 s, back, then beyond again from t = 0.2 s.
            let d = match i {
                5..=9 => 3.5e-3,
                20.. => -4e-3,
                _ => 1e-3,
            };
            if let Some(reason) = monitor.update(t, t * 6e-3, d, false) {
                stopped = Some((i, reason));
                break;
            }
        }
        assert!(
            matches!(stopped, Some((i, StopReason::PathLost)) if (30..=31).contains(&i)),
            "{stopped:?}"
        );
        let mut monitor = ProgressMonitor::new(rule);
        // Starting 4 mm away is an approach: no loss before the tool has been on the path.
        assert_eq!(monitor.update(0.0, 0.0, 4e-3, false), None);
        assert_eq!(monitor.update(0.2, 1e-3, 4e-3, false), None);
        assert_eq!(monitor.update(0.3, 2e-3, 1e-3, false), None);
        assert_eq!(monitor.update(0.4, 3e-3, f64::NAN, false), None);
        assert_eq!(
            monitor.update(0.55, 4e-3, f64::NAN, false),
            Some(StopReason::PathLost)
        );
        let parameters = PpfcParameters {
            horizon: 4,
            ..PpfcParameters::default()
        };
        let text = StopReason::PathLost.explanation(&parameters);
        assert!(
            text.contains("h_p = 4") && text.contains("40 ms") && text.contains("= 240 s²/m²"),
            "{text}"
        );
        let long = StopReason::PathLost.explanation(&PpfcParameters::default());
        assert!(
            long.contains("reach") && !long.contains("h_p = 8"),
            "{long}"
        );
        for bad in [0.0, -1.0, f64::NAN, 2.0] {
            let rule = StopRule {
                max_lateral_distance: bad,
                ..StopRule::default()
            };
            assert!(rule
                .validate()
                .unwrap_err()
                .to_string()
                .contains("max_lateral_distance"));
        }
    }
}
