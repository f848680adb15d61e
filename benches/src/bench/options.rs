//! The options of a benchmark run (the `bench` command line).

use std::path::PathBuf;
use std::time::Duration;

use mpc_core::{ModeLoopSettings, SolverSettings};

use crate::bench::{BenchError, BenchSolver, GradientKind, StateRecording};
use ppfc::cli_values::{integer_in, seed};
use ppfc::{PpfcParameters, ScenarioConfig};

/// Most recorded states a benchmark solves (per horizon, with every solver and gradient).
const MAX_STATES: usize = 100_000;

/// Longest wall-time budget of one benchmarked solve (ms), as `[solver] time_limit_ms`.
const MAX_TIME_LIMIT_MS: f64 = 10_000.0;

/// What [`crate::bench::run_bench`] measures. Derives [`clap::Args`], so a command line can
/// flatten it (`bench [--horizons 4,8,16,32] [--solvers …] [--states N] [--json FILE] …`);
/// [`BenchOptions::default`] equals the command line's defaults.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct BenchOptions {
    /// Prediction horizons h_p to benchmark (each on the closed loop recorded at that h_p).
    /// Valid: each in 1..=200 ([`PpfcParameters::MAX_HORIZON`]).
    #[arg(long, value_delimiter = ',', default_values_t = [4, 8, 16, 32],
          allow_negative_numbers = true,
          value_parser = integer_in("horizon", 1, PpfcParameters::MAX_HORIZON))]
    pub horizons: Vec<usize>,
    /// Solvers to benchmark (pg-sqp, pg-sqp-dense, clarabel-sqp, clarabel-sqp-ipm, rti and, with the `panoc`
    /// feature, panoc).
    #[arg(long, value_delimiter = ',', default_values_t = BenchSolver::ALL.to_vec())]
    pub solvers: Vec<BenchSolver>,
    /// Gradients to benchmark every solver on: analytic, finite-difference.
    #[arg(long, value_delimiter = ',', default_values_t = GradientKind::ALL.to_vec())]
    pub gradients: Vec<GradientKind>,
    /// Number of recorded states to solve, spread evenly over the closed-loop run. Valid:
    /// 1..=100,000.
    #[arg(long, default_value_t = 50, allow_negative_numbers = true,
          value_parser = integer_in("state count", 1, MAX_STATES))]
    pub states: usize,
    /// Write the report as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// A TOML scenario to record the states from (default: the default scenario; its h_p is
    /// replaced by each benchmarked one).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Seed of every random draw of the scenario (noise, dropouts, calibration error).
    #[arg(long, allow_negative_numbers = true, value_parser = seed)]
    pub seed: Option<u64>,
    /// Record at most this many control cycles per horizon (default: the whole run). Valid:
    /// 2..=[`ScenarioConfig::MAX_CYCLES`].
    #[arg(long, allow_negative_numbers = true,
          value_parser = integer_in("cycle count", 2, ScenarioConfig::MAX_CYCLES))]
    pub cycles: Option<usize>,
    /// Wall-time budget of one benchmarked OCP solve, Algorithm 2 included (ms). Valid:
    /// (0, 10,000] ms.
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    pub time_limit_ms: f64,
    /// Switch the OCP's tool-tilt cone on with this half-angle α_max (degrees), whatever the
    /// scenario says ([`PpfcParameters::tilt_cone_deg`]): the closed loop is recorded and every
    /// state solved with the nonlinear constraint. Valid: (0, 90]°.
    #[arg(long, allow_negative_numbers = true)]
    pub tilt_cone_deg: Option<f64>,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            horizons: vec![4, 8, 16, 32],
            solvers: BenchSolver::ALL.to_vec(),
            gradients: GradientKind::ALL.to_vec(),
            states: 50,
            json: None,
            config: None,
            seed: None,
            cycles: None,
            time_limit_ms: 1000.0,
            tilt_cone_deg: None,
        }
    }
}

impl BenchOptions {
    /// Checks every option.
    ///
    /// # Errors
    /// [`BenchError::InvalidOption`] naming the first bad option.
    pub fn validate(&self) -> Result<(), BenchError> {
        let invalid = |option, reason: &str| {
            Err(BenchError::InvalidOption {
                option,
                reason: reason.to_owned(),
            })
        };
        let horizons = 1..=PpfcParameters::MAX_HORIZON;
        if self.horizons.is_empty() || self.horizons.iter().any(|h| !horizons.contains(h)) {
            return invalid(
                "horizons",
                "give at least one horizon, each an integer in 1..=200",
            );
        }
        if self.solvers.is_empty() {
            return invalid("solvers", "give at least one solver");
        }
        if self.gradients.is_empty() {
            return invalid("gradients", "give at least one gradient");
        }
        if !(1..=MAX_STATES).contains(&self.states) {
            return invalid("states", "must be an integer in 1..=100000");
        }
        if self
            .cycles
            .is_some_and(|c| !(2..=ScenarioConfig::MAX_CYCLES).contains(&c))
        {
            return invalid(
                "cycles",
                "must be an integer in 2..=1000000 (cycle 0 has no previous cycle)",
            );
        }
        if !(self.time_limit_ms > 0.0 && self.time_limit_ms <= MAX_TIME_LIMIT_MS) {
            return invalid("time-limit-ms", "must be in (0, 10000] ms");
        }
        if self
            .tilt_cone_deg
            .is_some_and(|angle| !(angle > 0.0 && angle <= 90.0))
        {
            return invalid("tilt-cone-deg", "must be in (0, 90] degrees");
        }
        Ok(())
    }

