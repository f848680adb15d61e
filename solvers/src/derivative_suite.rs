//! The derivative-check suite as a library call: every derivative a problem offers, at random
//! points within its bounds (and random modes), for a user's crate as for the project's own
//! `tests/` suite.

use std::fmt;

use mpc_core::{Constraints, CoreError, DiscreteModes, Problem};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{
    check_constraint_jacobian, check_curvature, check_gauss_newton, check_gradient,
    GradientCheckOptions,
};

/// How [`check_derivatives`] samples a problem: `samples` points drawn from a generator seeded
/// with `seed`, coordinate i uniform on `[max(loᵢ, cᵢ − rᵢ), min(hiᵢ, cᵢ + rᵢ)]` around the
/// centre `c` (clamped into the bounds) with `rᵢ = radius · max(1, |cᵢ|)`, shrunk by the fraction
/// `margin` of its width at both ends; the checks use `options`. With `input_dimension` (µ a
/// sequence of inputs of that many entries, as an OCP's), failing components are labelled by
/// stage and input.
///
/// # Example
/// ```
/// use mpc_solvers::DerivativeSuite;
/// let suite = DerivativeSuite::default().with_samples(20).with_input_dimension(2);
/// assert_eq!((suite.samples, suite.input_dimension), (20, Some(2)));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DerivativeSuite {
    /// Points checked. Default 50.
    pub samples: usize,
    /// Seed of the generator. Default 0.
    pub seed: u64,
    /// Sampling radius relative to `max(1, |cᵢ|)`. Default 1.
    pub radius: f64,
    /// Fraction of each coordinate's interval kept clear at both ends (clamped to [0, ½]).
    /// Default 0.05.
    pub margin: f64,
    /// Entries per stage input, to label components `(stage, input)`. Default `None`.
    pub input_dimension: Option<usize>,
    /// The checks' tolerances.
    pub options: GradientCheckOptions,
}

impl Default for DerivativeSuite {
    fn default() -> Self {
        Self {
            samples: 50,
            seed: 0,
            radius: 1.0,
            margin: 0.05,
            input_dimension: None,
            options: GradientCheckOptions::default(),
        }
    }
}

impl DerivativeSuite {
    /// Sets [`DerivativeSuite::samples`].
    pub fn with_samples(mut self, samples: usize) -> Self {
        self.samples = samples;
        self
    }

    /// Sets [`DerivativeSuite::seed`].
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Sets [`DerivativeSuite::radius`] and [`DerivativeSuite::margin`].
    pub fn with_sampling(mut self, radius: f64, margin: f64) -> Self {
        self.radius = radius;
        self.margin = margin;
        self
    }

    /// Sets [`DerivativeSuite::input_dimension`].
    pub fn with_input_dimension(mut self, input_dimension: usize) -> Self {
        self.input_dimension = Some(input_dimension);
        self
    }

    fn validate(&self) -> Result<(), CoreError> {
        if !(self.radius.is_finite() && self.radius >= 0.0) || self.margin.is_nan() {
            return Err(CoreError::InvalidSetting {
                field: "derivative suite sampling",
                reason: format!(
                    "radius must be finite and non-negative and margin a number, got {} and {}",
                    self.radius, self.margin
                ),
            });
        }
        if self.input_dimension == Some(0) {
            return Err(CoreError::InvalidSetting {
                field: "derivative suite input_dimension",
                reason: "must be positive".into(),
            });
        }
        Ok(())
    }

    fn label(&self, index: usize) -> ComponentLabel {
        ComponentLabel {
            index,
            stage: self.input_dimension.map(|nu| (index / nu, index % nu)),
        }
    }
}

/// A component of µ, with its stage and input index when the suite knows the layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ComponentLabel {
    /// Index in µ.
    pub index: usize,
    /// `(stage, input)` for µ = [u_0; …; u_{N−1}].
    pub stage: Option<(usize, usize)>,
}

impl fmt::Display for ComponentLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.stage {
            Some((stage, input)) => write!(f, "µ[{}] (stage {stage}, input {input})", self.index),
            None => write!(f, "µ[{}]", self.index),
        }
    }
}

/// One sample that failed a check.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleFailure {
    /// The sample's number.
    pub sample: usize,
    /// The point µ.
    pub point: Vec<f64>,
    /// Every failing component of the gradient.
    pub gradient_components: Vec<ComponentLabel>,
    /// Every failing entry of the constraint Jacobian: (row, the row's name if any, component).
    pub constraint_entries: Vec<(usize, Option<String>, ComponentLabel)>,
    /// The failing checks' reports, in full.
    pub reports: Vec<String>,
}

