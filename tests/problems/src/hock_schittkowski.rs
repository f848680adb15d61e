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
//! [`nonlinear()`] holds the problems with nonlinear constraints, offered through
//! [`Problem::nonlinear_constraints`] as rows `l ≤ g(x) ≤ u` (with their Jacobian and, for the
//! Hessian of the Lagrangian, their curvature); their bounds and linear rows stay in
//! [`Problem::constraints`]. [`all()`] keeps to bounds and linear rows.
//!
//! Some problems also carry their exact Hessian and, where the cost is a sum of squares, its
//! Gauss-Newton residuals; [`HsProblem::offering`] chooses which of them the solvers see
//! ([`Offer`]), so one problem runs with every curvature source. [`curvature`] adds HS-style
//! problems whose curvature is singular, nearly singular or indefinite.
//!
//! # Example
//! ```
//! use mpc_core::Problem;
//! use mpc_test_problems::hock_schittkowski;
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
//! assert!(
//!     hock_schittkowski::all().iter().all(|case| case.nonlinear_constraints().is_none()),
//!     "all() keeps to bounds and linear constraints"
//! );
//! assert!(hock_schittkowski::all().iter().all(|case| case.name() != "HS71"));
//!
//! // The problems of the nonlinear part, most with rows `l ≤ g(x) ≤ u`: the published solution
//! // is feasible.
//! for case in hock_schittkowski::nonlinear() {
//!     let Some(point) = case.optimum_point() else { continue };
//!     assert!(case.constraints().max_violation(point) <= 1e-8, "{}", case.name());
//!     if let Some(rows) = case.nonlinear_constraints() {
//!         let mut values = vec![0.0; rows.constraint_count()];
//!         rows.values(&mut (), point, &mut values);
//!         assert!(rows.max_violation(&values) <= 1e-8, "{}", case.name());
//!     }
//! }
//! assert_eq!(hock_schittkowski::by_name("HS71").unwrap().number(), 71);
//! ```

mod bounds;
pub mod curvature;
mod linear_equalities;
mod linear_inequalities;
mod nonlinear;

use mpc_core::{
    Constraints, Curvature, CurvatureKind, DenseMatrix, GaussNewton, LinearConstraints,
    NonlinearConstraints, Problem,
};

/// The cost `f(x)` of a test problem.
type CostFn = fn(&[f64]) -> f64;
/// The gradient `∇f(x)`, written into the second argument.
type GradientFn = fn(&[f64], &mut [f64]);
/// The exact Hessian `∇²f(x)`, written (both triangles) into the second argument.
type HessianFn = fn(&[f64], &mut DenseMatrix);
/// The residuals `r(x)` and their Jacobian `∂r/∂x` of a cost `½‖r‖² + c`.
type ResidualFn = fn(&[f64], &mut [f64], &mut DenseMatrix);
/// The values `g(x)` of the nonlinear rows, written into the second argument.
type ValuesFn = fn(&[f64], &mut [f64]);
/// The Jacobian `∂g/∂x` of the nonlinear rows, written into the (zeroed) second argument.
type JacobianFn = fn(&[f64], &mut DenseMatrix);
/// `Σᵢ wᵢ ∇²gᵢ(x)` for the weights `w` (second argument), added (both triangles) to the third.
type WeightedHessianFn = fn(&[f64], &[f64], &mut DenseMatrix);

/// The nonlinear rows `lower ≤ g(x) ≤ upper` of a problem.
#[derive(Debug, Clone)]
struct Nonlinear {
    lower: Vec<f64>,
    upper: Vec<f64>,
    values: ValuesFn,
    jacobian: JacobianFn,
    hessian: Option<WeightedHessianFn>,
}

/// The Gauss-Newton form `f = ½‖r‖² + offset` of a sum-of-squares cost.
#[derive(Debug, Clone, Copy)]
struct Residuals {
    count: usize,
    offset: f64,
    evaluate: ResidualFn,
}

