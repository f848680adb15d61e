//! Small problems for the solvers' unit tests.

use mpc_core::{
    Constraints, Curvature, CurvatureKind, DenseMatrix, GaussNewton, LinearConstraints, Problem,
};

pub(crate) const INF: f64 = f64::INFINITY;

/// Which capabilities a test problem offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Offer {
    GradientOnly,
    ExactHessian,
    GaussNewton,
}

/// `f(µ) = ½ Σ wᵢ (µᵢ − tᵢ)²`, offered as gradient only, with its Hessian, or as residuals.
pub(crate) struct Quadratic {
    pub(crate) constraints: Constraints,
    pub(crate) target: Vec<f64>,
    pub(crate) weight: Vec<f64>,
    pub(crate) offer: Offer,
}

impl Quadratic {
    pub(crate) fn new(constraints: Constraints, target: &[f64]) -> Self {
        Self {
            weight: vec![1.0; target.len()],
            target: target.to_vec(),
            constraints,
            offer: Offer::GradientOnly,
        }
    }

    pub(crate) fn offering(mut self, offer: Offer) -> Self {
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

/// The 2-D Rosenbrock function `100(µ₁ − µ₀²)² + (1 − µ₀)²`, optionally with its exact
/// (indefinite away from the valley) Hessian or as residuals `(10(µ₁ − µ₀²), 1 − µ₀)`.
pub(crate) struct Rosenbrock {
    pub(crate) constraints: Constraints,
    pub(crate) offer: Offer,
}

impl Problem for Rosenbrock {
    type Workspace = ();
    fn dimension(&self) -> usize {
        2
    }
    fn workspace(&self) {}
    fn constraints(&self) -> &Constraints {
        &self.constraints
    }
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        100.0 * (mu[1] - mu[0] * mu[0]).powi(2) + (1.0 - mu[0]).powi(2)
    }
    fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        let valley = mu[1] - mu[0] * mu[0];
        gradient[0] = -400.0 * mu[0] * valley - 2.0 * (1.0 - mu[0]);
        gradient[1] = 200.0 * valley;
        self.cost(ws, mu)
    }
    fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> {
        (self.offer == Offer::ExactHessian).then_some(self as _)
    }
    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
        (self.offer == Offer::GaussNewton).then_some(self as _)
    }
}

impl Curvature for Rosenbrock {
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
        hessian.set(0, 0, 1200.0 * mu[0] * mu[0] - 400.0 * mu[1] + 2.0);
        hessian.set(0, 1, -400.0 * mu[0]);
        hessian.set(1, 0, -400.0 * mu[0]);
        hessian.set(1, 1, 200.0);
        self.cost_gradient(ws, mu, gradient)
    }
}

impl GaussNewton for Rosenbrock {
    type Workspace = ();
    fn residual_count(&self) -> usize {
        2
    }
    fn cost_offset(&self) -> f64 {
        0.0
    }
    fn residuals(&self, _: &mut (), mu: &[f64], r: &mut [f64], j: &mut DenseMatrix) {
        // f = ½‖r‖² with r = (√200 (µ₁ − µ₀²), √2 (1 − µ₀)).
        let (a, b) = (200.0_f64.sqrt(), 2.0_f64.sqrt());
        r[0] = a * (mu[1] - mu[0] * mu[0]);
        r[1] = b * (1.0 - mu[0]);
        j.set(0, 0, -2.0 * a * mu[0]);
        j.set(0, 1, a);
        j.set(1, 0, -b);
        j.set(1, 1, 0.0);
    }
}

/// A cost that is NaN everywhere, or whose gradient turns NaN for `µ₀ > 0.5`.
pub(crate) struct Poisoned {
    pub(crate) constraints: Constraints,
    pub(crate) everywhere: bool,
}

impl Problem for Poisoned {
    type Workspace = ();
    fn dimension(&self) -> usize {
        1
    }
    fn workspace(&self) {}
    fn constraints(&self) -> &Constraints {
        &self.constraints
    }
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        if self.everywhere {
            f64::NAN
        } else {
            (mu[0] - 2.0).powi(2)
        }
    }
    fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        gradient[0] = if mu[0] > 0.5 {
            f64::NAN
        } else {
            2.0 * (mu[0] - 2.0)
        };
        self.cost(ws, mu)
    }
}

/// `0 ≤ µ ≤ 10` with `µ₀ + µ₁ = 1` (an equality `l = u`).
pub(crate) fn simplex_equality() -> Constraints {
    let a = DenseMatrix::from_rows(&[&[1.0, 1.0]], 2).unwrap();
    let linear = LinearConstraints::new(a, vec![0.0], vec![1.0], vec![1.0]).unwrap();
    Constraints::with_bounds(vec![0.0; 2], vec![10.0; 2])
        .unwrap()
        .with_linear(linear)
        .unwrap()
}

/// `µ₀ + µ₁ ≥ 3` stated four ways (twice, scaled by 2, as `−µ₀ − µ₁ ≤ −3`), plus the
/// equality `µ₀ − µ₁ = 0` twice.
pub(crate) fn redundant_rows() -> Constraints {
    let a = DenseMatrix::from_rows(
        &[
            &[1.0, 1.0],
            &[1.0, 1.0],
            &[2.0, 2.0],
            &[-1.0, -1.0],
            &[1.0, -1.0],
            &[1.0, -1.0],
        ],
        2,
    )
    .unwrap();
    let linear = LinearConstraints::new(
        a,
        vec![0.0; 6],
        vec![3.0, 3.0, 6.0, -INF, 0.0, 0.0],
        vec![INF, INF, INF, -3.0, 0.0, 0.0],
    )
    .unwrap();
    Constraints::unconstrained(2).with_linear(linear).unwrap()
}

/// `µ ≥ 0`, `µ₀ + µ₁ ≥ 2` and `µ₀ + µ₁ ≤ 1`: an empty set.
pub(crate) fn empty_set() -> Constraints {
    let a = DenseMatrix::from_rows(&[&[1.0, 1.0], &[1.0, 1.0]], 2).unwrap();
    let linear = LinearConstraints::new(a, vec![0.0; 2], vec![2.0, -INF], vec![INF, 1.0]).unwrap();
    Constraints::with_bounds(vec![0.0; 2], vec![INF; 2])
        .unwrap()
        .with_linear(linear)
        .unwrap()
}

/// The box `[lo, hi]ⁿ`.
pub(crate) fn cube(n: usize, lo: f64, hi: f64) -> Constraints {
    Constraints::with_bounds(vec![lo; n], vec![hi; n]).unwrap()
}
