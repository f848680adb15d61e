//! The desired path P_d, N_d (Section II) with the per-segment data of eqs. (5)–(11), and
//! Algorithm 1.

use nalgebra::Vector3;

use crate::error::PathError;
use crate::rotation::rotate;

/// Points closer than this (m) are duplicates and are merged (Algorithm 1 needs every
/// ∆p_{d,k} > ε).
pub const DUPLICATE_DISTANCE: f64 = 1e-9;

/// Normals shorter than this are rejected as zero.
const MIN_NORMAL_LENGTH: f64 = 1e-9;

/// Normals longer than this are rejected: a length of 10⁹ or more (in any unit) is a corrupted
/// or mis-scaled value, not a direction someone meant.
const MAX_NORMAL_LENGTH: f64 = 1e9;

/// Consecutive normals closer than this to antiparallel (rad from π) are rejected.
const ANTIPARALLEL_MARGIN: f64 = 1e-6;

/// Below this |n_{d,k} × n_{d,k+1}| the normals are taken as parallel (θ_k = 0).
const PARALLEL_CROSS: f64 = 1e-15;

/// The limits [`DesiredPath::with_options`] enforces on a path; [`DesiredPath::new`] uses
/// [`PathValidation::default`].
///
/// A desired normal is the surface normal at a point of a path that lies on the surface, so it
/// is perpendicular to the path's direction there; the generated raster's normals are within a
/// fraction of a degree of perpendicular to their segments. A normal tilted towards its segment
/// breaks the controller's assumptions: the plane Π_k of (9)–(10) and the decoupling of the
/// translation along the tool axis (the external height controller's DoF, which then moves the
/// nozzle along the path) both degrade as n approaches e_k, and a normal along the path makes
/// the nozzle dive into the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathValidation {
    /// Smallest angle (degrees) allowed between a normal and the line of each adjacent segment
    /// (and between the interpolated normal of eq. (7) and its segment's line, along the whole
    /// segment). Default 60°: a normal may be up to 30° from perpendicular to the path, room for
    /// the normals of a scanned, noisy skin surface, while the tool axis keeps cos 60° = 0.5 or
    /// less of its motion along the travel direction. Valid: [1°, 89°].
    pub min_normal_to_segment_angle_deg: f64,
    /// Largest absolute value of a coordinate x, y, z (m, base frame). Default 100 m: a robot's
    /// workspace is a few metres, so this leaves room for any placement of the base frame while
    /// rejecting values such as 1e308 that overflow the geometry and hang the plots. Valid:
    /// (0, 10⁶] m (beyond 10⁶ m the spacing of doubles exceeds [`DUPLICATE_DISTANCE`]).
    pub max_coordinate: f64,
    /// Most points a path may have. Default 10⁶: 250 m of path at the raster's 0.25 mm spacing
    /// (hours of printing), about 200 MB of segment data, and a post-run registration of a few
    /// seconds. Valid: at least 2.
    pub max_points: usize,
}

impl Default for PathValidation {
    fn default() -> Self {
        Self {
            min_normal_to_segment_angle_deg: 60.0,
            max_coordinate: 100.0,
            max_points: 1_000_000,
        }
    }
}

impl PathValidation {
    /// Checks the limits themselves (see each field for its valid range).
    ///
    /// # Errors
    /// [`PathError::InvalidValidation`] naming the field.
    pub fn validate(&self) -> Result<(), PathError> {
        let angle = self.min_normal_to_segment_angle_deg;
        if !(1.0..=89.0).contains(&angle) {
            return Err(PathError::InvalidValidation {
                field: "min_normal_to_segment_angle_deg",
                reason: format!("must be in [1, 89]°, got {angle}"),
            });
        }
        let bound = self.max_coordinate;
        if !(bound > 0.0 && bound <= 1e6) {
            return Err(PathError::InvalidValidation {
                field: "max_coordinate",
                reason: format!("must be in (0, 1e6] m, got {bound}"),
            });
        }
        if self.max_points < 2 {
            return Err(PathError::InvalidValidation {
                field: "max_points",
                reason: format!("must be at least 2, got {}", self.max_points),
            });
        }
        Ok(())
    }
}

