//! A rigid transform stored as a plain rotation matrix and translation, the
//! form the evaluation loop multiplies fastest.

use nalgebra::{Isometry3, Matrix3, Rotation3, Vector3};

/// `x ↦ rotation · x + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RigidTransform {
    /// Orthonormal rotation matrix.
    pub(crate) rotation: Matrix3<f64>,
    /// Translation (m).
    pub(crate) translation: Vector3<f64>,
}

impl RigidTransform {
    /// The identity transform.
    pub(crate) fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A pure rotation.
    pub(crate) fn from_rotation(rotation: Matrix3<f64>) -> Self {
        Self {
            rotation,
            translation: Vector3::zeros(),
        }
    }

    /// The transform of a URDF `<origin xyz rpy>`: translation `xyz`, then the
    /// fixed-axis rotation `Rz(yaw) · Ry(pitch) · Rx(roll)`.
    pub(crate) fn from_urdf_origin(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self {
            rotation: Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner(),
            translation: Vector3::from(xyz),
        }
    }

    /// The same transform as a nalgebra isometry.
    pub(crate) fn from_isometry(isometry: &Isometry3<f64>) -> Self {
        Self {
            rotation: isometry.rotation.to_rotation_matrix().into_inner(),
            translation: isometry.translation.vector,
        }
    }

    /// `self · other`: frame `other`, given relative to frame `self`, chained
    /// onto it.
    pub(crate) fn then(&self, other: &Self) -> Self {
        Self {
            rotation: self.rotation * other.rotation,
            translation: self.translation + self.rotation * other.translation,
        }
    }
}

/// A rotation whose third column is the unit vector `axis`, so that a frame
/// rotated by it has its z axis along `axis`. It is exactly the identity when
/// `axis` is exactly `(0, 0, 1)`, which keeps z-axis chains (such as
/// modified-DH robots) free of extra rounding.
pub(crate) fn rotation_with_z_along(axis: &Vector3<f64>) -> Matrix3<f64> {
    let helper = if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = (helper - axis * helper.dot(axis)).normalize();
    let y = axis.cross(&x);
    Matrix3::from_columns(&[x, y, *axis])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_is_aligned_by_the_exact_identity() {
        assert_eq!(rotation_with_z_along(&Vector3::z()), Matrix3::identity());
    }

    #[test]
    fn aligned_frames_are_proper_rotations_with_z_along_the_axis() {
        let axes = [
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            Vector3::new(1.0, 1.0, 0.0).normalize(),
            Vector3::new(-1.0, 2.0, 0.5).normalize(),
            Vector3::new(0.95, 0.1, 0.0).normalize(),
        ];
        for axis in axes {
            let rotation = rotation_with_z_along(&axis);
            assert!((rotation.transpose() * rotation - Matrix3::identity()).norm() < 1e-15);
            assert!((rotation.determinant() - 1.0).abs() < 1e-15);
            assert_eq!(rotation.column(2).into_owned(), axis);
        }
    }
}
