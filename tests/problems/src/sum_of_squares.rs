//! A test problem for the derivative checkers, with every capability and switchable faults
//! (each fault a deliberate mistake the checkers must catch).
//!
//! `f(µ) = ½ Σₖ rₖ(µ)² + c` with `rₖ = sin(µₖ) + µₖ₊₁²` (k < m − 1) and `r_{m−1} = µ₀ − 1`, split
//! into the terms "waves" (the first m − 1 residuals), "anchor" (the last) and "offset" (c).

use mpc_core::{
    Constraints, CostTerms, Curvature, CurvatureKind, DenseMatrix, GaussNewton, Problem,
};

/// A deliberate mistake in one derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// Everything correct.
    None,
    /// The gradient of term `.0` is off in component `.1` (and so is the total gradient).
    TermGradient(usize, usize),
    /// The Jacobian entry `(.0, .1)` is off.
    Jacobian(usize, usize),
    /// The Hessian entries `(.0, .1)` and `(.1, .0)` are off by the same amount.
    Hessian(usize, usize),
    /// Only the Hessian entry `(.0, .1)` is off.
    AsymmetricHessian(usize, usize),
    /// The Gauss-Newton offset is wrong.
    Offset,
    /// The terms do not sum to the cost.
    TermSum,
}

/// `f(µ) = ½ Σₖ rₖ(µ)² + c` of the module documentation, with a planted [`Fault`].
pub struct SumOfSquares {
    /// The bounds and linear rows.
    pub constraints: Constraints,
    /// The planted mistake.
    pub fault: Fault,
    /// Whether [`Problem::cost_terms`] is offered.
    pub expose_terms: bool,
    /// The [`Problem::curvature`] offered (`None`: none).
    pub curvature: Option<CurvatureKind>,
    /// Whether the PSD kind returns the full (possibly indefinite) Hessian instead of `JᵀJ`.
    pub claim_indefinite_psd: bool,
}

const OFFSET: f64 = 0.75;
const TERM_NAMES: [&str; 3] = ["waves", "anchor", "offset"];

impl SumOfSquares {
    /// The problem in `dimension` variables, unconstrained, without faults or optional
    /// capabilities but Gauss-Newton.
    pub fn new(dimension: usize) -> Self {
        Self {
            constraints: Constraints::unconstrained(dimension),
            fault: Fault::None,
            expose_terms: false,
            curvature: None,
            claim_indefinite_psd: false,
        }
    }

    fn residual_rows(&self, mu: &[f64], residuals: &mut [f64], jacobian: &mut DenseMatrix) {
        let m = mu.len();
        jacobian.fill_zero();
        for k in 0..m - 1 {
            residuals[k] = mu[k].sin() + mu[k + 1] * mu[k + 1];
            jacobian.set(k, k, mu[k].cos());
            jacobian.set(k, k + 1, 2.0 * mu[k + 1]);
        }
        residuals[m - 1] = mu[0] - 1.0;
        jacobian.set(m - 1, 0, 1.0);
    }

    /// Term `term`'s value and gradient, with the fault applied.
    fn term(&self, term: usize, mu: &[f64], gradient: &mut [f64]) -> f64 {
        let m = mu.len();
        let mut residuals = vec![0.0; m];
        let mut jacobian = DenseMatrix::zeros(m, m);
        self.residual_rows(mu, &mut residuals, &mut jacobian);
        let rows = match term {
            0 => 0..m - 1,
            1 => m - 1..m,
            _ => 0..0,
        };
        gradient.fill(0.0);
        let mut value = if term == 2 { OFFSET } else { 0.0 };
        for k in rows {
            value += 0.5 * residuals[k] * residuals[k];
            for (i, g) in gradient.iter_mut().enumerate() {
                *g += residuals[k] * jacobian.get(k, i);
            }
        }
        if let Fault::TermGradient(t, i) = self.fault {
            if t == term {
                gradient[i] += 0.1 * (1.0 + gradient[i].abs());
            }
        }
        if self.fault == Fault::TermSum && term == 2 {
            value += 1e-3;
        }
        value
    }
}

