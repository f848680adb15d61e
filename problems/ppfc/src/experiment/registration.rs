//! Registration of the printed path onto the desired one: point-to-point ICP (Besl & McKay 1992)
//! and exact point-to-polyline distances.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::checks::invalid;
use super::ExperimentError;
use ppfc_ocp::DesiredPath;

/// The outcome of [`icp`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpResult {
    /// The rigid transform (base frame) mapping the source cloud onto the target cloud.
    pub transform: Isometry3<f64>,
    /// RMS distance (m) from the transformed source points to their closest target points.
    pub rms: f64,
    /// Number of rigid fits performed.
    pub iterations: usize,
    /// Whether the RMS decrease fell to the tolerance before `max_iterations`.
    pub converged: bool,
}

/// Point-to-point ICP (Besl & McKay 1992): the rigid transform that maps `source` onto `target`
/// (points in m, same frame).
///
/// Each iteration pairs every transformed source point with its closest target point (a kd-tree
/// built once over the distinct target points, in coordinates turned by a fixed rotation so that
/// no axis is degenerate: O(N log N) to build and O(log N) per pairing for N target points, also
/// when the target is a straight line, a flat path or a few points repeated many times) and
/// fits the rigid transform of the original source onto those pairs in closed form
/// (Kabsch/Horn: SVD of the cross-covariance, with the reflection fix). The RMS never
/// increases; a run stops when it decreases by at most `tolerance` (m) in one iteration, or
/// after `max_iterations` fits.
///
/// Two initial registration states are run, as Besl & McKay recommend a set of them: the
/// identity (right when the clouds are already close, e.g. a partial print) and the translation
/// matching the centroids (right when they cover the same shape). The run with the lower final
/// RMS is returned. Both are needed on raster paths: from the identity, an offset larger than half
/// the line or point spacing lets the regular sampling trap point-to-point ICP in a local minimum
/// (≈ 0.2–0.5 mm RMS for a 2 mm offset of the default raster).
///
/// # Errors
/// [`ExperimentError::Empty`] or [`ExperimentError::NonFinite`] naming `source` or `target`;
/// [`ExperimentError::InvalidParameter`] for a negative or NaN `tolerance`;
/// [`ExperimentError::SvdFailed`] if a fit's SVD does not converge.
pub fn icp(
    source: &[Vector3<f64>],
    target: &[Vector3<f64>],
    max_iterations: usize,
    tolerance: f64,
) -> Result<IcpResult, ExperimentError> {
    check_cloud("source", source)?;
    check_cloud("target", target)?;
    if tolerance.is_nan() || tolerance < 0.0 {
        return Err(invalid(
            "icp",
            "tolerance",
            format!("must be ≥ 0 m, got {tolerance}"),
        ));
    }
    let closest = ClosestPoints {
        target,
        tree: SearchTree::new(target, true),
    };
    let shift = Translation3::from(centroid(target) - centroid(source));
    let centroids = Isometry3::from_parts(shift, UnitQuaternion::identity());
    let from_identity = closest.run(source, Isometry3::identity(), max_iterations, tolerance)?;
    let from_centroids = closest.run(source, centroids, max_iterations, tolerance)?;
    Ok(if from_centroids.rms < from_identity.rms {
        from_centroids
    } else {
        from_identity
    })
}

/// The target cloud with its kd-tree.
struct ClosestPoints<'a> {
    target: &'a [Vector3<f64>],
    tree: SearchTree,
}

