//! A problem with some of its constraint rows made soft by slack variables.

use crate::constraints::check_len;
use crate::{
    interval_violation, ConstraintKind, Constraints, CoreError, Curvature, CurvatureKind,
    DenseMatrix, DiscreteModes, JacobianPattern, LinearConstraints, NonlinearConstraints, Problem,
    Shift, SoftRow,
};

/// The problem `P` with the rows of [`SoftRow`]s made soft: any solver sees the decision vector
/// `z = (µ, s)`, one slack `sₖ ≥ 0` per soft row, the cost `f(µ) + Σₖ (ρₖ sₖ + ½ wₖ sₖ²)` and,
/// for soft row k with value `v(µ)` and sides `l ≤ v ≤ u`, the rows `v(µ) + sₖ ≥ l` and
/// `v(µ) − sₖ ≤ u` (so `sₖ` is at least the row's violation). Hard rows stay as they are: a linear
/// row stays linear, a nonlinear row nonlinear.
///
/// Row layout of the softened problem: the problem's linear rows in their order (soft row j keeps
/// its place as `aⱼᵀµ + cⱼ + sₖ ≥ lⱼ`), then the upper sides `aⱼᵀµ + cⱼ − sₖ ≤ uⱼ` of the soft
/// linear rows, then two rows `µᵢ + sₖ ≥ loᵢ`, `µᵢ − sₖ ≤ hiᵢ` per soft bound (whose box is
/// lifted); nonlinear rows the same way (soft row j in place as `gⱼ + sₖ ≥ lⱼ`, then the upper
/// sides `gⱼ − sₖ ≤ uⱼ`). Slacks follow µ in the order of the soft rows given.
///
/// Offers the cost, gradient, nonlinear rows (with their one-pass evaluation and curvature when
/// `P` offers them), a curvature (`P`'s exact or semidefinite one, or `JᵀJ` of its Gauss-Newton
/// residuals, with `wₖ` on the slacks' diagonal) and, for a `P` with discrete modes, the same
/// modes. Not offered: Gauss-Newton residuals (the ℓ1 term is not a square), cost terms, a stage
/// structure, a sparse-row Jacobian.
///
/// A warm start comes from [`Softened::lift`], whose slacks are the rows' violations, so a point
/// outside a soft corridor is a feasible start; change `P` through [`Softened::update`], which
/// copies its new constraint data.
///
/// # Example
/// ```
/// use mpc_core::{Constraints, DenseMatrix, LinearConstraints, Problem, SoftRow, Softened};
/// # struct Square { constraints: Constraints }
/// # impl Problem for Square {
/// #     type Workspace = ();
/// #     fn dimension(&self) -> usize { 1 }
/// #     fn workspace(&self) {}
/// #     fn constraints(&self) -> &Constraints { &self.constraints }
/// #     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { 0.5 * (mu[0] - 3.0).powi(2) }
/// #     fn cost_gradient(&self, _: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
/// #         g[0] = mu[0] - 3.0;
/// #         self.cost(&mut (), mu)
/// #     }
/// # }
/// // min ½(µ − 3)² with the row µ ≤ 1 made soft (ρ = 10): the start µ = 5 lifts to s = 4.
/// let row = LinearConstraints::new(DenseMatrix::from_rows(&[&[1.0]], 1)?, vec![0.0], vec![f64::NEG_INFINITY], vec![1.0])?;
/// let square = Square { constraints: Constraints::unconstrained(1).with_linear(row)? };
/// let soft = Softened::new(square, vec![SoftRow::linear(0, 10.0)])?;
/// let mut z = vec![0.0; soft.dimension()];
/// soft.lift(&mut soft.workspace(), &[5.0], &mut z);
/// assert_eq!(z, [5.0, 4.0]);
/// assert_eq!(soft.constraints().max_violation(&z), 0.0);
/// assert_eq!(soft.cost(&mut soft.workspace(), &z), 0.5 * 4.0 + 10.0 * 4.0);
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Softened<P> {
    inner: P,
    soft: Vec<SoftRow>,
    constraints: Constraints,
    /// Per soft row, the extra row (linear or nonlinear, by kind) that holds its upper side;
    /// for a soft bound the first of its two linear rows.
    extra_row: Vec<usize>,
    linear_matrix: DenseMatrix,
    linear_offset: Vec<f64>,
    linear_lower: Vec<f64>,
    linear_upper: Vec<f64>,
    bound_lower: Vec<f64>,
    bound_upper: Vec<f64>,
    nonlinear_lower: Vec<f64>,
    nonlinear_upper: Vec<f64>,
    nonlinear_names: Vec<String>,
}

