//! The curvature checker: cost and gradient of the curvature pass, symmetry, and either the exact
//! Hessian against differences of the gradient or positive semidefiniteness.

use std::fmt;

use mpc_core::{CoreError, CurvatureKind, DenseMatrix, Problem};

use crate::check_support::{
    check_arguments, is_positive_definite_after_shift, Differencer, IdentityTally, Tally,
};
use crate::comparison::{Discrepancy, EntryError};
use crate::gradient_check::GradientCheckOptions;

/// What [`check_curvature`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvatureCheckReport {
    /// Whether every check passed.
    pub passed: bool,
    /// The kind of matrix the problem declares.
    pub kind: CurvatureKind,
    /// The cost the curvature pass returns (value) against [`Problem::cost`] (reference).
    pub cost: Discrepancy,
    /// The worst component of the curvature pass's gradient (value) against
    /// [`Problem::cost_gradient`] (reference).
    pub gradient: Option<Discrepancy>,
    /// Whether every gradient component matched.
    pub gradient_passed: bool,
    /// `max |Hᵢⱼ − Hⱼᵢ|`.
    pub asymmetry: f64,
    /// The entry `[i, j]` where the asymmetry is largest, when it exceeds the tolerance.
    pub asymmetric_entry: Option<[usize; 2]>,
    /// For [`CurvatureKind::Exact`]: the entry of `H` with the largest error/tolerance ratio
    /// against difference quotients of the gradient (`None` for the other kind).
    pub hessian_worst: Option<EntryError>,
    /// Number of entries of an exact `H` out of tolerance.
    pub hessian_failures: usize,
    /// For [`CurvatureKind::PositiveSemidefinite`]: whether `H + δI` has a Cholesky factor, with
    /// `δ = m · consistency_tolerance · max(1, maxᵢⱼ |Hᵢⱼ|)` (`None` for an exact Hessian).
    pub positive_semidefinite: Option<bool>,
    /// Columns of an exact `H` left unchecked because the bounds fix them (`lo = hi`).
    pub unchecked: Vec<usize>,
}

impl fmt::Display for CurvatureCheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = |passed: bool| if passed { "passed" } else { "FAILED" };
        write!(
            f,
            "curvature check {} ({:?}): cost {}: {}",
            verdict(self.passed),
            self.kind,
            verdict(self.cost.passed()),
            self.cost
        )?;
        if let Some(gradient) = &self.gradient {
            write!(
                f,
                "\n  gradient vs cost_gradient {}: worst {gradient}",
                verdict(self.gradient_passed)
            )?;
        }
        write!(f, "\n  asymmetry {:.3e}", self.asymmetry)?;
        if let Some([i, j]) = self.asymmetric_entry {
            write!(f, ": FAILED at entries ({i}, {j}) and ({j}, {i})")?;
        }
        if let Some(worst) = &self.hessian_worst {
            write!(
                f,
                "\n  Hessian vs differences of the gradient {}: {} entries out of tolerance, \
                 worst {worst}",
                verdict(self.hessian_failures == 0),
                self.hessian_failures
            )?;
        }
        if let Some(psd) = self.positive_semidefinite {
            write!(f, "\n  positive semidefinite: {}", verdict(psd))?;
        }
        if !self.unchecked.is_empty() {
            write!(
                f,
                "\n  unchecked columns (fixed by the bounds): {:?}",
                self.unchecked
            )?;
        }
        Ok(())
    }
}

