//! The nozzle-to-skin distance sensor (the Acuity AR-100 of Section V), simulated.

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::checks::invalid;
use super::surface::{ForearmSurface, MAX_RAY_RANGE};
use super::ExperimentError;
use crate::scenario::{above, within};

/// The configuration name used in error messages.
const SECTION: &str = "distance_sensor";

/// Parameters of the simulated [`DistanceSensor`] (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DistanceSensorConfig {
    /// Standard deviation of the additive Gaussian noise (m). Default 20e-6. Valid: [0, 0.01] m.
    pub noise_std: f64,
    /// Probability that a measurement is lost, in [0, 1]. Default 0.01. Valid: [0, 1].
    pub dropout_probability: f64,
    /// Largest distance measured (m), in (0, [`MAX_RAY_RANGE`]]. Default 0.05. Valid: (0, 1] m.
    pub max_range: f64,
    /// Probability that a reading is an outlier, in [0, 1]. Default 0. Valid: [0, 1].
    pub outlier_probability: f64,
    /// Error of an outlier (m, ≥ 0): the reading is off by ± this, the sign drawn at random.
    /// Default 5 mm. Valid: [0, 1] m.
    pub outlier_magnitude: f64,
    /// Seed of the noise and dropouts. Valid: any.
    pub seed: u64,
}

impl Default for DistanceSensorConfig {
    fn default() -> Self {
        Self {
            noise_std: 20e-6,
            dropout_probability: 0.01,
            max_range: 0.05,
            outlier_probability: 0.0,
            outlier_magnitude: 5e-3,
            seed: 0,
        }
    }
}

impl DistanceSensorConfig {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] naming the first bad field, its valid range and the
    /// value.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let error = |field| move |reason| invalid(SECTION, field, reason);
        within(self.noise_std, (0.0, 0.01), "m", error("noise_std"))?;
        within(
            self.dropout_probability,
            (0.0, 1.0),
            "",
            error("dropout_probability"),
        )?;
        within(
            self.outlier_probability,
            (0.0, 1.0),
            "",
            error("outlier_probability"),
        )?;
        within(
            self.outlier_magnitude,
            (0.0, 1.0),
            "m",
            error("outlier_magnitude"),
        )?;
        above(
            self.max_range,
            (0.0, MAX_RAY_RANGE),
            "m",
            error("max_range"),
        )
    }
}

/// A distance sensor fixed to the print head: it measures the distance from the nozzle to the
/// true skin along the tool axis n, with seeded Gaussian noise, random dropouts and random
/// outliers.
#[derive(Debug, Clone)]
pub struct DistanceSensor {
    config: DistanceSensorConfig,
    rng: ChaCha8Rng,
}

