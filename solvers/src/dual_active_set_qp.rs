//! A dense dual active-set QP solver (Goldfarb–Idnani, as in quadprog) on owned buffers.
//!
//! It solves `min ½ xᵀ H x + gᵀ x` subject to `lower ≤ x ≤ upper` and
//! `row_lower ≤ C x ≤ row_upper` for a positive definite `H` given by its Cholesky factor (or
//! `H = I`). Two-sided constraints are two one-sided ones of which at most one is active;
//! `lower = upper` makes an equality, which is never dropped once active.
//!
//! The method starts from the unconstrained minimiser `−H⁻¹g` and repeatedly adds the most
//! violated constraint (violation divided by the row norm), taking dual steps that drop active
//! inequalities whose multiplier would turn negative. It keeps `J = L⁻ᵀ Q` and the triangular
//! `R` of the active normals (`Jᵀ N = [R; 0]`) up to date with Givens rotations. `J` is only
//! formed when some constraint is violated, so a feasible unconstrained minimiser costs one
//! triangular solve pair and one feasibility check.

use std::time::Instant;

use mpc_core::{Constraints, LinearConstraints};
use thiserror::Error;

use crate::cholesky::DenseCholesky;

/// Why the QP has no solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub(crate) enum QpError {
    /// The constraints are inconsistent (a violated constraint cannot be satisfied).
    #[error("the QP constraints are inconsistent")]
    Infeasible,
    /// The active-set changes exceeded the iteration cap (degeneracy or cycling).
    #[error("the QP reached its iteration cap")]
    IterationLimit,
    /// The gradient or the constraint data hold a non-finite value.
    #[error("the QP data hold a non-finite value")]
    NonFinite,
    /// The deadline set by [`DualActiveSetQp::set_deadline`] passed during the solve.
    #[error("the QP ran past its deadline")]
    TimeLimit,
}

/// The Hessian of the QP.
#[derive(Clone, Copy)]
pub(crate) enum QpHessian<'a> {
    /// `H = I`: the QP is a Euclidean projection.
    Identity,
    /// `H = L Lᵀ`, given by its Cholesky factor.
    Factored(&'a DenseCholesky),
}

/// An active constraint `sign · nᵀx ≥ b`: a bound (`index < n`) or a linear row (`index − n`).
#[derive(Debug, Clone, Copy)]
struct Active {
    index: usize,
    sign: f64,
    equality: bool,
}

const NOT_ACTIVE: u8 = 0;
const ACTIVE: u8 = 1;

/// The dense dual active-set QP with its data and workspace.
///
/// # Allocation
/// [`DualActiveSetQp::resize`] allocates when the size changes; loading data and solving do not.
pub(crate) struct DualActiveSetQp {
    n: usize,
    rows: usize,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Start of each row's nonzeros of `C` (rows + 1 entries, compressed sparse rows).
    row_starts: Vec<usize>,
    /// Column of each nonzero of `C`, row by row.
    row_columns: Vec<usize>,
    /// Value of each nonzero of `C`, row by row.
    row_values: Vec<f64>,
    /// The [`LinearConstraints::matrix_generation`] of the `C` loaded (`None`: none, or sizes
    /// changed since).
    loaded_generation: Option<u64>,
    row_lower: Vec<f64>,
    row_upper: Vec<f64>,
    row_norms: Vec<f64>,
    x: Vec<f64>,
    j: Vec<f64>,
    r: Vec<f64>,
    active: Vec<Active>,
    status: Vec<u8>,
    multipliers: Vec<f64>,
    step_dual: Vec<f64>,
    step_primal: Vec<f64>,
    transformed: Vec<f64>,
    feasibility_tolerance: f64,
    max_iterations: usize,
    iterations: usize,
    deadline: Option<Instant>,
}

impl DualActiveSetQp {
    /// An empty QP (n = 0, no rows).
    pub(crate) fn new() -> Self {
        Self {
            n: 0,
            rows: 0,
            lower: Vec::new(),
            upper: Vec::new(),
            row_starts: Vec::new(),
            row_columns: Vec::new(),
            row_values: Vec::new(),
            loaded_generation: None,
            row_lower: Vec::new(),
            row_upper: Vec::new(),
            row_norms: Vec::new(),
            x: Vec::new(),
            j: Vec::new(),
            r: Vec::new(),
            active: Vec::new(),
            status: Vec::new(),
            multipliers: Vec::new(),
            step_dual: Vec::new(),
            step_primal: Vec::new(),
            transformed: Vec::new(),
            feasibility_tolerance: 1e-12,
            max_iterations: 1000,
            iterations: 0,
            deadline: None,
        }
    }

