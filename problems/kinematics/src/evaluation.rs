//! Forward kinematics, geometric Jacobian and the derivative of J(q) q̇,
//! evaluated into a [`KinematicsWorkspace`] without allocation.

use nalgebra::{Matrix3, Vector3};

use crate::chain::Chain;
use crate::error::KinematicsError;
use crate::workspace::KinematicsWorkspace;

impl Chain {
    /// Computes, at joint positions `q` (rad or m, base to tip), the tool
    /// pose (p, R, n) and the geometric Jacobian J = [Jp; Jr] of the tool
    /// point, all in the base frame, into `ws`.
    ///
    /// One pass over the joints: a 3 × 3 product with the precomputed
    /// constant transform and one `sin_cos` per revolute joint (every joint
    /// frame is pre-rotated so that its axis is z). No allocation.
    ///
    /// # Errors
    /// [`KinematicsError::WrongLength`] if `q` (argument `q`) or `ws`
    /// (argument `workspace`, made for another chain) does not have
    /// [`dof`](Self::dof) entries; `ws` is then left unchanged. The check is
    /// two integer comparisons, so this is also the fast path.
    pub fn update(&self, q: &[f64], ws: &mut KinematicsWorkspace) -> Result<(), KinematicsError> {
        self.check_lengths("q", q.len(), ws)?;
        let mut rotation = Matrix3::identity();
        let mut position = Vector3::zeros();
        for (joint, ((placement, kind), &coordinate)) in self
            .joint_placements
            .iter()
            .zip(&self.joint_kinds)
            .zip(q)
            .enumerate()
        {
            position += rotation * placement.translation;
            rotation *= placement.rotation;
            let axis = rotation.column(2).into_owned();
            ws.joint_origins[joint] = position;
            ws.joint_axes[joint] = axis;
            if kind.is_rotational() {
                let (sin, cos) = coordinate.sin_cos();
                let x = rotation.column(0).into_owned();
                let y = rotation.column(1).into_owned();
                rotation.set_column(0, &(x * cos + y * sin));
                rotation.set_column(1, &(y * cos - x * sin));
            } else {
                position += axis * coordinate;
            }
        }
        ws.position = position + rotation * self.last_joint_to_tool.translation;
        ws.rotation = rotation * self.last_joint_to_tool.rotation;

        let tool_point = ws.position;
        for (joint, kind) in self.joint_kinds.iter().enumerate() {
            let axis = ws.joint_axes[joint];
            let (linear, angular) = if kind.is_rotational() {
                (axis.cross(&(tool_point - ws.joint_origins[joint])), axis)
            } else {
                (axis, Vector3::zeros())
            };
            ws.linear_columns[joint] = linear;
            ws.angular_columns[joint] = angular;
            let mut column = ws.jacobian.column_mut(joint);
            column.fixed_rows_mut::<3>(0).copy_from(&linear);
            column.fixed_rows_mut::<3>(3).copy_from(&angular);
        }
        Ok(())
    }

    /// Computes, for joint velocities `qdot` and the q of the last
    /// [`update`](Self::update) of `ws`, the 3 × n matrices
    /// ∂(Jp(q) q̇)/∂q and ∂(Jr(q) q̇)/∂q, and the tool velocities Jp q̇ and
    /// Jr q̇, into `ws` (see
    /// [`KinematicsWorkspace::linear_rate_derivative`]). Base frame, SI units.
    ///
    /// Uses the closed-form column rules (see the crate documentation), which
    /// hold for revolute and prismatic joints alike because a prismatic
    /// column has j_r = 0:
    /// column l of ∂(Jp q̇)/∂q is j_{r,l} × Σ_{j≥l} q̇_j j_{p,j} + (Σ_{j<l} q̇_j j_{r,j}) × j_{p,l},
    /// column l of ∂(Jr q̇)/∂q is j_{r,l} × Σ_{j>l} q̇_j j_{r,j},
    /// evaluated with running sums in O(n). No allocation.
    ///
    /// # Errors
    /// [`KinematicsError::WrongLength`] if `qdot` (argument `qdot`) or `ws`
    /// (argument `workspace`) does not have [`dof`](Self::dof) entries; `ws`
    /// is then left unchanged.
    pub fn jacobian_rate_derivative(
        &self,
        qdot: &[f64],
        ws: &mut KinematicsWorkspace,
    ) -> Result<(), KinematicsError> {
        self.check_lengths("qdot", qdot.len(), ws)?;
        // Backward pass: the terms that sum over the joints from l on.
        let mut linear_from_l = Vector3::zeros();
        let mut angular_after_l = Vector3::zeros();
        for (joint, ((linear, angular), &rate)) in ws
            .linear_columns
            .iter()
            .zip(&ws.angular_columns)
            .zip(qdot)
            .enumerate()
            .rev()
        {
            linear_from_l += linear * rate;
            ws.linear_rate_derivative
                .set_column(joint, &angular.cross(&linear_from_l));
            ws.angular_rate_derivative
                .set_column(joint, &angular.cross(&angular_after_l));
            angular_after_l += angular * rate;
        }
        // Forward pass: the angular velocity of the links before joint l.
        let mut angular_before_l = Vector3::zeros();
        for (joint, ((linear, angular), &rate)) in ws
            .linear_columns
            .iter()
            .zip(&ws.angular_columns)
            .zip(qdot)
            .enumerate()
        {
            let mut column = ws.linear_rate_derivative.column_mut(joint);
            column += angular_before_l.cross(linear);
            angular_before_l += angular * rate;
        }
        ws.linear_velocity = linear_from_l;
        ws.angular_velocity = angular_after_l;
        Ok(())
    }

    /// Checks an argument's length and the workspace's size against the chain.
    fn check_lengths(
        &self,
        argument: &'static str,
        actual: usize,
        ws: &KinematicsWorkspace,
    ) -> Result<(), KinematicsError> {
        let expected = self.dof();
        if actual != expected {
            return Err(KinematicsError::WrongLength {
                argument,
                expected,
                actual,
            });
        }
        if ws.dof() != expected {
            return Err(KinematicsError::WrongLength {
                argument: "workspace",
                expected,
                actual: ws.dof(),
            });
        }
        Ok(())
    }
}