/// The workspace of a [`Softened`] problem: `P`'s own and the buffers that carry `P`'s
/// constraint values, Jacobian and curvature into the softened layout.
#[derive(Debug, Clone)]
pub struct SoftenedWorkspace<W> {
    /// `P`'s workspace.
    pub inner: W,
    values: Vec<f64>,
    jacobian: DenseMatrix,
    hessian: DenseMatrix,
    residuals: Vec<f64>,
    residual_jacobian: DenseMatrix,
    weights: Vec<f64>,
}

impl<P: Problem> Softened<P> {
    /// Makes the rows `soft` of `inner` soft.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] for bad weights ([`SoftRow::validate`]), a row that does not
    /// exist, a row declared soft twice, or a row with no finite side; errors of the softened
    /// constraint data (as [`LinearConstraints::with_pattern`]).
    pub fn new(inner: P, soft: Vec<SoftRow>) -> Result<Self, CoreError> {
        let m = inner.dimension();
        let linear_rows = inner.constraints().linear_rows();
        let nonlinear_rows = inner
            .nonlinear_constraints()
            .map_or(0, |g| g.constraint_count());
        let mut extra_row = Vec::with_capacity(soft.len());
        let (mut extra_linear, mut extra_nonlinear) = (linear_rows, nonlinear_rows);
        for (k, row) in soft.iter().enumerate() {
            row.validate()?;
            let invalid = |reason: String| CoreError::InvalidSetting {
                field: "soft rows",
                reason: format!("{}: {reason}", row.describe()),
            };
            let count = match row.kind {
                ConstraintKind::Bound => m,
                ConstraintKind::Linear => linear_rows,
                ConstraintKind::Nonlinear => nonlinear_rows,
            };
            if row.index >= count {
                return Err(invalid(format!("the problem has {count} such rows")));
            }
            if soft[..k]
                .iter()
                .any(|r| r.kind == row.kind && r.index == row.index)
            {
                return Err(invalid("is declared soft twice".into()));
            }
            let (lower, upper) = sides(&inner, row.kind, row.index);
            if lower == f64::NEG_INFINITY && upper == f64::INFINITY {
                return Err(invalid("has no finite side to soften".into()));
            }
            match row.kind {
                ConstraintKind::Nonlinear => {
                    extra_row.push(extra_nonlinear);
                    extra_nonlinear += 1;
                }
                ConstraintKind::Linear => {
                    extra_row.push(extra_linear);
                    extra_linear += 1;
                }
                ConstraintKind::Bound => {
                    extra_row.push(extra_linear);
                    extra_linear += 2;
                }
            }
        }
        let n = m + soft.len();
        let nonlinear_names = (0..extra_nonlinear)
            .map(|row| nonlinear_name(&inner, &soft, &extra_row, row))
            .collect();
        let mut softened = Self {
            inner,
            constraints: Constraints::unconstrained(n),
            extra_row,
            linear_matrix: DenseMatrix::zeros(extra_linear, n),
            linear_offset: vec![0.0; extra_linear],
            linear_lower: vec![0.0; extra_linear],
            linear_upper: vec![0.0; extra_linear],
            bound_lower: vec![0.0; n],
            bound_upper: vec![0.0; n],
            nonlinear_lower: vec![0.0; extra_nonlinear],
            nonlinear_upper: vec![0.0; extra_nonlinear],
            nonlinear_names,
            soft,
        };
        softened.copy_constraint_data();
        let mut constraints =
            Constraints::with_bounds(softened.bound_lower.clone(), softened.bound_upper.clone())?;
        if extra_linear > 0 {
            let pattern = softened.linear_pattern()?;
            constraints = constraints.with_linear(LinearConstraints::with_pattern(
                softened.linear_matrix.clone(),
                &pattern,
                softened.linear_offset.clone(),
                softened.linear_lower.clone(),
                softened.linear_upper.clone(),
            )?)?;
        }
        softened.constraints = constraints;
        Ok(softened)
    }

