//! The gradient checker: a problem's analytic gradient against difference quotients of its cost,
//! for the total and for every named cost term.

use std::fmt;

use mpc_core::{CoreError, Problem};

use crate::check_support::{check_arguments, Differencer, IdentityTally, Tally};
use crate::comparison::{ComponentError, Discrepancy};
use crate::difference_stencil::Formula;

/// How the checkers approximate derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DifferenceMethod {
    /// `(f(µ + hᵢeᵢ) − f(µ − hᵢeᵢ)) / 2hᵢ`: truncation error O(h²).
    Central,
    /// Richardson extrapolation of two central quotients (steps `hᵢ` and `hᵢ/2`), the five-point
    /// formula: truncation error O(h⁴), four evaluations per component.
    Richardson,
}

impl DifferenceMethod {
    /// The default relative step: `ε^(1/3) ≈ 6.1e-6` (central) or `ε^(1/5) ≈ 7.4e-4`
    /// (Richardson), which balance each method's truncation error against rounding error.
    pub fn default_step(self) -> f64 {
        match self {
            DifferenceMethod::Central => f64::EPSILON.cbrt(),
            DifferenceMethod::Richardson => f64::EPSILON.powf(0.2),
        }
    }

    pub(crate) fn formula(self) -> Formula {
        match self {
            DifferenceMethod::Central => Formula::Central,
            DifferenceMethod::Richardson => Formula::Richardson,
        }
    }
}

/// Settings of [`check_gradient`], [`crate::check_gauss_newton`] and [`crate::check_curvature`].
///
/// # Acceptance
/// A component passes when `|g_a − g_fd| ≤ atol·s + rtol·max(|g_a|, |g_fd|)`, with `s = 1`, or
/// `s = max(1, |f(µ)|)` when [`GradientCheckOptions::scale_absolute_tolerance`] is set (for
/// residual and Hessian columns, `|f|` is the largest residual or gradient entry).
///
/// # What a difference quotient can achieve
/// With `hᵢ = h·max(1, |µᵢ|)`, the central quotient errs by about `hᵢ²|f'''|/6` (truncation)
/// plus `ε|f|/hᵢ` (rounding of the two cost values); at the default `h = ε^(1/3) ≈ 6e-6` that is
/// `6e-12·|f'''| + 4e-11·|f|`. Neither part scales with the gradient itself:
/// - the rounding part is proportional to `|f|`, so a component that is small next to a large
///   cost can only be checked to about `1e-10·|f|` — hence the cost-scaled absolute tolerance;
/// - the truncation part needs room where the gradient vanishes but the third derivative does
///   not: at the minimum of Rosenbrock's function (`f = 0`, `∇f = 0`, `f''' = 2400`) the exact
///   central quotient is `1.5e-8`, not 0.
///
/// The defaults `rtol = 1e-6`, `atol = 1e-6` therefore accept third derivatives up to about `1e5`
/// (times the cost scale) at a vanishing gradient and relative agreement to `1e-6` elsewhere,
/// while a wrong gradient (a missing factor, a sign, a forgotten term) errs by O(1) relatively.
/// Richardson extrapolation ([`GradientCheckOptions::richardson`]) errs by about
/// `hᵢ⁴|f⁽⁵⁾|/30 + 3ε|f|/hᵢ ≈ 1e-14·|f⁽⁵⁾| + 1e-12·|f|` at its default `h = ε^(1/5) ≈ 7e-4` and
/// supports `rtol = atol = 1e-9` for the tightest checks. Next to a bound (with
/// [`GradientCheckOptions::respect_bounds`]) the quotients are one-sided and somewhat less
/// accurate (the same order, larger constants; O(h³) for the one-sided Richardson formula).
///
/// Identities that hold up to rounding (terms summing to the total, `½‖r‖² + c = f`, `Jᵀr = ∇f`,
/// symmetry) are checked with the relative [`GradientCheckOptions::consistency_tolerance`].
///
/// # Example
/// ```
/// use mpc_solvers::{DifferenceMethod, GradientCheckOptions};
/// let options = GradientCheckOptions::default().with_relative_tolerance(1e-5);
/// assert_eq!(options.method, DifferenceMethod::Central);
/// assert!(options.validate().is_ok());
/// assert!(GradientCheckOptions::richardson().validate().is_ok());
/// assert!(options.with_step(Some(-1.0)).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradientCheckOptions {
    /// The difference quotient. Default [`DifferenceMethod::Central`].
    pub method: DifferenceMethod,
    /// The relative step `h` (component `i` uses `h·max(1, |µᵢ|)`); `None` takes
    /// [`DifferenceMethod::default_step`]. Default `None`.
    pub step: Option<f64>,
    /// `rtol` of the acceptance test. Default `1e-6`.
    pub relative_tolerance: f64,
    /// `atol` of the acceptance test. Default `1e-6`.
    pub absolute_tolerance: f64,
    /// Whether `atol` is multiplied by `max(1, |f(µ)|)` (see the acceptance test). Default `true`.
    pub scale_absolute_tolerance: bool,
    /// Relative tolerance of identities that hold up to rounding. Default `1e-10`.
    pub consistency_tolerance: f64,
    /// Whether the cost is only evaluated inside the bounds `lo ≤ µ ≤ hi` (one-sided quotients
    /// next to a bound; components fixed by `lo = hi` are left unchecked; a component of µ
    /// already outside its bounds is differenced as if unbounded). Default `true`.
    pub respect_bounds: bool,
}