    /// Sizes every buffer for `n` variables and `rows` linear rows (allocates only on a change).
    pub(crate) fn resize(&mut self, n: usize, rows: usize) {
        if n == self.n && rows == self.rows && self.x.len() == n {
            return;
        }
        self.n = n;
        self.rows = rows;
        self.loaded_generation = None;
        for (buffer, len) in [
            (&mut self.lower, n),
            (&mut self.upper, n),
            (&mut self.row_lower, rows),
            (&mut self.row_upper, rows),
            (&mut self.row_norms, rows),
            (&mut self.x, n),
            (&mut self.j, n * n),
            (&mut self.r, n * n),
            (&mut self.multipliers, n + 1),
            (&mut self.step_dual, n),
            (&mut self.step_primal, n),
            (&mut self.transformed, n),
        ] {
            buffer.clear();
            buffer.resize(len, 0.0);
        }
        self.status.clear();
        self.status.resize(n + rows, NOT_ACTIVE);
        self.active = Vec::with_capacity(n);
    }

    /// Sets the feasibility tolerance (relative to `1 + |b| + Σ|cᵢ xᵢ|`) and the iteration cap.
    pub(crate) fn configure(&mut self, feasibility_tolerance: f64, max_iterations: usize) {
        self.feasibility_tolerance = feasibility_tolerance;
        self.max_iterations = max_iterations;
    }

    /// Sets a wall-clock deadline checked at every active-set change (`None`: none), so that one
    /// long QP cannot outlast the solver's time budget.
    pub(crate) fn set_deadline(&mut self, deadline: Option<Instant>) {
        self.deadline = deadline;
    }

    /// Copies the nonzeros of `A` of the linear constraints (row by row) and computes the row
    /// norms. Allocates only when the number of nonzeros grows.
    pub(crate) fn load_matrix(&mut self, linear: Option<&LinearConstraints>) {
        let generation = linear.map(LinearConstraints::matrix_generation);
        if generation.is_some() && generation == self.loaded_generation {
            return;
        }
        self.loaded_generation = generation;
        self.row_starts.clear();
        self.row_columns.clear();
        self.row_values.clear();
        self.row_starts.push(0);
        let Some(linear) = linear else {
            return;
        };
        for row in 0..self.rows {
            let (columns, values) = linear.sparse_row(row);
            self.row_columns.extend_from_slice(columns);
            self.row_values.extend_from_slice(values);
            self.row_starts.push(self.row_columns.len());
            self.row_norms[row] = values.iter().map(|v| v * v).sum::<f64>().sqrt();
        }
    }

    /// The nonzeros of row `row` of `C`: columns and values.
    fn sparse_row(&self, row: usize) -> (&[usize], &[f64]) {
        let range = self.row_starts[row]..self.row_starts[row + 1];
        (&self.row_columns[range.clone()], &self.row_values[range])
    }

    /// Loads the constraints of `set` shifted to the point `mu`, for steps `x = µ_new − µ`:
    /// `lo − µ ≤ x ≤ hi − µ`, `l − (Aµ + c) ≤ A x ≤ u − (Aµ + c)`. Call
    /// [`DualActiveSetQp::load_matrix`] first.
    pub(crate) fn load_shifted(&mut self, set: &Constraints, mu: &[f64]) {
        for (i, m) in mu.iter().enumerate() {
            self.lower[i] = set.lower()[i] - m;
            self.upper[i] = set.upper()[i] - m;
        }
        if let Some(linear) = set.linear() {
            for row in 0..self.rows {
                let value = linear.row_value(row, mu);
                self.row_lower[row] = linear.lower()[row] - value;
                self.row_upper[row] = linear.upper()[row] - value;
            }
        }
    }

    /// The solution `x` of the last successful solve.
    pub(crate) fn solution(&self) -> &[f64] {
        &self.x
    }

    /// Active-set changes of the last solve.
    #[cfg(test)]
    pub(crate) fn iterations(&self) -> usize {
        self.iterations
    }

