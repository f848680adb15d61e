//! A problem wrapper whose gradient is a finite difference of the wrapped problem's cost.

use mpc_core::{Constraints, CoreError, DenseMatrix, DiscreteModes, NonlinearConstraints, Problem};

use crate::difference_stencil::{Formula, Stencil};

/// Which difference quotient [`FiniteDifference`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FiniteDifferenceScheme {
    /// `(f(µ + hᵢeᵢ) − f(µ)) / hᵢ`: error O(h), `m + 1` cost evaluations per gradient.
    Forward,
    /// `(f(µ + hᵢeᵢ) − f(µ − hᵢeᵢ)) / 2hᵢ`: error O(h²), `2m + 1` cost evaluations per gradient.
    Central,
}

impl FiniteDifferenceScheme {
    /// The default relative step: `ε^(1/2) ≈ 1.5e-8` (forward) or `ε^(1/3) ≈ 6.1e-6` (central),
    /// which balance truncation against rounding error for a well-scaled cost.
    pub fn default_step(self) -> f64 {
        match self {
            FiniteDifferenceScheme::Forward => f64::EPSILON.sqrt(),
            FiniteDifferenceScheme::Central => f64::EPSILON.cbrt(),
        }
    }
}

/// Any [`Problem`], with its gradient replaced by a finite difference of its cost.
///
/// This is the numerical-differentiation baseline (the idea of Crocoddyl's `NumDiff` models): the
/// wrapped problem's `cost_gradient` is never called. Component `i` of the gradient uses the step
/// `hᵢ = h · max(1, |µᵢ|)` with the relative step `h` of [`FiniteDifference::with_step`] (default
/// [`FiniteDifferenceScheme::default_step`]).
///
/// # Bounds
/// The cost is never evaluated outside the bounds `lo ≤ µ ≤ hi` of the wrapped problem (linear
/// constraints are not considered): where a finite bound is closer than the difference reaches,
/// the quotient turns one-sided, pointing away from the bound — backward for the forward scheme,
/// the three-point formula `(−3f(µ) + 4f(µ ± hᵢeᵢ) − f(µ ± 2hᵢeᵢ)) / ±2hᵢ` (also second order) for
/// the central scheme — with `hᵢ` shrunk to the room there if necessary. A variable fixed by
/// `lo = hi` gets a zero gradient component. A component already outside its bounds (the cost
/// at µ is evaluated there anyway) is differenced as if unbounded.
///
/// # Cost
/// One gradient costs `m + 1` cost evaluations (forward) or `2m + 1` (central: `2m` for the
/// quotients and one for the cost at µ the gradient call returns), with `m` the dimension.
///
/// # Capabilities
/// It forwards [`Problem::constraints`] and, when the wrapped problem has them, [`DiscreteModes`]
/// (so mode loops drive a wrapped problem as they drive the original). When the wrapped problem
/// has [`NonlinearConstraints`], so does the wrapper: their values are the wrapped problem's and
/// their Jacobian is the same difference quotient of those values, column by column (the wrapped
/// problem's Jacobian and constraint curvature are never used). It offers no Gauss-Newton
/// residuals, curvature or cost terms — solvers fall back to quasi-Newton (BFGS) curvature, the
/// finite-difference baseline of the paper.
///
/// # Allocation
/// The workspace is the wrapped problem's plus one perturbation buffer; `cost` and
/// `cost_gradient` allocate nothing beyond what the wrapped `cost` does.
///
/// # Example
/// ```
/// use mpc_core::{Constraints, Problem};
/// use mpc_solvers::{FiniteDifference, FiniteDifferenceScheme};
///
/// /// f(µ) = µ₀² µ₁ + exp(µ₁), with µ₁ ≤ 0.
/// struct Smooth { constraints: Constraints }
///
/// impl Problem for Smooth {
///     type Workspace = ();
///     fn dimension(&self) -> usize { 2 }
///     fn workspace(&self) {}
///     fn constraints(&self) -> &Constraints { &self.constraints }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { mu[0] * mu[0] * mu[1] + mu[1].exp() }
///     fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
///         g[0] = 2.0 * mu[0] * mu[1];
///         g[1] = mu[0] * mu[0] + mu[1].exp();
///         self.cost(ws, mu)
///     }
/// }
///
/// let constraints = Constraints::with_bounds(vec![f64::NEG_INFINITY; 2], vec![f64::INFINITY, 0.0])?;
/// let problem = FiniteDifference::new(Smooth { constraints }, FiniteDifferenceScheme::Central);
/// let mut workspace = problem.workspace();
/// let mu = [1.5, 0.0]; // on the upper bound of µ₁: the quotient there is one-sided
/// let (mut numeric, mut analytic) = ([0.0; 2], [0.0; 2]);
/// let f = problem.cost_gradient(&mut workspace, &mu, &mut numeric);
/// problem.inner().cost_gradient(&mut (), &mu, &mut analytic);
/// assert_eq!(f, 1.0);
/// for (n, a) in numeric.iter().zip(&analytic) {
///     assert!((n - a).abs() < 1e-8 * a.abs().max(1.0));
/// }
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
#[derive(Debug, Clone)]
pub struct FiniteDifference<P> {
    inner: P,
    scheme: FiniteDifferenceScheme,
    step: f64,
}

