//! Problems of the Hock–Schittkowski collection with bounds and linear constraints only.
//!
//! Source: W. Hock, K. Schittkowski, *Test Examples for Nonlinear Programming Codes*, Lecture
//! Notes in Economics and Mathematical Systems 187, Springer, 1981. Each problem keeps the
//! collection's numbering, its standard starting point (which may violate the bounds: HS21,
//! HS41, HS45 — solvers that need a bound-feasible start project it), and its published optimal
//! value and solution; where the optimum has a closed form (e.g. HS4: 8/3, HS53: 176/43) the exact
//! value is used instead of the printed digits.
//!
//! Inequalities `g(x) ≥ 0` become rows `l ≤ A x ≤ u` of [`mpc_core::LinearConstraints`].
//!
//! Some problems also carry their exact Hessian and, where the cost is a sum of squares, its
//! Gauss-Newton residuals; [`HsProblem::offering`] chooses which of them the solvers see
//! ([`Offer`]), so one problem runs with every curvature source. [`curvature`] adds HS-style
//! problems whose curvature is singular, nearly singular or indefinite.
//!
//! # Example
//! ```
//! use mpc_core::Problem;
//! use mpc_tests::hock_schittkowski;
//!
//! for case in hock_schittkowski::all() {
//!     let mut workspace = case.workspace();
//!     assert_eq!(case.start().len(), case.dimension());
//!     // A solver would run here from `case.start()`; the published solution attains the optimum.
//!     if let Some(point) = case.optimum_point() {
//!         let f = case.cost(&mut workspace, point);
//!         assert!((f - case.optimum_value()).abs() <= 1e-6 * case.optimum_value().abs().max(1.0));
//!     }
//! }
//! assert!(hock_schittkowski::by_name("HS71").is_none(), "nonlinear constraints are not included");
//! ```

mod bounds;
pub mod curvature;
mod linear_equalities;
mod linear_inequalities;

use mpc_core::{
    Constraints, Curvature, CurvatureKind, DenseMatrix, GaussNewton, LinearConstraints, Problem,
};

/// The cost `f(x)` of a test problem.
type CostFn = fn(&[f64]) -> f64;
/// The gradient `∇f(x)`, written into the second argument.
type GradientFn = fn(&[f64], &mut [f64]);
/// The exact Hessian `∇²f(x)`, written (both triangles) into the second argument.
type HessianFn = fn(&[f64], &mut DenseMatrix);
/// The residuals `r(x)` and their Jacobian `∂r/∂x` of a cost `½‖r‖² + c`.
type ResidualFn = fn(&[f64], &mut [f64], &mut DenseMatrix);

/// The Gauss-Newton form `f = ½‖r‖² + offset` of a sum-of-squares cost.
#[derive(Debug, Clone, Copy)]
struct Residuals {
    count: usize,
    offset: f64,
    evaluate: ResidualFn,
}

/// Which derivative capability a problem offers the solvers, and so which curvature they use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Offer {
    /// The gradient only: the solvers use damped BFGS.
    Gradient,
    /// [`Problem::curvature`] with the exact Hessian.
    ExactHessian,
    /// [`Problem::gauss_newton`] with the residuals of a sum-of-squares cost.
    GaussNewton,
}

/// One Hock–Schittkowski problem: a [`Problem`] (with an empty workspace) plus its reference data.
#[derive(Debug, Clone)]
pub struct HsProblem {
    number: u32,
    name: String,
    constraints: Constraints,
    start: Vec<f64>,
    optimum_value: f64,
    optimum_point: Option<Vec<f64>>,
    cost: CostFn,
    gradient: GradientFn,
    hessian: Option<HessianFn>,
    residuals: Option<Residuals>,
    offer: Offer,
}

impl HsProblem {
    /// A problem in as many variables as `start` has, unconstrained until bounds or rows are added.
    fn new(number: u32, start: &[f64], cost: CostFn, gradient: GradientFn) -> Self {
        Self {
            number,
            name: format!("HS{number}"),
            constraints: Constraints::unconstrained(start.len()),
            start: start.to_vec(),
            optimum_value: f64::NAN,
            optimum_point: None,
            cost,
            gradient,
            hessian: None,
            residuals: None,
            offer: Offer::Gradient,
        }
    }

    /// Renames the problem (the HS-style problems of [`curvature`], which have number 0).
    fn named(mut self, name: &str) -> Self {
        self.name = name.to_owned();
        self
    }

    /// Adds the exact Hessian (offered once [`HsProblem::offering`] asks for it).
    fn hessian(mut self, hessian: HessianFn) -> Self {
        self.hessian = Some(hessian);
        self
    }

    /// Adds the Gauss-Newton form: `count` residuals with `f = ½‖r‖² + offset`.
    fn residuals(mut self, count: usize, offset: f64, evaluate: ResidualFn) -> Self {
        self.residuals = Some(Residuals {
            count,
            offset,
            evaluate,
        });
        self
    }

    /// Sets the bounds (the collection's data, consistent by construction).
    fn bounds(mut self, lower: &[f64], upper: &[f64]) -> Self {
        self.constraints = Constraints::with_bounds(lower.to_vec(), upper.to_vec())
            .expect("Hock–Schittkowski bounds are consistent");
        self
    }

