//! The constraint sets of the SQP subproblems of a problem with nonlinear constraints: the
//! problem's bounds and linear rows plus the linearisation of its nonlinear rows, as linear rows
//! the QP solvers already take; and the same with elastic slacks for feasibility restoration.

use mpc_core::{
    interval_violation, ConstraintKind, ConstraintRow, Constraints, CoreError, DenseMatrix,
    JacobianPattern, LinearConstraints, NonlinearConstraints,
};

/// `g(µ)`, `∂g/∂µ` at the current iterate and the subproblem sets built from them.
///
/// The linearised set has the problem's bounds and `r` linear rows, then the `p` rows
/// `l ≤ g(µ) + J (µ' − µ) ≤ u`, stored as `J µ' + (g(µ) − J µ)`, so a QP shifted to `µ` sees
/// `l − g(µ) ≤ J d ≤ u − g(µ)`. The elastic set has `n + 2p` variables `(µ', s⁺, s⁻)`, `s ≥ 0`,
/// and the rows `l ≤ g(µ) + J (µ' − µ) + s⁺ − s⁻ ≤ u`: it is never empty when the bounds and
/// linear rows hold at µ.
///
/// # Allocation
/// [`LinearizedConstraints::prepare`] allocates when the sizes change; nothing else does.
pub(crate) struct LinearizedConstraints {
    n: usize,
    linear_rows: usize,
    count: usize,
    values: Vec<f64>,
    jacobian: DenseMatrix,
    trial_values: Vec<f64>,
    combined_matrix: DenseMatrix,
    combined_offset: Vec<f64>,
    combined: Constraints,
    elastic_matrix: DenseMatrix,
    elastic: Constraints,
    elastic_point: Vec<f64>,
    row_lower: Vec<f64>,
    row_upper: Vec<f64>,
    elastic_lower: Vec<f64>,
    elastic_upper: Vec<f64>,
}

impl LinearizedConstraints {
    /// Empty sets (no variable, no row).
    pub(crate) fn new() -> Self {
        Self {
            n: 0,
            linear_rows: 0,
            count: 0,
            values: Vec::new(),
            jacobian: DenseMatrix::zeros(0, 0),
            trial_values: Vec::new(),
            combined_matrix: DenseMatrix::zeros(0, 0),
            combined_offset: Vec::new(),
            combined: Constraints::unconstrained(0),
            elastic_matrix: DenseMatrix::zeros(0, 0),
            elastic: Constraints::unconstrained(0),
            elastic_point: Vec::new(),
            row_lower: Vec::new(),
            row_upper: Vec::new(),
            elastic_lower: Vec::new(),
            elastic_upper: Vec::new(),
        }
    }

    /// Sizes the sets for `set` and `nonlinear` (allocating only when a size changes) and copies
    /// their current bounds, linear rows and sides into them.
    ///
    /// # Errors
    /// [`CoreError`] when the problem's own data do not fit together (checked by the solvers
    /// beforehand, so not expected).
    pub(crate) fn prepare<W>(
        &mut self,
        set: &Constraints,
        nonlinear: &dyn NonlinearConstraints<Workspace = W>,
    ) -> Result<(), CoreError> {
        let (n, r, p) = (
            set.dimension(),
            set.linear_rows(),
            nonlinear.constraint_count(),
        );
        if (n, r, p) != (self.n, self.linear_rows, self.count)
            || self.combined.dimension() != n
            || self.combined_pattern_differs(set)
        {
            self.build(set, p)?;
        }
        let (lower, upper) = (nonlinear.lower(), nonlinear.upper());
        if let Some(linear) = set.linear() {
            self.row_lower[..r].copy_from_slice(linear.lower());
            self.row_upper[..r].copy_from_slice(linear.upper());
            for row in 0..r {
                for col in 0..n {
                    self.combined_matrix
                        .set(row, col, linear.matrix().get(row, col));
                    self.elastic_matrix
                        .set(row, col, linear.matrix().get(row, col));
                }
            }
            self.combined_offset[..r].copy_from_slice(linear.offset());
        }
        self.row_lower[r..].copy_from_slice(lower);
        self.row_upper[r..].copy_from_slice(upper);
        self.combined.set_bounds(set.lower(), set.upper())?;
        self.elastic_lower[..n].copy_from_slice(set.lower());
        self.elastic_upper[..n].copy_from_slice(set.upper());
        self.elastic
            .set_bounds(&self.elastic_lower, &self.elastic_upper)?;
        for target in [&mut self.combined, &mut self.elastic] {
            if let Some(linear) = target.linear_mut() {
                linear.set_bounds(&self.row_lower, &self.row_upper)?;
            }
        }
        Ok(())
    }