    /// Solves the QP with gradient `g`.
    ///
    /// # Errors
    /// [`QpError`] when the constraints are inconsistent, the iteration cap is hit or the data are
    /// not finite.
    pub(crate) fn solve(
        &mut self,
        hessian: QpHessian<'_>,
        gradient: &[f64],
    ) -> Result<(), QpError> {
        let n = self.n;
        if gradient.iter().any(|g| !g.is_finite()) {
            return Err(QpError::NonFinite);
        }
        for (x, g) in self.x.iter_mut().zip(gradient) {
            *x = -g;
        }
        if let QpHessian::Factored(cholesky) = hessian {
            debug_assert_eq!(cholesky.dimension(), n);
            cholesky.solve_in_place(&mut self.x);
        }
        if self.x.iter().any(|x| !x.is_finite()) {
            return Err(QpError::NonFinite);
        }
        self.run(hessian)
    }

    /// Moves `mu` to its Euclidean projection onto `set` (loaded by
    /// [`DualActiveSetQp::load_matrix`]); bounds alone are clamped, a feasible `mu` is kept.
    ///
    /// # Errors
    /// As [`DualActiveSetQp::solve`]; `mu` is then unchanged.
    pub(crate) fn project(&mut self, set: &Constraints, mu: &mut [f64]) -> Result<(), QpError> {
        if set.linear().is_none() {
            set.project_onto_bounds(mu);
            return Ok(());
        }
        if set.max_violation(mu) == 0.0 {
            return Ok(());
        }
        self.load_shifted(set, mu);
        self.x.fill(0.0);
        self.run(QpHessian::Identity)?;
        for (m, x) in mu.iter_mut().zip(&self.x) {
            *m += x;
        }
        set.project_onto_bounds(mu);
        Ok(())
    }

    /// The active-set loop from the unconstrained minimiser in `x`.
    fn run(&mut self, hessian: QpHessian<'_>) -> Result<(), QpError> {
        // A row without nonzeros constrains nothing, but one whose interval excludes 0 (a
        // linearisation whose gradient vanishes, say) cannot be satisfied by any x.
        let zero_row_excludes_origin = (0..self.rows).any(|row| {
            let (lower, upper) = (self.row_lower[row], self.row_upper[row]);
            let tolerance = self.feasibility_tolerance * (1.0 + lower.abs().min(upper.abs()));
            self.row_norms[row] == 0.0 && (lower > tolerance || upper < -tolerance)
        });
        if zero_row_excludes_origin {
            return Err(QpError::Infeasible);
        }
        self.active.clear();
        self.status.fill(NOT_ACTIVE);
        self.iterations = 0;
        let mut j_ready = false;
        while let Some((index, sign)) = self.most_violated() {
            if !j_ready {
                self.initialise_j(hessian);
                j_ready = true;
            }
            self.add_constraint(index, sign)?;
        }
        Ok(())
    }

    fn initialise_j(&mut self, hessian: QpHessian<'_>) {
        let n = self.n;
        match hessian {
            QpHessian::Identity => {
                self.j.fill(0.0);
                for i in 0..n {
                    self.j[i * n + i] = 1.0;
                }
            }
            QpHessian::Factored(cholesky) => cholesky.inverse_transpose_into(&mut self.j),
        }
    }

    /// `nᵀx` for constraint `index` (unsigned), with `Σ|nᵢ xᵢ|` for the rounding tolerance.
    fn normal_dot(&self, index: usize, v: &[f64]) -> (f64, f64) {
        if index < self.n {
            (v[index], v[index].abs())
        } else {
            let (columns, values) = self.sparse_row(index - self.n);
            columns
                .iter()
                .zip(values)
                .fold((0.0, 0.0), |(s, a), (&col, c)| {
                    (s + c * v[col], a + (c * v[col]).abs())
                })
        }
    }

    fn interval(&self, index: usize) -> (f64, f64, f64) {
        if index < self.n {
            (self.lower[index], self.upper[index], 1.0)
        } else {
            let row = index - self.n;
            (
                self.row_lower[row],
                self.row_upper[row],
                self.row_norms[row],
            )
        }
    }