impl fmt::Display for SampleFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "sample {} at µ = {:?}:", self.sample, self.point)?;
        if !self.gradient_components.is_empty() {
            let list: Vec<String> = self
                .gradient_components
                .iter()
                .map(|c| c.to_string())
                .collect();
            writeln!(
                f,
                "  gradient components out of tolerance: {}",
                list.join(", ")
            )?;
        }
        if !self.constraint_entries.is_empty() {
            let list: Vec<String> = self
                .constraint_entries
                .iter()
                .map(|(row, name, c)| match name {
                    Some(name) => format!("row {row} (\"{name}\") × {c}"),
                    None => format!("row {row} × {c}"),
                })
                .collect();
            writeln!(
                f,
                "  constraint Jacobian entries out of tolerance: {}",
                list.join(", ")
            )?;
        }
        for report in &self.reports {
            writeln!(f, "  {report}")?;
        }
        Ok(())
    }
}

/// What [`check_derivatives`] found over its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteReport {
    /// Samples checked.
    pub samples: usize,
    /// The samples that failed, each with every failing component.
    pub failures: Vec<SampleFailure>,
}

impl SuiteReport {
    /// Whether every sample passed every check.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

impl fmt::Display for SuiteReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "derivative suite: {} of {} samples failed",
            self.failures.len(),
            self.samples
        )?;
        for failure in &self.failures {
            write!(f, "{failure}")?;
        }
        Ok(())
    }
}