/// Precomputed data of segment k, from p_{d,k} to p_{d,k+1} (base frame, SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start point p_{d,k} (m).
    pub start: Vector3<f64>,
    /// Unit direction e_k of eq. (5) (first form; the printed second form has a sign typo).
    pub direction: Vector3<f64>,
    /// Length ∆p_{d,k} (m).
    pub length: f64,
    /// Desired normal n_{d,k} at the start (unit).
    pub normal: Vector3<f64>,
    /// Rotation axis r_k of eq. (6): the minimal rotation, unit(n_{d,k} × n_{d,k+1}); any unit
    /// vector perpendicular to n_{d,k} when the normals are parallel (θ_k = 0).
    pub axis: Vector3<f64>,
    /// Rotation angle θ_k of eq. (6) (rad), in [0, π).
    pub angle: f64,
    /// c_k = θ_k / ∆p_{d,k} of eq. (7) (rad/m).
    pub angle_rate: f64,
    /// Intermediary normal n_{m,k} of eq. (9) (unit, perpendicular to e_k).
    pub mid_normal: Vector3<f64>,
    /// Unit normal of the plane Π_k: e_k × n_{m,k}, so that I − E_k E_kᵀ = ν νᵀ in (10)–(11).
    pub plane_normal: Vector3<f64>,
    /// Arc length of the path from its first point to p_{d,k} (m).
    pub arc_start: f64,
}

impl Segment {
    /// λ = e_kᵀ(p − p_{d,k}), the (unclamped) abscissa of p's projection on the segment's line (m).
    #[inline]
    pub fn abscissa(&self, p: &Vector3<f64>) -> f64 {
        self.direction.dot(&(p - self.start))
    }

    /// Signed distance νᵀ(p − p_{d,k}) from p to the plane Π_k; its magnitude is d_k of eq. (11).
    #[inline]
    pub fn plane_distance(&self, p: &Vector3<f64>) -> f64 {
        self.plane_normal.dot(&(p - self.start))
    }

    /// Projection p_{Π,k} of p on the plane Π_k, eq. (10).
    pub fn project_on_plane(&self, p: &Vector3<f64>) -> Vector3<f64> {
        p - self.plane_normal * self.plane_distance(p)
    }

    /// Interpolated desired normal n_{d,t} = R(r_k, c_k λ) n_{d,k} of eq. (7) at abscissa λ (m).
    #[inline]
    pub fn interpolated_normal(&self, lambda: f64) -> Vector3<f64> {
        rotate(&self.axis, self.angle_rate * lambda, &self.normal)
    }
}

/// A validated desired path: positions P_d and unit normals N_d with per-segment data.
///
/// # Repairs and rejections
/// - Consecutive points closer than [`DUPLICATE_DISTANCE`] are merged (the first is kept), so
///   every segment has ∆p_{d,k} > ε as Algorithm 1 assumes; [`DesiredPath::merged_points`]
///   counts them.
/// - Non-unit normals are normalised; normals shorter than 1e-9 or longer than 1e9 (their length
///   computed without overflow) are rejected.
/// - Rejected with the index of the offending point: non-finite values, coordinates beyond
///   [`PathValidation::max_coordinate`], more than [`PathValidation::max_points`] points, fewer
///   than two distinct points, antiparallel consecutive normals, and a normal (or the
///   interpolated normal of eq. (7) inside a segment) closer than
///   [`PathValidation::min_normal_to_segment_angle_deg`] to the line of an adjacent segment.
///
/// # Example
/// ```
/// use nalgebra::Vector3;
/// use ppfc_ocp::DesiredPath;
/// let up = Vector3::z();
/// let path = DesiredPath::new(
///     vec![Vector3::zeros(), Vector3::new(0.01, 0.0, 0.0), Vector3::new(0.02, 0.0, 0.0)],
///     vec![up, up, up],
/// )?;
/// assert_eq!(path.segment_count(), 2);
/// // Algorithm 1 from segment 0: a point 12 mm along lies on segment 1, 2 mm in.
/// let (k, lambda) = path.closest_segment(&Vector3::new(0.012, 0.001, 0.0), 0);
/// assert_eq!(k, 1);
/// assert!((lambda - 0.002).abs() < 1e-12);
/// # Ok::<(), ppfc_ocp::PathError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DesiredPath {
    points: Vec<Vector3<f64>>,
    normals: Vec<Vector3<f64>>,
    segments: Vec<Segment>,
    merged_points: usize,
    length: f64,
}