/// The workspace of a [`FiniteDifference`] problem: the wrapped problem's plus a perturbed µ.
#[derive(Debug, Clone)]
pub struct FiniteDifferenceWorkspace<W> {
    inner: W,
    perturbed: Vec<f64>,
    /// The nonlinear constraints' values at a perturbed point.
    perturbed_values: Vec<f64>,
}

impl<W> FiniteDifferenceWorkspace<W> {
    /// The wrapped problem's workspace.
    pub fn inner(&self) -> &W {
        &self.inner
    }

    /// The wrapped problem's workspace, mutable (to evaluate the wrapped problem directly).
    pub fn inner_mut(&mut self) -> &mut W {
        &mut self.inner
    }
}

impl<P> FiniteDifference<P> {
    /// Wraps `problem`, differencing its cost with `scheme` and the scheme's default step.
    pub fn new(problem: P, scheme: FiniteDifferenceScheme) -> Self {
        Self {
            inner: problem,
            scheme,
            step: scheme.default_step(),
        }
    }

    /// Sets the relative step `h` (the step of component `i` is `h · max(1, |µᵢ|)`).
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] unless `ε ≤ h ≤ 1` (`ε` the machine epsilon).
    pub fn with_step(mut self, step: f64) -> Result<Self, CoreError> {
        if !(f64::EPSILON..=1.0).contains(&step) {
            return Err(CoreError::InvalidSetting {
                field: "step",
                reason: format!("must lie in [{:e}, 1], got {step}", f64::EPSILON),
            });
        }
        self.step = step;
        Ok(self)
    }

    /// The difference scheme.
    pub fn scheme(&self) -> FiniteDifferenceScheme {
        self.scheme
    }

    /// The relative step `h`.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The wrapped problem.
    pub fn inner(&self) -> &P {
        &self.inner
    }

    /// The wrapped problem, mutable (to change its data between solves).
    pub fn inner_mut(&mut self) -> &mut P {
        &mut self.inner
    }

    /// Unwraps the problem.
    pub fn into_inner(self) -> P {
        self.inner
    }
}

impl<P: Problem> Problem for FiniteDifference<P> {
    type Workspace = FiniteDifferenceWorkspace<P::Workspace>;

    fn dimension(&self) -> usize {
        self.inner.dimension()
    }

    fn workspace(&self) -> Self::Workspace {
        let rows = self
            .inner
            .nonlinear_constraints()
            .map_or(0, |c| c.constraint_count());
        FiniteDifferenceWorkspace {
            inner: self.inner.workspace(),
            perturbed: vec![0.0; self.inner.dimension()],
            perturbed_values: vec![0.0; rows],
        }
    }

