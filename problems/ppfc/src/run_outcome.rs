//! How a simulated run ended, in one word for `summary.json` and the printed Table II.

use serde::Serialize;

use crate::metrics::RunMetrics;
use crate::StopReason;

/// How a run ended (`summary.json`'s `outcome`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunOutcome {
    /// The end of the path was reached.
    Completed,
    /// A stop rule other than the duration cap fired, and the controlled stop brought the robot
    /// to rest.
    StoppedSafely,
    /// The stop rule fired, and the run ended before the robot was at rest.
    StoppedNotAtRest,
    /// `[run] max_duration` ran out before the end of the path (the controller then braked).
    DurationCap,
}

impl RunOutcome {
    /// The outcome of a run with these metrics.
    pub fn of(metrics: &RunMetrics) -> Self {
        match (metrics.path_completed, metrics.stop_reason) {
            (true, _) => Self::Completed,
            (false, Some(StopReason::MaxDuration) | None) => Self::DurationCap,
            (false, Some(_)) if metrics.stopped_safely => Self::StoppedSafely,
            (false, Some(_)) => Self::StoppedNotAtRest,
        }
    }

    /// The name written to `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::StoppedSafely => "stopped_safely",
            Self::StoppedNotAtRest => "stopped_not_at_rest",
            Self::DurationCap => "duration_cap",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_written_names_are_the_printed_names() {
        for outcome in [
            RunOutcome::Completed,
            RunOutcome::StoppedSafely,
            RunOutcome::StoppedNotAtRest,
            RunOutcome::DurationCap,
        ] {
            assert_eq!(
                serde_json::to_string(&outcome).unwrap(),
                format!("\"{}\"", outcome.name())
            );
        }
    }
}
