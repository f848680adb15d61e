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

/// Consecutive normals closer than this to antiparallel (rad from π) are rejected.
const ANTIPARALLEL_MARGIN: f64 = 1e-6;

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
/// - Non-unit normals are normalised; normals shorter than 1e-9 are rejected.
/// - Non-finite values, fewer than two distinct points, antiparallel consecutive normals and a
///   normal along its segment are rejected with the index of the offending point.
///
/// # Example
/// ```
/// use nalgebra::Vector3;
/// use ppfc::DesiredPath;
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
/// # Ok::<(), ppfc::PathError>(())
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
    /// Validates the path and precomputes its segments (see the type's docs).
    ///
    /// # Errors
    /// [`PathError`] naming the offending point or segment.
    pub fn new(points: Vec<Vector3<f64>>, normals: Vec<Vector3<f64>>) -> Result<Self, PathError> {
        if points.len() != normals.len() {
            return Err(PathError::LengthMismatch {
                points: points.len(),
                normals: normals.len(),
            });
        }
        for (index, (p, n)) in points.iter().zip(&normals).enumerate() {
            check_finite(index, p, ["x", "y", "z"])?;
            check_finite(index, n, ["nx", "ny", "nz"])?;
            let norm = n.norm();
            if norm < MIN_NORMAL_LENGTH {
                return Err(PathError::ZeroNormal { index, norm });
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
        (k, lambda)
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

fn build_segment(
    k: usize,
    (index, next): (usize, usize),
    (start, end): (&Vector3<f64>, &Vector3<f64>),
    (normal, next_normal): (&Vector3<f64>, &Vector3<f64>),
    arc_start: f64,
) -> Result<Segment, PathError> {
    let delta = end - start;
    let length = delta.norm();
    let direction = delta / length;
    let cross = normal.cross(next_normal);
    let angle = cross.norm().atan2(normal.dot(next_normal));
    if angle > std::f64::consts::PI - ANTIPARALLEL_MARGIN {
        return Err(PathError::AntiparallelNormals {
            index,
            next,
            angle_deg: angle.to_degrees(),
        });
    }
    let axis = if cross.norm() > 1e-15 {
        cross.normalize()
    } else {
        any_perpendicular(normal)
    };
    let half = rotate(&axis, 0.5 * angle, normal);
    let in_plane = half - direction * direction.dot(&half);
    if in_plane.norm() < 1e-9 {
        return Err(PathError::NormalAlongSegment { index: k });
    }
    let mid_normal = in_plane.normalize();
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
        assert_eq!(
            DesiredPath::new(vec![o, x], vec![Vector3::x(), Vector3::x()]),
            Err(PathError::NormalAlongSegment { index: 0 })
        );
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
}
