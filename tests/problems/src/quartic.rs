//! A separable quartic on a box with inequality and equality rows: the allocation tests' problem,
//! with every derivative capability.

use mpc_core::{
    Constraints, Curvature, CurvatureKind, DenseMatrix, GaussNewton, LinearConstraints, Problem,
};

use crate::Offer;

const M: usize = 12;

/// `f(µ) = Σ ½eᵢ² + ⅛eᵢ⁴` with `e = µ − t`, as residuals `(eᵢ, ½eᵢ²)`, with its exact Hessian,
/// or gradient only; `0 ≤ µ ≤ 1` and rows `µᵢ + µᵢ₊₁ ≤ 1.2` for even `i`, `Σµ = 4` (equality).
pub struct Quartic {
    constraints: Constraints,
    target: [f64; M],
    offer: Offer,
}

impl Quartic {
    /// The number of variables.
    pub const DIMENSION: usize = M;

    /// The problem offering `offer` (its constraints are fixed).
    pub fn new(offer: Offer) -> Self {
        let mut rows = Vec::new();
        for i in (0..M).step_by(2) {
            let mut row = [0.0; M];
            row[i] = 1.0;
            row[i + 1] = 1.0;
            rows.push(row);
        }
        rows.push([1.0; M]);
        let refs: Vec<&[f64]> = rows.iter().map(|r| &r[..]).collect();
        let count = rows.len();
        let mut lower = vec![f64::NEG_INFINITY; count];
        let mut upper = vec![1.2; count];
        lower[count - 1] = 4.0;
        upper[count - 1] = 4.0;
        let linear = LinearConstraints::new(
            DenseMatrix::from_rows(&refs, M).expect("constant data"),
            vec![0.0; count],
            lower,
            upper,
        )
        .expect("constant data");
        let mut target = [0.0; M];
        for (i, t) in target.iter_mut().enumerate() {
            *t = 1.5 * ((i as f64) * 0.7).sin();
        }
        Self {
            constraints: Constraints::with_bounds(vec![0.0; M], vec![1.0; M])
                .expect("constant data")
                .with_linear(linear)
                .expect("constant data"),
            target,
            offer,
        }
    }
}

impl Problem for Quartic {
    type Workspace = ();
    fn dimension(&self) -> usize {
        M
    }
    fn workspace(&self) {}
    fn constraints(&self) -> &Constraints {
        &self.constraints
    }
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        mu.iter()
            .zip(&self.target)
            .map(|(m, t)| 0.5 * (m - t).powi(2) + 0.125 * (m - t).powi(4))
            .sum()
    }
    fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        for ((g, m), t) in gradient.iter_mut().zip(mu).zip(&self.target) {
            let e = m - t;
            *g = e + 0.5 * e.powi(3);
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

impl Curvature for Quartic {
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
        for (i, (m, t)) in mu.iter().zip(&self.target).enumerate() {
            hessian.set(i, i, 1.0 + 1.5 * (m - t).powi(2));
        }
        self.cost_gradient(ws, mu, gradient)
    }
}

impl GaussNewton for Quartic {
    type Workspace = ();
    fn residual_count(&self) -> usize {
        2 * M
    }
    fn cost_offset(&self) -> f64 {
        0.0
    }
    fn residuals(&self, _: &mut (), mu: &[f64], r: &mut [f64], j: &mut DenseMatrix) {
        j.fill_zero();
        for (i, (m, t)) in mu.iter().zip(&self.target).enumerate() {
            let e = m - t;
            r[i] = e;
            r[M + i] = 0.5 * e * e;
            j.set(i, i, 1.0);
            j.set(M + i, i, e);
        }
    }
}