    /// The inactive constraint with the largest scaled violation beyond tolerance, as
    /// `(index, sign)` with the constraint `sign · nᵀx ≥ b`.
    fn most_violated(&self) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        let mut best_violation = 0.0;
        for index in 0..self.n + self.rows {
            if self.status[index] != NOT_ACTIVE {
                continue;
            }
            let (lower, upper, norm) = self.interval(index);
            if lower == f64::NEG_INFINITY && upper == f64::INFINITY {
                continue;
            }
            if norm == 0.0 {
                continue;
            }
            let (value, magnitude) = self.normal_dot(index, &self.x);
            let (violation, sign, bound) = if lower - value > value - upper {
                (lower - value, 1.0, lower)
            } else {
                (value - upper, -1.0, upper)
            };
            let tolerance = self.feasibility_tolerance * (1.0 + bound.abs() + magnitude);
            if violation > tolerance && violation / norm > best_violation {
                best_violation = violation / norm;
                best = Some((index, sign));
            }
        }
        best
    }

    /// The right-hand side `b` of `sign · nᵀx ≥ b`.
    fn rhs(&self, index: usize, sign: f64) -> f64 {
        let (lower, upper, _) = self.interval(index);
        if sign > 0.0 {
            lower
        } else {
            -upper
        }
    }

    fn is_equality(&self, index: usize) -> bool {
        let (lower, upper, _) = self.interval(index);
        lower == upper
    }

    /// `transformed = sign · Jᵀ n`.
    fn transform_normal(&mut self, index: usize, sign: f64) {
        let n = self.n;
        if index < n {
            for (k, t) in self.transformed.iter_mut().enumerate() {
                *t = sign * self.j[k * n + index];
            }
        } else {
            let range = self.row_starts[index - n]..self.row_starts[index - n + 1];
            let (columns, values) = (&self.row_columns[range.clone()], &self.row_values[range]);
            for (k, t) in self.transformed.iter_mut().enumerate() {
                let column = &self.j[k * n..(k + 1) * n];
                *t = sign
                    * columns
                        .iter()
                        .zip(values)
                        .map(|(&col, c)| column[col] * c)
                        .sum::<f64>();
            }
        }
    }

    /// Adds constraint `(index, sign)` by the Goldfarb–Idnani step loop.
    fn add_constraint(&mut self, index: usize, sign: f64) -> Result<(), QpError> {
        let n = self.n;
        let equality = self.is_equality(index);
        let rhs = self.rhs(index, sign);
        let mut added_multiplier = 0.0;
        loop {
            self.iterations += 1;
            if self.iterations > self.max_iterations {
                return Err(QpError::IterationLimit);
            }
            if self.deadline.is_some_and(|d| Instant::now() >= d) {
                return Err(QpError::TimeLimit);
            }
            let q = self.active.len();
            self.transform_normal(index, sign);
            // Primal direction z = J₂ d₂ and its curvature along the normal, ‖d₂‖².
            let curvature: f64 = self.transformed[q..].iter().map(|d| d * d).sum();
            self.step_primal.fill(0.0);
            for k in q..n {
                let dk = self.transformed[k];
                if dk != 0.0 {
                    let column = &self.j[k * n..(k + 1) * n];
                    for (z, jv) in self.step_primal.iter_mut().zip(column) {
                        *z += jv * dk;
                    }
                }
            }
            // Dual direction r = R⁻¹ d₁.
            for i in (0..q).rev() {
                let mut value = self.transformed[i];
                for k in i + 1..q {
                    value -= self.r[k * n + i] * self.step_dual[k];
                }
                self.step_dual[i] = value / self.r[i * n + i];
            }
            // Partial (dual) step length: first active inequality whose multiplier reaches zero.
            let mut partial = f64::INFINITY;
            let mut blocking = None;
            for (position, active) in self.active.iter().enumerate() {
                let r = self.step_dual[position];
                if !active.equality && r > 0.0 {
                    let t = self.multipliers[position] / r;
                    if t < partial {
                        partial = t;
                        blocking = Some(position);
                    }
                }
            }
            // Full (primal) step length: to satisfy the constraint.
            let slack = sign * self.normal_dot(index, &self.x).0 - rhs;
            let norm_transformed: f64 = self.transformed.iter().map(|d| d * d).sum();
            let independent = curvature > 1e-20 * norm_transformed && curvature > 0.0;
            let full = if independent {
                (-slack).max(0.0) / curvature
            } else {
                f64::INFINITY
            };
            let step = partial.min(full);
            if step == f64::INFINITY {
                return Err(QpError::Infeasible);
            }
            if !step.is_finite() {
                return Err(QpError::NonFinite);
            }
            for position in 0..q {
                self.multipliers[position] -= step * self.step_dual[position];
            }
            added_multiplier += step;
            if independent {
                for (x, z) in self.x.iter_mut().zip(&self.step_primal) {
                    *x += step * z;
                }
            }
            if independent && full <= partial {
                self.push_active(Active {
                    index,
                    sign,
                    equality,
                });
                self.multipliers[q] = added_multiplier;
                return Ok(());
            }
            let Some(position) = blocking else {
                return Err(QpError::Infeasible);
            };
            self.multipliers[position] = 0.0;
            self.drop_active(position);
        }
    }

    /// Appends an active constraint: rotates `d = Jᵀn` so that `d[q+1..] = 0` and stores
    /// `d[..=q]` as the new column of `R`.
    fn push_active(&mut self, active: Active) {
        let n = self.n;
        let q = self.active.len();
        for k in (q + 1..n).rev() {
            let (a, b) = (self.transformed[k - 1], self.transformed[k]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (c, s) = (a / h, b / h);
            self.transformed[k - 1] = h;
            self.transformed[k] = 0.0;
            rotate_columns(&mut self.j, n, k - 1, c, s);
        }
        for i in 0..=q {
            self.r[q * n + i] = self.transformed[i];
        }
        self.status[active.index] = ACTIVE;
        self.active.push(active);
    }

    /// Removes the active constraint at `position`, restoring the triangular `R`.
    fn drop_active(&mut self, position: usize) {
        let n = self.n;
        let q = self.active.len();
        for col in position..q - 1 {
            for row in 0..=col + 1 {
                self.r[col * n + row] = self.r[(col + 1) * n + row];
            }
        }
        for col in position..q.saturating_sub(1) {
            let (a, b) = (self.r[col * n + col], self.r[col * n + col + 1]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (c, s) = (a / h, b / h);
            for k in col..q - 1 {
                let (x1, x2) = (self.r[k * n + col], self.r[k * n + col + 1]);
                self.r[k * n + col] = c * x1 + s * x2;
                self.r[k * n + col + 1] = -s * x1 + c * x2;
            }
            self.r[col * n + col + 1] = 0.0;
            rotate_columns(&mut self.j, n, col, c, s);
        }
        self.status[self.active[position].index] = NOT_ACTIVE;
        self.active.remove(position);
        for i in position..q - 1 {
            self.multipliers[i] = self.multipliers[i + 1];
        }
    }

    /// The last solve's multipliers `y` of the linear rows, in the sign convention
    /// `g + H x = Σ_rows y_r c_r + (bound terms)` (`y_r > 0` when the lower side is active,
    /// `< 0` for the upper side, zero when inactive); `out` has one entry per row.
    pub(crate) fn row_multipliers(&self, out: &mut [f64]) {
        out.fill(0.0);
        for (position, active) in self.active.iter().enumerate() {
            if active.index >= self.n {
                out[active.index - self.n] = self.multipliers[position] * active.sign;
            }
        }
    }

    /// `‖λ‖∞` of the last solve's multipliers (0 when nothing is active).
    pub(crate) fn multiplier_norm(&self) -> f64 {
        self.multipliers[..self.active.len()]
            .iter()
            .fold(0.0, |m, l| m.max(l.abs()))
    }

    /// First-order residual at `x = 0` of the problem whose gradient is `gradient`, with the
    /// multipliers `λ` of the last solve: `max(‖g − Σ λᵢ nᵢ‖∞, maxᵢ min(λᵢ, sᵢ(0)))` over the
    /// active inequalities `i` with slack `sᵢ(0) = −bᵢ` at `x = 0`. `work` needs `n` entries.
    pub(crate) fn kkt_residual_at_origin(&self, gradient: &[f64], work: &mut [f64]) -> f64 {
        let n = self.n;
        work.copy_from_slice(gradient);
        let mut complementarity: f64 = 0.0;
        for (position, active) in self.active.iter().enumerate() {
            let weight = self.multipliers[position] * active.sign;
            if active.index < n {
                work[active.index] -= weight;
            } else {
                let (columns, values) = self.sparse_row(active.index - n);
                for (&col, c) in columns.iter().zip(values) {
                    work[col] -= weight * c;
                }
            }
            if !active.equality {
                let slack = (-self.rhs(active.index, active.sign)).max(0.0);
                complementarity = complementarity.max(self.multipliers[position].min(slack));
            }
        }
        work.iter().fold(complementarity, |m, w| m.max(w.abs()))
    }
}

/// Applies the rotation `[c −s; s c]` to columns `k` and `k + 1` of the `n × n` column-major `j`.
fn rotate_columns(j: &mut [f64], n: usize, k: usize, c: f64, s: f64) {
    let (left, right) = j[k * n..(k + 2) * n].split_at_mut(n);
    for (a, b) in left.iter_mut().zip(right.iter_mut()) {
        let (x1, x2) = (*a, *b);
        *a = c * x1 + s * x2;
        *b = -s * x1 + c * x2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_core::DenseMatrix;

    const INF: f64 = f64::INFINITY;

    fn factored(matrix: &[f64], n: usize) -> DenseCholesky {
        let mut cholesky = DenseCholesky::new();
        cholesky.resize(n);
        assert!(cholesky.factor(matrix, 0.0, 1e-9));
        cholesky
    }

    fn qp_for(set: &Constraints) -> DualActiveSetQp {
        let mut qp = DualActiveSetQp::new();
        qp.resize(set.dimension(), set.linear_rows());
        qp.load_matrix(set.linear());
        qp.load_shifted(set, &vec![0.0; set.dimension()]);
        qp
    }

    fn assert_close(actual: &[f64], expected: &[f64], tolerance: f64) {
        for (a, e) in actual.iter().zip(expected) {
            assert!((a - e).abs() <= tolerance, "{actual:?} != {expected:?}");
        }
    }

    #[test]
    fn feasible_unconstrained_minimiser_needs_no_iteration() {
        let set = Constraints::with_bounds(vec![-10.0; 2], vec![10.0; 2]).unwrap();
        let mut qp = qp_for(&set);
        let h = factored(&[2.0, 0.0, 0.0, 4.0], 2);
        qp.solve(QpHessian::Factored(&h), &[-2.0, 4.0]).unwrap();
        assert_close(qp.solution(), &[1.0, -1.0], 1e-14);
        assert_eq!(qp.iterations(), 0);
    }

    /// A projection after the constraint matrix changed uses the new matrix (the loaded one is
    /// kept only while its generation is unchanged).
    #[test]
    fn a_changed_matrix_is_loaded_again() {
        // µ₀ + µ₁ ≤ 1, then 2µ₀ + µ₁ ≤ 1: the projection of (1, 1).
        let row = |a: f64| {
            let a = DenseMatrix::from_rows(&[&[a, 1.0]], 2).unwrap();
            LinearConstraints::new(a, vec![0.0], vec![-INF], vec![1.0]).unwrap()
        };
        let mut set = Constraints::unconstrained(2).with_linear(row(1.0)).unwrap();
        let mut qp = DualActiveSetQp::new();
        qp.resize(2, 1);
        let mut mu = [1.0, 1.0];
        qp.load_matrix(set.linear());
        qp.project(&set, &mut mu).unwrap();
        assert_close(&mu, &[0.5, 0.5], 1e-12);
        let changed = DenseMatrix::from_rows(&[&[2.0, 1.0]], 2).unwrap();
        set.linear_mut().unwrap().set_matrix(&changed).unwrap();
        let mut mu = [1.0, 1.0];
        qp.load_matrix(set.linear());
        qp.project(&set, &mut mu).unwrap();
        // The closest point of 2µ₀ + µ₁ = 1 to (1, 1): (1, 1) − (2/5)(2, 1).
        assert_close(&mu, &[0.2, 0.6], 1e-12);
    }

    /// The example of R's quadprog: min −(0,5,0)ᵀx + ½xᵀx s.t. Aᵀx ≥ b with
    /// A = [[−4,2,0],[−3,1,−2],[0,0,1]] (columns), b = (−8, 2, 0). Solution (0.476, 1.048, 2.095).
    fn quadprog_set() -> Constraints {
        let a = DenseMatrix::from_rows(
            &[&[-4.0, -3.0, 0.0], &[2.0, 1.0, 0.0], &[0.0, -2.0, 1.0]],
            3,
        )
        .unwrap();
        let linear =
            LinearConstraints::new(a, vec![0.0; 3], vec![-8.0, 2.0, 0.0], vec![INF; 3]).unwrap();
        Constraints::unconstrained(3).with_linear(linear).unwrap()
    }

    #[test]
    fn a_passed_deadline_stops_the_active_set_loop() {
        // The quadprog problem needs active-set changes: with a deadline in the past the first
        // change returns TimeLimit; without one the same QP solves.
        let set = quadprog_set();
        let mut qp = qp_for(&set);
        qp.set_deadline(Some(Instant::now()));
        assert!(matches!(
            qp.solve(QpHessian::Identity, &[0.0, -5.0, 0.0]),
            Err(QpError::TimeLimit)
        ));
        qp.set_deadline(None);
        qp.solve(QpHessian::Identity, &[0.0, -5.0, 0.0]).unwrap();
    }

    #[test]
    fn quadprog_reference_problem() {
        let set = quadprog_set();
        let mut qp = qp_for(&set);
        qp.solve(QpHessian::Identity, &[0.0, -5.0, 0.0]).unwrap();
        assert_close(qp.solution(), &[0.4761905, 1.0476190, 2.0952381], 1e-7);
        let mut work = [0.0; 3];
        // The residual refers to x = 0 (not the solution), so only check that it is finite.
        assert!(qp
            .kkt_residual_at_origin(&[0.0, -5.0, 0.0], &mut work)
            .is_finite());
    }

    #[test]
    fn equality_and_bounds() {
        // min ½‖x − (2, 2)‖² s.t. x₀ + x₁ = 1, x₀ ≤ 0.25.
        let a = DenseMatrix::from_rows(&[&[1.0, 1.0]], 2).unwrap();
        let linear = LinearConstraints::new(a, vec![0.0], vec![1.0], vec![1.0]).unwrap();
        let set = Constraints::with_bounds(vec![-INF; 2], vec![0.25, INF])
            .unwrap()
            .with_linear(linear)
            .unwrap();
        let mut qp = qp_for(&set);
        qp.solve(QpHessian::Identity, &[-2.0, -2.0]).unwrap();
        assert_close(qp.solution(), &[0.25, 0.75], 1e-14);
    }

    #[test]
    fn redundant_constraints_are_handled() {
        // The same row twice, a scaled copy, and an equality repeated: x₀ + x₁ ≥ 3.
        let a = DenseMatrix::from_rows(
            &[
                &[1.0, 1.0],
                &[1.0, 1.0],
                &[2.0, 2.0],
                &[1.0, -1.0],
                &[-1.0, 1.0],
            ],
            2,
        )
        .unwrap();
        let linear = LinearConstraints::new(
            a,
            vec![0.0; 5],
            vec![3.0, 3.0, 6.0, 0.0, 0.0],
            vec![INF, INF, INF, 0.0, 0.0],
        )
        .unwrap();
        let set = Constraints::unconstrained(2).with_linear(linear).unwrap();
        let mut qp = qp_for(&set);
        qp.solve(QpHessian::Identity, &[0.0, 0.0]).unwrap();
        assert_close(qp.solution(), &[1.5, 1.5], 1e-12);
    }

    #[test]
    fn detects_inconsistent_constraints() {
        // x₀ + x₁ ≥ 2 and x₀ + x₁ ≤ 1 (as two rows), with 0 ≤ x.
        let a = DenseMatrix::from_rows(&[&[1.0, 1.0], &[1.0, 1.0]], 2).unwrap();
        let linear =
            LinearConstraints::new(a, vec![0.0; 2], vec![2.0, -INF], vec![INF, 1.0]).unwrap();
        let set = Constraints::with_bounds(vec![0.0; 2], vec![INF; 2])
            .unwrap()
            .with_linear(linear)
            .unwrap();
        let mut qp = qp_for(&set);
        assert_eq!(
            qp.solve(QpHessian::Identity, &[0.0, 0.0]),
            Err(QpError::Infeasible)
        );
        assert_eq!(
            qp.solve(QpHessian::Identity, &[f64::NAN, 0.0]),
            Err(QpError::NonFinite)
        );
    }

    /// A small linear congruential generator in [-1, 1).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    #[test]
    fn random_feasible_qps_satisfy_the_kkt_conditions() {
        let (n, rows) = (6, 5);
        let mut rng = Lcg(7);
        for trial in 0..200 {
            // A feasible point x_f; bounds and rows around it, some equalities and one-sided rows.
            let feasible: Vec<f64> = (0..n).map(|_| rng.next()).collect();
            let lower: Vec<f64> = feasible
                .iter()
                .map(|x| x - 0.5 * (rng.next() + 1.0))
                .collect();
            let upper: Vec<f64> = feasible
                .iter()
                .map(|x| x + 0.5 * (rng.next() + 1.0))
                .collect();
            let entries: Vec<Vec<f64>> = (0..rows)
                .map(|_| (0..n).map(|_| rng.next()).collect())
                .collect();
            let row_refs: Vec<&[f64]> = entries.iter().map(Vec::as_slice).collect();
            let a = DenseMatrix::from_rows(&row_refs, n).unwrap();
            let mut values = vec![0.0; rows];
            a.mul_vec(&feasible, &mut values);
            let (mut row_lower, mut row_upper) = (vec![-INF; rows], vec![INF; rows]);
            for (r, value) in values.iter().enumerate() {
                match r % 3 {
                    0 if trial % 2 == 0 => (row_lower[r], row_upper[r]) = (*value, *value),
                    0 | 1 => row_lower[r] = value - 0.1 * (rng.next() + 1.0),
                    _ => row_upper[r] = value + 0.1 * (rng.next() + 1.0),
                }
            }
            let linear = LinearConstraints::new(a, vec![0.0; rows], row_lower, row_upper).unwrap();
            let set = Constraints::with_bounds(lower, upper)
                .unwrap()
                .with_linear(linear)
                .unwrap();
            // H = MᵀM + 0.1 I and a gradient that pushes the minimiser outside the set.
            let m: Vec<f64> = (0..n * n).map(|_| rng.next()).collect();
            let mut h = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    h[j * n + i] = (0..n).map(|k| m[i * n + k] * m[j * n + k]).sum::<f64>()
                        + if i == j { 0.1 } else { 0.0 };
                }
            }
            let g: Vec<f64> = (0..n).map(|_| 5.0 * rng.next()).collect();
            let cholesky = factored(&h, n);
            let mut qp = qp_for(&set);
            qp.solve(QpHessian::Factored(&cholesky), &g).unwrap();
            let x = qp.solution().to_vec();
            assert!(set.max_violation(&x) <= 1e-10, "trial {trial}: {x:?}");
            // KKT certificate at x: the QP shifted to x with gradient H x + g has the solution 0
            // and a zero first-order residual at 0.
            let shifted: Vec<f64> = (0..n)
                .map(|i| g[i] + (0..n).map(|j| h[j * n + i] * x[j]).sum::<f64>())
                .collect();
            qp.load_shifted(&set, &x);
            qp.solve(QpHessian::Factored(&cholesky), &shifted).unwrap();
            assert!(
                qp.solution().iter().all(|d| d.abs() < 1e-9),
                "trial {trial}"
            );
            let mut work = vec![0.0; n];
            let residual = qp.kkt_residual_at_origin(&shifted, &mut work);
            assert!(residual < 1e-9, "trial {trial}: residual {residual:e}");
        }
    }

    #[test]
    fn drops_constraints_with_negative_multipliers() {
        // min ½‖x − t‖² in the box [0, 1]² with t = (2, −1), then t = (0.5, 0.5): a dual step
        // sequence that must release bounds added along the way.
        let set = Constraints::with_bounds(vec![0.0; 2], vec![1.0; 2]).unwrap();
        let mut qp = qp_for(&set);
        qp.solve(QpHessian::Identity, &[-2.0, 1.0]).unwrap();
        assert_close(qp.solution(), &[1.0, 0.0], 1e-14);
        let h = factored(&[1.0, 0.9, 0.9, 1.0], 2);
        // Unconstrained minimiser of ½xᵀHx − (1, −1)ᵀx is (10, −10): both bounds active first,
        // the solution is x = (1, 0).
        qp.solve(QpHessian::Factored(&h), &[-1.0, 1.0]).unwrap();
        assert_close(qp.solution(), &[1.0, 0.0], 1e-12);
        let mut work = [0.0; 2];
        // At x = 0 the bounds x₀ ≤ 1 is inactive (slack 1) and x₁ ≥ 0 is active (slack 0).
        let residual = qp.kkt_residual_at_origin(&[-1.0, 1.0], &mut work);
        assert!(residual > 0.0);
    }
}
