//! The simulated skin: a forearm-like cylinder with a gentle Gaussian bump.

use nalgebra::{
    Isometry3, Matrix3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};
use serde::{Deserialize, Serialize};

use super::checks::{check_finite, invalid};
use super::ExperimentError;
use crate::scenario::within;
use ppfc_control::SkinModel;

/// Range (m) searched by [`ForearmSurface::ray_distance`].
pub const DEFAULT_RAY_RANGE: f64 = 0.1;

/// Largest range (m) [`ForearmSurface::ray_distance_within`] searches; longer ranges are clamped.
pub const MAX_RAY_RANGE: f64 = 1.0;

/// Step (m) of the ray march inside the shell where the bump lives. Two crossings closer
/// than this (a ray grazing the surface) may be missed.
const RAY_STEP: f64 = 5e-5;

/// Width (m) of the final bracket of a ray–surface intersection.
const RAY_TOLERANCE: f64 = 1e-12;

/// The configuration name used in error messages.
const SECTION: &str = "surface";

/// Parameters of the simulated forearm ([`ForearmSurface`]), SI units, base frame.
///
/// The surface is the cylinder of radius R about the axis through `axis_origin` along
/// `axis_direction`, with a Gaussian bump added to the radius:
/// r(a, s) = R + b·exp(−((a − a_b)² + (s − s_b)²) / (2σ²)), in the surface coordinates
/// a (axial, m, from `axis_origin` along the axis) and s = R·φ (arc, m), φ being the angle about
/// the axis measured from the top, the projection of the base +z on the plane normal to the axis.
/// The angle is taken in (−π, π], so the surface has a seam at the bottom (s = ±πR): keep the
/// bump several σ away from it (the default bump is 15σ away).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfaceConfig {
    /// Cylinder radius R (m). Default 0.040. Valid: [1e-3, 1] m (a finger to a torso).
    pub radius: f64,
    /// A point of the cylinder's axis (m, base frame), the origin of a. Default (0.45, 0, 0.20).
    /// Valid: each component in [−10, 10] m.
    #[serde(deserialize_with = "crate::exact_array::numbers")]
    pub axis_origin: [f64; 3],
    /// Direction of the axis (base frame, normalised on use; must not be vertical). Default +y.
    /// Valid: finite components, a non-zero finite length, not within 1e-6 of vertical.
    #[serde(deserialize_with = "crate::exact_array::numbers")]
    pub axis_direction: [f64; 3],
    /// Bump height b (m), added to the radius; negative for a dent (> −R). Default 0.004.
    /// Valid: [−0.1, 0.1] m and > −R.
    pub bump_height: f64,
    /// Bump width σ (m). Default 0.008. Valid: [1e-4, 1] m.
    pub bump_width: f64,
    /// Bump centre (a_b, s_b) in surface coordinates (m). Default (0, 0), the top of the patch.
    /// Valid: each coordinate in [−10, 10] m.
    #[serde(deserialize_with = "crate::exact_array::numbers")]
    pub bump_centre: [f64; 2],
}

impl Default for SurfaceConfig {
    fn default() -> Self {
        Self {
            radius: 0.040,
            axis_origin: [0.45, 0.0, 0.20],
            axis_direction: [0.0, 1.0, 0.0],
            bump_height: 0.004,
            bump_width: 0.008,
            bump_centre: [0.0, 0.0],
        }
    }
}

impl SurfaceConfig {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] naming the first bad field, its valid range and the
    /// value.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let error = |field| move |reason| invalid(SECTION, field, reason);
        within(self.radius, (1e-3, 1.0), "m", error("radius"))?;
        for v in self.axis_origin {
            within(v, (-10.0, 10.0), "m", error("axis_origin"))?;
        }
        check_finite(SECTION, "axis_direction", &self.axis_direction)?;
        let axis = Vector3::from(self.axis_direction);
        let norm = axis.norm();
        if !norm.is_finite() || norm <= 1e-9 {
            return Err(invalid(
                SECTION,
                "axis_direction",
                format!("must be a non-zero vector of finite length, got {norm:e}"),
            ));
        }
        if (axis / norm).z.abs() > 1.0 - 1e-6 {
            return Err(invalid(
                SECTION,
                "axis_direction",
                "must not be vertical: the arc coordinate is measured from the base +z".into(),
            ));
        }
        within(self.bump_height, (-0.1, 0.1), "m", error("bump_height"))?;
        if self.bump_height <= -self.radius {
            return Err(invalid(
                SECTION,
                "bump_height",
                format!(
                    "must be > −radius = {} m, got {} m",
                    -self.radius, self.bump_height
                ),
            ));
        }
        within(self.bump_width, (1e-4, 1.0), "m", error("bump_width"))?;
        for v in self.bump_centre {
            within(v, (-10.0, 10.0), "m", error("bump_centre"))?;
        }
        Ok(())
    }
}