pub use crate::Offer;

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
    nonlinear: Option<Nonlinear>,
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
            nonlinear: None,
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

    /// Adds the nonlinear rows `lower ≤ g(x) ≤ upper` (`lower = upper` for an equality, an infinite
    /// side free) with their values and Jacobian.
    fn nonlinear(
        mut self,
        lower: &[f64],
        upper: &[f64],
        values: ValuesFn,
        jacobian: JacobianFn,
    ) -> Self {
        assert_eq!(
            lower.len(),
            upper.len(),
            "one lower and one upper side per row"
        );
        assert!(
            lower.iter().zip(upper).all(|(l, u)| l <= u),
            "Hock–Schittkowski rows are consistent"
        );
        self.nonlinear = Some(Nonlinear {
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            values,
            jacobian,
            hessian: None,
        });
        self
    }

    /// Adds the curvature of the nonlinear rows: `Σᵢ wᵢ ∇²gᵢ(x)`, added to a matrix.
    fn constraint_hessian(mut self, hessian: WeightedHessianFn) -> Self {
        self.nonlinear
            .as_mut()
            .expect("the nonlinear rows come before their curvature")
            .hessian = Some(hessian);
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

    /// The published optimal objective value `f(x*)` (where [`nonlinear()`]'s problems refine
    /// the printed digits, or depart from them as HS47 does, the problem's documentation says so).
    pub fn optimum_value(&self) -> f64 {
        self.optimum_value
    }

    /// The published solution `x*`, where the collection gives one.
    pub fn optimum_point(&self) -> Option<&[f64]> {
        self.optimum_point.as_deref()
    }

    /// Whether the problem has nonlinear rows (offered by [`Problem::nonlinear_constraints`]).
    pub fn has_nonlinear_constraints(&self) -> bool {
        self.nonlinear.is_some()
    }

    /// The capabilities this problem can offer: always [`Offer::Gradient`], then
    /// [`Offer::ExactHessian`] (when it has the cost's Hessian and, with nonlinear rows, theirs)
    /// and [`Offer::GaussNewton`] where it has them.
    pub fn offers(&self) -> Vec<Offer> {
        let mut offers = vec![Offer::Gradient];
        let rows_curvature = self.nonlinear.as_ref().is_none_or(|n| n.hessian.is_some());
        if self.hessian.is_some() && rows_curvature {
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

    fn nonlinear_constraints(&self) -> Option<&dyn NonlinearConstraints<Workspace = ()>> {
        self.nonlinear.is_some().then_some(self as _)
    }
}

impl NonlinearConstraints for HsProblem {
    type Workspace = ();

    fn constraint_count(&self) -> usize {
        self.nonlinear.as_ref().map_or(0, |n| n.lower.len())
    }

    fn lower(&self) -> &[f64] {
        self.nonlinear.as_ref().map_or(&[], |n| &n.lower)
    }

    fn upper(&self) -> &[f64] {
        self.nonlinear.as_ref().map_or(&[], |n| &n.upper)
    }

    /// The values; NaN for arguments of the wrong size.
    fn values(&self, _: &mut (), mu: &[f64], values: &mut [f64]) {
        match &self.nonlinear {
            Some(rows) if mu.len() == self.dimension() && values.len() == rows.lower.len() => {
                (rows.values)(mu, values);
            }
            _ => values.fill(f64::NAN),
        }
    }

    /// The values and the Jacobian; NaN for arguments of the wrong size.
    fn values_jacobian(
        &self,
        workspace: &mut (),
        mu: &[f64],
        values: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        let count = self.constraint_count();
        match &self.nonlinear {
            Some(rows)
                if mu.len() == self.dimension()
                    && values.len() == count
                    && jacobian.rows() == count
                    && jacobian.cols() == self.dimension() =>
            {
                self.values(workspace, mu, values);
                jacobian.fill_zero();
                (rows.jacobian)(mu, jacobian);
            }
            _ => {
                values.fill(f64::NAN);
                jacobian.as_mut_slice().fill(f64::NAN);
            }
        }
    }

    /// Adds `Σᵢ wᵢ ∇²gᵢ(µ)` where the problem has it (NaN everywhere for arguments of the wrong
    /// size); `false`, adding nothing, where it has not.
    fn add_weighted_hessian(
        &self,
        _: &mut (),
        mu: &[f64],
        weights: &[f64],
        hessian: &mut DenseMatrix,
    ) -> bool {
        let m = self.dimension();
        let Some(evaluate) = self.nonlinear.as_ref().and_then(|n| n.hessian) else {
            return false;
        };
        if mu.len() == m
            && weights.len() == self.constraint_count()
            && hessian.rows() == m
            && hessian.cols() == m
        {
            evaluate(mu, weights, hessian);
        } else {
            hessian.as_mut_slice().fill(f64::NAN);
        }
        true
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

/// Every problem of the module with bounds and linear constraints only, in the collection's order
/// (the problems with nonlinear constraints are [`nonlinear()`]).
pub fn all() -> Vec<HsProblem> {
    let mut problems = bounds::problems();
    problems.extend(linear_inequalities::problems());
    problems.extend(linear_equalities::problems());
    problems.sort_by_key(HsProblem::number);
    problems
}

/// The problems with nonlinear constraints (and possibly bounds and linear rows), in the
/// collection's order: HS6 to HS80, each with its constraints' Jacobian and curvature; with them
/// HS9, whose only constraint is linear but whose cost is trigonometric (it belongs to the same
/// part of the collection and is not in [`all()`]).
pub fn nonlinear() -> Vec<HsProblem> {
    let mut problems = nonlinear::problems();
    problems.sort_by_key(HsProblem::number);
    problems
}

/// The problem called `name` (e.g. `"HS21"` or `"HS71"`), from [`all()`] or [`nonlinear()`], if
/// the module has it.
pub fn by_name(name: &str) -> Option<HsProblem> {
    all()
        .into_iter()
        .chain(nonlinear())
        .find(|p| p.name() == name)
}

#[cfg(test)]
mod nonlinear_tests;
#[cfg(test)]
mod tests;