    /// The problem whose rows are softened.
    pub fn inner(&self) -> &P {
        &self.inner
    }

    /// The soft rows, in the order of their slacks.
    pub fn soft_rows(&self) -> &[SoftRow] {
        &self.soft
    }

    /// Changes the problem with `change` (a new measured state, new offsets, bounds or linear
    /// matrix within its pattern), then copies its constraint data into the softened rows (no
    /// allocation). Returns what `change` returns.
    ///
    /// # Errors
    /// A soft row whose sides became both infinite ([`CoreError::InvalidSetting`]), a linear
    /// matrix outside the pattern it had at [`Softened::new`], or non-finite data.
    pub fn update<R>(&mut self, change: impl FnOnce(&mut P) -> R) -> Result<R, CoreError> {
        let result = change(&mut self.inner);
        for row in &self.soft {
            let (lower, upper) = sides(&self.inner, row.kind, row.index);
            if lower == f64::NEG_INFINITY && upper == f64::INFINITY {
                return Err(CoreError::InvalidSetting {
                    field: "soft rows",
                    reason: format!("{}: has no finite side to soften", row.describe()),
                });
            }
        }
        self.copy_constraint_data();
        self.constraints
            .set_bounds(&self.bound_lower, &self.bound_upper)?;
        if let Some(linear) = self.constraints.linear_mut() {
            linear.set_matrix(&self.linear_matrix)?;
            linear.set_offset(&self.linear_offset)?;
            linear.set_bounds(&self.linear_lower, &self.linear_upper)?;
        }
        Ok(result)
    }

    /// Writes the softened point `z = (µ, s)` of `mu` into `z`: each slack is its row's violation
    /// at `mu` (a NaN row value gives an infinite slack), so every soft row holds at `z`.
    ///
    /// # Panics
    /// When `mu` does not have `P`'s dimension or `z` the softened one.
    pub fn lift(&self, workspace: &mut SoftenedWorkspace<P::Workspace>, mu: &[f64], z: &mut [f64]) {
        let m = self.inner.dimension();
        z[..m].copy_from_slice(mu);
        if let Some(g) = self.inner.nonlinear_constraints() {
            g.values(&mut workspace.inner, mu, &mut workspace.values);
        }
        let set = self.inner.constraints();
        for (k, row) in self.soft.iter().enumerate() {
            let value = match row.kind {
                ConstraintKind::Bound => mu[row.index],
                ConstraintKind::Linear => set
                    .linear()
                    .map_or(f64::NAN, |a| a.row_value(row.index, mu)),
                ConstraintKind::Nonlinear => workspace.values[row.index],
            };
            let (lower, upper) = sides(&self.inner, row.kind, row.index);
            z[m + k] = interval_violation(value, lower, upper);
        }
    }