/// A smooth skin-like patch: a cylinder (the forearm) with a Gaussian bump, placed rigidly in
/// the robot base frame (see [`SurfaceConfig`] for the geometry).
///
/// The surface frame has its origin on the axis, y along the axis and z towards φ = 0 (the top);
/// in it, the point of coordinates (a, s) is (r sin φ, a, r cos φ) with φ = s/R. Every method
/// takes and returns base-frame quantities (m) and holds for any pose of the surface frame, so
/// [`ForearmSurface::transformed`] gives the camera's estimate of the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForearmSurface {
    frame: Isometry3<f64>,
    radius: f64,
    bump_height: f64,
    bump_width: f64,
    bump_centre: [f64; 2],
}

impl ForearmSurface {
    /// Builds the surface from `config` (validated here).
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] from [`SurfaceConfig::validate`].
    pub fn new(config: &SurfaceConfig) -> Result<Self, ExperimentError> {
        config.validate()?;
        let y = Vector3::from(config.axis_direction).normalize();
        let z = (Vector3::z() - y * y.z).normalize();
        let x = y.cross(&z);
        let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        Ok(Self {
            frame: Isometry3::from_parts(
                Translation3::from(Vector3::from(config.axis_origin)),
                UnitQuaternion::from_rotation_matrix(&rotation),
            ),
            radius: config.radius,
            bump_height: config.bump_height,
            bump_width: config.bump_width,
            bump_centre: config.bump_centre,
        })
    }

    /// The pose of the surface frame in the base frame (maps surface-frame points, m, to the base
    /// frame).
    pub fn frame(&self) -> &Isometry3<f64> {
        &self.frame
    }

    /// The nominal cylinder radius R (m), the scale of the arc coordinate s = R·φ.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The same surface moved rigidly by `motion` (a base-frame transform): its frame becomes
    /// `motion · frame`, so `transformed(m).point(a, s) = m · point(a, s)`.
    pub fn transformed(&self, motion: &Isometry3<f64>) -> Self {
        Self {
            frame: motion * self.frame,
            ..*self
        }
    }

    /// The local radius r(a, s) (m) at surface coordinates a, s (m).
    pub fn local_radius(&self, a: f64, s: f64) -> f64 {
        self.radius + self.bump_height * self.bump(a, s)
    }

    /// The surface point (m, base frame) at surface coordinates a (axial, m) and s (arc, m).
    pub fn point(&self, a: f64, s: f64) -> Vector3<f64> {
        let r = self.local_radius(a, s);
        let (sin, cos) = (s / self.radius).sin_cos();
        self.frame
            .transform_point(&Point3::new(r * sin, a, r * cos))
            .coords
    }

    /// The outward unit normal (base frame) at surface coordinates a, s (m), from the partial
    /// derivatives: ∂P/∂s × ∂P/∂a = (r/R) u − r_s t − (r/R) r_a y, with u the radial direction,
    /// t = ∂u/∂φ and y the axis.
    pub fn outward_normal(&self, a: f64, s: f64) -> Unit<Vector3<f64>> {
        Unit::new_normalize(self.frame.rotation * self.local_cross(a, s))
    }

    /// The outward unit normal (base frame) at the surface point radially below or above the
    /// base-frame point `p` (m), the direction that takes a nozzle at `p` away from the skin
    /// whether it is outside or inside it. `None` for a non-finite `p`.
    pub fn outward_normal_near(&self, p: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
        if !p.iter().all(|v| v.is_finite()) {
            return None;
        }
        let (a, s) = self.coordinates(p);
        Some(self.outward_normal(a, s))
    }

    /// The area element ‖∂P/∂a × ∂P/∂s‖ (m² of surface per m² of (a, s)) at a, s (m); 1 on the
    /// bare cylinder.
    pub fn area_element(&self, a: f64, s: f64) -> f64 {
        self.local_cross(a, s).norm()
    }

    /// ∂P/∂s × ∂P/∂a in the surface frame (dimensionless), pointing outwards.
    fn local_cross(&self, a: f64, s: f64) -> Vector3<f64> {
        let g = self.bump(a, s);
        let r = self.radius + self.bump_height * g;
        let scale = -self.bump_height * g / (self.bump_width * self.bump_width);
        let r_a = scale * (a - self.bump_centre[0]);
        let r_s = scale * (s - self.bump_centre[1]);
        let (sin, cos) = (s / self.radius).sin_cos();
        let ratio = r / self.radius;
        let radial = Vector3::new(sin, 0.0, cos);
        let tangent = Vector3::new(cos, 0.0, -sin);
        radial * ratio - tangent * r_s - Vector3::y() * (ratio * r_a)
    }

    /// The surface coordinates (a, s) (m) of the base-frame point `p` (m): the axial coordinate of
    /// p and the arc coordinate s = R·φ of its angle about the axis, φ ∈ (−π, π]. For a point on
    /// the surface, `point(a, s)` gives `p` back; a point off the surface is projected radially.
    pub fn coordinates(&self, p: &Vector3<f64>) -> (f64, f64) {
        let q = self.frame.inverse_transform_point(&Point3::from(*p));
        (q.y, self.radius * q.x.atan2(q.z))
    }

    /// The implicit function F(p) = ρ(p) − r(a(p), s(p)) (m) at the base-frame point `p` (m), with
    /// ρ the distance to the axis: negative inside the forearm, zero on the surface, positive
    /// outside; ≈ the distance to the surface along the radial direction.
    pub fn implicit(&self, p: &Vector3<f64>) -> f64 {
        let q = self.frame.inverse_transform_point(&Point3::from(*p));
        let s = self.radius * q.x.atan2(q.z);
        q.x.hypot(q.z) - self.local_radius(q.y, s)
    }

    /// The distance t ≥ 0 (m) along the ray from `origin` (m, base frame) in `direction` (base
    /// frame, normalised here) to its first intersection with the surface, searched up to
    /// [`DEFAULT_RAY_RANGE`]; see [`ForearmSurface::ray_distance_within`].
    pub fn ray_distance(&self, origin: &Vector3<f64>, direction: &Vector3<f64>) -> Option<f64> {
        self.ray_distance_within(origin, direction, DEFAULT_RAY_RANGE)
    }

    /// The distance t ∈ [0, `max_range`] (m) along the ray from `origin` (m, base frame) in
    /// `direction` (base frame, any length, normalised here) to its first intersection with the
    /// surface, from inside or outside; 0 for an origin on the surface (|F| ≤ 1e-12 m). `None`
    /// without a hit within range, for a zero or non-finite direction, a non-finite origin or a
    /// negative or NaN range. `max_range` is clamped to [`MAX_RAY_RANGE`].
    ///
    /// The ray is marched with steps that cannot skip a sign change of F: away from the shell
    /// R + min(b, 0) ≤ ρ ≤ R + max(b, 0), a step of |F| − |b| keeps F's sign (ρ is 1-Lipschitz
    /// and r varies by at most |b|); inside the shell the step is 50 µm, so only a ray grazing
    /// the surface (two crossings closer than that) can be missed. The bracketed crossing is then
    /// bisected to 1e-12 m.
    pub fn ray_distance_within(
        &self,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_range: f64,
    ) -> Option<f64> {
        let norm = direction.norm();
        let usable = norm.is_finite() && norm > 0.0 && max_range >= 0.0;
        if !usable || !origin.iter().all(|v| v.is_finite()) {
            return None;
        }
        let max_range = max_range.min(MAX_RAY_RANGE);
        let direction = direction / norm;
        let f = |t: f64| self.implicit(&(origin + direction * t));
        let shell = self.bump_height.abs();
        let (mut t0, mut f0) = (0.0, f(0.0));
        if f0.abs() <= RAY_TOLERANCE {
            return Some(0.0);
        }
        while t0 < max_range {
            let t1 = (t0 + (f0.abs() - shell).max(RAY_STEP)).min(max_range);
            let f1 = f(t1);
            if f1 == 0.0 {
                return Some(t1);
            }
            if (f1 > 0.0) != (f0 > 0.0) {
                return Some(bisect(f, t0, t1, f0));
            }
            (t0, f0) = (t1, f1);
        }
        None
    }

    /// The Gaussian exp(−((a − a_b)² + (s − s_b)²) / (2σ²)) of the bump (dimensionless).
    fn bump(&self, a: f64, s: f64) -> f64 {
        let da = a - self.bump_centre[0];
        let ds = s - self.bump_centre[1];
        (-(da * da + ds * ds) / (2.0 * self.bump_width * self.bump_width)).exp()
    }
}

