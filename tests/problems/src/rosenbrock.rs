//! The chained Rosenbrock function in any dimension, unconstrained or with bounds, with optional
//! Gauss-Newton residuals and exact Hessian.
//!
//! `f(µ) = Σᵢ₌₀^{n−2} 100 (µᵢ₊₁ − µᵢ²)² + (1 − µᵢ)²`, the standard start is
//! `(−1.2, 1, −1.2, 1, …)` and the unconstrained minimum is `f(1, …, 1) = 0`. For `n ≥ 4` the
//! function also has a local minimum near `(−1, 1, …, 1)`, so a local solver may legitimately stop
//! there from some starts. With `µ ≤ 0.5` the minimiser is known for a few dimensions
//! ([`BOUNDED_MINIMA`]).
//!
//! As a sum of squares it offers the Gauss-Newton form `f = ½‖r‖²` with
//! `r₂ᵢ = √200 (µᵢ₊₁ − µᵢ²)` and `r₂ᵢ₊₁ = √2 (1 − µᵢ)`, so solvers' Gauss-Newton path gets
//! exercised; [`Rosenbrock::without_gauss_newton`] hides it (solvers then fall back to BFGS or
//! the exact Hessian). The cost is also split into the terms `"valley"` (the `100(·)²` part) and
//! `"distance to one"` (the `(1 − µᵢ)²` part).
//!
//! # Example
//! ```
//! use mpc_core::Problem;
//! use mpc_test_problems::rosenbrock::Rosenbrock;
//!
//! let free = Rosenbrock::new(4)?;
//! assert_eq!(free.start(), vec![-1.2, 1.0, -1.2, 1.0]);
//! assert_eq!(free.cost(&mut (), &[1.0; 4]), 0.0);
//! assert!(free.gauss_newton().is_some());
//!
//! let capped = Rosenbrock::bounded(2, 0.5)?.without_gauss_newton();
//! assert!(capped.gauss_newton().is_none());
//! assert_eq!(capped.optimum_value(), Some(0.25)); // at (0.5, 0.25)
//! # Ok::<(), mpc_core::CoreError>(())
//! ```

use mpc_core::{
    Constraints, CoreError, CostTerms, Curvature, CurvatureKind, DenseMatrix, GaussNewton, Problem,
};

use crate::Offer;

const VALLEY: f64 = 100.0;

/// Minimisers of the chained Rosenbrock function subject to `µ ≤ 0.5`, for `n = 2, 3, 4, 5, 10`:
/// `µ₀` sits on its bound, the others are free. For `n = 2` it is `(0.5, 0.25)` exactly, with value
/// `0.25`; the others were computed by a projected Newton method to a projected gradient below
/// `1e-13` (values 0.806930693069307, 1.66787512266307, 2.64566588762686, 7.59481294894687); a
/// multi-start search over `[−2.5, 0.5]ⁿ` found no lower KKT point.
pub const BOUNDED_MINIMA: [&[f64]; 5] = [
    &[0.5, 0.25],
    &[0.5, 0.2574257425742575, 0.06626801293990787],
    &[
        0.5,
        0.2622132052888702,
        0.07797600497808238,
        0.006080257352341927,
    ],
    &[
        0.5,
        0.26303737934581833,
        0.07996232778898614,
        0.016231657292508184,
        0.0002634666984614341,
    ],
    &[
        0.5,
        0.26306598272517784,
        0.08003111375648665,
        0.01657423429055959,
        0.010380676308272482,
        0.010212005158611488,
        0.010208410849102708,
        0.010204212096910574,
        0.010004085093582908,
        0.00010008171855964774,
    ],
];

/// The chained Rosenbrock problem (workspace `()`); see the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct Rosenbrock {
    constraints: Constraints,
    gauss_newton: bool,
    exact_hessian: bool,
}

impl Rosenbrock {
    /// The unconstrained problem in `dimension ≥ 2` variables, with Gauss-Newton residuals.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] for `dimension < 2`.
    pub fn new(dimension: usize) -> Result<Self, CoreError> {
        if dimension < 2 {
            return Err(CoreError::InvalidSetting {
                field: "dimension",
                reason: format!(
                    "the chained Rosenbrock function needs at least 2, got {dimension}"
                ),
            });
        }
        Ok(Self {
            constraints: Constraints::unconstrained(dimension),
            gauss_newton: true,
            exact_hessian: false,
        })
    }

    /// The problem with every `µᵢ ≤ upper` (e.g. `0.5`, which cuts off the optimum at 1).
    ///
    /// # Errors
    /// As [`Rosenbrock::new`], and [`CoreError::NonFinite`] for a NaN `upper`.
    pub fn bounded(dimension: usize, upper: f64) -> Result<Self, CoreError> {
        let lower = vec![f64::NEG_INFINITY; dimension];
        Self::new(dimension)?.with_bounds(lower, vec![upper; dimension])
    }

