//! The floor of Table II's positioning metric: what an ideal tracker of the desired path scores.

use nalgebra::Vector3;

use crate::experiment::{apply_to_path, icp, ErrorStatistics};
use crate::metrics::nearest_on_window;
use crate::DesiredPath;
use ppfc_ocp::PpfcError;

/// The positioning error of Table II for an ideal tracker: a tool that follows the desired path
/// exactly in the five DoFs the PPFC controls and whose position along the path's normal n is
/// where the external controller would put it, `p + n · offset(p, n)` (`offset` in m along n;
/// `None`, or a controller that does not act, leaves the point on the path), evaluated as the
/// run is: the desired path registered onto the ideal points by ICP, then each point's distance
/// to the registered polyline (near its own segment).
///
/// With the layer-height controller of (22) holding h_d above the true skin, `offset` is the
/// true distance along n minus h_d: where the calibration error's component along the normals
/// varies over a curved patch, the ideal points are not a rigid motion of the desired path and
/// ICP cannot remove the difference — the error no controller can get below on this metric.
/// A rigid offset (a flat surface under a pure translation error) has a floor of zero.
///
/// # Errors
/// [`PpfcError::Experiment`] for a failed registration or a non-finite offset.
///
/// # Example
/// ```
/// use nalgebra::Vector3;
/// use ppfc::{metric_floor, DesiredPath};
///
/// // A straight path 1 mm above the flat skin z = 0, normals along −z (into the skin); the
/// // external controller holds 0.8 mm: every point moves 0.2 mm along n, rigidly.
/// let points: Vec<Vector3<f64>> = (0..200).map(|i| Vector3::new(i as f64 * 2.5e-4, 0.0, 1e-3)).collect();
/// let path = DesiredPath::new(points, vec![-Vector3::z(); 200])?;
/// let floor = metric_floor(&path, |p, _| Some(p.z - 0.8e-3))?;
/// assert!(floor.rms < 1e-9);
/// # Ok::<(), ppfc::PpfcError>(())
/// ```
pub fn metric_floor(
    path: &DesiredPath,
    offset: impl Fn(&Vector3<f64>, &Vector3<f64>) -> Option<f64>,
) -> Result<ErrorStatistics, PpfcError> {
    let ideal: Vec<Vector3<f64>> = path
        .points()
        .iter()
        .zip(path.normals())
        .map(|(p, n)| p + n * offset(p, n).unwrap_or(0.0))
        .collect();
    let registration = icp(&ideal, path.points(), 100, 1e-12)?.transform.inverse();
    let registered = apply_to_path(path, &registration)?;
    let last = path.segment_count() - 1;
    let errors: Vec<f64> = ideal
        .iter()
        .enumerate()
        .map(|(i, p)| nearest_on_window(&registered, p, i.min(last)).distance)
        .collect();
    Ok(ErrorStatistics::from_values(&errors)?)
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::metric_floor;
    use crate::DesiredPath;

    /// A raster of four 20 mm lines 1 mm apart on the surface `height(x, y)` (z up), sampled
    /// every 0.25 mm, shifted by `error` (the camera's calibration error, a pure translation),
    /// with the surface normals pointing into it (−∇ of z − height, normalised).
    fn raster(height: impl Fn(f64, f64) -> (f64, [f64; 2]), error: Vector3<f64>) -> DesiredPath {
        let (mut points, mut normals) = (Vec::new(), Vec::new());
        for line in 0..4 {
            let y = line as f64 * 1e-3;
            for i in 0..=80 {
                let s = i as f64 * 0.25e-3;
                let x = if line % 2 == 0 { s } else { 20e-3 - s };
                let (z, [dzdx, dzdy]) = height(x, y);
                points.push(Vector3::new(x, y, z) + error);
                normals.push(Vector3::new(dzdx, dzdy, -1.0).normalize());
            }
            if line < 3 {
                let (z, [dzdx, dzdy]) = height(points.last().unwrap().x - error.x, y + 0.5e-3);
                points.push(Vector3::new(
                    points.last().unwrap().x,
                    y + 0.5e-3 + error.y,
                    z + error.z,
                ));
                normals.push(Vector3::new(dzdx, dzdy, -1.0).normalize());
            }
        }
        DesiredPath::new(points, normals).unwrap()
    }

    #[test]
    fn a_flat_surface_under_a_pure_translation_has_no_floor() {
        // The external controller holds h_d = 0.8 mm above the true skin z = 0: the camera's
        // path, 2 mm too high and shifted sideways, moves rigidly down its normals.
        let error = Vector3::new(1e-3, -0.5e-3, 2e-3);
        let path = raster(|_, _| (0.0, [0.0, 0.0]), error);
        let floor = metric_floor(&path, |p, _| Some(p.z - 0.8e-3)).unwrap();
        assert!(floor.rms < 1e-9 && floor.max < 1e-9, "{floor:?}");
        assert_eq!(floor.count, path.points().len());
    }

    #[test]
    fn a_curved_surface_under_the_same_translation_has_one() {
        // A cylinder of radius 20 mm along x (z = √(R² − y²) − R): the translation's component
        // along the normals varies across the lines, which no rigid registration removes.
        let radius = 20e-3;
        let height = |_: f64, y: f64| {
            let root = (radius * radius - y * y).sqrt();
            (root - radius, [0.0, -y / root])
        };
        let error = Vector3::new(1e-3, -0.5e-3, 2e-3);
        let path = raster(height, error);
        // The true distance along n from the camera's point to the cylinder, minus h_d.
        let floor = metric_floor(&path, |p, n| {
            let centre = Vector3::new(p.x, 0.0, -radius);
            let (o, d) = (p - centre, Vector3::new(0.0, n.y, n.z));
            let (a, b, c) = (
                d.norm_squared(),
                o.y * d.y + o.z * d.z,
                o.y * o.y + o.z * o.z - radius * radius,
            );
            let t = (-b - (b * b - a * c).sqrt()) / a;
            Some(t - 0.8e-3)
        })
        .unwrap();
        assert!(floor.rms > 1e-6, "{floor:?}");
        assert!(floor.max < 1e-3, "{floor:?}");
    }
}