impl ClosestPoints<'_> {
    /// One ICP run from `initial` (see [`icp`]).
    fn run(
        &self,
        source: &[Vector3<f64>],
        initial: Isometry3<f64>,
        max_iterations: usize,
        tolerance: f64,
    ) -> Result<IcpResult, ExperimentError> {
        let mut matched = vec![Vector3::zeros(); source.len()];
        let mut transform = initial;
        let mut rms = self.pair(source, &transform, &mut matched);
        let mut iterations = 0;
        let mut converged = false;
        while iterations < max_iterations {
            let candidate = rigid_fit(source, &matched)?;
            iterations += 1;
            let candidate_rms = self.pair(source, &candidate, &mut matched);
            if candidate_rms > rms {
                // Only rounding can make the RMS grow: keep the previous transform.
                converged = true;
                break;
            }
            let decrease = rms - candidate_rms;
            transform = candidate;
            rms = candidate_rms;
            if decrease <= tolerance {
                converged = true;
                break;
            }
        }
        Ok(IcpResult {
            transform,
            rms,
            iterations,
            converged,
        })
    }

    /// Pairs each point of `source` moved by `transform` with its closest target point (into
    /// `matched`) and returns the RMS of the pair distances (m).
    fn pair(
        &self,
        source: &[Vector3<f64>],
        transform: &Isometry3<f64>,
        matched: &mut [Vector3<f64>],
    ) -> f64 {
        let mut squares = 0.0;
        for (p, m) in source.iter().zip(matched.iter_mut()) {
            let q = transform.transform_point(&Point3::from(*p)).coords;
            *m = self.target[self.tree.nearest(&q)];
            squares += (q - *m).norm_squared();
        }
        (squares / source.len() as f64).sqrt()
    }
}

/// A kd-tree over a point cloud, in coordinates turned by a fixed rotation.
///
/// kiddo's balanced tree splits each level on the next axis in turn at the median, moving the
/// split off a run of equal values. On a cloud whose points share a coordinate (a straight line
/// along an axis, a flat path at z = 0) every split on that axis puts one point on one side and
/// the rest on the other, so a leaf ends up with most of the cloud and each query scans it: ICP
/// became quadratic (10⁶ points on a line: about 90 µs per pairing, over 10 minutes for a run's
/// registration). Distances do not change under a rotation, and after a rotation with no
/// axis-aligned structure no axis is degenerate for such clouds. Repeated points are a second
/// way to degenerate (an alternating path A, B, A, B, … is valid): with `distinct`, the tree holds
/// one copy of each point, the one with the lowest index.
#[derive(Debug, Clone)]
struct SearchTree {
    tree: ImmutableKdTree<f64, 3>,
    /// Cloud index of each tree item.
    indices: Vec<usize>,
    /// The fixed rotation into the tree's coordinates.
    rotation: Matrix3<f64>,
}

impl SearchTree {
    /// Builds the tree over `cloud` (finite points, m); `distinct` keeps one copy of each
    /// repeated point.
    fn new(cloud: &[Vector3<f64>], distinct: bool) -> Self {
        // 1.1 rad about the axis (0.57, 0.69, −0.45): no relation to the coordinate axes or to
        // common angles.
        let axis = Vector3::new(0.57, 0.69, -0.45).normalize();
        let rotation = *Rotation3::from_scaled_axis(axis * 1.1).matrix();
        let mut indices: Vec<usize> = (0..cloud.len()).collect();
        if distinct {
            let order = |&i: &usize, &j: &usize| {
                let (p, q) = (&cloud[i], &cloud[j]);
                p.x.total_cmp(&q.x)
                    .then(p.y.total_cmp(&q.y))
                    .then(p.z.total_cmp(&q.z))
                    .then(i.cmp(&j))
            };
            indices.sort_unstable_by(order);
            indices.dedup_by(|later, kept| cloud[*later] == cloud[*kept]);
            indices.sort_unstable();
        }
        let keys: Vec<[f64; 3]> = indices.iter().map(|&i| key(&rotation, &cloud[i])).collect();
        Self {
            tree: ImmutableKdTree::new_from_slice(&keys),
            indices,
            rotation,
        }
    }

    /// The cloud index of the point closest to `p` (m).
    fn nearest(&self, p: &Vector3<f64>) -> usize {
        let nearest = self
            .tree
            .nearest_one::<SquaredEuclidean>(&key(&self.rotation, p));
        self.indices[tree_index(nearest.item)]
    }

