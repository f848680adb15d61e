//! The tool-tilt cone: the optional nonlinear constraint `n_iᵀ n_{d,t,i} ≥ cos α_max` of the
//! OCP at every predicted step ([`crate::PpfcParameters::tilt_cone_deg`]).

use mpc_core::{DenseMatrix, NonlinearConstraints};

use crate::workspace::PpfcWorkspace;
use crate::PpfcProblem;

/// One row per predicted stage i = 1 … h_p: the cosine `n_iᵀ n_{d,t,i}` of the angle between the
/// predicted tool axis and the desired normal (7) at the predicted position (the segment of the
/// frozen mode K̂_i), bounded below by `cos α_max`. Offered by [`PpfcProblem`] through
/// `Problem::nonlinear_constraints` only when the cone is set.
impl NonlinearConstraints for PpfcProblem {
    type Workspace = PpfcWorkspace;

    fn constraint_count(&self) -> usize {
        self.tilt_lower.len()
    }

    fn lower(&self) -> &[f64] {
        &self.tilt_lower
    }

    fn upper(&self) -> &[f64] {
        &self.tilt_upper
    }

    fn row_name(&self, row: usize) -> Option<&str> {
        self.tilt_names.get(row).map(String::as_str)
    }

    fn values(&self, workspace: &mut PpfcWorkspace, mu: &[f64], values: &mut [f64]) {
        self.tilt_rows(workspace, mu, values, None);
    }

    fn values_jacobian(
        &self,
        workspace: &mut PpfcWorkspace,
        mu: &[f64],
        values: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        self.tilt_rows(workspace, mu, values, Some(jacobian));
    }
}