/// The skin model of the simulated experiment: the clearance is the implicit function (≈ the
/// radial distance to the skin, m) and the normal the outward one under the point.
impl SkinModel for ForearmSurface {
    fn clearance(&self, p: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
        let clearance = self.implicit(p);
        let outward = self.outward_normal_near(p)?;
        clearance
            .is_finite()
            .then(|| (clearance, outward.into_inner()))
    }
}

/// Bisection of the sign change of `f` on [lo, hi] (`f_lo` = f(lo)) down to [`RAY_TOLERANCE`].
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, mut f_lo: f64) -> f64 {
    while hi - lo > RAY_TOLERANCE {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let f_mid = f(mid);
        if f_mid == 0.0 {
            return mid;
        }
        if (f_mid > 0.0) == (f_lo > 0.0) {
            (lo, f_lo) = (mid, f_mid);
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_kinematics::{Chain, PANDA_READY};
    use nalgebra::{DMatrix, DVector};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn surface() -> ForearmSurface {
        ForearmSurface::new(&SurfaceConfig::default()).unwrap()
    }

    fn camera_motion() -> Isometry3<f64> {
        Isometry3::new(
            Vector3::new(0.002, -0.001, 0.0015),
            Vector3::new(0.01, -0.02, 0.015),
        )
    }

    #[test]
    fn defaults_put_the_top_at_0_24_m_plus_the_bump() {
        let s = surface();
        assert!((s.point(0.0, 0.0) - Vector3::new(0.45, 0.0, 0.244)).norm() < 1e-15);
        assert!((s.outward_normal(0.0, 0.0).into_inner() - Vector3::z()).norm() < 1e-15);
        // Axial along +y; positive s towards +x.
        let far = s.point(0.1, 0.0);
        assert!((far - Vector3::new(0.45, 0.1, 0.24)).norm() < 1e-15);
        assert!(s.point(0.0, 0.05).x > 0.45);
    }

    #[test]
    fn analytic_normal_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let moved = surface().transformed(&camera_motion());
        let tilted = ForearmSurface::new(&SurfaceConfig {
            axis_direction: [0.3, 1.0, 0.2],
            bump_centre: [0.003, -0.004],
            ..Default::default()
        })
        .unwrap();
        let h = 1e-6;
        for s in [surface(), moved, tilted] {
            for _ in 0..200 {
                let a = rng.random_range(-0.03..0.03);
                let arc = rng.random_range(-0.05..0.05);
                let d_a = (s.point(a + h, arc) - s.point(a - h, arc)) / (2.0 * h);
                let d_s = (s.point(a, arc + h) - s.point(a, arc - h)) / (2.0 * h);
                let fd = d_s.cross(&d_a).normalize();
                let n = s.outward_normal(a, arc);
                assert!((n.into_inner() - fd).norm() < 1e-8, "{n:?} vs {fd:?}");
                // Outward: F increases along n.
                let p = s.point(a, arc);
                assert!(s.implicit(&(p + n.into_inner() * 1e-5)) > 0.0);
            }
        }
    }

    #[test]
    fn coordinates_invert_point_and_points_lie_on_the_surface() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for s in [surface(), surface().transformed(&camera_motion())] {
            for _ in 0..200 {
                let a = rng.random_range(-0.05..0.05);
                let arc = rng.random_range(-0.1..0.1);
                let p = s.point(a, arc);
                let (a2, arc2) = s.coordinates(&p);
                assert!((a - a2).abs() < 1e-15 && (arc - arc2).abs() < 1e-15);
                assert!(s.implicit(&p).abs() < 1e-15);
            }
        }
    }

    /// First intersection of the ray with the bare cylinder of radius R about the axis through
    /// c along +y, by the quadratic formula.
    fn cylinder_hit(c: &Vector3<f64>, r: f64, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<f64> {
        let (ox, oz) = (o.x - c.x, o.z - c.z);
        let qa = d.x * d.x + d.z * d.z;
        let qb = 2.0 * (ox * d.x + oz * d.z);
        let qc = ox * ox + oz * oz - r * r;
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)]
            .into_iter()
            .find(|t| *t >= 0.0)
    }

    #[test]
    fn ray_distance_matches_the_exact_cylinder_intersection() {
        let config = SurfaceConfig {
            bump_height: 0.0,
            ..Default::default()
        };
        let s = ForearmSurface::new(&config).unwrap();
        let centre = Vector3::from(config.axis_origin);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut hits = 0;
        for _ in 0..300 {
            let target = s.point(rng.random_range(-0.02..0.02), rng.random_range(-0.04..0.04));
            let origin = target
                + Vector3::new(
                    rng.random_range(-0.02..0.02),
                    rng.random_range(-0.02..0.02),
                    rng.random_range(0.0..0.04),
                );
            let direction = target - origin
                + Vector3::new(
                    rng.random_range(-0.003..0.003),
                    rng.random_range(-0.003..0.003),
                    rng.random_range(-0.003..0.003),
                );
            let exact = cylinder_hit(&centre, config.radius, &origin, &direction.normalize())
                .filter(|t| *t <= DEFAULT_RAY_RANGE);
            let found = s.ray_distance(&origin, &direction);
            match (exact, found) {
                (Some(e), Some(f)) => {
                    assert!((e - f).abs() < 2e-12, "exact {e}, found {f}");
                    hits += 1;
                }
                (None, None) => {}
                other => panic!("exact and marched disagree: {other:?}"),
            }
        }
        assert!(hits > 250);
        // From inside, the ray exits through the surface.
        let inside = Vector3::new(0.45, 0.0, 0.21);
        let up = s.ray_distance(&inside, &Vector3::z()).unwrap();
        assert!((up - 0.03).abs() < 1e-12);
    }

    #[test]
    fn ray_hits_lie_on_the_bumpy_and_the_moved_surface_and_are_the_first() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for s in [surface(), surface().transformed(&camera_motion())] {
            for _ in 0..100 {
                let a = rng.random_range(-0.02..0.02);
                let arc = rng.random_range(-0.015..0.015);
                let p = s.point(a, arc);
                let n = s.outward_normal(a, arc).into_inner();
                let height = rng.random_range(1e-4..0.02);
                let tilt = Vector3::new(
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-0.3..0.3),
                );
                let origin = p + n * height;
                let direction = (-n + tilt).normalize();
                let t = s.ray_distance(&origin, &direction).unwrap();
                assert!(s.implicit(&(origin + direction * t)).abs() < 1e-11);
                // No crossing before t.
                for i in 0..200 {
                    let before = origin + direction * (t * i as f64 / 200.0);
                    assert!(s.implicit(&before) > 0.0);
                }
                // The hit is within the tilt's reach of the nominal target.
                assert!((origin + direction * t - p).norm() < 0.02);
            }
        }
    }

    #[test]
    fn degenerate_rays_and_misses_give_none() {
        let s = surface();
        let above = Vector3::new(0.45, 0.0, 0.30);
        assert_eq!(s.ray_distance(&above, &Vector3::zeros()), None);
        assert_eq!(
            s.ray_distance(&above, &Vector3::new(f64::NAN, 0.0, -1.0)),
            None
        );
        assert_eq!(s.ray_distance(&above, &Vector3::z()), None);
        assert_eq!(s.ray_distance_within(&above, &-Vector3::z(), 0.01), None);
        assert_eq!(
            s.ray_distance_within(&above, &-Vector3::z(), f64::NAN),
            None
        );
        let t = s.ray_distance_within(&above, &-Vector3::z(), 0.1).unwrap();
        assert!((t - 0.056).abs() < 1e-12);
        let on = s.point(0.0, 0.0);
        assert_eq!(s.ray_distance(&on, &-Vector3::z()), Some(0.0));
    }

    #[test]
    fn validation_names_the_bad_field_and_serde_round_trips() {
        let field = |config: SurfaceConfig| match config.validate() {
            Err(ExperimentError::InvalidParameter { field, .. }) => field,
            other => panic!("expected an invalid parameter, got {other:?}"),
        };
        let d = SurfaceConfig::default();
        assert!(d.validate().is_ok());
        assert_eq!(field(SurfaceConfig { radius: 0.0, ..d }), "radius");
        assert_eq!(
            field(SurfaceConfig {
                axis_direction: [0.0, 0.0, 2.0],
                ..d
            }),
            "axis_direction"
        );
        assert_eq!(
            field(SurfaceConfig {
                axis_direction: [0.0; 3],
                ..d
            }),
            "axis_direction"
        );
        assert_eq!(
            field(SurfaceConfig {
                bump_height: -0.05,
                ..d
            }),
            "bump_height"
        );
        assert_eq!(
            field(SurfaceConfig {
                bump_width: f64::NAN,
                ..d
            }),
            "bump_width"
        );
        assert_eq!(
            field(SurfaceConfig {
                axis_origin: [0.0, f64::INFINITY, 0.0],
                ..d
            }),
            "axis_origin"
        );
        assert!(ForearmSurface::new(&SurfaceConfig { radius: -1.0, ..d }).is_err());
        let text = toml::to_string(&d).unwrap();
        assert_eq!(toml::from_str::<SurfaceConfig>(&text).unwrap(), d);
        let partial: SurfaceConfig = toml::from_str("radius = 0.05").unwrap();
        assert_eq!(partial, SurfaceConfig { radius: 0.05, ..d });
        assert!(toml::from_str::<SurfaceConfig>("radiu = 0.05").is_err());
    }

    /// Damped least squares on position and tool axis; returns the final errors (m, rad) and
    /// whether every joint stayed within its limits.
    fn reach(chain: &Chain, target: &Vector3<f64>, axis: &Vector3<f64>) -> (f64, f64, bool) {
        let mut ws = chain.workspace();
        let limits = chain.limits();
        let mut q = PANDA_READY.to_vec();
        for _ in 0..300 {
            chain.update(&q, &mut ws).unwrap();
            let ep = target - ws.position();
            let eo = ws.tool_axis().cross(axis);
            let task = DVector::from_iterator(6, ep.iter().chain(eo.iter()).copied());
            let j = DMatrix::from_iterator(6, 7, ws.jacobian().iter().copied());
            let damped = &j * j.transpose() + DMatrix::identity(6, 6) * 1e-6;
            let dq = j.transpose() * damped.lu().solve(&task).unwrap();
            for (i, qi) in q.iter_mut().enumerate() {
                *qi = (*qi + dq[i]).clamp(limits.position_min[i], limits.position_max[i]);
            }
        }
        chain.update(&q, &mut ws).unwrap();
        let within = q
            .iter()
            .enumerate()
            .all(|(i, qi)| *qi > limits.position_min[i] && *qi < limits.position_max[i]);
        (
            (target - ws.position()).norm(),
            ws.tool_axis().cross(axis).norm().asin(),
            within,
        )
    }

    #[test]
    fn default_patch_is_reachable_by_a_panda_with_a_0_1_m_print_head() {
        let chain = Chain::panda().with_tool(Isometry3::translation(0.0, 0.0, 0.1));
        let s = surface();
        // The corners of the default raster (34 mm × 24 mm) and the bump's top, with the nozzle
        // 0.8 mm above the skin and the tool axis into the surface.
        for (a, arc) in [
            (0.0, 0.0),
            (-0.017, -0.012),
            (0.017, -0.012),
            (-0.017, 0.012),
            (0.017, 0.012),
        ] {
            let n = s.outward_normal(a, arc).into_inner();
            let nozzle = s.point(a, arc) + n * 0.8e-3;
            let (position_error, angle_error, within) = reach(&chain, &nozzle, &-n);
            assert!(
                position_error < 1e-9 && angle_error < 1e-9,
                "({a}, {arc}): {position_error}, {angle_error}"
            );
            assert!(within, "({a}, {arc}) needs a joint at its limit");
        }
    }
}