    /// Replaces the bounds.
    ///
    /// # Errors
    /// As [`Constraints::with_bounds`], or [`CoreError::DimensionMismatch`] for bounds of another
    /// dimension.
    pub fn with_bounds(mut self, lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, CoreError> {
        if lower.len() != self.dimension() {
            return Err(CoreError::DimensionMismatch {
                what: "Rosenbrock bounds",
                expected: self.dimension(),
                found: lower.len(),
            });
        }
        self.constraints = Constraints::with_bounds(lower, upper)?;
        Ok(self)
    }

    /// The same problem without the Gauss-Newton capability.
    pub fn without_gauss_newton(mut self) -> Self {
        self.gauss_newton = false;
        self
    }

    /// The same problem offering exactly `offer`: the gradient only, the exact Hessian (no
    /// residuals), or the Gauss-Newton residuals (no Hessian).
    pub fn offering(mut self, offer: Offer) -> Self {
        self.gauss_newton = offer == Offer::GaussNewton;
        self.exact_hessian = offer == Offer::ExactHessian;
        self
    }

    /// The same problem with its exact Hessian as [`Problem::curvature`].
    pub fn with_exact_hessian(mut self) -> Self {
        self.exact_hessian = true;
        self
    }

    /// The standard start `(−1.2, 1, −1.2, 1, …)`.
    pub fn start(&self) -> Vec<f64> {
        (0..self.dimension())
            .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
            .collect()
    }

    /// The global minimum value where it is known (see [`Rosenbrock::optimum_point`]).
    pub fn optimum_value(&self) -> Option<f64> {
        self.optimum_point().map(|point| chained_cost(&point))
    }

    /// The global minimiser where it is known: `(1, …, 1)` when it is feasible, and for
    /// `µ ≤ 0.5` (no lower bound above the minimiser) with `n ∈ {2, 3, 4, 5, 10}` the minimiser
    /// of [`BOUNDED_MINIMA`]; `None` otherwise.
    pub fn optimum_point(&self) -> Option<Vec<f64>> {
        let ones = vec![1.0; self.dimension()];
        if self.constraints.bound_violation(&ones) == 0.0 {
            return Some(ones);
        }
        let point = BOUNDED_MINIMA
            .iter()
            .find(|point| point.len() == self.dimension())?;
        let capped = self.constraints.upper().iter().all(|u| *u == 0.5);
        let lower_free = self
            .constraints
            .lower()
            .iter()
            .zip(point.iter())
            .all(|(l, p)| l < p);
        (capped && lower_free).then(|| point.to_vec())
    }

    /// Writes the residuals and their Jacobian (the Jacobian is filled completely).
    fn residual_rows(mu: &[f64], residuals: &mut [f64], jacobian: &mut DenseMatrix) {
        let (valley, distance) = (200f64.sqrt(), 2f64.sqrt());
        jacobian.fill_zero();
        for i in 0..mu.len() - 1 {
            residuals[2 * i] = valley * (mu[i + 1] - mu[i] * mu[i]);
            residuals[2 * i + 1] = distance * (1.0 - mu[i]);
            jacobian.set(2 * i, i, -2.0 * valley * mu[i]);
            jacobian.set(2 * i, i + 1, valley);
            jacobian.set(2 * i + 1, i, -distance);
        }
    }
}

/// `Σ 100(µᵢ₊₁ − µᵢ²)² + (1 − µᵢ)²`.
fn chained_cost(mu: &[f64]) -> f64 {
    valley_cost(mu) + distance_cost(mu)
}

fn valley_cost(mu: &[f64]) -> f64 {
    mu.windows(2)
        .map(|w| VALLEY * (w[1] - w[0] * w[0]).powi(2))
        .sum()
}

fn distance_cost(mu: &[f64]) -> f64 {
    mu[..mu.len() - 1].iter().map(|m| (1.0 - m).powi(2)).sum()
}

/// Adds the gradient of the valley term into `gradient`.
fn add_valley_gradient(mu: &[f64], gradient: &mut [f64]) {
    for (i, w) in mu.windows(2).enumerate() {
        let valley = w[1] - w[0] * w[0];
        gradient[i] -= 4.0 * VALLEY * w[0] * valley;
        gradient[i + 1] += 2.0 * VALLEY * valley;
    }
}

/// Adds the gradient of the distance term into `gradient`.
fn add_distance_gradient(mu: &[f64], gradient: &mut [f64]) {
    for (g, m) in gradient.iter_mut().zip(&mu[..mu.len() - 1]) {
        *g -= 2.0 * (1.0 - m);
    }
}

impl Rosenbrock {
    /// Whether `mu` and `gradient` have the problem's dimension (NaN results otherwise).
    fn fits(&self, mu: &[f64], gradient: &mut [f64]) -> bool {
        let fits = mu.len() == self.dimension() && gradient.len() == self.dimension();
        if !fits {
            gradient.fill(f64::NAN);
        }
        fits
    }
}

impl Problem for Rosenbrock {
    type Workspace = ();

