//! The camera-to-base calibration error: a seeded random rigid transform of given magnitudes.

use std::f64::consts::{PI, TAU};

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::checks::invalid;
use super::ExperimentError;
use crate::scenario::within;
use ppfc_ocp::DesiredPath;

/// The configuration name used in error messages.
const SECTION: &str = "calibration";

/// The error of the camera-to-base calibration, as the rigid transform (base frame) that maps
/// the true surface onto the camera's estimate of it: a rotation by exactly `rotation` about a
/// random axis through `pivot`, then a translation by exactly `translation` in a random
/// direction. The pivot therefore moves by exactly `translation`; with the pivot at the base
/// origin the transform's translation part has exactly that norm. Axis and direction are
/// uniform on the sphere, drawn from `seed`.
///
/// The controller is handed the path generated on the estimate (the true path moved by this
/// transform, [`apply_to_path`]); the distance sensor sees the true surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CalibrationError {
    /// Translation magnitude (m). Default 2e-3 (the ≈ 2 mm of Section V). Valid: [0, 0.1] m (a
    /// camera calibration off by more is no calibration).
    pub translation: f64,
    /// Rotation angle (rad), in [0, π]. Default 1° = π/180. Valid: [0, π] rad.
    pub rotation: f64,
    /// Centre of the rotation (m, base frame). Default (0.45, 0, 0.24), the top of the default
    /// forearm, so that the error at the skin is ≈ `translation`, not amplified by the lever arm
    /// from the base. Valid: each component in [−10, 10] m.
    #[serde(deserialize_with = "crate::exact_array::numbers")]
    pub pivot: [f64; 3],
    /// Seed of the random axis and direction. Valid: any.
    pub seed: u64,
}

impl Default for CalibrationError {
    fn default() -> Self {
        Self {
            translation: 2e-3,
            rotation: PI / 180.0,
            pivot: [0.45, 0.0, 0.24],
            seed: 0,
        }
    }
}

impl CalibrationError {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] naming the first bad field, its valid range and the
    /// value.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let error = |field| move |reason| invalid(SECTION, field, reason);
        within(self.translation, (0.0, 0.1), "m", error("translation"))?;
        within(self.rotation, (0.0, PI), "rad", error("rotation"))?;
        for v in self.pivot {
            within(v, (-10.0, 10.0), "m", error("pivot"))?;
        }
        Ok(())
    }

    /// The transform (base frame → base frame, m) from the true surface to the camera's estimate.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] from [`CalibrationError::validate`].
    pub fn transform(&self) -> Result<Isometry3<f64>, ExperimentError> {
        self.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let direction = random_unit(&mut rng);
        let axis = Unit::new_unchecked(random_unit(&mut rng));
        let rotation = UnitQuaternion::from_axis_angle(&axis, self.rotation);
        let pivot = Vector3::from(self.pivot);
        let shift = pivot - rotation * pivot + direction * self.translation;
        Ok(Isometry3::from_parts(Translation3::from(shift), rotation))
    }
}

/// The path `path` moved rigidly by `transform` (base frame): points transformed, normals
/// rotated.
///
/// # Errors
/// [`ExperimentError::Path`] if the transform is not finite (a rigid motion of a valid path is
/// otherwise valid).
pub fn apply_to_path(
    path: &DesiredPath,
    transform: &Isometry3<f64>,
) -> Result<DesiredPath, ExperimentError> {
    let points = path
        .points()
        .iter()
        .map(|p| transform.transform_point(&Point3::from(*p)).coords)
        .collect();
    let normals = path
        .normals()
        .iter()
        .map(|n| transform.rotation * n)
        .collect();
    Ok(DesiredPath::new(points, normals)?)
}

