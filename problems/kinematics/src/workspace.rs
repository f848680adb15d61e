//! Caller-owned evaluation buffers.

use nalgebra::{Matrix3, Matrix3xX, Matrix6xX, Vector3};

/// Results of the last evaluation of a [`Chain`](crate::Chain), and the
/// buffers they live in.
///
/// Create one per chain with [`Chain::workspace`](crate::Chain::workspace)
/// (the only allocation), then call
/// [`Chain::update`](crate::Chain::update) and
/// [`Chain::jacobian_rate_derivative`](crate::Chain::jacobian_rate_derivative)
/// as often as needed: they overwrite these buffers in place and never
/// allocate. Everything is expressed in the chain's base frame, in SI units
/// (m, rad, m/s, rad/s). A fresh workspace holds the identity pose and zero
/// matrices until the first update.
#[derive(Debug, Clone)]
pub struct KinematicsWorkspace {
    pub(crate) position: Vector3<f64>,
    pub(crate) rotation: Matrix3<f64>,
    pub(crate) joint_origins: Vec<Vector3<f64>>,
    pub(crate) joint_axes: Vec<Vector3<f64>>,
    pub(crate) linear_columns: Vec<Vector3<f64>>,
    pub(crate) angular_columns: Vec<Vector3<f64>>,
    pub(crate) jacobian: Matrix6xX<f64>,
    pub(crate) linear_velocity: Vector3<f64>,
    pub(crate) angular_velocity: Vector3<f64>,
    pub(crate) linear_rate_derivative: Matrix3xX<f64>,
    pub(crate) angular_rate_derivative: Matrix3xX<f64>,
}

impl KinematicsWorkspace {
    /// Buffers for a chain with `dof` joints.
    pub(crate) fn new(dof: usize) -> Self {
        Self {
            position: Vector3::zeros(),
            rotation: Matrix3::identity(),
            joint_origins: vec![Vector3::zeros(); dof],
            joint_axes: vec![Vector3::zeros(); dof],
            linear_columns: vec![Vector3::zeros(); dof],
            angular_columns: vec![Vector3::zeros(); dof],
            jacobian: Matrix6xX::zeros(dof),
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            linear_rate_derivative: Matrix3xX::zeros(dof),
            angular_rate_derivative: Matrix3xX::zeros(dof),
        }
    }

    /// Number of joints the buffers are sized for.
    pub fn dof(&self) -> usize {
        self.joint_axes.len()
    }

    /// Tool-point position p in the base frame (m), from the last
    /// [`Chain::update`](crate::Chain::update).
    pub fn position(&self) -> &Vector3<f64> {
        &self.position
    }

    /// Tool-frame orientation R in the base frame (columns are the tool
    /// frame's x, y, z axes expressed in the base frame), from the last update.
    pub fn rotation(&self) -> &Matrix3<f64> {
        &self.rotation
    }

    /// Tool axis n: the tool frame's unit z axis in the base frame (the third
    /// column of [`rotation`](Self::rotation)), from the last update.
    pub fn tool_axis(&self) -> Vector3<f64> {
        self.rotation.column(2).into_owned()
    }

    /// Geometric Jacobian J = [Jp; Jr] of the tool point (6 × dof, base
    /// frame): rows 0–2 map q̇ to the tool point's linear velocity (m/s),
    /// rows 3–5 to the tool frame's angular velocity (rad/s). From the last
    /// update.
    pub fn jacobian(&self) -> &Matrix6xX<f64> {
        &self.jacobian
    }

    /// Columns j_{p,j} of the linear Jacobian Jp, one per joint (base frame),
    /// from the last update. Same numbers as rows 0–2 of
    /// [`jacobian`](Self::jacobian).
    pub fn linear_jacobian_columns(&self) -> &[Vector3<f64>] {
        &self.linear_columns
    }

    /// Columns j_{r,j} of the angular Jacobian Jr, one per joint (base frame;
    /// zero for prismatic joints), from the last update. Same numbers as rows
    /// 3–5 of [`jacobian`](Self::jacobian).
    pub fn angular_jacobian_columns(&self) -> &[Vector3<f64>] {
        &self.angular_columns
    }

    /// Origin of each joint's frame in the base frame (m), from the last update.
    pub fn joint_origins(&self) -> &[Vector3<f64>] {
        &self.joint_origins
    }

    /// Unit axis of each joint in the base frame, from the last update.
    pub fn joint_axes(&self) -> &[Vector3<f64>] {
        &self.joint_axes
    }

    /// Tool-point linear velocity Jp q̇ (m/s, base frame) for the q̇ of the last
    /// [`Chain::jacobian_rate_derivative`](crate::Chain::jacobian_rate_derivative).
    pub fn linear_velocity(&self) -> &Vector3<f64> {
        &self.linear_velocity
    }

    /// Tool-frame angular velocity Jr q̇ (rad/s, base frame) for the q̇ of the
    /// last [`Chain::jacobian_rate_derivative`](crate::Chain::jacobian_rate_derivative).
    pub fn angular_velocity(&self) -> &Vector3<f64> {
        &self.angular_velocity
    }

    /// ∂(Jp(q) q̇)/∂q (3 × dof, base frame; column l is the derivative with
    /// respect to q_l, in m/s per unit of q_l) for the q of the last update
    /// and the q̇ of the last
    /// [`Chain::jacobian_rate_derivative`](crate::Chain::jacobian_rate_derivative).
    pub fn linear_rate_derivative(&self) -> &Matrix3xX<f64> {
        &self.linear_rate_derivative
    }

    /// ∂(Jr(q) q̇)/∂q (3 × dof, base frame; column l is the derivative with
    /// respect to q_l, in rad/s per unit of q_l), like
    /// [`linear_rate_derivative`](Self::linear_rate_derivative).
    pub fn angular_rate_derivative(&self) -> &Matrix3xX<f64> {
        &self.angular_rate_derivative
    }
}