    /// The cloud indices of the points within `radius` (m) of `p`, in no particular order.
    fn within(&self, p: &Vector3<f64>, radius: f64) -> impl Iterator<Item = usize> + '_ {
        self.tree
            .within_unsorted::<SquaredEuclidean>(&key(&self.rotation, p), radius * radius)
            .into_iter()
            .map(|found| self.indices[tree_index(found.item)])
    }
}

/// `p` (m) turned by `rotation`, as a kd-tree key.
fn key(rotation: &Matrix3<f64>, p: &Vector3<f64>) -> [f64; 3] {
    let turned = rotation * p;
    [turned.x, turned.y, turned.z]
}

/// The centroid of a non-empty cloud (m).
fn centroid(cloud: &[Vector3<f64>]) -> Vector3<f64> {
    cloud.iter().sum::<Vector3<f64>>() / cloud.len() as f64
}

/// The rigid transform minimising Σ‖T source_i − target_i‖² (Kabsch/Horn): R = V diag(1, 1, d)
/// Uᵀ from the SVD H = U Σ Vᵀ of the cross-covariance H = Σ (s_i − s̄)(t_i − t̄)ᵀ, with d = ±1
/// flipping the least singular direction when needed so that det R = +1.
fn rigid_fit(
    source: &[Vector3<f64>],
    target: &[Vector3<f64>],
) -> Result<Isometry3<f64>, ExperimentError> {
    let source_mean = centroid(source);
    let target_mean = centroid(target);
    let mut h = Matrix3::zeros();
    for (s, t) in source.iter().zip(target) {
        h += (s - source_mean) * (t - target_mean).transpose();
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(ExperimentError::SvdFailed);
    };
    let v = v_t.transpose();
    let mut correction = Matrix3::identity();
    if (v * u.transpose()).determinant() < 0.0 {
        let least = svd.singular_values.imin();
        correction[(least, least)] = -1.0;
    }
    let rotation = Rotation3::from_matrix_unchecked(v * correction * u.transpose());
    let rotation = UnitQuaternion::from_rotation_matrix(&rotation);
    let translation = target_mean - rotation * source_mean;
    Ok(Isometry3::from_parts(
        Translation3::from(translation),
        rotation,
    ))
}

/// Checks that a point cloud is non-empty and finite.
fn check_cloud(which: &'static str, cloud: &[Vector3<f64>]) -> Result<(), ExperimentError> {
    if cloud.is_empty() {
        return Err(ExperimentError::Empty { which });
    }
    match cloud.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        Some(index) => Err(ExperimentError::NonFinite { which, index }),
        None => Ok(()),
    }
}

/// The closest point of a polyline to a query point, from [`PolylineDistance::distance`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolylineQuery {
    /// Euclidean distance (m) from the query point to the polyline.
    pub distance: f64,
    /// Index k of the closest segment, from point k to point k + 1 (the segment of the same index
    /// of a [`DesiredPath`] built from the points).
    pub segment: usize,
    /// Abscissa λ ∈ [0, ∆p_k] (m) of the closest point along segment k, from point k, as taken by
    /// [`crate::Segment::interpolated_normal`].
    pub lambda: f64,
    /// The closest point (m, same frame as the polyline).
    pub closest: Vector3<f64>,
}

/// Exact distances from query points to a polyline (for example the registered desired path),
/// accelerated by a kd-tree over the segments' midpoints.
///
/// A segment k with midpoint m_k and half-length h_k is at least ‖q − m_k‖ − h_k from q. With U
/// the distance to the segment of the nearest midpoint and h the largest half-length, every
/// segment closer than U has its midpoint within U + h of q, so the exact point-to-segment
/// distances of those candidates give the same result as a brute-force scan (ties go to the
/// lowest segment index, as a forward scan would).
#[derive(Debug, Clone)]
pub struct PolylineDistance {
    points: Vec<Vector3<f64>>,
    /// Over the segments' midpoints (all of them: repeated midpoints are distinct segments).
    tree: SearchTree,
    max_half_length: f64,
}