/// A unit vector uniform on the sphere: z uniform in [−1, 1], azimuth uniform in [0, 2π).
fn random_unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    let z: f64 = rng.random_range(-1.0..=1.0);
    let azimuth: f64 = rng.random_range(0.0..TAU);
    let planar = (1.0 - z * z).max(0.0).sqrt();
    Vector3::new(planar * azimuth.cos(), planar * azimuth.sin(), z).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_transform_has_exactly_the_requested_magnitudes() {
        for seed in 0..20 {
            let error = CalibrationError {
                seed,
                ..Default::default()
            };
            let t = error.transform().unwrap();
            assert!((t.rotation.angle() - PI / 180.0).abs() < 1e-15);
            let pivot = Point3::from(Vector3::from(error.pivot));
            let moved = (t.transform_point(&pivot) - pivot).norm();
            assert!((moved - 2e-3).abs() < 1e-15, "{moved}");
            let at_origin = CalibrationError {
                pivot: [0.0; 3],
                ..error
            }
            .transform()
            .unwrap();
            assert!((at_origin.translation.vector.norm() - 2e-3).abs() < 1e-18);
            assert!((at_origin.rotation.angle() - PI / 180.0).abs() < 1e-15);
        }
        let a = CalibrationError::default().transform().unwrap();
        let b = CalibrationError::default().transform().unwrap();
        let c = CalibrationError {
            seed: 1,
            ..Default::default()
        }
        .transform()
        .unwrap();
        assert_eq!(a, b);
        assert!((a.translation.vector - c.translation.vector).norm() > 1e-4);
    }

    #[test]
    fn random_directions_cover_the_sphere() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let count = 4000;
        let mean: Vector3<f64> = (0..count)
            .map(|_| random_unit(&mut rng))
            .sum::<Vector3<f64>>()
            / count as f64;
        // The mean of a uniform sample on the sphere is 0 (std of each coordinate 1/√(3N)).
        assert!(mean.norm() < 4.0 / (3.0 * count as f64).sqrt());
    }

    #[test]
    fn paths_move_rigidly() {
        let points: Vec<_> = (0..10)
            .map(|i| Vector3::new(0.45, 1e-3 * i as f64, 0.24 + 1e-5 * (i * i) as f64))
            .collect();
        let normals: Vec<_> = (0..10)
            .map(|i| Vector3::new(0.05 * i as f64, 0.0, -1.0).normalize())
            .collect();
        let path = DesiredPath::new(points, normals).unwrap();
        let t = CalibrationError::default().transform().unwrap();
        let moved = apply_to_path(&path, &t).unwrap();
        for (k, (p, n)) in moved.points().iter().zip(moved.normals()).enumerate() {
            let p0 = path.points()[k];
            assert!((p - t.transform_point(&Point3::from(p0)).coords).norm() < 1e-16);
            assert!((n - t.rotation * path.normals()[k]).norm() < 1e-15);
        }
        assert!((moved.length() - path.length()).abs() < 1e-15);
        let bad = Isometry3::translation(f64::NAN, 0.0, 0.0);
        assert!(matches!(
            apply_to_path(&path, &bad),
            Err(ExperimentError::Path(_))
        ));
    }

    #[test]
    fn bad_fields_are_named_and_serde_round_trips() {
        let field = |e: CalibrationError| match e.transform() {
            Err(ExperimentError::InvalidParameter { field, .. }) => field,
            other => panic!("expected an invalid parameter, got {other:?}"),
        };
        let d = CalibrationError::default();
        assert_eq!(
            field(CalibrationError {
                translation: -1.0,
                ..d
            }),
            "translation"
        );
        assert_eq!(field(CalibrationError { rotation: 4.0, ..d }), "rotation");
        assert_eq!(
            field(CalibrationError {
                rotation: f64::NAN,
                ..d
            }),
            "rotation"
        );
        assert_eq!(
            field(CalibrationError {
                pivot: [f64::NAN, 0.0, 0.0],
                ..d
            }),
            "pivot"
        );
        let text = toml::to_string(&d).unwrap();
        assert_eq!(toml::from_str::<CalibrationError>(&text).unwrap(), d);
    }
}