impl DesiredPath {
    /// Validates the path with [`PathValidation::default`] and precomputes its segments (see
    /// the type's docs). Points in m, base frame; normals of any length in (1e-9, 1e9).
    ///
    /// # Errors
    /// [`PathError`] naming the offending point or segment.
    pub fn new(points: Vec<Vector3<f64>>, normals: Vec<Vector3<f64>>) -> Result<Self, PathError> {
        Self::with_options(points, normals, &PathValidation::default())
    }

    /// Validates the path with the limits of `validation` and precomputes its segments (see the
    /// type's docs). Points in m, base frame; normals of any length in (1e-9, 1e9).
    ///
    /// # Errors
    /// [`PathError::InvalidValidation`] if `validation` is out of range, then [`PathError`]
    /// naming the offending point or segment.
    pub fn with_options(
        points: Vec<Vector3<f64>>,
        normals: Vec<Vector3<f64>>,
        validation: &PathValidation,
    ) -> Result<Self, PathError> {
        validation.validate()?;
        if points.len() != normals.len() {
            return Err(PathError::LengthMismatch {
                points: points.len(),
                normals: normals.len(),
            });
        }
        if points.len() > validation.max_points {
            return Err(PathError::TooManyPoints {
                found: points.len(),
                limit: validation.max_points,
            });
        }
        for (index, (p, n)) in points.iter().zip(&normals).enumerate() {
            check_finite(index, p, ["x", "y", "z"])?;
            check_finite(index, n, ["nx", "ny", "nz"])?;
            for (value, field) in p.iter().zip(["x", "y", "z"]) {
                if value.abs() > validation.max_coordinate {
                    return Err(PathError::CoordinateOutOfRange {
                        index,
                        field,
                        value: *value,
                        limit: validation.max_coordinate,
                    });
                }
            }
            let norm = robust_norm(n);
            if norm < MIN_NORMAL_LENGTH {
                return Err(PathError::ZeroNormal { index, norm });
            }
            if norm > MAX_NORMAL_LENGTH {
                return Err(PathError::NormalTooLong {
                    index,
                    norm,
                    limit: MAX_NORMAL_LENGTH,
                });
            }
        }
        let mut kept_points: Vec<Vector3<f64>> = Vec::with_capacity(points.len());
        let mut kept_normals: Vec<Vector3<f64>> = Vec::with_capacity(points.len());
        let mut kept_index = Vec::with_capacity(points.len());
        for (index, (p, n)) in points.iter().zip(&normals).enumerate() {
            if kept_points
                .last()
                .is_some_and(|last| (p - last).norm() < DUPLICATE_DISTANCE)
            {
                continue;
            }
            kept_points.push(*p);
            // The length is in [1e-9, 1e9]: its square neither overflows nor underflows.
            kept_normals.push(n.normalize());
            kept_index.push(index);
        }
        if kept_points.len() < 2 {
            return Err(PathError::TooFewPoints {
                found: kept_points.len(),
            });
        }
        let mut segments = Vec::with_capacity(kept_points.len() - 1);
        let mut arc = 0.0;
        for k in 0..kept_points.len() - 1 {
            let segment = build_segment(
                k,
                (kept_index[k], kept_index[k + 1]),
                (&kept_points[k], &kept_points[k + 1]),
                (&kept_normals[k], &kept_normals[k + 1]),
                arc,
                validation.min_normal_to_segment_angle_deg,
            )?;
            arc += segment.length;
            segments.push(segment);
        }
        Ok(Self {
            merged_points: points.len() - kept_points.len(),
            points: kept_points,
            normals: kept_normals,
            segments,
            length: arc,
        })
    }

    /// The points after merging duplicates (m, base frame).
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// The unit normals after normalisation.
    pub fn normals(&self) -> &[Vector3<f64>] {
        &self.normals
    }

    /// The segments (one fewer than the points).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Segment `k`, clamped to the last one.
    #[inline]
    pub fn segment(&self, k: usize) -> &Segment {
        &self.segments[k.min(self.segments.len() - 1)]
    }

    /// Number of segments N − 1.
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// How many duplicate points were merged.
    pub fn merged_points(&self) -> usize {
        self.merged_points
    }