    /// Adds the rows `lower ≤ A x ≤ upper` (the collection's data, consistent by construction).
    fn rows(mut self, rows: &[&[f64]], lower: &[f64], upper: &[f64]) -> Self {
        let matrix = DenseMatrix::from_rows(rows, self.start.len())
            .expect("Hock–Schittkowski rows have one entry per variable");
        let linear = LinearConstraints::new(
            matrix,
            vec![0.0; rows.len()],
            lower.to_vec(),
            upper.to_vec(),
        )
        .expect("Hock–Schittkowski rows are consistent");
        self.constraints = self
            .constraints
            .with_linear(linear)
            .expect("Hock–Schittkowski rows match the dimension");
        self
    }

    /// Sets the published optimum.
    fn optimum(mut self, value: f64, point: Option<&[f64]>) -> Self {
        self.optimum_value = value;
        self.optimum_point = point.map(<[f64]>::to_vec);
        self
    }

    /// The collection's number (e.g. 21); 0 for the HS-style problems of [`curvature`].
    pub fn number(&self) -> u32 {
        self.number
    }

    /// The name: `"HS"` followed by the number (e.g. `"HS21"`) for the collection's problems.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The collection's standard starting point (it may violate the bounds).
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// The published optimal objective value `f(x*)`.
    pub fn optimum_value(&self) -> f64 {
        self.optimum_value
    }

    /// The published solution `x*`, where the collection gives one.
    pub fn optimum_point(&self) -> Option<&[f64]> {
        self.optimum_point.as_deref()
    }

    /// The capabilities this problem can offer: always [`Offer::Gradient`], then
    /// [`Offer::ExactHessian`] and [`Offer::GaussNewton`] where it has them.
    pub fn offers(&self) -> Vec<Offer> {
        let mut offers = vec![Offer::Gradient];
        if self.hessian.is_some() {
            offers.push(Offer::ExactHessian);
        }
        if self.residuals.is_some() {
            offers.push(Offer::GaussNewton);
        }
        offers
    }

    /// The capability offered now ([`Offer::Gradient`] unless [`HsProblem::offering`] changed
    /// it).
    pub fn offer(&self) -> Offer {
        self.offer
    }

    /// The same problem offering `offer`; `None` when it has no such capability.
    pub fn offering(&self, offer: Offer) -> Option<Self> {
        self.offers().contains(&offer).then(|| Self {
            offer,
            ..self.clone()
        })
    }
}

impl Problem for HsProblem {
    type Workspace = ();

    fn dimension(&self) -> usize {
        self.start.len()
    }

    fn workspace(&self) -> Self::Workspace {}

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    /// The cost; NaN for a µ of the wrong length.
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        if mu.len() == self.dimension() {
            (self.cost)(mu)
        } else {
            f64::NAN
        }
    }

    /// The cost and gradient; NaN (and a NaN gradient) for a µ or gradient of the wrong length.
    fn cost_gradient(&self, _: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        if mu.len() == self.dimension() && gradient.len() == self.dimension() {
            (self.gradient)(mu, gradient);
            (self.cost)(mu)
        } else {
            gradient.fill(f64::NAN);
            f64::NAN
        }
    }

    fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> {
        (self.offer == Offer::ExactHessian && self.hessian.is_some()).then_some(self as _)
    }

    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
        (self.offer == Offer::GaussNewton && self.residuals.is_some()).then_some(self as _)
    }
}

impl Curvature for HsProblem {
    type Workspace = ();

    fn curvature_kind(&self) -> CurvatureKind {
        CurvatureKind::Exact
    }

    /// The cost, gradient and exact Hessian; NaN everywhere for arguments of the wrong size.
    fn cost_gradient_curvature(
        &self,
        workspace: &mut (),
        mu: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64 {
        let m = self.dimension();
        match self.hessian {
            Some(evaluate) if mu.len() == m && hessian.rows() == m && hessian.cols() == m => {
                hessian.fill_zero();
                evaluate(mu, hessian);
                self.cost_gradient(workspace, mu, gradient)
            }
            _ => {
                hessian.as_mut_slice().fill(f64::NAN);
                gradient.fill(f64::NAN);
                f64::NAN
            }
        }
    }
}

impl GaussNewton for HsProblem {
    type Workspace = ();

    fn residual_count(&self) -> usize {
        self.residuals.map_or(0, |r| r.count)
    }

    fn cost_offset(&self) -> f64 {
        self.residuals.map_or(0.0, |r| r.offset)
    }

    /// The residuals and Jacobian; NaN for arguments of the wrong size.
    fn residuals(&self, _: &mut (), mu: &[f64], residuals: &mut [f64], jacobian: &mut DenseMatrix) {
        match self.residuals {
            Some(form)
                if mu.len() == self.dimension()
                    && residuals.len() == form.count
                    && jacobian.rows() == form.count
                    && jacobian.cols() == self.dimension() =>
            {
                jacobian.fill_zero();
                (form.evaluate)(mu, residuals, jacobian);
            }
            _ => {
                residuals.fill(f64::NAN);
                jacobian.as_mut_slice().fill(f64::NAN);
            }
        }
    }
}

/// Sets `h[i][j]` and `h[j][i]` to `value`.
fn set_symmetric(h: &mut DenseMatrix, i: usize, j: usize, value: f64) {
    h.set(i, j, value);
    h.set(j, i, value);
}

/// Every problem of the module, in the collection's order.
pub fn all() -> Vec<HsProblem> {
    let mut problems = bounds::problems();
    problems.extend(linear_inequalities::problems());
    problems.extend(linear_equalities::problems());
    problems.sort_by_key(HsProblem::number);
    problems
}

/// The problem called `name` (e.g. `"HS21"`), if the module has it.
pub fn by_name(name: &str) -> Option<HsProblem> {
    all().into_iter().find(|p| p.name() == name)
}

#[cfg(test)]
mod tests;
