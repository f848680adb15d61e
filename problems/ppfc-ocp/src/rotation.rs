//! Axis–angle rotation R(r, φ) of eqs. (6)–(7).

use nalgebra::Vector3;

/// R(r, φ) v by Rodrigues' formula: v cos φ + (r × v) sin φ + r (rᵀv)(1 − cos φ), for a unit axis
/// `r` and an angle `phi` (rad). Its derivative with respect to φ is r × R(r, φ) v.
#[inline]
pub fn rotate(axis: &Vector3<f64>, phi: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let (sin, cos) = phi.sin_cos();
    v * cos + axis.cross(v) * sin + axis * (axis.dot(v) * (1.0 - cos))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_nalgebra_and_its_derivative() {
        let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
        let v = Vector3::new(0.3, 0.1, -0.7);
        let phi = 0.83;
        let reference =
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), phi) * v;
        assert!((rotate(&axis, phi, &v) - reference).norm() < 1e-15);
        let h = 1e-6;
        let numeric = (rotate(&axis, phi + h, &v) - rotate(&axis, phi - h, &v)) / (2.0 * h);
        assert!((numeric - axis.cross(&rotate(&axis, phi, &v))).norm() < 1e-9);
    }
}