    /// Total length of the polyline (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Algorithm 1: the segment k̂ ≥ k0 closest to p and the abscissa λ on it.
    ///
    /// Starting at k0, moves to the next segment while λ ≥ ∆p_{d,k}; λ is clamped to 0 when p
    /// falls behind the start of the new segment (the point lies in the outer corner of a
    /// turn). Only forward moves are made, so self-intersecting paths are followed in order.
    /// The search stops at the last segment, where λ may exceed its length (the printed
    /// algorithm would read past the last point). A `k0` beyond the last segment is clamped.
    /// For a finite `p`, λ is finite: an abscissa beyond the range of `f64` (a query point
    /// near ±1e308) is clamped to ±`f64::MAX`.
    pub fn closest_segment(&self, p: &Vector3<f64>, k0: usize) -> (usize, f64) {
        let last = self.segments.len() - 1;
        let mut k = k0.min(last);
        let mut lambda = self.segments[k].abscissa(p);
        while lambda >= self.segments[k].length && k < last {
            k += 1;
            lambda = self.segments[k].abscissa(p);
            if lambda < 0.0 {
                lambda = 0.0;
                break;
            }
        }
        (k, lambda.clamp(-f64::MAX, f64::MAX))
    }

    /// Arc length (m) of the point at abscissa λ on segment k, clamped to the path.
    pub fn arc_length(&self, k: usize, lambda: f64) -> f64 {
        let segment = self.segment(k);
        (segment.arc_start + lambda.clamp(0.0, segment.length)).min(self.length)
    }
}