    /// The µ part of a softened point `z`.
    pub fn variables<'z>(&self, z: &'z [f64]) -> &'z [f64] {
        &z[..self.inner.dimension()]
    }

    /// The slacks of a softened point `z`, in the order of [`Softened::soft_rows`].
    pub fn slacks<'z>(&self, z: &'z [f64]) -> &'z [f64] {
        &z[self.inner.dimension()..]
    }

    /// The penalty `Σₖ (ρₖ sₖ + ½ wₖ sₖ²)` of the slacks of `z`.
    pub fn penalty(&self, z: &[f64]) -> f64 {
        self.soft
            .iter()
            .zip(self.slacks(z))
            .map(|(row, &s)| row.penalty(s))
            .sum()
    }

    /// Copies `P`'s bounds, linear rows and nonlinear sides into the softened layout.
    fn copy_constraint_data(&mut self) {
        let m = self.inner.dimension();
        let set = self.inner.constraints();
        self.bound_lower[..m].copy_from_slice(set.lower());
        self.bound_upper[..m].copy_from_slice(set.upper());
        self.bound_lower[m..].fill(0.0);
        self.bound_upper[m..].fill(f64::INFINITY);
        self.linear_matrix.fill_zero();
        if let Some(linear) = set.linear() {
            let rows = linear.rows();
            for col in 0..m {
                self.linear_matrix.column_mut(col)[..rows]
                    .copy_from_slice(linear.matrix().column(col));
            }
            self.linear_offset[..rows].copy_from_slice(linear.offset());
            self.linear_lower[..rows].copy_from_slice(linear.lower());
            self.linear_upper[..rows].copy_from_slice(linear.upper());
        }
        if let Some(g) = self.inner.nonlinear_constraints() {
            let rows = g.constraint_count();
            self.nonlinear_lower[..rows].copy_from_slice(g.lower());
            self.nonlinear_upper[..rows].copy_from_slice(g.upper());
        }
        for (k, row) in self.soft.iter().enumerate() {
            let (slack, extra, index) = (m + k, self.extra_row[k], row.index);
            let (lower, upper) = sides(&self.inner, row.kind, index);
            match row.kind {
                ConstraintKind::Bound => {
                    self.bound_lower[index] = f64::NEG_INFINITY;
                    self.bound_upper[index] = f64::INFINITY;
                    for (r, sign, lo, hi) in [
                        (extra, 1.0, lower, f64::INFINITY),
                        (extra + 1, -1.0, f64::NEG_INFINITY, upper),
                    ] {
                        self.linear_matrix.set(r, index, 1.0);
                        self.linear_matrix.set(r, slack, sign);
                        self.linear_offset[r] = 0.0;
                        self.linear_lower[r] = lo;
                        self.linear_upper[r] = hi;
                    }
                }
                ConstraintKind::Linear => {
                    for col in 0..m {
                        let a = self.linear_matrix.get(index, col);
                        self.linear_matrix.set(extra, col, a);
                    }
                    self.linear_matrix.set(index, slack, 1.0);
                    self.linear_matrix.set(extra, slack, -1.0);
                    self.linear_offset[extra] = self.linear_offset[index];
                    self.linear_upper[index] = f64::INFINITY;
                    self.linear_lower[extra] = f64::NEG_INFINITY;
                    self.linear_upper[extra] = upper;
                }
                ConstraintKind::Nonlinear => {
                    self.nonlinear_upper[index] = f64::INFINITY;
                    self.nonlinear_lower[extra] = f64::NEG_INFINITY;
                    self.nonlinear_upper[extra] = upper;
                }
            }
        }
    }

    /// The structural nonzeros of the softened linear rows: `P`'s rows' and the slacks'.
    fn linear_pattern(&self) -> Result<JacobianPattern, CoreError> {
        let m = self.inner.dimension();
        let mut rows: Vec<Vec<usize>> = vec![Vec::new(); self.linear_matrix.rows()];
        if let Some(linear) = self.inner.constraints().linear() {
            for (row, columns) in rows.iter_mut().enumerate().take(linear.rows()) {
                columns.extend_from_slice(linear.sparse_row(row).0);
            }
        }
        for (k, soft) in self.soft.iter().enumerate() {
            let (slack, extra) = (m + k, self.extra_row[k]);
            match soft.kind {
                ConstraintKind::Bound => {
                    rows[extra] = vec![soft.index, slack];
                    rows[extra + 1] = vec![soft.index, slack];
                }
                ConstraintKind::Linear => {
                    rows[soft.index].push(slack);
                    rows[extra] = rows[soft.index].clone();
                }
                ConstraintKind::Nonlinear => {}
            }
        }
        JacobianPattern::new(m + self.soft.len(), rows)
    }

    /// Carries `P`'s constraint values (in `workspace.values`) and, when given, Jacobian (in
    /// `workspace.jacobian`) into the softened rows at `z`.
    fn spread_rows(
        &self,
        workspace: &SoftenedWorkspace<P::Workspace>,
        z: &[f64],
        values: &mut [f64],
        jacobian: Option<&mut DenseMatrix>,
    ) {
        let (m, p) = (self.inner.dimension(), workspace.values.len());
        values[..p].copy_from_slice(&workspace.values);
        let soft_nonlinear = || {
            self.soft
                .iter()
                .enumerate()
                .filter(|(_, row)| row.kind == ConstraintKind::Nonlinear)
        };
        for (k, row) in soft_nonlinear() {
            let extra = self.extra_row[k];
            values[extra] = workspace.values[row.index] - z[m + k];
            values[row.index] += z[m + k];
        }
        let Some(jacobian) = jacobian else {
            return;
        };
        jacobian.fill_zero();
        for col in 0..m {
            let source = workspace.jacobian.column(col);
            let target = jacobian.column_mut(col);
            target[..p].copy_from_slice(source);
            for (k, row) in soft_nonlinear() {
                target[self.extra_row[k]] = source[row.index];
            }
        }
        for (k, row) in soft_nonlinear() {
            jacobian.set(row.index, m + k, 1.0);
            jacobian.set(self.extra_row[k], m + k, -1.0);
        }
    }

    /// Adds the slacks' penalty gradient to `gradient` and returns the penalty.
    fn slack_gradient(&self, z: &[f64], gradient: &mut [f64]) -> f64 {
        let m = self.inner.dimension();
        for ((row, &s), g) in self.soft.iter().zip(&z[m..]).zip(&mut gradient[m..]) {
            *g = row.penalty_slope(s);
        }
        self.penalty(z)
    }
}