    fn dimension(&self) -> usize {
        self.constraints.dimension()
    }

    fn workspace(&self) -> Self::Workspace {}

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    /// The cost; NaN for a µ of the wrong length.
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        if mu.len() == self.dimension() {
            chained_cost(mu)
        } else {
            f64::NAN
        }
    }

    /// The cost and gradient; NaN (and a NaN gradient) for a µ or gradient of the wrong length.
    fn cost_gradient(&self, _: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        if !self.fits(mu, gradient) {
            return f64::NAN;
        }
        gradient.fill(0.0);
        add_valley_gradient(mu, gradient);
        add_distance_gradient(mu, gradient);
        chained_cost(mu)
    }

    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
        self.gauss_newton
            .then_some(self as &dyn GaussNewton<Workspace = ()>)
    }

    fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> {
        self.exact_hessian
            .then_some(self as &dyn Curvature<Workspace = ()>)
    }

    fn cost_terms(&self) -> Option<&dyn CostTerms<Workspace = ()>> {
        Some(self)
    }
}

impl GaussNewton for Rosenbrock {
    type Workspace = ();

    /// `2(n − 1)` residuals.
    fn residual_count(&self) -> usize {
        2 * (self.dimension() - 1)
    }

    fn cost_offset(&self) -> f64 {
        0.0
    }

    /// Writes NaN residuals for arguments of the wrong size.
    fn residuals(&self, _: &mut (), mu: &[f64], residuals: &mut [f64], jacobian: &mut DenseMatrix) {
        let rows = self.residual_count();
        let fits = mu.len() == self.dimension()
            && residuals.len() == rows
            && jacobian.rows() == rows
            && jacobian.cols() == self.dimension();
        if fits {
            Self::residual_rows(mu, residuals, jacobian);
        } else {
            residuals.fill(f64::NAN);
        }
    }
}

impl Curvature for Rosenbrock {
    type Workspace = ();

    fn curvature_kind(&self) -> CurvatureKind {
        CurvatureKind::Exact
    }

    /// Writes a NaN gradient for arguments of the wrong size.
    fn cost_gradient_curvature(
        &self,
        workspace: &mut (),
        mu: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64 {
        let m = self.dimension();
        if hessian.rows() != m || hessian.cols() != m {
            gradient.fill(f64::NAN);
            return f64::NAN;
        }
        let cost = self.cost_gradient(workspace, mu, gradient);
        if cost.is_nan() {
            return cost;
        }
        hessian.fill_zero();
        for (i, w) in mu.windows(2).enumerate() {
            let (x, y) = (w[0], w[1]);
            hessian.add(i, i, VALLEY * (12.0 * x * x - 4.0 * y) + 2.0);
            hessian.add(i, i + 1, -4.0 * VALLEY * x);
            hessian.add(i + 1, i, -4.0 * VALLEY * x);
            hessian.add(i + 1, i + 1, 2.0 * VALLEY);
        }
        cost
    }
}

const TERM_NAMES: [&str; 2] = ["valley", "distance to one"];

impl CostTerms for Rosenbrock {
    type Workspace = ();

    fn term_count(&self) -> usize {
        TERM_NAMES.len()
    }

    /// The name of `term`; `""` past the last term.
    fn term_name(&self, term: usize) -> &str {
        TERM_NAMES.get(term).copied().unwrap_or("")
    }