impl Default for GradientCheckOptions {
    fn default() -> Self {
        Self {
            method: DifferenceMethod::Central,
            step: None,
            relative_tolerance: 1e-6,
            absolute_tolerance: 1e-6,
            scale_absolute_tolerance: true,
            consistency_tolerance: 1e-10,
            respect_bounds: true,
        }
    }
}

impl GradientCheckOptions {
    /// Richardson extrapolation with tight tolerances: `rtol = 1e-9`, `atol = 1e-9`.
    pub fn richardson() -> Self {
        Self {
            method: DifferenceMethod::Richardson,
            relative_tolerance: 1e-9,
            absolute_tolerance: 1e-9,
            ..Self::default()
        }
    }

    /// Sets [`GradientCheckOptions::method`].
    pub fn with_method(mut self, method: DifferenceMethod) -> Self {
        self.method = method;
        self
    }

    /// Sets [`GradientCheckOptions::step`].
    pub fn with_step(mut self, step: Option<f64>) -> Self {
        self.step = step;
        self
    }

    /// Sets [`GradientCheckOptions::relative_tolerance`].
    pub fn with_relative_tolerance(mut self, tolerance: f64) -> Self {
        self.relative_tolerance = tolerance;
        self
    }

    /// Sets [`GradientCheckOptions::absolute_tolerance`].
    pub fn with_absolute_tolerance(mut self, tolerance: f64) -> Self {
        self.absolute_tolerance = tolerance;
        self
    }

    /// Sets [`GradientCheckOptions::scale_absolute_tolerance`].
    pub fn with_scale_absolute_tolerance(mut self, scale: bool) -> Self {
        self.scale_absolute_tolerance = scale;
        self
    }

    /// Sets [`GradientCheckOptions::consistency_tolerance`].
    pub fn with_consistency_tolerance(mut self, tolerance: f64) -> Self {
        self.consistency_tolerance = tolerance;
        self
    }

    /// Sets [`GradientCheckOptions::respect_bounds`].
    pub fn with_respect_bounds(mut self, respect_bounds: bool) -> Self {
        self.respect_bounds = respect_bounds;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] naming the first bad field: the step must lie in `[ε, 1]`,
    /// the tolerances must be finite and non-negative, and `rtol` or `atol` must be positive.
    pub fn validate(&self) -> Result<(), CoreError> {
        if let Some(step) = self.step {
            if !(f64::EPSILON..=1.0).contains(&step) {
                return Err(CoreError::InvalidSetting {
                    field: "step",
                    reason: format!("must lie in [{:e}, 1], got {step}", f64::EPSILON),
                });
            }
        }
        let tolerances = [
            ("relative_tolerance", self.relative_tolerance),
            ("absolute_tolerance", self.absolute_tolerance),
            ("consistency_tolerance", self.consistency_tolerance),
        ];
        for (field, value) in tolerances {
            if !(value.is_finite() && value >= 0.0) {
                return Err(CoreError::InvalidSetting {
                    field,
                    reason: format!("must be finite and >= 0, got {value}"),
                });
            }
        }
        if self.relative_tolerance == 0.0 && self.absolute_tolerance == 0.0 {
            return Err(CoreError::InvalidSetting {
                field: "relative_tolerance",
                reason: "relative and absolute tolerance cannot both be 0".into(),
            });
        }
        Ok(())
    }