/// Checks every derivative `problem` offers — the gradient (with its cost terms), the
/// Gauss-Newton residuals, the curvature and the nonlinear constraints' Jacobian — at
/// `suite.samples` random points around `centre` within the bounds, as the project's own suite
/// does, and lists every failing component of every failing sample.
///
/// # Errors
/// [`CoreError::DimensionMismatch`] for a centre of the wrong size, [`CoreError::InvalidSetting`]
/// for bad sampling settings, and the checkers' errors.
///
/// # Example
/// ```
/// use mpc_core::{Constraints, Problem};
/// use mpc_solvers::{check_derivatives, DerivativeSuite};
/// /// f(µ) = Σ µᵢ⁴ with the gradient of component 2 wrong.
/// struct Quartic(Constraints);
/// impl Problem for Quartic {
///     type Workspace = ();
///     fn dimension(&self) -> usize { 4 }
///     fn workspace(&self) {}
///     fn constraints(&self) -> &Constraints { &self.0 }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { mu.iter().map(|m| m.powi(4)).sum() }
///     fn cost_gradient(&self, w: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
///         for (g, m) in g.iter_mut().zip(mu) { *g = 4.0 * m.powi(3); }
///         g[2] *= 1.1;
///         self.cost(w, mu)
///     }
/// }
/// let problem = Quartic(Constraints::unconstrained(4));
/// let suite = DerivativeSuite::default().with_samples(5).with_input_dimension(2);
/// let report = check_derivatives(&problem, &mut (), &[1.0; 4], &suite)?;
/// assert!(!report.passed());
/// assert!(report.to_string().contains("µ[2] (stage 1, input 0)"), "{report}");
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub fn check_derivatives<P: Problem>(
    problem: &P,
    workspace: &mut P::Workspace,
    centre: &[f64],
    suite: &DerivativeSuite,
) -> Result<SuiteReport, CoreError> {
    suite.validate()?;
    if centre.len() != problem.dimension() {
        return Err(CoreError::DimensionMismatch {
            what: "derivative suite centre",
            expected: problem.dimension(),
            found: centre.len(),
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(suite.seed);
    let mut failures = Vec::new();
    for sample in 0..suite.samples {
        let point = sample_in_bounds(
            problem.constraints(),
            centre,
            suite.radius,
            suite.margin,
            &mut rng,
        );
        if let Some(mut failure) = check_point(problem, workspace, &point, suite)? {
            failure.sample = sample;
            failures.push(failure);
        }
    }
    Ok(SuiteReport {
        samples: suite.samples,
        failures,
    })
}

/// As [`check_derivatives`] for a problem with discrete modes: before each sample every mode is
/// drawn uniformly from `0..mode_values` and frozen; the problem's own modes are restored at the
/// end.
///
/// # Errors
/// As [`check_derivatives`]; [`CoreError::InvalidSetting`] for `mode_values = 0`; the problem's
/// rejection of a drawn assignment.
pub fn check_derivatives_with_modes<P: DiscreteModes>(
    problem: &mut P,
    workspace: &mut P::Workspace,
    centre: &[f64],
    mode_values: usize,
    suite: &DerivativeSuite,
) -> Result<SuiteReport, CoreError> {
    if mode_values == 0 {
        return Err(CoreError::InvalidSetting {
            field: "mode_values",
            reason: "must be positive".into(),
        });
    }
    let original = problem.modes().to_vec();
    let mut modes = vec![0; problem.mode_count()];
    let mut rng = ChaCha8Rng::seed_from_u64(suite.seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut failures = Vec::new();
    let mut checked = Ok(());
    for sample in 0..suite.samples {
        for mode in &mut modes {
            *mode = rng.random_range(0..mode_values);
        }
        let one = DerivativeSuite {
            samples: 1,
            seed: suite.seed.wrapping_add(sample as u64),
            ..suite.clone()
        };
        let report = problem
            .set_modes(&modes)
            .and_then(|()| check_derivatives(&*problem, workspace, centre, &one));
        match report {
            Ok(report) => failures.extend(report.failures.into_iter().map(|mut failure| {
                failure.sample = sample;
                failure
            })),
            Err(error) => {
                checked = Err(error);
                break;
            }
        }
    }
    problem.set_modes(&original)?;
    checked?;
    Ok(SuiteReport {
        samples: suite.samples,
        failures,
    })
}

/// Every check `problem` offers at the one point `mu` (the body of [`check_derivatives`]);
/// `None` when all pass, else the failure (numbered 0) with every failing component labelled by
/// `suite`.
///
/// # Errors
/// The checkers' errors for a bad `mu`.
pub fn check_point<P: Problem>(
    problem: &P,
    workspace: &mut P::Workspace,
    mu: &[f64],
    suite: &DerivativeSuite,
) -> Result<Option<SampleFailure>, CoreError> {
    let mut failure = SampleFailure {
        sample: 0,
        point: mu.to_vec(),
        gradient_components: Vec::new(),
        constraint_entries: Vec::new(),
        reports: Vec::new(),
    };
    let gradient = check_gradient(problem, workspace, mu, &suite.options)?;
    if !gradient.passed {
        failure.gradient_components = gradient
            .failing_components
            .iter()
            .map(|&i| suite.label(i))
            .collect();
        failure.reports.push(gradient.to_string());
    }
    if let Some(report) =
        check_gauss_newton(problem, workspace, mu, &suite.options)?.filter(|r| !r.passed)
    {
        failure.reports.push(report.to_string());
    }
    if let Some(report) =
        check_curvature(problem, workspace, mu, &suite.options)?.filter(|r| !r.passed)
    {
        failure.reports.push(report.to_string());
    }
    if let Some(report) =
        check_constraint_jacobian(problem, workspace, mu, &suite.options)?.filter(|r| !r.passed)
    {
        let rows = problem.nonlinear_constraints();
        failure.constraint_entries = report
            .failing_entries
            .iter()
            .map(|&(row, column)| {
                let name = rows.and_then(|g| g.row_name(row)).map(str::to_owned);
                (row, name, suite.label(column))
            })
            .collect();
        failure.reports.push(report.to_string());
    }
    Ok((!failure.reports.is_empty()).then_some(failure))
}

/// A random point in the bounds near `centre`: coordinate `i` is uniform on
/// `[max(loᵢ, cᵢ − rᵢ), min(hiᵢ, cᵢ + rᵢ)]` with `rᵢ = radius · max(1, |cᵢ|)` and `cᵢ` clamped
/// into the bounds, shrunk by the fraction `margin` (clamped to [0, ½]) of its width at both ends
/// (to keep away from singularities on a bound); a coordinate whose interval is empty stays at
/// `cᵢ`.
pub fn sample_in_bounds(
    constraints: &Constraints,
    centre: &[f64],
    radius: f64,
    margin: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    let bounds = constraints.lower().iter().zip(constraints.upper());
    centre
        .iter()
        .zip(bounds)
        .map(|(c, (lower, upper))| {
            let c = c.clamp(*lower, *upper);
            let r = radius * c.abs().max(1.0);
            let (a, b) = ((c - r).max(*lower), (c + r).min(*upper));
            let shrink = margin.clamp(0.0, 0.5) * (b - a);
            let (a, b) = (a + shrink, b - shrink);
            if a < b {
                rng.random_range(a..=b)
            } else {
                c
            }
        })
        .collect()
}