impl DistanceSensor {
    /// A sensor with the given configuration, its random stream seeded from `config.seed`.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] from [`DistanceSensorConfig::validate`].
    pub fn new(config: &DistanceSensorConfig) -> Result<Self, ExperimentError> {
        config.validate()?;
        Ok(Self {
            config: *config,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DistanceSensorConfig {
        &self.config
    }

    /// A measurement: [`DistanceSensor::true_distance`] plus Gaussian noise of standard deviation
    /// `noise_std` (m), or `None` on a dropout or without a surface within `max_range`; with
    /// probability `outlier_probability` the reading is off by ±`outlier_magnitude`.
    ///
    /// Every call draws one dropout decision and one noise sample, in that order, then (only when
    /// `outlier_probability` > 0, so the stream of an outlier-free sensor is unchanged) one
    /// outlier decision and one sign, whatever the geometry, so the random stream does not depend
    /// on the trajectory.
    pub fn measure(
        &mut self,
        surface: &ForearmSurface,
        nozzle: &Vector3<f64>,
        axis: &Vector3<f64>,
    ) -> Option<f64> {
        let dropout = self.rng.random_bool(self.config.dropout_probability);
        let noise: f64 = self.rng.sample(StandardNormal);
        let outlier = if self.config.outlier_probability > 0.0 {
            let hit = self.rng.random_bool(self.config.outlier_probability);
            let sign = if self.rng.random_bool(0.5) { 1.0 } else { -1.0 };
            if hit {
                sign * self.config.outlier_magnitude
            } else {
                0.0
            }
        } else {
            0.0
        };
        if dropout {
            return None;
        }
        self.true_distance(surface, nozzle, axis)
            .map(|d| d + noise * self.config.noise_std + outlier)
    }

    /// The exact signed distance (m) from `nozzle` (m, base frame) to `surface` along the tool
    /// axis `axis` (base frame, normalised here; pointing into the surface): the ray–surface
    /// intersection from the nozzle along +n when the nozzle is outside the skin, and minus the
    /// distance back along −n to the surface when the nozzle is inside it. `None` without a hit
    /// within `max_range`, or for a zero or non-finite axis or nozzle.
    pub fn true_distance(
        &self,
        surface: &ForearmSurface,
        nozzle: &Vector3<f64>,
        axis: &Vector3<f64>,
    ) -> Option<f64> {
        let range = self.config.max_range;
        if surface.implicit(nozzle) < 0.0 {
            surface
                .ray_distance_within(nozzle, &-axis, range)
                .map(|t| -t)
        } else {
            surface.ray_distance_within(nozzle, axis, range)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::surface::SurfaceConfig;

    fn surface() -> ForearmSurface {
        ForearmSurface::new(&SurfaceConfig::default()).unwrap()
    }

    #[test]
    fn true_distance_is_signed_along_the_tool_axis() {
        let s = surface();
        let sensor = DistanceSensor::new(&DistanceSensorConfig::default()).unwrap();
        for (a, arc) in [(0.0, 0.0), (0.01, -0.005), (-0.015, 0.012)] {
            let p = s.point(a, arc);
            let n = -s.outward_normal(a, arc).into_inner();
            for h in [0.8e-3, 3e-3, -1e-3] {
                let d = sensor.true_distance(&s, &(p - n * h), &n).unwrap();
                assert!((d - h).abs() < 1e-11, "{d} vs {h}");
            }
            // The axis is normalised.
            let d = sensor
                .true_distance(&s, &(p - n * 1e-3), &(n * 7.0))
                .unwrap();
            assert!((d - 1e-3).abs() < 1e-11);
        }
        let top = s.point(0.0, 0.0);
        let n = -Vector3::z();
        assert_eq!(
            sensor.true_distance(&s, &(top + Vector3::z() * 0.06), &n),
            None
        );
        assert_eq!(
            sensor.true_distance(&s, &(top + Vector3::z() * 0.01), &Vector3::zeros()),
            None
        );
        assert_eq!(
            sensor.true_distance(&s, &(top + Vector3::z() * 0.01), &-n),
            None
        );
    }

    #[test]
    fn measurements_have_the_configured_noise_and_dropouts() {
        let s = surface();
        let config = DistanceSensorConfig {
            seed: 9,
            ..Default::default()
        };
        let mut sensor = DistanceSensor::new(&config).unwrap();
        let nozzle = s.point(0.0, 0.0) + Vector3::z() * 0.8e-3;
        let axis = -Vector3::z();
        let count = 4000;
        let values: Vec<f64> = (0..count)
            .filter_map(|_| sensor.measure(&s, &nozzle, &axis))
            .collect();
        let dropped = count - values.len();
        // Binomial(4000, 0.01): mean 40, std 6.3.
        assert!((15..=65).contains(&dropped), "{dropped} dropouts");
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let std =
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64).sqrt();
        assert!((mean - 0.8e-3).abs() < 4.0 * 20e-6 / (values.len() as f64).sqrt());
        assert!((std / 20e-6 - 1.0).abs() < 0.06, "std {std}");
        // Same seed, same stream.
        let mut again = DistanceSensor::new(&config).unwrap();
        let replay: Vec<f64> = (0..count)
            .filter_map(|_| again.measure(&s, &nozzle, &axis))
            .collect();
        assert_eq!(values, replay);
    }

    #[test]
    fn outliers_have_the_configured_rate_and_size() {
        let s = surface();
        let config = DistanceSensorConfig {
            noise_std: 0.0,
            dropout_probability: 0.0,
            outlier_probability: 0.1,
            outlier_magnitude: 4e-3,
            seed: 3,
            ..Default::default()
        };
        let mut sensor = DistanceSensor::new(&config).unwrap();
        let nozzle = s.point(0.0, 0.0) + Vector3::z() * 0.8e-3;
        let axis = -Vector3::z();
        let truth = sensor.true_distance(&s, &nozzle, &axis).unwrap();
        let errors: Vec<f64> = (0..2000)
            .map(|_| sensor.measure(&s, &nozzle, &axis).unwrap() - truth)
            .collect();
        let outliers = errors.iter().filter(|e| e.abs() > 1e-9).count();
        // Binomial(2000, 0.1): mean 200, std 13.4.
        assert!((150..=250).contains(&outliers), "{outliers} outliers");
        assert!(errors
            .iter()
            .all(|e| e.abs() < 1e-12 || (e.abs() - 4e-3).abs() < 1e-12));
        assert!(errors.iter().any(|e| *e > 0.0) && errors.iter().any(|e| *e < 0.0));
    }

    #[test]
    fn a_noiseless_sensor_measures_the_true_distance() {
        let s = surface();
        let mut sensor = DistanceSensor::new(&DistanceSensorConfig {
            noise_std: 0.0,
            dropout_probability: 0.0,
            ..Default::default()
        })
        .unwrap();
        let nozzle = s.point(0.005, 0.003) + Vector3::new(0.0001, 0.0, 0.002);
        let axis = Vector3::new(0.05, -0.02, -1.0);
        let truth = sensor.true_distance(&s, &nozzle, &axis);
        assert!(truth.is_some());
        assert_eq!(sensor.measure(&s, &nozzle, &axis), truth);
    }

    #[test]
    fn bad_fields_are_named_and_serde_round_trips() {
        let field = |c: DistanceSensorConfig| match DistanceSensor::new(&c) {
            Err(ExperimentError::InvalidParameter { field, .. }) => field,
            other => panic!("expected an invalid parameter, got {other:?}"),
        };
        let d = DistanceSensorConfig::default();
        assert_eq!(
            field(DistanceSensorConfig {
                noise_std: -1.0,
                ..d
            }),
            "noise_std"
        );
        assert_eq!(
            field(DistanceSensorConfig {
                dropout_probability: 1.5,
                ..d
            }),
            "dropout_probability"
        );
        assert_eq!(
            field(DistanceSensorConfig {
                outlier_probability: -0.1,
                ..d
            }),
            "outlier_probability"
        );
        assert_eq!(
            field(DistanceSensorConfig {
                outlier_magnitude: f64::INFINITY,
                ..d
            }),
            "outlier_magnitude"
        );
        assert_eq!(
            field(DistanceSensorConfig {
                max_range: 0.0,
                ..d
            }),
            "max_range"
        );
        assert_eq!(
            field(DistanceSensorConfig {
                max_range: f64::NAN,
                ..d
            }),
            "max_range"
        );
        let text = toml::to_string(&d).unwrap();
        assert_eq!(toml::from_str::<DistanceSensorConfig>(&text).unwrap(), d);
    }
}