    /// The relative step in use.
    pub(crate) fn effective_step(&self) -> f64 {
        self.step.unwrap_or_else(|| self.method.default_step())
    }

    /// The acceptance tolerance of one component with the scale `scale` (e.g. `|f(µ)|`).
    pub(crate) fn tolerance(&self, scale: f64, analytic: f64, numeric: f64) -> f64 {
        let scale = if self.scale_absolute_tolerance {
            scale.abs().max(1.0)
        } else {
            1.0
        };
        self.absolute_tolerance * scale
            + self.relative_tolerance * analytic.abs().max(numeric.abs())
    }

    /// The tolerance of an identity whose sides are sums with magnitude `magnitude`.
    pub(crate) fn consistency(&self, magnitude: f64) -> f64 {
        self.consistency_tolerance * magnitude.abs().max(1.0)
    }
}

/// The check of one cost term `fₜ` against its own difference quotients.
#[derive(Debug, Clone, PartialEq)]
pub struct TermCheck {
    /// Index `t` of the term.
    pub term: usize,
    /// Name of the term.
    pub name: String,
    /// Whether every checked component passed.
    pub passed: bool,
    /// `fₜ(µ)`.
    pub cost: f64,
    /// The component with the largest error/tolerance ratio.
    pub worst: Option<ComponentError>,
    /// Number of components out of tolerance.
    pub failures: usize,
    /// `‖∇fₜ − ∇fₜ,fd‖∞ / max(‖∇fₜ,fd‖∞, tiny)`.
    pub max_relative_error: f64,
}

/// Whether the cost terms sum to the total cost and gradient.
#[derive(Debug, Clone, PartialEq)]
pub struct TermSumCheck {
    /// Whether both sums match.
    pub passed: bool,
    /// `Σₜ fₜ(µ)` (value) against `f(µ)` (reference).
    pub cost: Discrepancy,
    /// The worst component of `Σₜ ∇fₜ(µ)` (value) against `∇f(µ)` (reference).
    pub gradient: Option<Discrepancy>,
}

/// What [`check_gradient`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct GradientCheckReport {
    /// Whether the gradient, the cost consistency, every term and the term sums passed.
    pub passed: bool,
    /// `f(µ)`, as [`Problem::cost_gradient`] returns it.
    pub cost: f64,
    /// The value [`Problem::cost_gradient`] returns against [`Problem::cost`] at µ.
    pub cost_consistency: Discrepancy,
    /// Number of components `m`.
    pub dimension: usize,
    /// The component of `∇f` with the largest error/tolerance ratio (`None` when `m = 0`).
    pub worst: Option<ComponentError>,
    /// Number of components of `∇f` out of tolerance.
    pub failures: usize,
    /// Every component of `∇f` out of tolerance (increasing).
    pub failing_components: Vec<usize>,
    /// `‖g_a − g_fd‖∞ / max(‖g_fd‖∞, tiny)` over the whole gradient.
    pub max_relative_error: f64,
    /// Components left unchecked because the bounds fix them (`lo = hi`).
    pub unchecked: Vec<usize>,
    /// One check per cost term (empty when the problem exposes none).
    pub terms: Vec<TermCheck>,
    /// Whether the terms sum to the total (`None` when the problem exposes no terms).
    pub term_sum: Option<TermSumCheck>,
}