    /// Whether the linear rows of `set` have nonzeros outside the pattern the combined set was
    /// built with (a problem that changed its linear rows' sparsity between solves).
    fn combined_pattern_differs(&self, set: &Constraints) -> bool {
        let (Some(linear), Some(combined)) = (set.linear(), self.combined.linear()) else {
            return false;
        };
        (0..linear.rows()).any(|row| {
            let built = combined.sparse_row(row).0;
            linear
                .sparse_row(row)
                .0
                .iter()
                .any(|c| built.binary_search(c).is_err())
        })
    }

    fn build(&mut self, set: &Constraints, p: usize) -> Result<(), CoreError> {
        let (n, r) = (set.dimension(), set.linear_rows());
        self.n = n;
        self.linear_rows = r;
        self.count = p;
        self.values = vec![0.0; p];
        self.trial_values = vec![0.0; p];
        self.jacobian = DenseMatrix::zeros(p, n);
        self.combined_matrix = DenseMatrix::zeros(r + p, n);
        self.combined_offset = vec![0.0; r + p];
        let linear_pattern: Vec<Vec<usize>> = (0..r)
            .map(|row| {
                set.linear()
                    .map_or(Vec::new(), |l| l.sparse_row(row).0.to_vec())
            })
            .collect();
        let mut rows = linear_pattern.clone();
        rows.extend((0..p).map(|_| (0..n).collect::<Vec<usize>>()));
        let pattern = JacobianPattern::new(n, rows)?;
        let sides = (vec![f64::NEG_INFINITY; r + p], vec![f64::INFINITY; r + p]);
        let combined_rows = LinearConstraints::with_pattern(
            self.combined_matrix.clone(),
            &pattern,
            self.combined_offset.clone(),
            sides.0.clone(),
            sides.1.clone(),
        )?;
        self.combined = Constraints::unconstrained(n).with_linear(combined_rows)?;

        let m = n + 2 * p;
        self.elastic_matrix = DenseMatrix::zeros(r + p, m);
        for row in 0..p {
            self.elastic_matrix.set(r + row, n + row, 1.0);
            self.elastic_matrix.set(r + row, n + p + row, -1.0);
        }
        let mut rows = linear_pattern;
        rows.extend((0..p).map(|row| {
            let mut columns: Vec<usize> = (0..n).collect();
            columns.extend([n + row, n + p + row]);
            columns
        }));
        let pattern = JacobianPattern::new(m, rows)?;
        let elastic_rows = LinearConstraints::with_pattern(
            self.elastic_matrix.clone(),
            &pattern,
            self.combined_offset.clone(),
            sides.0,
            sides.1,
        )?;
        let mut lower = vec![0.0; m];
        lower[..n].fill(f64::NEG_INFINITY);
        self.elastic_lower = lower.clone();
        self.elastic_upper = vec![f64::INFINITY; m];
        self.elastic = Constraints::with_bounds(lower, self.elastic_upper.clone())?
            .with_linear(elastic_rows)?;
        self.elastic_point = vec![0.0; m];
        self.row_lower = vec![f64::NEG_INFINITY; r + p];
        self.row_upper = vec![f64::INFINITY; r + p];
        Ok(())
    }

    /// Number of nonlinear rows `p`.
    pub(crate) fn count(&self) -> usize {
        self.count
    }

    /// `g(µ)` of the last [`LinearizedConstraints::linearize`].
    pub(crate) fn values(&self) -> &[f64] {
        &self.values
    }

    /// `g` at a trial point, written by [`LinearizedConstraints::trial_violation`].
    pub(crate) fn trial_values(&self) -> &[f64] {
        &self.trial_values
    }

    /// The values buffer and Jacobian to evaluate `g(µ)` and `∂g/∂µ` into, before
    /// [`LinearizedConstraints::linearize`].
    pub(crate) fn buffers(&mut self) -> (&mut [f64], &mut DenseMatrix) {
        (&mut self.values, &mut self.jacobian)
    }

    /// The Jacobian `∂g/∂µ` of the last evaluation.
    pub(crate) fn jacobian(&self) -> &DenseMatrix {
        &self.jacobian
    }

    /// Writes the linearisation at `mu` (from the values and Jacobian in
    /// [`LinearizedConstraints::buffers`]) into both sets; `false` when they are not finite.
    pub(crate) fn linearize(&mut self, mu: &[f64]) -> bool {
        let (n, r, p) = (self.n, self.linear_rows, self.count);
        if self.values.iter().any(|v| !v.is_finite())
            || self.jacobian.as_slice().iter().any(|v| !v.is_finite())
        {
            return false;
        }
        for row in 0..p {
            let mut offset = self.values[row];
            for (col, m) in mu.iter().enumerate().take(n) {
                let entry = self.jacobian.get(row, col);
                self.combined_matrix.set(r + row, col, entry);
                self.elastic_matrix.set(r + row, col, entry);
                offset -= entry * m;
            }
            self.combined_offset[r + row] = offset;
        }
        self.load_offsets()
    }