    fn constraints(&self) -> &Constraints {
        self.inner.constraints()
    }

    fn cost(&self, workspace: &mut Self::Workspace, mu: &[f64]) -> f64 {
        self.inner.cost(&mut workspace.inner, mu)
    }

    fn cost_gradient(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        let FiniteDifferenceWorkspace {
            inner, perturbed, ..
        } = workspace;
        let cost = self.inner.cost(inner, mu);
        perturbed.clear();
        perturbed.extend_from_slice(mu);
        let formula = self.formula();
        let constraints = self.inner.constraints();
        let bounds = constraints.lower().iter().zip(constraints.upper());
        for (i, (g, (lower, upper))) in gradient.iter_mut().zip(bounds).enumerate() {
            let Some(&x) = mu.get(i) else { break };
            let step = self.step * x.abs().max(1.0);
            *g = match Stencil::new(formula, x, *lower, *upper, step, true) {
                None => 0.0,
                Some(stencil) => {
                    let mut derivative = if stencil.centre_weight() == 0.0 {
                        0.0
                    } else {
                        stencil.centre_weight() * cost
                    };
                    for (point, weight) in stencil.nodes() {
                        perturbed[i] = point;
                        derivative += weight * self.inner.cost(inner, perturbed);
                    }
                    perturbed[i] = x;
                    derivative
                }
            };
        }
        cost
    }

    fn nonlinear_constraints(
        &self,
    ) -> Option<&dyn NonlinearConstraints<Workspace = Self::Workspace>> {
        self.inner.nonlinear_constraints().map(|_| self as _)
    }
}

impl<P> FiniteDifference<P> {
    fn formula(&self) -> Formula {
        match self.scheme {
            FiniteDifferenceScheme::Forward => Formula::Forward,
            FiniteDifferenceScheme::Central => Formula::Central,
        }
    }
}

impl<P: Problem> NonlinearConstraints for FiniteDifference<P> {
    type Workspace = FiniteDifferenceWorkspace<P::Workspace>;

    fn constraint_count(&self) -> usize {
        self.inner
            .nonlinear_constraints()
            .map_or(0, |c| c.constraint_count())
    }

    fn lower(&self) -> &[f64] {
        self.inner
            .nonlinear_constraints()
            .map_or(&[], |c| c.lower())
    }

    fn upper(&self) -> &[f64] {
        self.inner
            .nonlinear_constraints()
            .map_or(&[], |c| c.upper())
    }

    fn row_name(&self, row: usize) -> Option<&str> {
        self.inner.nonlinear_constraints()?.row_name(row)
    }

    fn values(&self, workspace: &mut Self::Workspace, mu: &[f64], values: &mut [f64]) {
        if let Some(constraints) = self.inner.nonlinear_constraints() {
            constraints.values(&mut workspace.inner, mu, values);
        }
    }

    /// The values of the wrapped constraints and the difference quotient of them along each
    /// component of µ, with the stencils (and bounds handling) of the gradient.
    fn values_jacobian(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        values: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        let Some(constraints) = self.inner.nonlinear_constraints() else {
            return;
        };
        let FiniteDifferenceWorkspace {
            inner,
            perturbed,
            perturbed_values,
        } = workspace;
        constraints.values(inner, mu, values);
        perturbed.clear();
        perturbed.extend_from_slice(mu);
        let bounds = self.inner.constraints();
        for (i, &x) in mu.iter().enumerate() {
            let step = self.step * x.abs().max(1.0);
            let stencil = Stencil::new(
                self.formula(),
                x,
                bounds.lower()[i],
                bounds.upper()[i],
                step,
                true,
            );
            let column = jacobian.column_mut(i);
            let Some(stencil) = stencil else {
                column.fill(0.0);
                continue;
            };
            for (c, v) in column.iter_mut().zip(values.iter()) {
                *c = if stencil.centre_weight() == 0.0 {
                    0.0
                } else {
                    stencil.centre_weight() * v
                };
            }
            for (point, weight) in stencil.nodes() {
                perturbed[i] = point;
                constraints.values(inner, perturbed, perturbed_values);
                for (c, v) in column.iter_mut().zip(perturbed_values.iter()) {
                    *c += weight * v;
                }
            }
            perturbed[i] = x;
        }
    }
}