/// The sides of `P`'s row `index` of `kind`.
fn sides<P: Problem>(problem: &P, kind: ConstraintKind, index: usize) -> (f64, f64) {
    let set = problem.constraints();
    match kind {
        ConstraintKind::Bound => (set.lower()[index], set.upper()[index]),
        ConstraintKind::Linear => set
            .linear()
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |a| {
                (a.lower()[index], a.upper()[index])
            }),
        ConstraintKind::Nonlinear => problem
            .nonlinear_constraints()
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |g| {
                (g.lower()[index], g.upper()[index])
            }),
    }
}

/// The name of softened nonlinear row `row`: `P`'s name of the row it comes from (or "nonlinear
/// row j"), marked for the soft rows' lower and upper sides.
fn nonlinear_name<P: Problem>(
    inner: &P,
    soft: &[SoftRow],
    extra_row: &[usize],
    row: usize,
) -> String {
    let name = |index: usize| {
        inner
            .nonlinear_constraints()
            .and_then(|g| g.row_name(index).map(str::to_owned))
            .unwrap_or_else(|| format!("nonlinear row {index}"))
    };
    let mut soft_nonlinear = soft
        .iter()
        .enumerate()
        .filter(|(_, r)| r.kind == ConstraintKind::Nonlinear);
    if soft_nonlinear.clone().any(|(_, r)| r.index == row) {
        return format!("{} (soft, lower side)", name(row));
    }
    match soft_nonlinear.find(|(k, _)| extra_row[*k] == row) {
        Some((_, r)) => format!("{} (soft, upper side)", name(r.index)),
        None => name(row),
    }
}

