//! Lagrange multipliers of a point for its bounds, linear rows and nonlinear rows, and the KKT
//! residual computed from them (first-order least-squares estimate on the active constraints).

use mpc_core::{interval_violation, ConstraintKind, CoreError, DenseMatrix, Problem};

use crate::cholesky::DenseCholesky;
use crate::vectors::norm_inf;

/// The activity tolerance the solvers' `multipliers` use: a constraint within
/// `1e-6 · (1 + |side|)` of a side is active (both solvers end with active constraints within
/// their `constraint_tolerance`, and inactive ones farther away).
pub const DEFAULT_ACTIVITY_TOLERANCE: f64 = 1e-6;

/// Relative shift of the normal equations `CᵀC` (against their largest diagonal entry), raised
/// ×100 up to [`MAX_SHIFT_RAISES`] times when the active gradients are linearly dependent.
const NORMAL_SHIFT: f64 = 1e-12;
const MAX_SHIFT_RAISES: usize = 4;

/// Refinement steps of the shifted normal equations against the unshifted ones.
const REFINEMENT_STEPS: usize = 2;

/// Lagrange multipliers at a point µ, in the convention `∇f(µ) = Σ yᵢ ∇cᵢ(µ)` over every
/// constraint `cᵢ` (bounds `µᵢ`, linear rows `(Aµ + c)ᵢ`, nonlinear rows `gᵢ(µ)`): `yᵢ > 0`
/// where the lower side holds, `yᵢ < 0` where the upper side does, `0` for an inactive
/// constraint — the Lagrangian `f − yᵀc` is stationary at a KKT point.
///
/// Units: cost units per unit of the constraint's value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Multipliers {
    /// One per variable (the bound multipliers).
    pub bounds: Vec<f64>,
    /// One per linear row.
    pub linear: Vec<f64>,
    /// One per nonlinear row.
    pub nonlinear: Vec<f64>,
    /// `‖∇f − Σ yᵢ∇cᵢ‖∞`, the stationarity of the Lagrangian with these multipliers.
    pub stationarity: f64,
    /// The largest multiplier of the wrong sign (`−yᵢ` at a lower side, `yᵢ` at an upper side;
    /// 0 when every sign is right).
    pub sign_error: f64,
    /// Largest violation of any constraint at µ (primal feasibility).
    pub violation: f64,
    /// `max(stationarity, sign_error, violation)`: µ is a KKT point to this accuracy.
    pub kkt_residual: f64,
}

/// Which side of an active constraint holds.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Side {
    Lower,
    Upper,
    /// An equality, or sides closer than the activity tolerance: the multiplier's sign is free.
    Both,
}

/// Estimates [`Multipliers`] at a point: the constraints within an activity tolerance of a side
/// are taken as active, and their multipliers are the least-squares solution of
/// `Σ_active yᵢ ∇cᵢ = ∇f` (normal equations, shifted where the active gradients are dependent);
/// inactive constraints get 0. At a KKT point whose active gradients are independent this is
/// the exact multiplier vector; anywhere else the residual says how far from KKT the point is.
/// Solver-independent: it can follow any solver's solve (both SQP solvers offer it as
/// `multipliers`).
///
/// # Allocation
/// Buffers are sized on the first estimate of a problem size and again when the number of active
/// constraints grows; not meant for a hot path.
///
/// # Example
/// ```
/// use mpc_core::{Constraints, Problem};
/// use mpc_solvers::MultiplierEstimate;
/// # struct Square(Constraints);
/// # impl Problem for Square {
/// #     type Workspace = ();
/// #     fn dimension(&self) -> usize { 1 }
/// #     fn workspace(&self) {}
/// #     fn constraints(&self) -> &Constraints { &self.0 }
/// #     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { 0.5 * (mu[0] - 3.0).powi(2) }
/// #     fn cost_gradient(&self, _: &mut (), mu: &[f64], g: &mut [f64]) -> f64 { g[0] = mu[0] - 3.0; self.cost(&mut (), mu) }
/// # }
/// // min ½(µ − 3)² with µ ≤ 1: at µ = 1 the upper bound holds with multiplier ∇f = −2.
/// let square = Square(Constraints::with_bounds(vec![f64::NEG_INFINITY], vec![1.0])?);
/// let mut estimate = MultiplierEstimate::new();
/// let multipliers = estimate.at(&square, &mut (), &[1.0], 1e-8)?;
/// assert!((multipliers.bounds[0] + 2.0).abs() < 1e-14);
/// assert!(multipliers.kkt_residual < 1e-14);
/// // At µ = 0.5 nothing is active: the residual is the gradient.
/// assert_eq!(estimate.at(&square, &mut (), &[0.5], 1e-8)?.kkt_residual, 2.5);
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub struct MultiplierEstimate {
    multipliers: Multipliers,
    gradient: Vec<f64>,
    values: Vec<f64>,
    jacobian: DenseMatrix,
    active: Vec<(ConstraintKind, usize, Side)>,
    columns: Vec<f64>,
    normal: Vec<f64>,
    rhs: Vec<f64>,
    solution: Vec<f64>,
    correction: Vec<f64>,
    residual: Vec<f64>,
    cholesky: Option<DenseCholesky>,
}