impl<P: DiscreteModes> DiscreteModes for FiniteDifference<P> {
    fn mode_count(&self) -> usize {
        self.inner.mode_count()
    }

    fn modes(&self) -> &[usize] {
        self.inner.modes()
    }

    fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError> {
        self.inner.set_modes(modes)
    }

    fn modes_for(&self, workspace: &mut Self::Workspace, mu: &[f64], modes: &mut [usize]) {
        self.inner.modes_for(&mut workspace.inner, mu, modes);
    }
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use mpc_core::{CostTerms, GaussNewton};

    use super::*;

    /// f(µ) = Σᵢ (i + 1) sin(µᵢ) µᵢ₊₁² + √µ₀ with µ₀ ≥ 0, counting evaluations outside the box.
    #[derive(Clone)]
    struct Smooth {
        constraints: Constraints,
        outside: Cell<usize>,
        evaluations: Cell<usize>,
    }

    impl Smooth {
        fn new(lower: Vec<f64>, upper: Vec<f64>) -> Self {
            Self {
                constraints: Constraints::with_bounds(lower, upper).unwrap(),
                outside: Cell::new(0),
                evaluations: Cell::new(0),
            }
        }
    }

    impl Problem for Smooth {
        type Workspace = ();
        fn dimension(&self) -> usize {
            self.constraints.dimension()
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.constraints
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            self.evaluations.set(self.evaluations.get() + 1);
            if self.constraints.bound_violation(mu) > 0.0 {
                self.outside.set(self.outside.get() + 1);
            }
            let chain: f64 = mu
                .windows(2)
                .enumerate()
                .map(|(i, w)| (i + 1) as f64 * w[0].sin() * w[1] * w[1])
                .sum();
            chain + mu[0].sqrt()
        }
        fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
            g.fill(0.0);
            for (i, w) in mu.windows(2).enumerate() {
                let c = (i + 1) as f64;
                g[i] += c * w[0].cos() * w[1] * w[1];
                g[i + 1] += 2.0 * c * w[0].sin() * w[1];
            }
            g[0] += 0.5 / mu[0].sqrt();
            self.cost(ws, mu)
        }
    }

    fn gradients(problem: &FiniteDifference<Smooth>, mu: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut workspace = problem.workspace();
        let mut numeric = vec![0.0; mu.len()];
        let mut analytic = vec![0.0; mu.len()];
        let f = problem.cost_gradient(&mut workspace, mu, &mut numeric);
        let g = problem.inner().cost_gradient(&mut (), mu, &mut analytic);
        assert_eq!(f, g);
        (numeric, analytic)
    }

    fn max_relative_error(numeric: &[f64], analytic: &[f64]) -> f64 {
        numeric
            .iter()
            .zip(analytic)
            .map(|(n, a)| (n - a).abs() / a.abs().max(1.0))
            .fold(0.0, f64::max)
    }

    #[test]
    fn both_schemes_match_the_analytic_gradient_in_the_interior() {
        let mu = [0.7, -1.3, 2.1, 0.4, -25.0];
        for (scheme, tolerance) in [
            (FiniteDifferenceScheme::Forward, 1e-5),
            (FiniteDifferenceScheme::Central, 1e-8),
        ] {
            let smooth = Smooth::new(
                vec![0.0, -10.0, -10.0, -10.0, f64::NEG_INFINITY],
                vec![f64::INFINITY; 5],
            );
            let problem = FiniteDifference::new(smooth, scheme);
            let (numeric, analytic) = gradients(&problem, &mu);
            let error = max_relative_error(&numeric, &analytic);
            assert!(error < tolerance, "{scheme:?}: error {error}");
            let expected = match scheme {
                FiniteDifferenceScheme::Forward => mu.len() + 1,
                FiniteDifferenceScheme::Central => 2 * mu.len() + 1,
            };
            assert_eq!(problem.inner().evaluations.get(), expected + 1);
        }
    }

    #[test]
    fn points_on_a_bound_are_differenced_inside_the_box() {
        // µ₀ on its lower bound 1e-2 (√ undefined below 0), µ₁ on its upper bound, µ₂ fixed.
        let lower = vec![1e-2, -1.0, 0.3];
        let upper = vec![1.0, 0.5, 0.3];
        let mu = [1e-2, 0.5, 0.3];
        for (scheme, tolerance) in [
            (FiniteDifferenceScheme::Forward, 1e-5),
            (FiniteDifferenceScheme::Central, 1e-6),
        ] {
            let problem = FiniteDifference::new(Smooth::new(lower.clone(), upper.clone()), scheme);
            let (numeric, analytic) = gradients(&problem, &mu);
            assert_eq!(problem.inner().outside.get(), 0, "{scheme:?} left the box");
            let error = max_relative_error(&numeric[..2], &analytic[..2]);
            assert!(error < tolerance, "{scheme:?}: error {error}");
            assert_eq!(numeric[2], 0.0, "a fixed variable has no difference");
        }
    }

    #[test]
    fn a_tiny_box_shrinks_the_step() {
        let problem = FiniteDifference::new(
            Smooth::new(vec![0.5, 1.0], vec![0.5 + 1e-9, 1.0 + 1e-9]),
            FiniteDifferenceScheme::Central,
        );
        let (numeric, analytic) = gradients(&problem, &[0.5, 1.0]);
        assert_eq!(problem.inner().outside.get(), 0);
        assert!(max_relative_error(&numeric, &analytic) < 1e-5);
    }

    #[test]
    fn step_setting_and_accessors() {
        let problem = FiniteDifference::new(
            Smooth::new(vec![0.0], vec![1.0]),
            FiniteDifferenceScheme::Forward,
        );
        assert_eq!(problem.step(), f64::EPSILON.sqrt());
        assert!(problem.clone().with_step(0.0).is_err());
        assert!(problem.clone().with_step(f64::NAN).is_err());
        let mut problem = problem.with_step(1e-6).unwrap();
        assert_eq!(
            (problem.step(), problem.scheme()),
            (1e-6, FiniteDifferenceScheme::Forward)
        );
        assert_eq!(problem.dimension(), 1);
        assert_eq!(problem.constraints().upper(), &[1.0]);
        problem.inner_mut().evaluations.set(7);
        assert_eq!(problem.into_inner().evaluations.get(), 7);
    }

    /// f(µ) = (µ − t_k)², with the mode k = ⌊µ⌋ clamped to the targets; also offers cost terms
    /// and Gauss-Newton residuals that the wrapper must hide.
    struct Steps {
        constraints: Constraints,
        mode: [usize; 1],
    }

    const TARGETS: [f64; 3] = [1.5, 2.5, 2.7];

    impl Problem for Steps {
        type Workspace = ();
        fn dimension(&self) -> usize {
            1
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.constraints
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            (mu[0] - TARGETS[self.mode[0]]).powi(2)
        }
        fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
            g[0] = 2.0 * (mu[0] - TARGETS[self.mode[0]]);
            self.cost(ws, mu)
        }
        fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
            Some(self)
        }
        fn cost_terms(&self) -> Option<&dyn CostTerms<Workspace = ()>> {
            Some(self)
        }
    }

    impl GaussNewton for Steps {
        type Workspace = ();
        fn residual_count(&self) -> usize {
            1
        }
        fn cost_offset(&self) -> f64 {
            0.0
        }
        fn residuals(&self, _: &mut (), mu: &[f64], r: &mut [f64], j: &mut mpc_core::DenseMatrix) {
            r[0] = 2f64.sqrt() * (mu[0] - TARGETS[self.mode[0]]);
            j.set(0, 0, 2f64.sqrt());
        }
    }

    impl CostTerms for Steps {
        type Workspace = ();
        fn term_count(&self) -> usize {
            1
        }
        fn term_name(&self, _: usize) -> &str {
            "distance"
        }
        fn term_cost_gradient(&self, ws: &mut (), _: usize, mu: &[f64], g: &mut [f64]) -> f64 {
            self.cost_gradient(ws, mu, g)
        }
    }

    impl DiscreteModes for Steps {
        fn mode_count(&self) -> usize {
            1
        }
        fn modes(&self) -> &[usize] {
            &self.mode
        }
        fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError> {
            if modes[0] >= TARGETS.len() {
                return Err(CoreError::InvalidMode {
                    index: 0,
                    value: modes[0],
                    reason: "no such target".into(),
                });
            }
            self.mode[0] = modes[0];
            Ok(())
        }
        fn modes_for(&self, _: &mut (), mu: &[f64], modes: &mut [usize]) {
            modes[0] = mu[0].floor().clamp(0.0, 2.0) as usize;
        }
    }

    #[test]
    fn modes_are_forwarded_and_capabilities_hidden() {
        let mut problem = FiniteDifference::new(
            Steps {
                constraints: Constraints::unconstrained(1),
                mode: [0],
            },
            FiniteDifferenceScheme::Central,
        );
        assert!(problem.gauss_newton().is_none());
        assert!(problem.cost_terms().is_none());
        assert!(problem.curvature().is_none());
        let mut workspace = problem.workspace();
        let mut modes = [0];
        problem.modes_for(&mut workspace, &[2.2], &mut modes);
        assert_eq!(modes, [2]);
        problem.set_modes(&modes).unwrap();
        assert_eq!((problem.mode_count(), problem.modes()), (1, &[2][..]));
        assert!(problem.set_modes(&[3]).is_err());
        let mut gradient = [0.0];
        let f = problem.cost_gradient(&mut workspace, &[2.0], &mut gradient);
        assert!((f - 0.49).abs() < 1e-15);
        assert!((gradient[0] + 1.4).abs() < 1e-9);
        assert_eq!(problem.inner().cost(workspace.inner_mut(), &[2.0]), f);
        assert_eq!(workspace.inner(), &());
    }

    #[test]
    fn mode_loop_drives_a_wrapped_problem() {
        use mpc_core::{
            ModeLoop, ModeLoopSettings, SolveReport, SolveStatus, Solver, SolverSettings,
        };

        /// Newton on a quadratic with unit curvature 2, using whatever gradient the problem has.
        struct Newton;
        impl Solver for Newton {
            fn name(&self) -> &'static str {
                "newton"
            }
            fn solve<P: Problem>(
                &mut self,
                problem: &P,
                workspace: &mut P::Workspace,
                mu: &mut [f64],
                _: &SolverSettings,
            ) -> Result<SolveReport, CoreError> {
                let mut g = [0.0];
                problem.cost_gradient(workspace, mu, &mut g);
                mu[0] -= g[0] / 2.0;
                let mut report = SolveReport::new(SolveStatus::Converged);
                report.cost = problem.cost(workspace, mu);
                Ok(report)
            }
        }

        let mut problem = FiniteDifference::new(
            Steps {
                constraints: Constraints::unconstrained(1),
                mode: [0],
            },
            FiniteDifferenceScheme::Central,
        );
        let mut workspace = problem.workspace();
        let mut mu = [0.5];
        ModeLoop::new()
            .run(
                &mut problem,
                &mut workspace,
                &mut Newton,
                &mut mu,
                &SolverSettings::default(),
                &ModeLoopSettings::default(),
            )
            .unwrap();
        assert!((mu[0] - 2.7).abs() < 1e-8);
        assert_eq!(problem.modes(), &[2]);
    }
}
