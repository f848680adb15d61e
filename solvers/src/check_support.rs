//! Machinery shared by the derivative checkers: argument checks, difference quotients of scalar
//! and vector functions, and the tally of compared components.

use mpc_core::{CoreError, Problem};

use crate::comparison::{ratio, ComponentError, Discrepancy};
use crate::difference_stencil::Stencil;
use crate::gradient_check::GradientCheckOptions;

/// Checks what every checker receives: valid options, a finite µ of the problem's dimension.
pub(crate) fn check_arguments<P: Problem>(
    problem: &P,
    mu: &[f64],
    options: &GradientCheckOptions,
) -> Result<(), CoreError> {
    options.validate()?;
    let dimension = problem.dimension();
    let sizes = [
        ("µ", mu.len()),
        ("constraint set", problem.constraints().dimension()),
    ];
    for (what, found) in sizes {
        if found != dimension {
            return Err(CoreError::DimensionMismatch {
                what,
                expected: dimension,
                found,
            });
        }
    }
    match mu.iter().position(|m| !m.is_finite()) {
        Some(index) => Err(CoreError::NonFinite {
            what: "µ",
            index,
            value: mu[index],
        }),
        None => Ok(()),
    }
}

/// Differences along the coordinates of µ, inside the bounds when the options ask for it.
pub(crate) struct Differencer<'a> {
    mu: &'a [f64],
    lower: &'a [f64],
    upper: &'a [f64],
    options: &'a GradientCheckOptions,
    point: Vec<f64>,
}

impl<'a> Differencer<'a> {
    /// A differencer around `mu` for `problem`'s bounds.
    pub(crate) fn new<P: Problem>(
        problem: &'a P,
        mu: &'a [f64],
        options: &'a GradientCheckOptions,
    ) -> Self {
        let constraints = problem.constraints();
        Self {
            mu,
            lower: constraints.lower(),
            upper: constraints.upper(),
            options,
            point: mu.to_vec(),
        }
    }

    fn stencil(&self, i: usize) -> Option<Stencil> {
        let x = self.mu[i];
        let step = self.options.effective_step() * x.abs().max(1.0);
        Stencil::new(
            self.options.method.formula(),
            x,
            self.lower[i],
            self.upper[i],
            step,
            self.options.respect_bounds,
        )
    }

    /// `∂f/∂µᵢ` of a scalar function with `f(µ) = value`; `None` when the bounds leave no room.
    pub(crate) fn scalar(
        &mut self,
        i: usize,
        value: f64,
        mut f: impl FnMut(&[f64]) -> f64,
    ) -> Option<f64> {
        let stencil = self.stencil(i)?;
        let mut derivative = if stencil.centre_weight() == 0.0 {
            0.0
        } else {
            stencil.centre_weight() * value
        };
        for (point, weight) in stencil.nodes() {
            self.point[i] = point;
            derivative += weight * f(&self.point);
        }
        self.point[i] = self.mu[i];
        Some(derivative)
    }

    /// `∂v/∂µᵢ` of a vector function with `v(µ) = value`, written into `derivative`; `scratch`
    /// has the length of `value`. Returns `false` when the bounds leave no room.
    pub(crate) fn vector(
        &mut self,
        i: usize,
        value: &[f64],
        scratch: &mut [f64],
        derivative: &mut [f64],
        mut v: impl FnMut(&[f64], &mut [f64]),
    ) -> bool {
        let Some(stencil) = self.stencil(i) else {
            return false;
        };
        for (d, v0) in derivative.iter_mut().zip(value) {
            *d = if stencil.centre_weight() == 0.0 {
                0.0
            } else {
                stencil.centre_weight() * v0
            };
        }
        for (point, weight) in stencil.nodes() {
            self.point[i] = point;
            v(&self.point, scratch);
            for (d, s) in derivative.iter_mut().zip(scratch.iter()) {
                *d += weight * s;
            }
        }
        self.point[i] = self.mu[i];
        true
    }
}

/// The running comparison of analytic against numeric components.
#[derive(Debug, Default)]
pub(crate) struct Tally {
    pub(crate) worst: Option<ComponentError>,
    pub(crate) failures: usize,
    /// The indices of the components out of tolerance, in the order compared.
    pub(crate) failing: Vec<usize>,
    max_difference: f64,
    max_numeric: f64,
}

impl Tally {
    /// Compares component `index` against `tolerance`.
    pub(crate) fn add(&mut self, index: usize, analytic: f64, numeric: f64, tolerance: f64) {
        let error = (analytic - numeric).abs();
        let ratio = ratio(error, tolerance);
        if ratio > 1.0 {
            self.failures += 1;
            self.failing.push(index);
        }
        if self.worst.is_none_or(|w| ratio > w.ratio) {
            self.worst = Some(ComponentError {
                index,
                analytic,
                numeric,
                error,
                tolerance,
                ratio,
            });
        }
        self.max_difference =
            self.max_difference
                .max(if error.is_nan() { f64::INFINITY } else { error });
        self.max_numeric = self.max_numeric.max(numeric.abs());
    }

    /// `‖g_a − g_fd‖∞ / max(‖g_fd‖∞, tiny)`.
    pub(crate) fn max_relative_error(&self) -> f64 {
        self.max_difference / self.max_numeric.max(f64::MIN_POSITIVE)
    }
}

/// The running comparison of the two sides of an identity that holds up to rounding.
#[derive(Debug, Default)]
pub(crate) struct IdentityTally {
    pub(crate) worst: Option<Discrepancy>,
    pub(crate) failures: usize,
}

impl IdentityTally {
    /// Compares `value` with `reference` at `index`, within `tolerance`.
    pub(crate) fn add(&mut self, index: usize, value: f64, reference: f64, tolerance: f64) {
        let discrepancy = Discrepancy::new(index, value, reference, tolerance);
        if !discrepancy.passed() {
            self.failures += 1;
        }
        if self.worst.is_none_or(|w| discrepancy.ratio > w.ratio) {
            self.worst = Some(discrepancy);
        }
    }
}

/// Cholesky factorisation of the symmetric part of the `n × n` column-major `matrix` plus
/// `shift · I`; `true` when it succeeds, i.e. the matrix is positive semidefinite up to `shift`.
pub(crate) fn is_positive_definite_after_shift(matrix: &[f64], n: usize, shift: f64) -> bool {
    let mut factor = vec![0.0; n * n];
    for j in 0..n {
        for i in j..n {
            let symmetric = 0.5 * (matrix[j * n + i] + matrix[i * n + j]);
            let mut sum = symmetric + if i == j { shift } else { 0.0 };
            for k in 0..j {
                sum -= factor[k * n + i] * factor[k * n + j];
            }
            if i == j {
                if sum.is_nan() || sum <= 0.0 {
                    return false;
                }
                factor[j * n + j] = sum.sqrt();
            } else {
                factor[j * n + i] = sum / factor[j * n + j];
            }
        }
    }
    true
}