impl Problem for SumOfSquares {
    type Workspace = ();

    fn dimension(&self) -> usize {
        self.constraints.dimension()
    }

    fn workspace(&self) {}

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        let mut scratch = vec![0.0; mu.len()];
        (0..3).map(|t| self.term(t, mu, &mut scratch)).sum::<f64>()
            - if self.fault == Fault::TermSum {
                1e-3
            } else {
                0.0
            }
    }

    fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        let mut term = vec![0.0; mu.len()];
        gradient.fill(0.0);
        for t in 0..3 {
            self.term(t, mu, &mut term);
            for (g, d) in gradient.iter_mut().zip(&term) {
                *g += d;
            }
        }
        self.cost(ws, mu)
    }

    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
        Some(self)
    }

    fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> {
        self.curvature
            .map(|_| self as &dyn Curvature<Workspace = ()>)
    }

    fn cost_terms(&self) -> Option<&dyn CostTerms<Workspace = ()>> {
        self.expose_terms
            .then_some(self as &dyn CostTerms<Workspace = ()>)
    }
}

impl GaussNewton for SumOfSquares {
    type Workspace = ();

    fn residual_count(&self) -> usize {
        self.dimension()
    }

    fn cost_offset(&self) -> f64 {
        if self.fault == Fault::Offset {
            OFFSET + 0.5
        } else {
            OFFSET
        }
    }

    fn residuals(&self, _: &mut (), mu: &[f64], residuals: &mut [f64], jacobian: &mut DenseMatrix) {
        self.residual_rows(mu, residuals, jacobian);
        if let Fault::Jacobian(row, col) = self.fault {
            jacobian.add(row, col, 0.1 * (1.0 + jacobian.get(row, col).abs()));
        }
    }
}

impl Curvature for SumOfSquares {
    type Workspace = ();

    fn curvature_kind(&self) -> CurvatureKind {
        self.curvature.unwrap_or(CurvatureKind::Exact)
    }

    fn cost_gradient_curvature(
        &self,
        ws: &mut (),
        mu: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64 {
        let m = mu.len();
        let mut residuals = vec![0.0; m];
        let mut jacobian = DenseMatrix::zeros(m, m);
        self.residual_rows(mu, &mut residuals, &mut jacobian);
        hessian.fill_zero();
        for i in 0..m {
            for j in 0..m {
                let jtj: f64 = (0..m)
                    .map(|k| jacobian.get(k, i) * jacobian.get(k, j))
                    .sum();
                hessian.set(i, j, jtj);
            }
        }
        let exact = self.curvature_kind() == CurvatureKind::Exact || self.claim_indefinite_psd;
        if exact {
            for k in 0..m - 1 {
                hessian.add(k, k, -residuals[k] * mu[k].sin());
                hessian.add(k + 1, k + 1, 2.0 * residuals[k]);
            }
        }
        match self.fault {
            Fault::Hessian(i, j) => {
                hessian.add(i, j, 0.1);
                if i != j {
                    hessian.add(j, i, 0.1);
                }
            }
            Fault::AsymmetricHessian(i, j) => hessian.add(i, j, 0.1),
            _ => {}
        }
        self.cost_gradient(ws, mu, gradient)
    }
}

impl CostTerms for SumOfSquares {
    type Workspace = ();

    fn term_count(&self) -> usize {
        3
    }

    fn term_name(&self, term: usize) -> &str {
        TERM_NAMES[term]
    }

    fn term_cost_gradient(&self, _: &mut (), term: usize, mu: &[f64], gradient: &mut [f64]) -> f64 {
        self.term(term, mu, gradient)
    }
}

/// Points that exercise every component (none special, some large).
pub const POINTS: [[f64; 4]; 4] = [
    [0.3, -0.7, 1.1, 0.2],
    [-2.0, 0.5, 0.0, 3.0],
    [10.0, -4.0, 2.5, -0.1],
    [1.0, 1.0, 1.0, 1.0],
];