    /// The scenario the states are recorded from: the `--config` file or the default scenario,
    /// with `--seed` applied to the plant, the sensor and the calibration error, and
    /// `--tilt-cone-deg` to the controller.
    ///
    /// # Errors
    /// [`ppfc::PpfcError::InvalidParameter`] for an unreadable or invalid file.
    pub fn scenario(&self) -> Result<ScenarioConfig, BenchError> {
        let mut config = match &self.config {
            Some(file) => ScenarioConfig::from_toml_file(file)?,
            None => ScenarioConfig::default(),
        };
        if let Some(seed) = self.seed {
            config.plant.seed = seed;
            config.sensor.seed = seed;
            config.calibration.seed = seed;
        }
        if self.tilt_cone_deg.is_some() {
            config.controller.tilt_cone_deg = self.tilt_cone_deg;
        }
        Ok(config)
    }

    /// [`BenchOptions::scenario`] with the prediction horizon h_p set to `horizon`: the
    /// scenario whose closed loop the states of that horizon are recorded from.
    ///
    /// # Errors
    /// As [`BenchOptions::scenario`].
    pub fn scenario_at(&self, horizon: usize) -> Result<ScenarioConfig, BenchError> {
        let mut config = self.scenario()?;
        config.controller.horizon = horizon;
        Ok(config)
    }

    /// The closed loop of [`BenchOptions::scenario_at`] `horizon`, recorded for at most
    /// `--cycles` cycles ([`StateRecording::record`]).
    ///
    /// # Errors
    /// As [`BenchOptions::scenario`] and [`StateRecording::record`];
    /// [`BenchError::TooFewCycles`] for a recording of fewer than two cycles.
    pub fn record_at(&self, horizon: usize) -> Result<StateRecording, BenchError> {
        let recording = StateRecording::record(&self.scenario_at(horizon)?, self.cycles)?;
        let cycles = recording.snapshots().len();
        if cycles < 2 {
            return Err(BenchError::TooFewCycles { cycles });
        }
        Ok(recording)
    }

    /// The settings of every benchmarked solve: the recorded controller's (tolerance, iteration
    /// cap, Algorithm 2 settings) with the wall-time budget `--time-limit-ms`.
    pub fn solver_settings(
        &self,
        recording: &StateRecording,
    ) -> (SolverSettings, ModeLoopSettings) {
        let controller = recording.controller_settings();
        let budget = Duration::from_secs_f64(self.time_limit_ms * 1e-3);
        (
            controller.solver.with_time_limit(Some(budget)),
            controller.mode_loop,
        )
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Debug, Parser)]
    struct Command {
        #[command(flatten)]
        options: BenchOptions,
    }

    #[test]
    fn the_defaults_are_the_command_line_defaults() {
        let parsed = Command::try_parse_from(["bench"]).unwrap();
        assert_eq!(parsed.options, BenchOptions::default());
        assert!(parsed.options.validate().is_ok());
    }

    #[test]
    fn lists_parse_and_bad_values_are_named() {
        let parsed = Command::try_parse_from([
            "bench",
            "--horizons",
            "4,16",
            "--solvers",
            "clarabel-sqp",
            "--gradients",
            "analytic",
            "--states",
            "3",
            "--json",
            "/tmp/b.json",
        ])
        .unwrap()
        .options;
        assert_eq!(parsed.horizons, [4, 16]);
        assert_eq!(parsed.solvers, [BenchSolver::ClarabelSqp]);
        assert_eq!(parsed.gradients, [GradientKind::Analytic]);
        assert_eq!(parsed.states, 3);
        let error = Command::try_parse_from(["bench", "--solvers", "ipopt"]).unwrap_err();
        assert!(error.to_string().contains("ipopt"), "{error}");
        let bad = BenchOptions {
            horizons: vec![8, 0],
            ..BenchOptions::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("horizons"));
    }

    #[test]
    fn the_tilt_cone_option_reaches_the_scenario_and_is_checked() {
        let parsed = Command::try_parse_from(["bench", "--tilt-cone-deg", "2.5"])
            .unwrap()
            .options;
        assert_eq!(
            parsed.scenario_at(8).unwrap().controller.tilt_cone_deg,
            Some(2.5)
        );
        assert_eq!(
            BenchOptions::default()
                .scenario()
                .unwrap()
                .controller
                .tilt_cone_deg,
            None
        );
        for angle in [0.0, -1.0, 91.0, f64::NAN] {
            let bad = BenchOptions {
                tilt_cone_deg: Some(angle),
                ..BenchOptions::default()
            };
            let error = bad.validate().unwrap_err().to_string();
            assert!(error.contains("tilt-cone-deg"), "{angle}: {error}");
        }
    }
}