impl PolylineDistance {
    /// Builds the search structure over the polyline through `points` (m).
    ///
    /// # Errors
    /// [`ExperimentError::TooFew`] for fewer than two points, [`ExperimentError::NonFinite`]
    /// naming `points` for a NaN or infinite coordinate.
    pub fn new(points: &[Vector3<f64>]) -> Result<Self, ExperimentError> {
        if points.len() < 2 {
            return Err(ExperimentError::TooFew {
                which: "points",
                needed: 2,
                found: points.len(),
            });
        }
        check_cloud("points", points)?;
        Ok(Self::build(points))
    }

    /// Builds the search structure over the points of `path` (its segments keep their indices).
    pub fn from_path(path: &DesiredPath) -> Self {
        Self::build(path.points())
    }

    /// Number of segments (one fewer than the points).
    pub fn segment_count(&self) -> usize {
        self.points.len() - 1
    }

    /// The closest point of the polyline to `p` (m): distance, segment index and abscissa.
    ///
    /// # Errors
    /// [`ExperimentError::NonFinite`] naming `query` if `p` has a NaN or infinite coordinate.
    pub fn distance(&self, p: &Vector3<f64>) -> Result<PolylineQuery, ExperimentError> {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(ExperimentError::NonFinite {
                which: "query",
                index: 0,
            });
        }
        let mut best = self.to_segment(p, self.tree.nearest(p));
        // The margin covers the rounding of distances, also in the tree's rotated coordinates
        // (a few ulps of the coordinates' magnitude).
        let radius =
            (best.distance + self.max_half_length) * (1.0 + 1e-9) + 1e-15 * (1.0 + p.amax());
        for k in self.tree.within(p, radius) {
            let found = self.to_segment(p, k);
            if found.distance < best.distance
                || (found.distance == best.distance && found.segment < best.segment)
            {
                best = found;
            }
        }
        Ok(best)
    }

    /// The closest point of segment k to p.
    fn to_segment(&self, p: &Vector3<f64>, k: usize) -> PolylineQuery {
        let start = self.points[k];
        let delta = self.points[k + 1] - start;
        let length = delta.norm();
        let lambda = if length > 0.0 {
            (delta.dot(&(p - start)) / length).clamp(0.0, length)
        } else {
            0.0
        };
        let closest = if length > 0.0 {
            start + delta * (lambda / length)
        } else {
            start
        };
        PolylineQuery {
            distance: (p - closest).norm(),
            segment: k,
            lambda,
            closest,
        }
    }

    /// Builds from at least two finite points.
    fn build(points: &[Vector3<f64>]) -> Self {
        let midpoints: Vec<Vector3<f64>> = points.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        let max_half_length = points
            .windows(2)
            .map(|w| 0.5 * (w[1] - w[0]).norm())
            .fold(0.0, f64::max);
        Self {
            points: points.to_vec(),
            tree: SearchTree::new(&midpoints, false),
            max_half_length,
        }
    }
}