impl GradientCheckReport {
    /// The first failing term, if any.
    pub fn failing_term(&self) -> Option<&TermCheck> {
        self.terms.iter().find(|t| !t.passed)
    }
}

fn verdict(passed: bool) -> &'static str {
    if passed {
        "passed"
    } else {
        "FAILED"
    }
}

impl fmt::Display for GradientCheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "gradient check {} (m = {}, f = {:e}): {} of {} components out of tolerance, \
             max relative error {:.3e}",
            verdict(self.passed),
            self.dimension,
            self.cost,
            self.failures,
            self.dimension,
            self.max_relative_error
        )?;
        if let Some(worst) = &self.worst {
            write!(f, "; worst {worst}")?;
        }
        if !self.cost_consistency.passed() {
            write!(
                f,
                "\n  cost_gradient returns a different cost than cost: {}",
                self.cost_consistency
            )?;
        }
        for term in &self.terms {
            write!(
                f,
                "\n  term {} \"{}\" (f = {:e}): {}, {} components out of tolerance, max relative \
                 error {:.3e}",
                term.term,
                term.name,
                term.cost,
                verdict(term.passed),
                term.failures,
                term.max_relative_error
            )?;
            if let Some(worst) = &term.worst {
                write!(f, "; worst {worst}")?;
            }
        }
        if let Some(sum) = &self.term_sum {
            write!(
                f,
                "\n  terms sum to the total: {}; cost {}",
                verdict(sum.passed),
                sum.cost
            )?;
            if let Some(gradient) = &sum.gradient {
                write!(f, "; gradient {gradient}")?;
            }
        }
        if !self.unchecked.is_empty() {
            write!(
                f,
                "\n  unchecked components (fixed by the bounds): {:?}",
                self.unchecked
            )?;
        }
        Ok(())
    }
}