impl<P: Problem> Problem for Softened<P> {
    type Workspace = SoftenedWorkspace<P::Workspace>;

    fn dimension(&self) -> usize {
        self.inner.dimension() + self.soft.len()
    }

    fn workspace(&self) -> Self::Workspace {
        let m = self.inner.dimension();
        let p = self
            .inner
            .nonlinear_constraints()
            .map_or(0, |g| g.constraint_count());
        let r = self
            .inner
            .gauss_newton()
            .map_or(0, |gn| gn.residual_count());
        SoftenedWorkspace {
            inner: self.inner.workspace(),
            values: vec![0.0; p],
            jacobian: DenseMatrix::zeros(p, m),
            hessian: DenseMatrix::zeros(m, m),
            residuals: vec![0.0; r],
            residual_jacobian: DenseMatrix::zeros(r, m),
            weights: vec![0.0; p],
        }
    }

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    fn cost(&self, workspace: &mut Self::Workspace, z: &[f64]) -> f64 {
        self.inner.cost(&mut workspace.inner, self.variables(z)) + self.penalty(z)
    }

    fn cost_gradient(
        &self,
        workspace: &mut Self::Workspace,
        z: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        let m = self.inner.dimension();
        let cost = self
            .inner
            .cost_gradient(&mut workspace.inner, &z[..m], &mut gradient[..m]);
        cost + self.slack_gradient(z, gradient)
    }

    fn curvature(&self) -> Option<&dyn Curvature<Workspace = Self::Workspace>> {
        (self.inner.curvature().is_some() || self.inner.gauss_newton().is_some())
            .then_some(self as _)
    }

    fn nonlinear_constraints(
        &self,
    ) -> Option<&dyn NonlinearConstraints<Workspace = Self::Workspace>> {
        (!self.nonlinear_lower.is_empty()).then_some(self as _)
    }
}

impl<P: Problem> Curvature for Softened<P> {
    type Workspace = SoftenedWorkspace<P::Workspace>;

    fn curvature_kind(&self) -> CurvatureKind {
        self.inner
            .curvature()
            .map_or(CurvatureKind::PositiveSemidefinite, |c| c.curvature_kind())
    }

    fn cost_gradient_curvature(
        &self,
        workspace: &mut Self::Workspace,
        z: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64 {
        let m = self.inner.dimension();
        let ws = workspace;
        let cost = if let Some(curvature) = self.inner.curvature() {
            curvature.cost_gradient_curvature(
                &mut ws.inner,
                &z[..m],
                &mut gradient[..m],
                &mut ws.hessian,
            )
        } else if let Some(gn) = self.inner.gauss_newton() {
            gn.residuals(
                &mut ws.inner,
                &z[..m],
                &mut ws.residuals,
                &mut ws.residual_jacobian,
            );
            ws.residual_jacobian
                .mul_transpose_vec(&ws.residuals, &mut gradient[..m]);
            for i in 0..m {
                let column_i = ws.residual_jacobian.column(i);
                for j in 0..=i {
                    let entry: f64 = column_i
                        .iter()
                        .zip(ws.residual_jacobian.column(j))
                        .map(|(a, b)| a * b)
                        .sum();
                    ws.hessian.set(i, j, entry);
                    ws.hessian.set(j, i, entry);
                }
            }
            0.5 * ws.residuals.iter().map(|r| r * r).sum::<f64>() + gn.cost_offset()
        } else {
            self.inner
                .cost_gradient(&mut ws.inner, &z[..m], &mut gradient[..m])
        };
        hessian.fill_zero();
        for col in 0..m {
            hessian.column_mut(col)[..m].copy_from_slice(ws.hessian.column(col));
        }
        for (k, row) in self.soft.iter().enumerate() {
            hessian.set(m + k, m + k, row.quadratic_weight);
        }
        cost + self.slack_gradient(z, gradient)
    }
}

impl<P: Problem> NonlinearConstraints for Softened<P> {
    type Workspace = SoftenedWorkspace<P::Workspace>;