    /// Adds `correction` (p entries) to the offsets of the nonlinear rows: the second-order
    /// correction's constraints `g(µ) + J d̂ + (g(µ + d) − g(µ) − J d) ∈ [l, u]`. Undo by adding
    /// its negative.
    pub(crate) fn shift_offsets(&mut self, correction: &[f64]) -> bool {
        let r = self.linear_rows;
        for (offset, c) in self.combined_offset[r..].iter_mut().zip(correction) {
            *offset += c;
        }
        self.load_offsets()
    }

    fn load_offsets(&mut self) -> bool {
        let ok = |linear: Option<&mut LinearConstraints>, matrix: &DenseMatrix, offset: &[f64]| {
            linear.is_some_and(|l| l.set_matrix(matrix).is_ok() && l.set_offset(offset).is_ok())
        };
        ok(
            self.combined.linear_mut(),
            &self.combined_matrix,
            &self.combined_offset,
        ) && ok(
            self.elastic.linear_mut(),
            &self.elastic_matrix,
            &self.combined_offset,
        )
    }

    /// The linearised set (n variables).
    pub(crate) fn combined(&self) -> &Constraints {
        &self.combined
    }

    /// The elastic set (`n + 2p` variables) and the point `(µ, 0, 0)` to shift it to.
    pub(crate) fn elastic(&mut self, mu: &[f64]) -> (&Constraints, &[f64]) {
        self.elastic_point[..self.n].copy_from_slice(mu);
        self.elastic_point[self.n..].fill(0.0);
        (&self.elastic, &self.elastic_point)
    }

    /// ℓ1 violation of the nonlinear rows' linearisation at `mu + step` (`Σ viol(g + J d)`).
    pub(crate) fn linearized_violation(&self, lower: &[f64], upper: &[f64], step: &[f64]) -> f64 {
        (0..self.count)
            .map(|row| {
                let predicted = self.values[row] + self.jacobian.row_dot(row, step);
                interval_violation(predicted, lower[row], upper[row])
            })
            .sum()
    }

    /// Evaluates `g` at `point` into the trial buffer and returns the ℓ1 violation of every
    /// constraint there (bounds, linear rows of `set`, nonlinear rows).
    pub(crate) fn trial_violation<W>(
        &mut self,
        set: &Constraints,
        nonlinear: &dyn NonlinearConstraints<Workspace = W>,
        workspace: &mut W,
        point: &[f64],
    ) -> f64 {
        nonlinear.values(workspace, point, &mut self.trial_values);
        l1_violation(set, nonlinear, point, &self.trial_values)
    }
}

/// `Σ` of the violations of every bound, linear row of `set` and nonlinear row (values `g`).
pub(crate) fn l1_violation<W>(
    set: &Constraints,
    nonlinear: &dyn NonlinearConstraints<Workspace = W>,
    mu: &[f64],
    g: &[f64],
) -> f64 {
    let bounds: f64 = mu
        .iter()
        .zip(set.lower().iter().zip(set.upper()))
        .map(|(m, (l, u))| interval_violation(*m, *l, *u))
        .sum();
    let linear: f64 = set.linear().map_or(0.0, |linear| {
        (0..linear.rows())
            .map(|row| {
                interval_violation(
                    linear.row_value(row, mu),
                    linear.lower()[row],
                    linear.upper()[row],
                )
            })
            .sum()
    });
    let rows: f64 = g
        .iter()
        .zip(nonlinear.lower().iter().zip(nonlinear.upper()))
        .map(|(v, (l, u))| interval_violation(*v, *l, *u))
        .sum();
    bounds + linear + rows
}

/// The most violated constraint of `set` and the nonlinear rows (values `g`) at `mu`, or `None`
/// when nothing is violated.
pub(crate) fn worst_row<W>(
    set: &Constraints,
    nonlinear: Option<&dyn NonlinearConstraints<Workspace = W>>,
    mu: &[f64],
    g: &[f64],
) -> Option<ConstraintRow> {
    let mut worst: Option<ConstraintRow> = None;
    let mut consider = |kind, index, violation: f64| {
        if violation > 0.0 && worst.is_none_or(|w| violation > w.violation) {
            worst = Some(ConstraintRow {
                kind,
                index,
                violation,
            });
        }
    };
    for (i, m) in mu.iter().enumerate() {
        consider(
            ConstraintKind::Bound,
            i,
            interval_violation(*m, set.lower()[i], set.upper()[i]),
        );
    }
    if let Some(linear) = set.linear() {
        for row in 0..linear.rows() {
            let value = linear.row_value(row, mu);
            consider(
                ConstraintKind::Linear,
                row,
                interval_violation(value, linear.lower()[row], linear.upper()[row]),
            );
        }
    }
    if let Some(nonlinear) = nonlinear {
        for (row, v) in g.iter().enumerate() {
            consider(
                ConstraintKind::Nonlinear,
                row,
                interval_violation(*v, nonlinear.lower()[row], nonlinear.upper()[row]),
            );
        }
    }
    worst
}