impl std::fmt::Debug for MultiplierEstimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MultiplierEstimate")
            .field("multipliers", &self.multipliers)
            .finish_non_exhaustive()
    }
}

impl Default for MultiplierEstimate {
    fn default() -> Self {
        Self::new()
    }
}

impl MultiplierEstimate {
    /// An estimator with no buffers yet.
    pub fn new() -> Self {
        Self {
            multipliers: Multipliers::default(),
            gradient: Vec::new(),
            values: Vec::new(),
            jacobian: DenseMatrix::zeros(0, 0),
            active: Vec::new(),
            columns: Vec::new(),
            normal: Vec::new(),
            rhs: Vec::new(),
            solution: Vec::new(),
            correction: Vec::new(),
            residual: Vec::new(),
            cholesky: None,
        }
    }

    /// The last estimate.
    pub fn multipliers(&self) -> &Multipliers {
        &self.multipliers
    }

    /// Estimates the multipliers of `problem` at `mu`; a constraint is active where its value is
    /// within `activity_tolerance · (1 + |side|)` of a side.
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] for a `mu` of the wrong size;
    /// [`CoreError::InvalidSetting`] for a tolerance that is negative or not finite;
    /// [`CoreError::NonFinite`] for a non-finite `mu`, gradient or constraint value.
    pub fn at<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
        activity_tolerance: f64,
    ) -> Result<&Multipliers, CoreError> {
        let m = problem.dimension();
        if mu.len() != m {
            return Err(CoreError::DimensionMismatch {
                what: "multiplier estimate point",
                expected: m,
                found: mu.len(),
            });
        }
        if !(activity_tolerance.is_finite() && activity_tolerance >= 0.0) {
            return Err(CoreError::InvalidSetting {
                field: "activity_tolerance",
                reason: format!("must be finite and non-negative, got {activity_tolerance}"),
            });
        }
        check_finite("multiplier estimate point", mu)?;
        let set = problem.constraints();
        let r = set.linear_rows();
        let nonlinear = problem.nonlinear_constraints();
        let p = nonlinear.map_or(0, |g| g.constraint_count());
        self.gradient.resize(m, 0.0);
        self.values.resize(p, 0.0);
        if self.jacobian.rows() != p || self.jacobian.cols() != m {
            self.jacobian = DenseMatrix::zeros(p, m);
        }
        problem.cost_gradient(workspace, mu, &mut self.gradient);
        check_finite("cost gradient", &self.gradient)?;
        if let Some(g) = nonlinear {
            g.values_jacobian(workspace, mu, &mut self.values, &mut self.jacobian);
            check_finite("nonlinear constraint values", &self.values)?;
        }

        let active = |value: f64, lower: f64, upper: f64| {
            let near = |side: f64| {
                side.is_finite() && (value - side).abs() <= activity_tolerance * (1.0 + side.abs())
            };
            match (near(lower), near(upper)) {
                (true, true) => Some(Side::Both),
                (true, false) => Some(Side::Lower),
                (false, true) => Some(Side::Upper),
                (false, false) => None,
            }
        };
        self.active.clear();
        let mut violation = 0.0_f64;
        for (i, &value) in mu.iter().enumerate() {
            let (lower, upper) = (set.lower()[i], set.upper()[i]);
            violation = violation.max(interval_violation(value, lower, upper));
            if let Some(side) = active(value, lower, upper) {
                self.active.push((ConstraintKind::Bound, i, side));
            }
        }
        if let Some(linear) = set.linear() {
            for j in 0..r {
                let (value, lower, upper) = (
                    linear.row_value(j, mu),
                    linear.lower()[j],
                    linear.upper()[j],
                );
                violation = violation.max(interval_violation(value, lower, upper));
                if let Some(side) = active(value, lower, upper) {
                    self.active.push((ConstraintKind::Linear, j, side));
                }
            }
        }
        if let Some(g) = nonlinear {
            for j in 0..p {
                let (value, lower, upper) = (self.values[j], g.lower()[j], g.upper()[j]);
                violation = violation.max(interval_violation(value, lower, upper));
                if let Some(side) = active(value, lower, upper) {
                    self.active.push((ConstraintKind::Nonlinear, j, side));
                }
            }
        }

        let k = self.active.len();
        self.columns.clear();
        self.columns.resize(m * k, 0.0);
        for (t, &(kind, index, _)) in self.active.iter().enumerate() {
            let column = &mut self.columns[t * m..(t + 1) * m];
            match kind {
                ConstraintKind::Bound => column[index] = 1.0,
                ConstraintKind::Linear => {
                    if let Some(linear) = set.linear() {
                        let (cols, entries) = linear.sparse_row(index);
                        for (&c, &a) in cols.iter().zip(entries) {
                            column[c] = a;
                        }
                    }
                }
                ConstraintKind::Nonlinear => {
                    for (c, entry) in column.iter_mut().enumerate() {
                        *entry = self.jacobian.get(index, c);
                    }
                }
            }
        }
        self.solve_least_squares(m, k);

        let multipliers = &mut self.multipliers;
        multipliers.bounds.clear();
        multipliers.bounds.resize(m, 0.0);
        multipliers.linear.clear();
        multipliers.linear.resize(r, 0.0);
        multipliers.nonlinear.clear();
        multipliers.nonlinear.resize(p, 0.0);
        let mut sign_error = 0.0_f64;
        for (&(kind, index, side), &y) in self.active.iter().zip(&self.solution) {
            let target = match kind {
                ConstraintKind::Bound => &mut multipliers.bounds[index],
                ConstraintKind::Linear => &mut multipliers.linear[index],
                ConstraintKind::Nonlinear => &mut multipliers.nonlinear[index],
            };
            *target = y;
            sign_error = sign_error.max(match side {
                Side::Lower => -y,
                Side::Upper => y,
                Side::Both => 0.0,
            });
        }
        multipliers.stationarity = norm_inf(&self.residual);
        multipliers.sign_error = sign_error;
        multipliers.violation = violation;
        multipliers.kkt_residual = multipliers.stationarity.max(sign_error).max(violation);
        Ok(&self.multipliers)
    }

    /// Solves `min ‖∇f − C y‖` over the `k` active columns `C` (m × k, in `columns`) into
    /// `solution`, and writes the residual `∇f − C y` into `residual`.
    fn solve_least_squares(&mut self, m: usize, k: usize) {
        self.solution.clear();
        self.solution.resize(k, 0.0);
        self.residual.clear();
        self.residual.extend_from_slice(&self.gradient);
        if k == 0 {
            return;
        }
        self.normal.clear();
        self.normal.resize(k * k, 0.0);
        let column = |t: usize| &self.columns[t * m..(t + 1) * m];
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        for a in 0..k {
            for b in 0..=a {
                let entry = dot(column(a), column(b));
                self.normal[a * k + b] = entry;
                self.normal[b * k + a] = entry;
            }
            self.solution[a] = dot(column(a), &self.gradient);
        }
        self.rhs.clear();
        self.rhs.extend_from_slice(&self.solution);
        self.correction.clear();
        self.correction.resize(k, 0.0);
        let scale = (0..k)
            .map(|t| self.normal[t * k + t])
            .fold(1.0_f64, f64::max);
        let cholesky = self.cholesky.get_or_insert_with(DenseCholesky::new);
        cholesky.resize(k);
        let mut shift = NORMAL_SHIFT * scale;
        let mut factored = false;
        for _ in 0..=MAX_SHIFT_RAISES {
            if cholesky.factor(&self.normal, shift, 0.0) {
                factored = true;
                break;
            }
            shift *= 100.0;
        }
        if !factored {
            self.solution.fill(0.0);
            return;
        }
        cholesky.solve_in_place(&mut self.solution);
        // Iterative refinement against the unshifted equations removes the shift's bias.
        for _ in 0..REFINEMENT_STEPS {
            for a in 0..k {
                let normal_row = &self.normal[a * k..(a + 1) * k];
                self.correction[a] = self.rhs[a] - dot(normal_row, &self.solution);
            }
            cholesky.solve_in_place(&mut self.correction);
            for (y, dy) in self.solution.iter_mut().zip(&self.correction) {
                *y += dy;
            }
        }
        for (t, &y) in self.solution.iter().enumerate() {
            for (res, c) in self
                .residual
                .iter_mut()
                .zip(&self.columns[t * m..(t + 1) * m])
            {
                *res -= y * c;
            }
        }
    }
}

fn check_finite(what: &'static str, values: &[f64]) -> Result<(), CoreError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(CoreError::NonFinite {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}