    fn constraint_count(&self) -> usize {
        self.nonlinear_lower.len()
    }

    fn lower(&self) -> &[f64] {
        &self.nonlinear_lower
    }

    fn upper(&self) -> &[f64] {
        &self.nonlinear_upper
    }

    fn row_name(&self, row: usize) -> Option<&str> {
        self.nonlinear_names.get(row).map(String::as_str)
    }

    fn values(&self, workspace: &mut Self::Workspace, z: &[f64], values: &mut [f64]) {
        if let Some(g) = self.inner.nonlinear_constraints() {
            g.values(
                &mut workspace.inner,
                self.variables(z),
                &mut workspace.values,
            );
        }
        self.spread_rows(workspace, z, values, None);
    }

    fn values_jacobian(
        &self,
        workspace: &mut Self::Workspace,
        z: &[f64],
        values: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        if let Some(g) = self.inner.nonlinear_constraints() {
            let ws = &mut *workspace;
            g.values_jacobian(
                &mut ws.inner,
                self.variables(z),
                &mut ws.values,
                &mut ws.jacobian,
            );
        }
        self.spread_rows(workspace, z, values, Some(jacobian));
    }

    fn add_weighted_hessian(
        &self,
        workspace: &mut Self::Workspace,
        z: &[f64],
        weights: &[f64],
        hessian: &mut DenseMatrix,
    ) -> bool {
        let Some(g) = self.inner.nonlinear_constraints() else {
            return false;
        };
        let m = self.inner.dimension();
        let ws = workspace;
        let p = ws.weights.len();
        ws.weights.copy_from_slice(&weights[..p]);
        for (k, row) in self.soft.iter().enumerate() {
            if row.kind == ConstraintKind::Nonlinear {
                ws.weights[row.index] += weights[self.extra_row[k]];
            }
        }
        ws.hessian.fill_zero();
        if !g.add_weighted_hessian(&mut ws.inner, &z[..m], &ws.weights, &mut ws.hessian) {
            return false;
        }
        for col in 0..m {
            for (target, source) in hessian.column_mut(col)[..m]
                .iter_mut()
                .zip(ws.hessian.column(col))
            {
                *target += source;
            }
        }
        true
    }

    fn cost_gradient_values_jacobian(
        &self,
        workspace: &mut Self::Workspace,
        z: &[f64],
        gradient: &mut [f64],
        values: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) -> Option<f64> {
        let g = self.inner.nonlinear_constraints()?;
        let m = self.inner.dimension();
        let ws = &mut *workspace;
        let cost = g.cost_gradient_values_jacobian(
            &mut ws.inner,
            &z[..m],
            &mut gradient[..m],
            &mut ws.values,
            &mut ws.jacobian,
        )?;
        self.spread_rows(workspace, z, values, Some(jacobian));
        Some(cost + self.slack_gradient(z, gradient))
    }
}

impl<P: DiscreteModes> DiscreteModes for Softened<P> {
    fn mode_count(&self) -> usize {
        self.inner.mode_count()
    }

    fn modes(&self) -> &[usize] {
        self.inner.modes()
    }

    fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError> {
        check_len("modes", self.inner.mode_count(), modes.len())?;
        self.inner.set_modes(modes)
    }

    fn modes_for(&self, workspace: &mut Self::Workspace, z: &[f64], modes: &mut [usize]) {
        self.inner
            .modes_for(&mut workspace.inner, self.variables(z), modes);
    }
}

/// The wrapped problem's input comes first in `z`; a shift moves µ as the wrapped problem does
/// and keeps the slacks (a solver restores any row they no longer cover).
impl<P: Shift> Shift for Softened<P> {
    fn input_dimension(&self) -> usize {
        self.inner.input_dimension()
    }

    fn shift(&self, z: &mut [f64]) {
        let m = self.inner.dimension();
        self.inner.shift(&mut z[..m]);
    }
}
