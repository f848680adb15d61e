//! Optional capabilities a problem may offer: Gauss-Newton residuals, curvature, cost terms.

use crate::{DenseMatrix, TermSelection};

/// Gauss-Newton form of the cost: `f(µ) = ½‖r(µ)‖² + c` with residuals `r ∈ Rʳ`.
///
/// A solver builds the curvature `JᵀJ` from the residual Jacobian `J = ∂r/∂µ` (r × m).
pub trait GaussNewton {
    /// The problem's workspace type.
    type Workspace;

    /// Number of residuals `r`.
    fn residual_count(&self) -> usize;

    /// The constant `c` in `f = ½‖r‖² + c`.
    fn cost_offset(&self) -> f64;

    /// Writes `r(µ)` into `residuals` (r entries) and `∂r/∂µ` into `jacobian` (r × m). No allocation.
    fn residuals(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        residuals: &mut [f64],
        jacobian: &mut DenseMatrix,
    );
}

/// Which kind of matrix a [`Curvature`] provides.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurvatureKind {
    /// The exact Hessian `∇²f(µ)`; it may be indefinite.
    Exact,
    /// A positive semidefinite approximation (e.g. the Gauss-Newton matrix `JᵀJ`).
    PositiveSemidefinite,
}

/// A curvature matrix of the cost, evaluated with the cost and gradient in one pass.
pub trait Curvature {
    /// The problem's workspace type.
    type Workspace;

    /// Whether the matrix is exact or a positive semidefinite approximation.
    fn curvature_kind(&self) -> CurvatureKind;

    /// Writes `∇f(µ)` into `gradient` and the curvature matrix (m × m, symmetric, both triangles
    /// filled) into `hessian`; returns `f(µ)`. No allocation.
    fn cost_gradient_curvature(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64;
}

/// The cost as a sum of named terms `f(µ) = Σₜ fₜ(µ)`, so a gradient check can name a faulty term.
pub trait CostTerms {
    /// The problem's workspace type.
    type Workspace;

    /// Number of terms.
    fn term_count(&self) -> usize;

    /// Name of term `term` (e.g. `"plane distance (11)"`).
    fn term_name(&self, term: usize) -> &str;

    /// Value of term `term` at µ, with its gradient written into `gradient`. No allocation.
    fn term_cost_gradient(
        &self,
        workspace: &mut Self::Workspace,
        term: usize,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64;

    /// Value of the sum of the terms in `terms` at µ, with its gradient written into `gradient`
    /// (indices at or beyond [`CostTerms::term_count`] are ignored).
    ///
    /// The default evaluates each selected term with [`CostTerms::term_cost_gradient`] into
    /// `scratch` (m entries, caller-owned) and sums them; a problem whose terms share work (the
    /// kinematics of one prediction, say) overrides it to evaluate them in one pass. No
    /// allocation.
    fn selected_cost_gradient(
        &self,
        workspace: &mut Self::Workspace,
        terms: TermSelection,
        mu: &[f64],
        gradient: &mut [f64],
        scratch: &mut [f64],
    ) -> f64 {
        gradient.fill(0.0);
        let mut value = 0.0;
        for term in terms.iter().take_while(|t| *t < self.term_count()) {
            value += self.term_cost_gradient(workspace, term, mu, scratch);
            for (g, s) in gradient.iter_mut().zip(scratch.iter()) {
                *g += s;
            }
        }
        value
    }
}