fn check_finite(
    index: usize,
    v: &Vector3<f64>,
    fields: [&'static str; 3],
) -> Result<(), PathError> {
    for (value, field) in v.iter().zip(fields) {
        if !value.is_finite() {
            return Err(PathError::NonFinite {
                index,
                field,
                value: *value,
            });
        }
    }
    Ok(())
}

/// The Euclidean length of `v` without overflow or underflow: scaled by its largest component.
fn robust_norm(v: &Vector3<f64>) -> f64 {
    let scale = v.amax();
    if scale == 0.0 {
        0.0
    } else {
        scale * (v / scale).norm()
    }
}

/// The angle (rad, in [0, π/2]) between the unit vector `n` and the line of the unit vector `e`.
fn angle_to_line(n: &Vector3<f64>, e: &Vector3<f64>) -> f64 {
    n.cross(e).norm().atan2(n.dot(e).abs())
}

/// Segment k's data from its end points and unit normals, checking the normals against its line
/// (at least `limit_deg` degrees from it) and against each other.
fn build_segment(
    k: usize,
    (index, next): (usize, usize),
    (start, end): (&Vector3<f64>, &Vector3<f64>),
    (normal, next_normal): (&Vector3<f64>, &Vector3<f64>),
    arc_start: f64,
    limit_deg: f64,
) -> Result<Segment, PathError> {
    let min_angle = limit_deg.to_radians();
    let delta = end - start;
    let length = delta.norm();
    let direction = delta / length;
    for (point, n) in [(index, normal), (next, next_normal)] {
        let found = angle_to_line(n, &direction);
        if found < min_angle {
            return Err(PathError::NormalNearSegment {
                index: point,
                segment: k,
                angle_deg: found.to_degrees(),
                limit_deg,
            });
        }
    }
    let cross = normal.cross(next_normal);
    let angle = cross.norm().atan2(normal.dot(next_normal));
    if angle > std::f64::consts::PI - ANTIPARALLEL_MARGIN {
        return Err(PathError::AntiparallelNormals {
            index,
            next,
            angle_deg: angle.to_degrees(),
        });
    }
    let axis = if cross.norm() > PARALLEL_CROSS {
        let axis = cross.normalize();
        if let Some(found) = closest_interior_approach(normal, &axis, angle, &direction) {
            if found < min_angle {
                return Err(PathError::InterpolatedNormalNearSegment {
                    segment: k,
                    index,
                    next,
                    angle_deg: found.to_degrees(),
                    limit_deg,
                });
            }
        }
        axis
    } else {
        any_perpendicular(normal)
    };
    // Every normal of the arc is at least `min_angle` ≥ 1° from the line, so the half-way
    // normal's component perpendicular to e_k has length ≥ sin 1°.
    let half = rotate(&axis, 0.5 * angle, normal);
    let mid_normal = (half - direction * direction.dot(&half)).normalize();
    Ok(Segment {
        start: *start,
        direction,
        length,
        normal: *normal,
        axis,
        angle,
        angle_rate: angle / length,
        mid_normal,
        plane_normal: direction.cross(&mid_normal),
        arc_start,
    })
}

/// The smallest angle (rad) between the line of the unit vector `e` and the normals
/// n(φ) = R(r, φ) n₀ of eq. (7) strictly inside the arc 0 < φ < θ, if the arc's closest approach
/// to the line lies inside it (otherwise the end points are the closest).
///
/// n(φ) = n₀ cos φ + b sin φ with b = r × n₀, so |n(φ)·e| = |a cos φ + c sin φ| (a = n₀·e,
/// c = b·e) peaks at ρ = √(a² + c²) where φ ≡ atan2(c, a) (mod π); there the angle to the line
/// is the angle between e and the arc's plane, atan2(|r·e|, ρ).
fn closest_interior_approach(
    n0: &Vector3<f64>,
    axis: &Vector3<f64>,
    theta: f64,
    e: &Vector3<f64>,
) -> Option<f64> {
    let b = axis.cross(n0);
    let (a, c) = (n0.dot(e), b.dot(e));
    let peak = c.atan2(a).rem_euclid(std::f64::consts::PI);
    (peak > 0.0 && peak < theta).then(|| axis.dot(e).abs().atan2(a.hypot(c)))
}

/// A unit vector perpendicular to the unit vector `v`.
fn any_perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let helper = if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    v.cross(&helper).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(n: usize, spacing: f64) -> DesiredPath {
        let points = (0..n)
            .map(|i| Vector3::new(i as f64 * spacing, 0.0, 0.0))
            .collect();
        DesiredPath::new(points, vec![Vector3::z(); n]).unwrap()
    }

    #[test]
    fn segment_data_follow_eqs_5_to_9() {
        let a = Vector3::new(0.0, 0.0, 0.0);
        let b = Vector3::new(0.0, 0.002, 0.0);
        let n0 = Vector3::z();
        let n1 = Vector3::new(0.3f64.sin(), 0.0, 0.3f64.cos());
        let path = DesiredPath::new(vec![a, b], vec![n0, n1 * 2.0]).unwrap();
        let s = path.segment(0);
        assert!((s.direction - Vector3::y()).norm() < 1e-15);
        assert!((s.length - 0.002).abs() < 1e-15);
        assert!((s.angle - 0.3).abs() < 1e-14);
        assert!((s.axis - Vector3::y()).norm() < 1e-14);
        // (6): R(r, θ) n_{d,k} = n_{d,k+1}; (7) at λ = ∆p gives n_{d,k+1}.
        assert!((s.interpolated_normal(s.length) - n1).norm() < 1e-14);
        assert!((s.interpolated_normal(0.0) - n0).norm() < 1e-15);
        // (9): n_m is the half-way normal, perpendicular to e.
        let half = Vector3::new(0.15f64.sin(), 0.0, 0.15f64.cos());
        assert!((s.mid_normal - half).norm() < 1e-14);
        assert!(s.mid_normal.dot(&s.direction).abs() < 1e-15);
        // (10)–(11): the projection lies in the plane, the distance is along ν.
        let p = Vector3::new(0.001, 0.0005, 0.003);
        let projected = s.project_on_plane(&p);
        assert!(s.plane_distance(&projected).abs() < 1e-16);
        let e = nalgebra::Matrix3x2::from_columns(&[s.direction, s.mid_normal]);
        let d_printed =
            ((nalgebra::Matrix3::identity() - e * e.transpose()) * (p - s.start)).norm();
        assert!((s.plane_distance(&p).abs() - d_printed).abs() < 1e-16);
    }

    #[test]
    fn algorithm_1_walks_forward_and_clamps() {
        let path = straight(5, 0.001);
        let (k, lambda) = path.closest_segment(&Vector3::new(0.0025, 0.0, 0.0), 0);
        assert_eq!(k, 2);
        assert!((lambda - 0.0005).abs() < 1e-15);
        // Behind the first segment: λ < 0 stays on segment 0, unclamped.
        let (k, lambda) = path.closest_segment(&Vector3::new(-0.001, 0.0, 0.0), 0);
        assert_eq!(k, 0);
        assert!((lambda + 0.001).abs() < 1e-15);
        // Past the end: stops at the last segment with λ > ∆p.
        let (k, lambda) = path.closest_segment(&Vector3::new(0.01, 0.0, 0.0), 1);
        assert_eq!(k, 3);
        assert!((lambda - 0.007).abs() < 1e-15);
        // k0 is never moved backwards.
        assert_eq!(path.closest_segment(&Vector3::zeros(), 2).0, 2);
        // Exactly at a segment end: moves on to the next segment at λ = 0.
        let (k, lambda) = path.closest_segment(&Vector3::new(0.002, 0.0, 0.0), 0);
        assert_eq!(k, 2);
        assert!(lambda.abs() < 1e-15);
    }

    #[test]
    fn algorithm_1_clamps_in_the_outer_corner_of_a_turn() {
        // A right-angle turn: a point beyond the corner, behind the start of the second segment.
        let points = vec![
            Vector3::zeros(),
            Vector3::new(0.001, 0.0, 0.0),
            Vector3::new(0.001, 0.001, 0.0),
        ];
        let path = DesiredPath::new(points, vec![Vector3::z(); 3]).unwrap();
        assert_eq!(
            path.closest_segment(&Vector3::new(0.0015, -0.0005, 0.0), 0),
            (1, 0.0)
        );
    }

    #[test]
    fn a_figure_eight_is_followed_through_its_crossing() {
        // Lemniscate of Gerono sampled densely: it crosses itself at the origin.
        let count = 2000;
        let points: Vec<_> = (0..count)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / count as f64 + 0.3;
                Vector3::new(0.02 * t.cos(), 0.02 * t.sin() * t.cos(), 0.0)
            })
            .collect();
        let path = DesiredPath::new(points.clone(), vec![Vector3::z(); count]).unwrap();
        let mut k0 = 0;
        for (i, p) in points.iter().enumerate().skip(1).take(count - 3) {
            let probe = p + Vector3::new(0.0, 0.0, 1e-4);
            let (k, _) = path.closest_segment(&probe, k0);
            // The tracked segment never jumps ahead to the other branch through the crossing.
            assert!(k == i || k + 1 == i, "point {i} tracked as segment {k}");
            k0 = k;
        }
    }

    #[test]
    fn validation_names_the_bad_point() {
        let z = Vector3::z();
        let o = Vector3::zeros();
        let x = Vector3::new(0.001, 0.0, 0.0);
        assert_eq!(
            DesiredPath::new(vec![o], vec![z]),
            Err(PathError::TooFewPoints { found: 1 })
        );
        assert_eq!(
            DesiredPath::new(vec![o, o], vec![z, z]),
            Err(PathError::TooFewPoints { found: 1 })
        );
        assert!(matches!(
            DesiredPath::new(vec![o, Vector3::new(f64::NAN, 0.0, 0.0)], vec![z, z]),
            Err(PathError::NonFinite {
                index: 1,
                field: "x",
                ..
            })
        ));
        assert!(matches!(
            DesiredPath::new(vec![o, x], vec![z, Vector3::zeros()]),
            Err(PathError::ZeroNormal { index: 1, .. })
        ));
        assert!(matches!(
            DesiredPath::new(vec![o, x], vec![z, -z]),
            Err(PathError::AntiparallelNormals {
                index: 0,
                next: 1,
                ..
            })
        ));
        assert!(matches!(
            DesiredPath::new(vec![o, x], vec![Vector3::x(), Vector3::x()]),
            Err(PathError::NormalNearSegment {
                index: 0,
                segment: 0,
                angle_deg,
                limit_deg: 60.0,
            }) if angle_deg == 0.0
        ));
        assert!(matches!(
            DesiredPath::new(vec![o, x], vec![z]),
            Err(PathError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn duplicates_are_merged_and_normals_normalised() {
        let z = Vector3::z();
        let x = Vector3::new(0.001, 0.0, 0.0);
        let path = DesiredPath::new(
            vec![Vector3::zeros(), Vector3::zeros(), x],
            vec![z * 3.0, z, z],
        )
        .unwrap();
        assert_eq!((path.segment_count(), path.merged_points()), (1, 1));
        assert!((path.normals()[0] - z).norm() < 1e-15);
        assert!((path.length() - 0.001).abs() < 1e-15);
    }

    fn tilted(angle_deg: f64) -> Vector3<f64> {
        let a = angle_deg.to_radians();
        Vector3::new(a.cos(), 0.0, a.sin())
    }

    #[test]
    fn the_normal_to_segment_limit_is_inclusive_and_configurable() {
        let points = vec![Vector3::zeros(), Vector3::new(0.001, 0.0, 0.0)];
        // 61° from the segment passes the default 60°; 59° does not.
        assert!(DesiredPath::new(points.clone(), vec![tilted(61.0); 2]).is_ok());
        let err = DesiredPath::new(points.clone(), vec![Vector3::z(), tilted(59.0)]).unwrap_err();
        assert!(
            matches!(err, PathError::NormalNearSegment { index: 1, segment: 0, angle_deg, .. }
                if (angle_deg - 59.0).abs() < 1e-9),
            "{err:?}"
        );
        // A backward tilt is as bad: the angle is to the segment's line.
        assert!(DesiredPath::new(points.clone(), vec![tilted(180.0 - 59.0); 2]).is_err());
        let loose = PathValidation {
            min_normal_to_segment_angle_deg: 45.0,
            ..PathValidation::default()
        };
        assert!(DesiredPath::with_options(points.clone(), vec![tilted(50.0); 2], &loose).is_ok());
        for bad in [
            PathValidation {
                min_normal_to_segment_angle_deg: 0.0,
                ..PathValidation::default()
            },
            PathValidation {
                min_normal_to_segment_angle_deg: f64::NAN,
                ..PathValidation::default()
            },
            PathValidation {
                max_coordinate: f64::INFINITY,
                ..PathValidation::default()
            },
            PathValidation {
                max_points: 1,
                ..PathValidation::default()
            },
        ] {
            assert!(matches!(
                DesiredPath::with_options(points.clone(), vec![Vector3::z(); 2], &bad),
                Err(PathError::InvalidValidation { .. })
            ));
        }
        let few = PathValidation {
            max_points: 2,
            ..PathValidation::default()
        };
        let three = vec![Vector3::zeros(), Vector3::x() * 1e-3, Vector3::x() * 2e-3];
        assert_eq!(
            DesiredPath::with_options(three, vec![Vector3::z(); 3], &few),
            Err(PathError::TooManyPoints { found: 3, limit: 2 })
        );
    }

    #[test]
    fn the_interpolated_normal_must_stay_away_from_the_segment() {
        // Both end normals 70° from the segment, on either side of it in the x–y plane: the
        // minimal rotation between them (140°) sweeps through 0°, along the segment.
        let e = Vector3::x();
        let points = vec![Vector3::zeros(), e * 1e-3];
        let a = 70f64.to_radians();
        let normals = vec![
            Vector3::new(a.cos(), a.sin(), 0.0),
            Vector3::new(a.cos(), -a.sin(), 0.0),
        ];
        let err = DesiredPath::new(points.clone(), normals).unwrap_err();
        assert!(
            matches!(err, PathError::InterpolatedNormalNearSegment { segment: 0, index: 0, next: 1, angle_deg, .. }
                if angle_deg.abs() < 1e-9),
            "{err:?}"
        );
        // Out of the plane of e the arc keeps its distance: 70° and 80° tilts about y.
        let normals = vec![tilted(70.0), tilted(80.0)];
        assert!(DesiredPath::new(points, normals).is_ok());
    }

    #[test]
    fn magnitudes_are_bounded() {
        let z = Vector3::z();
        let o = Vector3::zeros();
        let x = Vector3::new(0.001, 0.0, 0.0);
        assert!(matches!(
            DesiredPath::new(vec![o, Vector3::new(0.0, 1e308, 0.0)], vec![z, z]),
            Err(PathError::CoordinateOutOfRange { index: 1, field: "y", limit, .. }) if limit == 100.0
        ));
        assert!(matches!(
            DesiredPath::new(vec![o, x], vec![z, z * 1e200]),
            Err(PathError::NormalTooLong { index: 1, norm, .. }) if norm == 1e200
        ));
        assert!(matches!(
            DesiredPath::new(vec![o, x], vec![z, z * 1e-300]),
            Err(PathError::ZeroNormal { index: 1, norm }) if norm == 1e-300
        ));
        // Long but sane, and subnormal components: normalised exactly.
        let path =
            DesiredPath::new(vec![o, x], vec![z * 1e8, Vector3::new(1e-310, 0.0, 1.0)]).unwrap();
        assert_eq!(path.normals()[0], z);
        assert!((path.normals()[1].norm() - 1.0).abs() < 1e-15);
        // Algorithm 1 keeps λ finite for an extreme (finite) query point.
        let diagonal =
            DesiredPath::new(vec![o, Vector3::new(1e-3, 1e-3, 0.0)], vec![z, z]).unwrap();
        let far = Vector3::new(f64::MAX, f64::MAX, 0.0);
        assert_eq!(diagonal.segment(0).abscissa(&far), f64::INFINITY);
        assert_eq!(diagonal.closest_segment(&far, 0), (0, f64::MAX));
    }
}