    /// Term 0 is the valley, term 1 the distance to one; NaN past the last term.
    fn term_cost_gradient(&self, _: &mut (), term: usize, mu: &[f64], gradient: &mut [f64]) -> f64 {
        if !self.fits(mu, gradient) {
            return f64::NAN;
        }
        gradient.fill(0.0);
        match term {
            0 => {
                add_valley_gradient(mu, gradient);
                valley_cost(mu)
            }
            1 => {
                add_distance_gradient(mu, gradient);
                distance_cost(mu)
            }
            _ => {
                gradient.fill(f64::NAN);
                f64::NAN
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use mpc_solvers::{check_curvature, check_gauss_newton, check_gradient, GradientCheckOptions};

    use super::*;

    #[test]
    fn values_at_the_start_and_the_optimum() {
        let problem = Rosenbrock::new(2).unwrap();
        assert!((problem.cost(&mut (), &problem.start()) - 24.2).abs() < 1e-12);
        let problem = Rosenbrock::new(5).unwrap();
        assert_eq!(problem.start(), [-1.2, 1.0, -1.2, 1.0, -1.2]);
        // Each of the four links: 100(1 − 1.44)² + 4.84 or 100(−1.2 − 1)² + 0.
        let expected = 2.0 * (100.0 * 0.44f64.powi(2) + 4.84) + 2.0 * 100.0 * 2.2f64.powi(2);
        assert!((problem.cost(&mut (), &problem.start()) - expected).abs() < 1e-9);
        assert_eq!(problem.optimum_value(), Some(0.0));
        assert_eq!(problem.optimum_point(), Some(vec![1.0; 5]));
        assert!(Rosenbrock::new(1).is_err());
        assert!(Rosenbrock::bounded(3, f64::NAN).is_err());
        assert!(Rosenbrock::new(3)
            .unwrap()
            .with_bounds(vec![0.0; 2], vec![1.0; 2])
            .is_err());
    }

    #[test]
    fn the_bounded_minima_are_kkt_points() {
        let expected = [
            0.25,
            0.806930693069307,
            1.66787512266307,
            2.64566588762686,
            7.59481294894687,
        ];
        for (point, value) in BOUNDED_MINIMA.iter().zip(expected) {
            let problem = Rosenbrock::bounded(point.len(), 0.5).unwrap();
            assert_eq!(problem.optimum_point().as_deref(), Some(*point));
            let f = problem.optimum_value().unwrap();
            assert!((f - value).abs() < 1e-13, "n = {}: {f}", point.len());
            let mut gradient = vec![0.0; point.len()];
            problem.cost_gradient(&mut (), point, &mut gradient);
            // µ₀ sits on its upper bound with the cost still decreasing upwards; the rest are free.
            assert!(gradient[0] < -0.1, "{gradient:?}");
            let free = gradient[1..].iter().fold(0.0_f64, |m, g| m.max(g.abs()));
            assert!(
                free < 1e-10,
                "n = {}: projected gradient {free}",
                point.len()
            );
            assert_eq!(problem.constraints().bound_violation(point), 0.0);
        }
        assert_eq!(
            Rosenbrock::bounded(2, 0.5).unwrap().optimum_value(),
            Some(0.25)
        );
        assert_eq!(Rosenbrock::bounded(6, 0.5).unwrap().optimum_value(), None);
        assert_eq!(Rosenbrock::bounded(3, 0.4).unwrap().optimum_value(), None);
        assert_eq!(
            Rosenbrock::bounded(2, 2.0).unwrap().optimum_value(),
            Some(0.0)
        );
    }

    #[test]
    fn every_capability_is_consistent() {
        let problem = Rosenbrock::new(6).unwrap().with_exact_hessian();
        let options = GradientCheckOptions::default();
        let points = [
            problem.start(),
            vec![0.3, -0.7, 1.1, 0.2, 2.0, -1.5],
            vec![1.0; 6],
        ];
        for mu in &points {
            let report = check_gradient(&problem, &mut (), mu, &options).unwrap();
            assert!(report.passed && report.terms.len() == 2, "{report}");
            let report = check_gauss_newton(&problem, &mut (), mu, &options)
                .unwrap()
                .unwrap();
            assert!(report.passed && report.residual_count == 10, "{report}");
            let report = check_curvature(&problem, &mut (), mu, &options)
                .unwrap()
                .unwrap();
            assert!(report.passed, "{report}");
        }
        let plain = Rosenbrock::new(6).unwrap().without_gauss_newton();
        assert!(plain.gauss_newton().is_none() && plain.curvature().is_none());
    }

    #[test]
    fn wrong_sizes_give_nan_instead_of_panicking() {
        let problem = Rosenbrock::new(3).unwrap().with_exact_hessian();
        let mut gradient = [0.0; 3];
        assert!(problem.cost(&mut (), &[1.0]).is_nan());
        assert!(problem
            .cost_gradient(&mut (), &[1.0; 2], &mut gradient)
            .is_nan());
        assert!(problem
            .term_cost_gradient(&mut (), 5, &[1.0; 3], &mut gradient)
            .is_nan());
        assert_eq!(problem.term_name(5), "");
        let mut residuals = [0.0; 4];
        problem.residuals(
            &mut (),
            &[1.0; 3],
            &mut residuals,
            &mut DenseMatrix::zeros(1, 1),
        );
        assert!(residuals.iter().all(|r| r.is_nan()));
        let mut hessian = DenseMatrix::zeros(2, 2);
        assert!(problem
            .cost_gradient_curvature(&mut (), &[1.0; 3], &mut gradient, &mut hessian)
            .is_nan());
    }
}