/// Checks the [`Problem::curvature`] capability of `problem` at `mu`.
///
/// Always: the cost and gradient of the curvature pass equal [`Problem::cost`] and
/// [`Problem::cost_gradient`], and the matrix is symmetric (both up to rounding, see
/// [`GradientCheckOptions::consistency_tolerance`]). For an exact Hessian, every column matches
/// difference quotients of the analytic gradient under the acceptance test of
/// [`GradientCheckOptions`] (scaled by `max(1, ‖∇f‖∞)`); for a positive semidefinite
/// approximation, a shifted Cholesky factorisation confirms it is positive semidefinite.
///
/// Returns `Ok(None)` when the problem offers no curvature.
///
/// # Errors
/// As [`crate::check_gradient`].
///
/// # Example
/// ```
/// use mpc_core::{Constraints, Curvature, CurvatureKind, DenseMatrix, Problem};
/// use mpc_solvers::{check_curvature, GradientCheckOptions};
///
/// /// f(µ) = µ₀⁴ + µ₀ µ₁ with its exact Hessian.
/// struct Quartic { constraints: Constraints }
///
/// impl Problem for Quartic {
///     type Workspace = ();
///     fn dimension(&self) -> usize { 2 }
///     fn workspace(&self) {}
///     fn constraints(&self) -> &Constraints { &self.constraints }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { mu[0].powi(4) + mu[0] * mu[1] }
///     fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
///         g[0] = 4.0 * mu[0].powi(3) + mu[1];
///         g[1] = mu[0];
///         self.cost(ws, mu)
///     }
///     fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> { Some(self) }
/// }
///
/// impl Curvature for Quartic {
///     type Workspace = ();
///     fn curvature_kind(&self) -> CurvatureKind { CurvatureKind::Exact }
///     fn cost_gradient_curvature(&self, ws: &mut (), mu: &[f64], g: &mut [f64],
///                                h: &mut DenseMatrix) -> f64 {
///         h.set(0, 0, 12.0 * mu[0] * mu[0]);
///         h.set(0, 1, 1.0);
///         h.set(1, 0, 1.0);
///         h.set(1, 1, 0.0);
///         self.cost_gradient(ws, mu, g)
///     }
/// }
///
/// let problem = Quartic { constraints: Constraints::unconstrained(2) };
/// let options = GradientCheckOptions::default();
/// let report = check_curvature(&problem, &mut (), &[1.5, -2.0], &options)?.unwrap();
/// assert!(report.passed, "{report}");
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub fn check_curvature<P: Problem>(
    problem: &P,
    workspace: &mut P::Workspace,
    mu: &[f64],
    options: &GradientCheckOptions,
) -> Result<Option<CurvatureCheckReport>, CoreError> {
    check_arguments(problem, mu, options)?;
    let Some(curvature) = problem.curvature() else {
        return Ok(None);
    };
    let m = mu.len();
    let kind = curvature.curvature_kind();
    let mut curvature_gradient = vec![0.0; m];
    let mut hessian = DenseMatrix::zeros(m, m);
    let curvature_cost =
        curvature.cost_gradient_curvature(workspace, mu, &mut curvature_gradient, &mut hessian);
    let cost = problem.cost(workspace, mu);
    let cost_check = Discrepancy::new(0, curvature_cost, cost, options.consistency(cost));

    let mut gradient = vec![0.0; m];
    problem.cost_gradient(workspace, mu, &mut gradient);
    let mut gradient_check = IdentityTally::default();
    for (i, (value, reference)) in curvature_gradient.iter().zip(&gradient).enumerate() {
        gradient_check.add(
            i,
            *value,
            *reference,
            options.consistency(value.abs() + reference.abs()),
        );
    }

    let largest = hessian
        .as_slice()
        .iter()
        .fold(0.0_f64, |s, h| s.max(h.abs()));
    let symmetry_tolerance = options.consistency(largest);
    let (mut asymmetry, mut worst_pair) = (0.0_f64, [0, 0]);
    for j in 0..m {
        for i in j + 1..m {
            let difference = (hessian.get(i, j) - hessian.get(j, i)).abs();
            if difference.is_nan() || difference > asymmetry {
                asymmetry = if difference.is_nan() {
                    f64::INFINITY
                } else {
                    difference
                };
                worst_pair = [i, j];
            }
        }
    }
    let asymmetric_entry = (asymmetry > symmetry_tolerance).then_some(worst_pair);

    let mut tally = Tally::default();
    let mut unchecked = Vec::new();
    let mut positive_semidefinite = None;
    match kind {
        CurvatureKind::Exact => {
            let scale = gradient.iter().fold(0.0_f64, |s, g| s.max(g.abs()));
            let mut differencer = Differencer::new(problem, mu, options);
            let mut scratch = vec![0.0; m];
            let mut column = vec![0.0; m];
            for i in 0..m {
                let differenced =
                    differencer.vector(i, &gradient, &mut scratch, &mut column, |point, out| {
                        problem.cost_gradient(workspace, point, out);
                    });
                if !differenced {
                    unchecked.push(i);
                    continue;
                }
                for (k, (analytic, numeric)) in hessian.column(i).iter().zip(&column).enumerate() {
                    let tolerance = options.tolerance(scale, *analytic, *numeric);
                    tally.add(i * m + k, *analytic, *numeric, tolerance);
                }
            }
        }
        CurvatureKind::PositiveSemidefinite => {
            let shift = m as f64 * options.consistency(largest);
            positive_semidefinite = Some(is_positive_definite_after_shift(
                hessian.as_slice(),
                m,
                shift,
            ));
        }
    }

    let gradient_passed = gradient_check.failures == 0;
    Ok(Some(CurvatureCheckReport {
        passed: cost_check.passed()
            && gradient_passed
            && asymmetric_entry.is_none()
            && tally.failures == 0
            && positive_semidefinite != Some(false),
        kind,
        cost: cost_check,
        gradient: gradient_check.worst,
        gradient_passed,
        asymmetry,
        asymmetric_entry,
        hessian_worst: tally.worst.map(|w| EntryError::from_flat(w, m)),
        hessian_failures: tally.failures,
        positive_semidefinite,
        unchecked,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_test_problems::sum_of_squares::{Fault, SumOfSquares, POINTS};

    fn problem(kind: CurvatureKind, fault: Fault) -> SumOfSquares {
        let mut problem = SumOfSquares::new(4);
        problem.curvature = Some(kind);
        problem.fault = fault;
        problem
    }

    fn check(problem: &SumOfSquares, mu: &[f64]) -> CurvatureCheckReport {
        check_curvature(problem, &mut (), mu, &GradientCheckOptions::default())
            .unwrap()
            .unwrap()
    }

    #[test]
    fn exact_hessians_and_psd_approximations_pass() {
        for kind in [CurvatureKind::Exact, CurvatureKind::PositiveSemidefinite] {
            let problem = problem(kind, Fault::None);
            for mu in &POINTS {
                let report = check(&problem, mu);
                assert!(report.passed, "{report}");
                assert_eq!(report.kind, kind);
                assert_eq!(
                    report.positive_semidefinite,
                    (kind == CurvatureKind::PositiveSemidefinite).then_some(true)
                );
                assert_eq!(report.hessian_worst.is_some(), kind == CurvatureKind::Exact);
            }
        }
    }

    #[test]
    fn a_wrong_hessian_entry_is_named() {
        let problem = problem(CurvatureKind::Exact, Fault::Hessian(3, 1));
        let report = check(&problem, &POINTS[0]);
        assert!(!report.passed && report.asymmetric_entry.is_none());
        assert_eq!(report.hessian_failures, 2);
        let worst = report.hessian_worst.unwrap();
        assert!(
            [(3, 1), (1, 3)].contains(&(worst.row, worst.column)),
            "{report}"
        );
        assert!(report
            .to_string()
            .contains("Hessian vs differences of the gradient FAILED"));
    }

    #[test]
    fn an_asymmetric_matrix_is_named() {
        let problem = problem(
            CurvatureKind::PositiveSemidefinite,
            Fault::AsymmetricHessian(0, 2),
        );
        let report = check(&problem, &POINTS[1]);
        assert!(!report.passed);
        assert_eq!(report.asymmetric_entry, Some([2, 0]));
        assert!((report.asymmetry - 0.1).abs() < 1e-12);
        assert!(report.to_string().contains("entries (2, 0) and (0, 2)"));
    }

    #[test]
    fn an_indefinite_matrix_claimed_psd_fails() {
        let mut problem = problem(CurvatureKind::PositiveSemidefinite, Fault::None);
        problem.claim_indefinite_psd = true;
        // At µ = (−2, 0.5, 0, 3): r₀ = sin(−2) + 0.25 < 0 and H₀₀ = cos²(−2) − r₀ sin(−2) < 0.
        let mu = POINTS[1];
        let r0 = mu[0].sin() + mu[1] * mu[1];
        assert!(mu[0].cos().powi(2) - r0 * mu[0].sin() < 0.0);
        let report = check(&problem, &mu);
        assert!(!report.passed);
        assert_eq!(report.positive_semidefinite, Some(false));
        assert!(report.to_string().contains("positive semidefinite: FAILED"));
        // The same matrix declared exact is right.
        problem.curvature = Some(CurvatureKind::Exact);
        assert!(check(&problem, &mu).passed);
    }

    #[test]
    fn problems_without_curvature_give_none() {
        let problem = SumOfSquares::new(4);
        let options = GradientCheckOptions::default();
        assert_eq!(
            check_curvature(&problem, &mut (), &POINTS[0], &options),
            Ok(None)
        );
    }
}