/// A kd-tree item (an index into the slice the tree was built from) as a slice index.
fn tree_index(item: u64) -> usize {
    // The tree holds fewer items than the address space: the conversion is exact.
    item as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::calibration::CalibrationError;
    use crate::experiment::print_path::RasterConfig;
    use crate::experiment::surface::{ForearmSurface, SurfaceConfig};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn raster() -> DesiredPath {
        let surface = ForearmSurface::new(&SurfaceConfig::default()).unwrap();
        RasterConfig::default().generate(&surface).unwrap().path
    }

    #[test]
    fn icp_recovers_a_2_mm_1_degree_transform_of_a_raster() {
        let path = raster();
        let source = path.points();
        let worst = |found: &Isometry3<f64>, known: &Isometry3<f64>| {
            source
                .iter()
                .map(|p| {
                    let p = Point3::from(*p);
                    (found.transform_point(&p) - known.transform_point(&p)).norm()
                })
                .fold(0.0, f64::max)
        };
        for seed in 0..4 {
            let known = CalibrationError {
                seed,
                ..Default::default()
            }
            .transform()
            .unwrap();
            let target: Vec<_> = source
                .iter()
                .map(|p| known.transform_point(&Point3::from(*p)).coords)
                .collect();
            let result = icp(source, &target, 200, 1e-15).unwrap();
            let error = worst(&result.transform, &known);
            assert!(error < 1e-6, "seed {seed}: worst {error}, {result:?}");
            assert!(result.rms < 1e-6 && result.converged);
        }
        // A partial print (the first half) registered onto the whole desired path offset along
        // the normals, the well-posed direction for an incomplete run: the identity start wins.
        let half = &source[..source.len() / 2];
        let known = Isometry3::translation(0.0, 0.0, -1.5e-3);
        let target: Vec<_> = source
            .iter()
            .map(|p| known.transform_point(&Point3::from(*p)).coords)
            .collect();
        let result = icp(half, &target, 200, 1e-15).unwrap();
        let error = half
            .iter()
            .map(|p| {
                let p = Point3::from(*p);
                (result.transform.transform_point(&p) - known.transform_point(&p)).norm()
            })
            .fold(0.0, f64::max);
        assert!(error < 1e-6, "partial: worst {error}, {result:?}");
    }

    #[test]
    fn the_search_tree_pairs_as_a_brute_force_scan() {
        // The default raster: every pairing (hence every ICP result) equals the exhaustive one.
        let path = raster();
        let target = path.points();
        let tree = SearchTree::new(target, true);
        let brute = |q: &Vector3<f64>| {
            (0..target.len())
                .min_by(|&i, &j| {
                    (target[i] - q)
                        .norm_squared()
                        .total_cmp(&(target[j] - q).norm_squared())
                })
                .unwrap()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(14);
        for i in 0..2000 {
            let scale = if i % 4 == 0 { 0.02 } else { 5e-4 };
            let q = target[rng.random_range(0..target.len())]
                + Vector3::new(
                    rng.random_range(-scale..scale),
                    rng.random_range(-scale..scale),
                    rng.random_range(-scale..scale),
                );
            assert_eq!(tree.nearest(&q), brute(&q), "query {q:?}");
        }
        // Repeated points: one copy, the first, answers.
        let a = Vector3::new(0.1, 0.0, 0.0);
        let b = Vector3::new(0.2, 0.0, 0.0);
        let repeated: Vec<_> = (0..100).map(|i| if i % 2 == 0 { a } else { b }).collect();
        let tree = SearchTree::new(&repeated, true);
        assert_eq!(tree.indices, vec![0, 1]);
        assert_eq!(tree.nearest(&Vector3::new(0.19, 0.01, 0.0)), 1);
    }

    #[test]
    fn rigid_fit_is_exact_and_never_a_reflection() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let cloud: Vec<_> = (0..50)
            .map(|_| {
                Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
            })
            .collect();
        let known = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.5, -1.0, 2.0));
        let moved: Vec<_> = cloud
            .iter()
            .map(|p| known.transform_point(&Point3::from(*p)).coords)
            .collect();
        let fit = rigid_fit(&cloud, &moved).unwrap();
        assert!((fit.to_homogeneous() - known.to_homogeneous()).norm() < 1e-12);
        // A planar cloud and its mirror image: the best proper rotation, det = +1.
        let planar: Vec<_> = cloud.iter().map(|p| Vector3::new(p.x, p.y, 0.0)).collect();
        let mirrored: Vec<_> = planar
            .iter()
            .map(|p| Vector3::new(p.x, -p.y, 0.0))
            .collect();
        let fit = rigid_fit(&planar, &mirrored).unwrap();
        assert!((fit.rotation.to_rotation_matrix().matrix().determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn icp_rejects_bad_clouds() {
        let p = [Vector3::zeros()];
        assert_eq!(
            icp(&[], &p, 10, 0.0),
            Err(ExperimentError::Empty { which: "source" })
        );
        assert_eq!(
            icp(&p, &[], 10, 0.0),
            Err(ExperimentError::Empty { which: "target" })
        );
        let bad = [Vector3::zeros(), Vector3::new(0.0, f64::NAN, 0.0)];
        assert_eq!(
            icp(&p, &bad, 10, 0.0),
            Err(ExperimentError::NonFinite {
                which: "target",
                index: 1
            })
        );
        assert!(matches!(
            icp(&p, &p, 10, f64::NAN),
            Err(ExperimentError::InvalidParameter {
                field: "tolerance",
                ..
            })
        ));
        let same = icp(&p, &p, 0, 0.0).unwrap();
        assert_eq!((same.iterations, same.converged, same.rms), (0, false, 0.0));
    }

    fn brute_force(
        points: &[Vector3<f64>],
        p: &Vector3<f64>,
        search: &PolylineDistance,
    ) -> PolylineQuery {
        let mut best = search.to_segment(p, 0);
        for k in 1..points.len() - 1 {
            let found = search.to_segment(p, k);
            if found.distance < best.distance {
                best = found;
            }
        }
        best
    }

    #[test]
    fn polyline_distance_equals_brute_force() {
        let path = raster();
        let search = PolylineDistance::from_path(&path);
        assert_eq!(search.segment_count(), path.segment_count());
        let points = path.points();
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for i in 0..400 {
            // Near the path (on, just off, between lines) and far from it.
            let scale = if i % 4 == 0 { 0.03 } else { 1e-3 };
            let anchor = points[rng.random_range(0..points.len())];
            let q = anchor
                + Vector3::new(
                    rng.random_range(-scale..scale),
                    rng.random_range(-scale..scale),
                    rng.random_range(-scale..scale),
                );
            let fast = search.distance(&q).unwrap();
            assert_eq!(fast, brute_force(points, &q, &search));
            // λ and the segment index interpolate the path's normal.
            let segment = path.segment(fast.segment);
            assert!(
                (segment.start + segment.direction * fast.lambda - fast.closest).norm() < 1e-15
            );
        }
        // On a vertex.
        let on = search.distance(&points[100]).unwrap();
        assert_eq!(on.distance, 0.0);
    }

    #[test]
    fn polyline_distance_handles_uneven_and_repeated_points() {
        let points = vec![
            Vector3::zeros(),
            Vector3::new(0.01, 0.0, 0.0),
            Vector3::new(0.01, 0.0, 0.0),
            Vector3::new(0.0101, 0.0, 0.0),
            Vector3::new(0.0101, 0.05, 0.0),
            Vector3::new(0.0, 0.0, 0.001),
        ];
        let search = PolylineDistance::new(&points).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let mut nearest_midpoint_misled = 0;
        for _ in 0..500 {
            let q = Vector3::new(
                rng.random_range(-0.02..0.03),
                rng.random_range(-0.02..0.06),
                rng.random_range(-0.01..0.01),
            );
            let found = search.distance(&q).unwrap();
            assert_eq!(found, brute_force(&points, &q, &search));
            if search.tree.nearest(&q) != found.segment {
                nearest_midpoint_misled += 1;
            }
        }
        // The neighbourhood search matters: the nearest midpoint alone is often wrong here.
        assert!(nearest_midpoint_misled > 50, "{nearest_midpoint_misled}");
        assert!(matches!(
            PolylineDistance::new(&points[..1]),
            Err(ExperimentError::TooFew { found: 1, .. })
        ));
        assert!(matches!(
            search.distance(&Vector3::new(f64::NAN, 0.0, 0.0)),
            Err(ExperimentError::NonFinite { which: "query", .. })
        ));
    }
}
