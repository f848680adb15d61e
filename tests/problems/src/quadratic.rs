//! A separable weighted quadratic with every derivative capability.

use mpc_core::{Constraints, Curvature, CurvatureKind, DenseMatrix, GaussNewton, Problem};

use crate::Offer;

/// `f(µ) = ½ Σ wᵢ (µᵢ − tᵢ)²`, offered as gradient only, with its Hessian, or as residuals.
pub struct Quadratic {
    /// The bounds and linear rows.
    pub constraints: Constraints,
    /// The minimiser `t` without constraints.
    pub target: Vec<f64>,
    /// The weights `w` (all positive for a strictly convex cost).
    pub weight: Vec<f64>,
    /// The capabilities offered.
    pub offer: Offer,
}

impl Quadratic {
    /// `f(µ) = ½‖µ − target‖²` (unit weights) on `constraints`, offering the gradient only.
    pub fn new(constraints: Constraints, target: &[f64]) -> Self {
        Self {
            weight: vec![1.0; target.len()],
            target: target.to_vec(),
            constraints,
            offer: Offer::Gradient,
        }
    }

    /// The same problem offering `offer`.
    pub fn offering(mut self, offer: Offer) -> Self {
        self.offer = offer;
        self
    }
}

impl Problem for Quadratic {
    type Workspace = ();
    fn dimension(&self) -> usize {
        self.target.len()
    }
    fn workspace(&self) {}
    fn constraints(&self) -> &Constraints {
        &self.constraints
    }
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        mu.iter()
            .zip(&self.target)
            .zip(&self.weight)
            .map(|((m, t), w)| 0.5 * w * (m - t).powi(2))
            .sum()
    }
    fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        for (((g, m), t), w) in gradient
            .iter_mut()
            .zip(mu)
            .zip(&self.target)
            .zip(&self.weight)
        {
            *g = w * (m - t);
        }
        self.cost(ws, mu)
    }
    fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> {
        (self.offer == Offer::ExactHessian).then_some(self as _)
    }
    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
        (self.offer == Offer::GaussNewton).then_some(self as _)
    }
}

impl Curvature for Quadratic {
    type Workspace = ();
    fn curvature_kind(&self) -> CurvatureKind {
        CurvatureKind::Exact
    }
    fn cost_gradient_curvature(
        &self,
        ws: &mut (),
        mu: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64 {
        hessian.fill_zero();
        for (i, w) in self.weight.iter().enumerate() {
            hessian.set(i, i, *w);
        }
        self.cost_gradient(ws, mu, gradient)
    }
}

impl GaussNewton for Quadratic {
    type Workspace = ();
    fn residual_count(&self) -> usize {
        self.target.len()
    }
    fn cost_offset(&self) -> f64 {
        0.0
    }
    fn residuals(&self, _: &mut (), mu: &[f64], r: &mut [f64], j: &mut DenseMatrix) {
        j.fill_zero();
        for i in 0..mu.len() {
            let root = self.weight[i].sqrt();
            r[i] = root * (mu[i] - self.target[i]);
            j.set(i, i, root);
        }
    }
}