/// Checks the analytic gradient of `problem` at `mu` against difference quotients of its cost.
///
/// Component `i` uses the step `hᵢ = h·max(1, |µᵢ|)` and the acceptance test of
/// [`GradientCheckOptions`]. When the problem exposes [`Problem::cost_terms`], every term's
/// gradient is checked against differences of that term alone, and the terms are checked to sum
/// to the total cost and gradient — so a failure names the faulty term and component.
///
/// A non-finite cost or gradient is not an error: it fails the check (its ratio is infinite).
///
/// # Cost
/// About `2m` cost evaluations (`4m` with Richardson), and as many term evaluations per term.
///
/// # Errors
/// [`CoreError::DimensionMismatch`] when µ or the constraint set does not have
/// [`Problem::dimension`] entries, [`CoreError::NonFinite`] for a non-finite µ,
/// [`CoreError::InvalidSetting`] for invalid options.
///
/// # Example
/// ```
/// use mpc_core::{Constraints, Problem};
/// use mpc_solvers::{check_gradient, GradientCheckOptions};
///
/// /// f(µ) = µ₀² µ₁ with a gradient whose second component is wrong.
/// struct Faulty { constraints: Constraints }
///
/// impl Problem for Faulty {
///     type Workspace = ();
///     fn dimension(&self) -> usize { 2 }
///     fn workspace(&self) {}
///     fn constraints(&self) -> &Constraints { &self.constraints }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { mu[0] * mu[0] * mu[1] }
///     fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
///         g[0] = 2.0 * mu[0] * mu[1];
///         g[1] = mu[0]; // should be µ₀²
///         self.cost(ws, mu)
///     }
/// }
///
/// let problem = Faulty { constraints: Constraints::unconstrained(2) };
/// let report = check_gradient(&problem, &mut (), &[3.0, 1.0], &GradientCheckOptions::default())?;
/// assert!(!report.passed);
/// let worst = report.worst.unwrap();
/// assert_eq!((worst.index, worst.analytic), (1, 3.0));
/// assert!((worst.numeric - 9.0).abs() < 1e-6);
/// assert!(report.to_string().contains("component 1"));
///
/// // At µ₀ = 1 the faulty gradient happens to be right.
/// assert!(check_gradient(&problem, &mut (), &[1.0, 2.0], &GradientCheckOptions::default())?.passed);
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub fn check_gradient<P: Problem>(
    problem: &P,
    workspace: &mut P::Workspace,
    mu: &[f64],
    options: &GradientCheckOptions,
) -> Result<GradientCheckReport, CoreError> {
    check_arguments(problem, mu, options)?;
    let m = mu.len();
    let mut differencer = Differencer::new(problem, mu, options);
    let mut gradient = vec![0.0; m];
    let cost = problem.cost_gradient(workspace, mu, &mut gradient);
    let cost_only = problem.cost(workspace, mu);
    let cost_consistency = Discrepancy::new(0, cost, cost_only, options.consistency(cost_only));
    let mut tally = Tally::default();
    let mut unchecked = Vec::new();
    for (i, analytic) in gradient.iter().enumerate() {
        match differencer.scalar(i, cost, |point| problem.cost(workspace, point)) {
            Some(numeric) => tally.add(
                i,
                *analytic,
                numeric,
                options.tolerance(cost, *analytic, numeric),
            ),
            None => unchecked.push(i),
        }
    }

    let mut terms = Vec::new();
    let mut term_sum = None;
    if let Some(cost_terms) = problem.cost_terms() {
        let mut term_gradient = vec![0.0; m];
        let mut scratch = vec![0.0; m];
        let mut cost_sum = 0.0;
        let mut cost_magnitude = 0.0;
        let mut gradient_sum = vec![0.0; m];
        let mut gradient_magnitude = vec![0.0; m];
        for term in 0..cost_terms.term_count() {
            let term_cost = cost_terms.term_cost_gradient(workspace, term, mu, &mut term_gradient);
            cost_sum += term_cost;
            cost_magnitude += term_cost.abs();
            for (k, g) in term_gradient.iter().enumerate() {
                gradient_sum[k] += g;
                gradient_magnitude[k] += g.abs();
            }
            let mut term_tally = Tally::default();
            for (i, analytic) in term_gradient.iter().enumerate() {
                let numeric = differencer.scalar(i, term_cost, |point| {
                    cost_terms.term_cost_gradient(workspace, term, point, &mut scratch)
                });
                if let Some(numeric) = numeric {
                    let tolerance = options.tolerance(term_cost, *analytic, numeric);
                    term_tally.add(i, *analytic, numeric, tolerance);
                }
            }
            terms.push(TermCheck {
                term,
                name: cost_terms.term_name(term).to_owned(),
                passed: term_tally.failures == 0,
                cost: term_cost,
                worst: term_tally.worst,
                failures: term_tally.failures,
                max_relative_error: term_tally.max_relative_error(),
            });
        }
        let cost_check = Discrepancy::new(
            0,
            cost_sum,
            cost,
            options.consistency(cost_magnitude + cost.abs()),
        );
        let mut gradient_check = IdentityTally::default();
        for (k, (sum, total)) in gradient_sum.iter().zip(&gradient).enumerate() {
            let tolerance = options.consistency(gradient_magnitude[k] + total.abs());
            gradient_check.add(k, *sum, *total, tolerance);
        }
        term_sum = Some(TermSumCheck {
            passed: cost_check.passed() && gradient_check.failures == 0,
            cost: cost_check,
            gradient: gradient_check.worst,
        });
    }

    let passed = tally.failures == 0
        && cost_consistency.passed()
        && terms.iter().all(|t| t.passed)
        && term_sum.as_ref().is_none_or(|s| s.passed);
    Ok(GradientCheckReport {
        passed,
        cost,
        cost_consistency,
        dimension: m,
        worst: tally.worst,
        failures: tally.failures,
        max_relative_error: tally.max_relative_error(),
        failing_components: tally.failing.clone(),
        unchecked,
        terms,
        term_sum,
    })
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use mpc_core::Constraints;

    use super::*;
    use mpc_test_problems::sum_of_squares::{Fault, SumOfSquares, POINTS};

    fn check(
        problem: &SumOfSquares,
        mu: &[f64],
        options: &GradientCheckOptions,
    ) -> GradientCheckReport {
        check_gradient(problem, &mut (), mu, options).unwrap()
    }

    #[test]
    fn correct_gradients_pass_with_both_methods() {
        let mut problem = SumOfSquares::new(4);
        for expose_terms in [false, true] {
            problem.expose_terms = expose_terms;
            for options in [
                GradientCheckOptions::default(),
                GradientCheckOptions::richardson(),
            ] {
                for mu in &POINTS {
                    let report = check(&problem, mu, &options);
                    assert!(report.passed, "{report}");
                    assert_eq!(report.terms.len(), if expose_terms { 3 } else { 0 });
                    assert_eq!(report.term_sum.is_some(), expose_terms);
                    assert!(report.max_relative_error < 1e-8, "{report}");
                    assert!(report.to_string().starts_with("gradient check passed"));
                }
            }
        }
    }

    #[test]
    fn richardson_is_more_accurate_than_central() {
        let problem = SumOfSquares::new(4);
        let mu = POINTS[0];
        let central = check(&problem, &mu, &GradientCheckOptions::default());
        let richardson = check(&problem, &mu, &GradientCheckOptions::richardson());
        assert!(richardson.max_relative_error < 1e-11, "{richardson}");
        assert!(richardson.max_relative_error < central.max_relative_error);
    }

    #[test]
    fn a_corrupted_component_is_named() {
        let mut problem = SumOfSquares::new(4);
        problem.fault = Fault::TermGradient(0, 2);
        for mu in &POINTS {
            let report = check(&problem, mu, &GradientCheckOptions::default());
            assert!(!report.passed);
            assert_eq!(report.failures, 1, "{report}");
            let worst = report.worst.unwrap();
            assert_eq!(worst.index, 2);
            assert!(worst.ratio > 1e3);
            assert!(report.max_relative_error > 1e-3);
            let text = report.to_string();
            assert!(
                text.contains("FAILED") && text.contains("worst component 2:"),
                "{text}"
            );
        }
    }

    #[test]
    fn a_corrupted_term_is_named_with_its_component() {
        let mut problem = SumOfSquares::new(4);
        problem.expose_terms = true;
        problem.fault = Fault::TermGradient(1, 3);
        let report = check(&problem, &POINTS[1], &GradientCheckOptions::default());
        assert!(!report.passed);
        assert_eq!(report.worst.unwrap().index, 3);
        let term = report.failing_term().unwrap();
        assert_eq!((term.term, term.name.as_str()), (1, "anchor"));
        assert_eq!((term.failures, term.worst.unwrap().index), (1, 3));
        assert!(report.terms[0].passed && report.terms[2].passed);
        assert!(report.term_sum.as_ref().unwrap().passed, "{report}");
        let text = report.to_string();
        assert!(
            text.contains("term 1 \"anchor\"") && text.contains("worst component 3:"),
            "{text}"
        );
    }

    #[test]
    fn terms_that_do_not_sum_to_the_cost_fail() {
        let mut problem = SumOfSquares::new(4);
        problem.expose_terms = true;
        problem.fault = Fault::TermSum;
        let report = check(&problem, &POINTS[0], &GradientCheckOptions::default());
        assert!(!report.passed);
        assert!(report.worst.unwrap().ratio <= 1.0);
        assert!(report.terms.iter().all(|t| t.passed));
        let sum = report.term_sum.as_ref().unwrap();
        assert!(!sum.passed && !sum.cost.passed());
        assert!((sum.cost.error - 1e-3).abs() < 1e-12);
        assert!(report
            .to_string()
            .contains("terms sum to the total: FAILED"));
    }

    /// f(µ) = √µ₀ + µ₀ µ₁ on µ₀ ≥ 0 (NaN below), with a switchable cost/gradient mismatch.
    struct Root {
        constraints: Constraints,
        outside: Cell<usize>,
        gradient_value_offset: f64,
        nan_gradient: bool,
    }

    impl Root {
        fn new(lower: Vec<f64>, upper: Vec<f64>) -> Self {
            Self {
                constraints: Constraints::with_bounds(lower, upper).unwrap(),
                outside: Cell::new(0),
                gradient_value_offset: 0.0,
                nan_gradient: false,
            }
        }
    }

    impl Problem for Root {
        type Workspace = ();
        fn dimension(&self) -> usize {
            2
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.constraints
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            if self.constraints.bound_violation(mu) > 0.0 {
                self.outside.set(self.outside.get() + 1);
            }
            mu[0].sqrt() + mu[0] * mu[1]
        }
        fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
            g[0] = 0.5 / mu[0].sqrt() + mu[1];
            g[1] = if self.nan_gradient { f64::NAN } else { mu[0] };
            self.cost(ws, mu) + self.gradient_value_offset
        }
    }

    #[test]
    fn bounds_are_respected_and_fixed_components_reported() {
        let problem = Root::new(vec![0.25, 2.0], vec![4.0, 2.0]);
        for options in [
            GradientCheckOptions::default(),
            GradientCheckOptions::richardson(),
        ] {
            let report = check_gradient(&problem, &mut (), &[0.25, 2.0], &options).unwrap();
            assert!(report.passed, "{report}");
            assert_eq!(report.unchecked, vec![1]);
            assert!(report.to_string().contains("unchecked components"));
        }
        assert_eq!(problem.outside.get(), 0);
        let options = GradientCheckOptions::default().with_respect_bounds(false);
        let report = check_gradient(&problem, &mut (), &[0.25, 2.0], &options).unwrap();
        assert!(report.passed && report.unchecked.is_empty(), "{report}");
        assert!(problem.outside.get() > 0);
    }

    #[test]
    fn non_finite_gradients_and_inconsistent_costs_fail() {
        let mut problem = Root::new(vec![0.0; 2], vec![10.0; 2]);
        problem.nan_gradient = true;
        let report = check_gradient(&problem, &mut (), &[1.0, 1.0], &Default::default()).unwrap();
        assert!(!report.passed);
        let worst = report.worst.unwrap();
        assert_eq!((worst.index, worst.ratio), (1, f64::INFINITY));
        assert_eq!(report.max_relative_error, f64::INFINITY);

        problem.nan_gradient = false;
        problem.gradient_value_offset = 1e-6;
        let report = check_gradient(&problem, &mut (), &[1.0, 1.0], &Default::default()).unwrap();
        assert!(!report.passed && !report.cost_consistency.passed());
        assert!(report.to_string().contains("different cost"));
    }

    #[test]
    fn set_up_mistakes_are_errors() {
        let problem = SumOfSquares::new(4);
        let options = GradientCheckOptions::default();
        let err = check_gradient(&problem, &mut (), &[0.0; 3], &options).unwrap_err();
        assert!(matches!(
            err,
            CoreError::DimensionMismatch {
                expected: 4,
                found: 3,
                ..
            }
        ));
        let err =
            check_gradient(&problem, &mut (), &[0.0, f64::NAN, 0.0, 0.0], &options).unwrap_err();
        assert!(matches!(err, CoreError::NonFinite { index: 1, .. }));
        for bad in [
            options.with_step(Some(0.0)),
            options.with_step(Some(2.0)),
            options.with_relative_tolerance(f64::NAN),
            options.with_absolute_tolerance(-1.0),
            options.with_consistency_tolerance(f64::INFINITY),
            options
                .with_relative_tolerance(0.0)
                .with_absolute_tolerance(0.0),
        ] {
            let err = check_gradient(&problem, &mut (), &[0.0; 4], &bad).unwrap_err();
            assert!(matches!(err, CoreError::InvalidSetting { .. }), "{bad:?}");
        }
    }

    #[test]
    fn the_unscaled_absolute_tolerance_is_the_literal_formula() {
        let problem = SumOfSquares::new(4);
        let options = GradientCheckOptions::default()
            .with_scale_absolute_tolerance(false)
            .with_method(DifferenceMethod::Central)
            .with_step(Some(1e-4));
        let report = check(&problem, &POINTS[2], &options);
        let worst = report.worst.unwrap();
        let expected = 1e-6 + 1e-6 * worst.analytic.abs().max(worst.numeric.abs());
        assert_eq!(worst.tolerance, expected);
    }
}
