//! A simulated velocity-controlled robot: the plant of the closed-loop experiment.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::scenario::{count_within, setting, shown, within};
use ppfc_ocp::PpfcError;

/// Parameters of the simulated robot (the `[plant]` section).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// Time constant τ of the first-order lag with which joint velocities track the command (s).
    /// Default 5 ms. Valid: [0, 1] s (0: no lag).
    pub time_constant: f64,
    /// Latency before a command takes effect (s), rounded to internal steps. Default 1 ms.
    /// Valid: [0, 1] s, and at most [`PlantConfig::MAX_DELAY_STEPS`] internal steps
    /// (latency · substeps / ∆t, the length of the delay line the robot allocates).
    pub latency: f64,
    /// Internal integration steps per control period. Default 10. Valid: 1..=1000 (each cycle
    /// integrates every one of them).
    pub substeps: usize,
    /// Standard deviation of the joint position measurement noise (rad). Default 2e-6 rad.
    /// Valid: [0, 0.1] rad.
    pub position_noise: f64,
    /// Seed of the measurement noise. Valid: any.
    pub seed: u64,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            time_constant: 0.005,
            latency: 0.001,
            substeps: 10,
            position_noise: 2e-6,
            seed: 1,
        }
    }
}

/// The scenario section of the plant, for error messages.
const SECTION: &str = "plant";

impl PlantConfig {
    /// Longest delay line (internal steps): one joint command per step, so 10⁵ steps are
    /// 5.6 MB for 7 joints (the default has 1; 1 s of latency at ∆t = 10 ms and 10 substeps
    /// has 1000).
    pub const MAX_DELAY_STEPS: usize = 100_000;

    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[plant]`, the bad key and its valid range.
    pub fn validate(&self) -> Result<(), PpfcError> {
        within(
            self.time_constant,
            (0.0, 1.0),
            "s",
            setting(SECTION, "time_constant"),
        )?;
        within(self.latency, (0.0, 1.0), "s", setting(SECTION, "latency"))?;
        count_within(
            self.substeps,
            1..=1000,
            "steps per control period",
            setting(SECTION, "substeps"),
        )?;
        within(
            self.position_noise,
            (0.0, 0.1),
            "rad",
            setting(SECTION, "position_noise"),
        )
    }

    /// [`PlantConfig::validate`], and that the delay line at control period `dt` (s),
    /// latency · substeps / dt internal steps, has at most [`PlantConfig::MAX_DELAY_STEPS`].
    ///
    /// # Errors
    /// As [`PlantConfig::validate`]; [`PpfcError::InvalidSetting`] naming `[plant] latency` for
    /// too long a delay line (or a `dt` that is not positive and finite).
    pub fn validate_for_period(&self, dt: f64) -> Result<(), PpfcError> {
        self.validate()?;
        let steps = self.latency * self.substeps as f64 / dt;
        if !(dt.is_finite() && dt > 0.0 && steps <= Self::MAX_DELAY_STEPS as f64) {
            return Err(setting(SECTION, "latency")(format!(
                "gives latency · substeps / dt = {} · {} / {} = {} delay steps, more than {}: \
                 must be at most {} s at this dt and substeps",
                shown(self.latency),
                self.substeps,
                shown(dt),
                shown(steps),
                Self::MAX_DELAY_STEPS,
                shown(Self::MAX_DELAY_STEPS as f64 * dt / self.substeps as f64)
            )));
        }
        Ok(())
    }
}

/// The simulated robot: joint velocities follow the (delayed) command through a first-order lag,
/// integrated at `substeps` internal steps per control period; joint positions are measured with
/// Gaussian noise. Seeded and reproducible.
///
/// # Allocation
/// At construction only.
#[derive(Debug, Clone)]
pub struct SimulatedRobot {
    config: PlantConfig,
    q: Vec<f64>,
    qdot: Vec<f64>,
    delay_line: Vec<f64>,
    delay_head: usize,
    delay_steps: usize,
    noise: Normal<f64>,
    rng: ChaCha8Rng,
}

impl SimulatedRobot {
    /// A robot at rest at `q0` (rad) controlled with period `dt` (s).
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] for an invalid configuration.
    pub fn new(config: PlantConfig, q0: &[f64], dt: f64) -> Result<Self, PpfcError> {
        config.validate_for_period(dt)?;
        let n = q0.len();
        let step = dt / config.substeps as f64;
        let delay_steps = (config.latency / step).round() as usize;
        let noise =
            Normal::new(0.0, config.position_noise).map_err(|e| PpfcError::InvalidParameter {
                field: "position_noise",
                reason: e.to_string(),
            })?;
        Ok(Self {
            config,
            q: q0.to_vec(),
            qdot: vec![0.0; n],
            delay_line: vec![0.0; n * (delay_steps + 1)],
            delay_head: 0,
            delay_steps,
            noise,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
        })
    }

    /// The true joint positions (rad).
    pub fn positions(&self) -> &[f64] {
        &self.q
    }

    /// The true joint velocities (rad/s).
    pub fn velocities(&self) -> &[f64] {
        &self.qdot
    }

    /// Writes the measured joint positions (true positions plus noise, rad) into `out`.
    pub fn measure(&mut self, out: &mut [f64]) {
        for (o, q) in out.iter_mut().zip(&self.q) {
            *o = q + self.noise.sample(&mut self.rng);
        }
    }

    /// Applies the joint velocity `command` (rad/s) for one control period `dt` (s).
    pub fn advance(&mut self, command: &[f64], dt: f64) {
        let n = self.q.len();
        let step = dt / self.config.substeps as f64;
        let blend = if self.config.time_constant > 0.0 {
            1.0 - (-step / self.config.time_constant).exp()
        } else {
            1.0
        };
        let slots = self.delay_steps + 1;
        for _ in 0..self.config.substeps {
            let write = (self.delay_head + self.delay_steps) % slots;
            self.delay_line[write * n..(write + 1) * n].copy_from_slice(command);
            let read = self.delay_head;
            for l in 0..n {
                let target = self.delay_line[read * n + l];
                let before = self.qdot[l];
                self.qdot[l] += blend * (target - before);
                self.q[l] += 0.5 * (before + self.qdot[l]) * step;
            }
            self.delay_head = (self.delay_head + 1) % slots;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_command_is_delayed_and_lagged() {
        let config = PlantConfig {
            time_constant: 0.005,
            latency: 0.002,
            substeps: 10,
            position_noise: 0.0,
            seed: 0,
        };
        let mut robot = SimulatedRobot::new(config, &[0.0], 0.01).unwrap();
        robot.advance(&[1.0], 0.01);
        // 2 ms dead time, then 8 ms of first-order rise: 1 − e^{−8/5}.
        assert!((robot.velocities()[0] - (1.0 - (-1.6f64).exp())).abs() < 1e-12);
        for _ in 0..100 {
            robot.advance(&[1.0], 0.01);
        }
        assert!((robot.velocities()[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn noise_is_seeded() {
        let config = PlantConfig::default();
        let mut a = SimulatedRobot::new(config, &[0.0; 3], 0.01).unwrap();
        let mut b = SimulatedRobot::new(config, &[0.0; 3], 0.01).unwrap();
        let (mut x, mut y) = ([0.0; 3], [0.0; 3]);
        a.measure(&mut x);
        b.measure(&mut y);
        assert_eq!(x, y);
        assert!(x.iter().all(|v| v.abs() < 1e-4 && *v != 0.0));
    }
}
