//! The SQP subproblem of a problem with a [`mpc_core::StageStructure`] in multiple-shooting form,
//! for Clarabel: the state deviations `δx_1 … δx_N` are variables beside the input steps, the
//! dynamics `δx_{k+1} − A_k δx_k − B_k δu_k = 0` (`δx_0 = 0`) are equality rows, the curvature is
//! the block-diagonal stage model, and a linear row that bounds one state entry `x_k[i]`
//! ([`mpc_core::StageStructure::state_row`], checked against the dynamics) is written on that one
//! variable. The QP is the condensed one exactly (the states are functions of the inputs through
//! the equalities, and the gradient sits on the inputs), but its KKT matrix is banded: Clarabel's
//! sparse factorisation costs O(N · (nx + nu)³) per interior-point iteration instead of the
//! O((N · nu)³) of the dense condensed `P`.
//!
//! Variables: `[δu_0 … δu_{N−1}, δx̃_1 … δx̃_N]` (`n = N·nu` inputs first), the states scaled,
//! `δx_k[i] = σ_i δx̃_k[i]` ([`MultipleShooting::set_scale`]). Rows: the constraint rows of the
//! condensed QP (a state row as `σ_i δx̃_k[i]`, so its multiplier is the condensed row's), then
//! the `N·nx` dynamics rows (equation k, for `δx̃_{k+1}`, in rows `k·nx …`, each divided by
//! `σ_r` so that `δx̃_{k+1}` has coefficient 1).

use mpc_core::{DenseMatrix, LinearConstraints, StageLayout, StageModel, StateEntry};

/// The dynamics of the subproblem's stages.
#[derive(Clone, Copy)]
pub(crate) enum StageDynamics<'a> {
    /// The same `A` (nx × nx) and `B` (nx × nu) at every stage.
    Constant(&'a DenseMatrix, &'a DenseMatrix),
    /// `A_k`, `B_k` held by the stage model ([`StageModel::with_dynamics`]).
    FromModel,
}

/// The stage form of one subproblem's curvature: the model, its dynamics, the claimed state entry
/// of every linear row, and the shift added to the input blocks (`R_k + shift · I`, which is the
/// condensed `H + shift · I`).
#[derive(Clone, Copy)]
pub(crate) struct StageCurvature<'a> {
    pub(crate) model: &'a StageModel,
    pub(crate) dynamics: StageDynamics<'a>,
    pub(crate) state_rows: &'a [Option<StateEntry>],
    pub(crate) shift: f64,
}

impl StageCurvature<'_> {
    /// `A_k` (column-major nx × nx).
    fn transition(&self, k: usize) -> &[f64] {
        match self.dynamics {
            StageDynamics::Constant(a, _) => a.as_slice(),
            StageDynamics::FromModel => self.model.state_transition(k).unwrap_or(&[]),
        }
    }

    /// `B_k` (column-major nx × nu).
    fn input(&self, k: usize) -> &[f64] {
        match self.dynamics {
            StageDynamics::Constant(_, b) => b.as_slice(),
            StageDynamics::FromModel => self.model.input_matrix(k).unwrap_or(&[]),
        }
    }
}

/// What the multiple-shooting pattern was built for, and the scratch of its checks.
///
/// # Allocation
/// [`MultipleShooting::prepare`] allocates (it runs when Clarabel's solver is rebuilt); the
/// checks of [`MultipleShooting::covers`] and the value fills do not.
pub(crate) struct MultipleShooting {
    layout: StageLayout,
    /// Per linear row: the state entry it bounds, when the claim matched the dynamics.
    state_rows: Vec<Option<StateEntry>>,
    /// The claims the rows were checked for.
    claimed_rows: Vec<Option<StateEntry>>,
    /// Per stage, `A_k` then `B_k` flags (column-major): whether the entry is in the pattern.
    dynamics_pattern: Vec<bool>,
    /// The same for the curvature blocks, in the order of [`hessian_entries`]: every `R_k`, then
    /// every `S_k`, then `Q_1 … Q_N`.
    hessian_pattern: Vec<bool>,
    /// The linear matrix and dynamics the claims were checked with (empty when none is claimed).
    checked_matrix: Vec<f64>,
    checked_dynamics: Vec<f64>,
    /// `∂x_k/∂µ` (nx × n per stage) of the check.
    sensitivity: Vec<f64>,
    /// The scale `σ_i` of state component i: the variables are `δx_k[i] / σ_i`.
    scale: Vec<f64>,
}

/// A block of the stage model.
#[derive(Clone, Copy)]
enum Block {
    /// `R_k`.
    Input,
    /// `S_k`.
    Cross,
    /// `Q_k`.
    State,
}

/// Sets `pattern` to the nonzero flags of `values`, or'ed into the old flags when `keep` (the
/// same layout, so the same number of values).
fn merge_pattern<'v>(pattern: &mut Vec<bool>, values: impl Iterator<Item = &'v f64>, keep: bool) {
    if keep {
        for (flag, v) in pattern.iter_mut().zip(values) {
            *flag |= *v != 0.0;
        }
    } else {
        pattern.clear();
        pattern.extend(values.map(|v| *v != 0.0));
    }
}

/// Every entry of the curvature blocks of `model`, column-major: `R_0 … R_{N−1}`, then
/// `S_0 … S_{N−1}`, then `Q_1 … Q_N`.
fn hessian_entries(model: &StageModel) -> impl Iterator<Item = &f64> {
    let stages = model.layout().stages;
    (0..stages)
        .flat_map(|k| model.input_hessian(k))
        .chain((0..stages).flat_map(|k| model.cross_hessian(k)))
        .chain((1..=stages).flat_map(|k| model.state_hessian(k)))
}

/// Relative tolerance of the check of a claimed state row against `∂x_k[i]/∂µ`: rounding of the
/// recursion and of the problem's own formula, far below any real difference.
const STATE_ROW_TOLERANCE: f64 = 1e-9;

impl MultipleShooting {
    /// A pattern for `curvature` and `linear` (none checked yet).
    pub(crate) fn new(curvature: &StageCurvature<'_>, linear: Option<&LinearConstraints>) -> Self {
        let mut form = Self {
            layout: StageLayout {
                stages: 0,
                state_dimension: 0,
                input_dimension: 0,
            },
            state_rows: Vec::new(),
            claimed_rows: Vec::new(),
            dynamics_pattern: Vec::new(),
            hessian_pattern: Vec::new(),
            checked_matrix: Vec::new(),
            checked_dynamics: Vec::new(),
            sensitivity: Vec::new(),
            scale: Vec::new(),
        };
        form.prepare(curvature, linear);
        form
    }

    /// Number of input variables `n = N · nu`.
    pub(crate) fn inputs(&self) -> usize {
        self.layout.stages * self.layout.input_dimension
    }

    /// Number of variables, inputs and states.
    pub(crate) fn variables(&self) -> usize {
        self.inputs() + self.dynamics_rows()
    }

    /// Number of dynamics rows `N · nx`.
    pub(crate) fn dynamics_rows(&self) -> usize {
        self.layout.stages * self.layout.state_dimension
    }

    /// Sets the state scales for `curvature`: `σ_i = min(1, √(r / max_k Q_k[i,i]))` (1 where
    /// that diagonal is not finite), `r` the largest diagonal entry of the `R_k` (1 if zero), so
    /// that every scaled state has at most the inputs' curvature. An MPC stage cost weighs positions
    /// heavily (PPFC: `Q` entries up to 10⁶ against `R` of order 1), and unscaled the KKT
    /// system's large state block limits the accuracy of the input step. No allocation after the
    /// first call for a layout.
    pub(crate) fn set_scale(&mut self, curvature: &StageCurvature<'_>) {
        let StageLayout {
            stages,
            state_dimension: nx,
            input_dimension: nu,
        } = self.layout;
        let model = curvature.model;
        let input_scale = (0..stages)
            .flat_map(|k| (0..nu).map(move |i| model.input_hessian(k)[i * nu + i].abs()))
            .fold(0.0_f64, f64::max);
        let input_scale = if input_scale > 0.0 { input_scale } else { 1.0 };
        self.scale.clear();
        self.scale.extend((0..nx).map(|i| {
            let largest = (1..=stages)
                .map(|k| model.state_hessian(k)[i * nx + i].abs())
                .fold(0.0_f64, f64::max);
            if largest > input_scale && largest.is_finite() {
                (input_scale / largest).sqrt()
            } else {
                1.0
            }
        }));
    }

    /// The scale `σ_i` of the state variable `col` (≥ n): its coefficient in a state row.
    pub(crate) fn state_scale(&self, col: usize) -> f64 {
        self.scale[(col - self.inputs()) % self.layout.state_dimension]
    }

    /// The variable index of `δx_k[i]`.
    pub(crate) fn state_variable(&self, entry: StateEntry) -> usize {
        self.inputs() + (entry.stage - 1) * self.layout.state_dimension + entry.component
    }

    /// The checked state entry of linear row `row` (`None`: a row on the inputs).
    pub(crate) fn state_row(&self, row: usize) -> Option<StateEntry> {
        self.state_rows.get(row).copied().flatten()
    }

    /// Whether the pattern serves `curvature` and `linear` unchanged: same layout and claims, the
    /// same dynamics and matrix the claims were checked with (when any is claimed), and every
    /// nonzero dynamics entry in the pattern.
    pub(crate) fn covers(
        &self,
        curvature: &StageCurvature<'_>,
        linear: Option<&LinearConstraints>,
    ) -> bool {
        if !self.claims_hold(curvature, linear) {
            return false;
        }
        let mut pattern = self.dynamics_pattern.iter();
        let dynamics_covered = (0..self.layout.stages).all(|k| {
            curvature
                .transition(k)
                .iter()
                .chain(curvature.input(k))
                .all(|v| pattern.next().is_some_and(|&kept| kept || *v == 0.0))
        });
        dynamics_covered
            && hessian_entries(curvature.model)
                .zip(&self.hessian_pattern)
                .all(|(v, &kept)| kept || *v == 0.0)
    }

    /// Whether the checked state rows still hold for `curvature` and `linear`: same layout and
    /// claims and, when any is claimed, the same matrix and dynamics they were checked with.
    fn claims_hold(
        &self,
        curvature: &StageCurvature<'_>,
        linear: Option<&LinearConstraints>,
    ) -> bool {
        if curvature.model.layout() != self.layout || curvature.state_rows != self.claimed_rows {
            return false;
        }
        if self.checked_matrix.is_empty() {
            return true;
        }
        let matrix = linear.map_or(&[][..], |l| l.matrix().as_slice());
        let mut checked = self.checked_dynamics.iter();
        let same_dynamics = (0..self.layout.stages).all(|k| {
            curvature
                .transition(k)
                .iter()
                .chain(curvature.input(k))
                .all(|v| checked.next() == Some(v))
        });
        matrix == self.checked_matrix.as_slice() && same_dynamics
    }

    /// Rebuilds the pattern for `curvature` and `linear`: the nonzero entries of the dynamics and
    /// curvature blocks — with the entries that were nonzero before when the layout is the same,
    /// so that an entry passing through zero does not make every other solve rebuild Clarabel's
    /// solver — and checks the claimed state rows unless they still hold. Allocates only when the
    /// layout grows or the claims are checked again.
    pub(crate) fn rebuild(
        &mut self,
        curvature: &StageCurvature<'_>,
        linear: Option<&LinearConstraints>,
    ) {
        if self.claims_hold(curvature, linear) {
            self.merge_patterns(curvature);
        } else {
            self.prepare(curvature, linear);
        }
    }

    /// The nonzero flags of the dynamics and curvature blocks, or'ed into the current ones when
    /// the layout is the same (else replacing them).
    fn merge_patterns(&mut self, curvature: &StageCurvature<'_>) {
        let keep = self.layout == curvature.model.layout();
        self.layout = curvature.model.layout();
        let dynamics = (0..self.layout.stages)
            .flat_map(|k| curvature.transition(k).iter().chain(curvature.input(k)));
        merge_pattern(&mut self.dynamics_pattern, dynamics, keep);
        merge_pattern(
            &mut self.hessian_pattern,
            hessian_entries(curvature.model),
            keep,
        );
    }

    /// As [`MultipleShooting::rebuild`], with the claims checked whatever held before.
    fn prepare(&mut self, curvature: &StageCurvature<'_>, linear: Option<&LinearConstraints>) {
        self.merge_patterns(curvature);
        self.claimed_rows.clear();
        self.claimed_rows.extend_from_slice(curvature.state_rows);
        self.state_rows.clear();
        self.checked_matrix.clear();
        self.checked_dynamics.clear();
        let Some(linear) = linear.filter(|_| curvature.state_rows.iter().any(Option::is_some))
        else {
            self.state_rows.resize(linear.map_or(0, |l| l.rows()), None);
            return;
        };
        self.compute_sensitivity(curvature);
        for row in 0..linear.rows() {
            let claim = curvature.state_rows.get(row).copied().flatten();
            let matches = claim.is_some_and(|entry| self.row_matches(linear, row, entry));
            self.state_rows.push(claim.filter(|_| matches));
        }
        self.checked_matrix
            .extend_from_slice(linear.matrix().as_slice());
        for k in 0..self.layout.stages {
            self.checked_dynamics
                .extend(curvature.transition(k).iter().chain(curvature.input(k)));
        }
    }

    /// `∂x_k/∂µ` for k = 1 … N by `Φ_{k+1} = A_k Φ_k + B_k E_k`, `Φ_1 = B_0 E_0`.
    fn compute_sensitivity(&mut self, curvature: &StageCurvature<'_>) {
        let StageLayout {
            stages,
            state_dimension: nx,
            input_dimension: nu,
        } = self.layout;
        let n = stages * nu;
        let block = nx * n;
        self.sensitivity.clear();
        self.sensitivity.resize(stages * block, 0.0);
        for k in 0..stages {
            let (earlier, later) = self.sensitivity.split_at_mut(k * block);
            let next = &mut later[..block];
            if k > 0 {
                let previous = &earlier[(k - 1) * block..];
                let a = curvature.transition(k);
                for col in 0..k * nu {
                    for r in 0..nx {
                        next[col * nx + r] = (0..nx)
                            .map(|c| a[c * nx + r] * previous[col * nx + c])
                            .sum();
                    }
                }
            }
            let b = curvature.input(k);
            for c in 0..nu {
                let col = k * nu + c;
                next[col * nx..(col + 1) * nx].copy_from_slice(&b[c * nx..(c + 1) * nx]);
            }
        }
    }

    /// Whether linear row `row` equals `∂x_k[i]/∂µ` to [`STATE_ROW_TOLERANCE`] (relative).
    fn row_matches(&self, linear: &LinearConstraints, row: usize, entry: StateEntry) -> bool {
        let StageLayout {
            stages,
            state_dimension: nx,
            input_dimension: nu,
        } = self.layout;
        if entry.stage == 0 || entry.stage > stages || entry.component >= nx {
            return false;
        }
        let n = stages * nu;
        let block = &self.sensitivity[(entry.stage - 1) * nx * n..entry.stage * nx * n];
        let expected = |col: usize| block[col * nx + entry.component];
        let scale = (0..n).fold(0.0_f64, |m, col| m.max(expected(col).abs()));
        (0..n).all(|col| {
            (linear.matrix().get(row, col) - expected(col)).abs() <= STATE_ROW_TOLERANCE * scale
        }) && scale > 0.0
    }

    /// Whether dynamics entry `(r, c)` of `B_k` (`input`) or `A_k` is in the pattern.
    fn kept(&self, k: usize, r: usize, c: usize, input: bool) -> bool {
        let nx = self.layout.state_dimension;
        let per_stage = nx * (nx + self.layout.input_dimension);
        let offset = if input { nx * nx } else { 0 };
        self.dynamics_pattern[k * per_stage + offset + c * nx + r]
    }

    /// Appends the row indices of the dynamics entries of column `col` (after the `rows`
    /// constraint rows) to `rowval`, in increasing order.
    pub(crate) fn dynamics_rows_of(&self, col: usize, rows: usize, rowval: &mut Vec<usize>) {
        let (nx, nu) = (self.layout.state_dimension, self.layout.input_dimension);
        let n = self.inputs();
        if col < n {
            let (k, c) = (col / nu, col % nu);
            rowval.extend(
                (0..nx)
                    .filter(|&r| self.kept(k, r, c, true))
                    .map(|r| rows + k * nx + r),
            );
        } else {
            let (k, c) = ((col - n) / nx + 1, (col - n) % nx);
            rowval.push(rows + (k - 1) * nx + c);
            if k < self.layout.stages {
                rowval.extend(
                    (0..nx)
                        .filter(|&r| self.kept(k, r, c, false))
                        .map(|r| rows + k * nx + r),
                );
            }
        }
    }

    /// The coefficient of variable `col` in dynamics row `row` (counted from the first dynamics
    /// row): `+1` on `δx_{k+1}`, `−A_k`, `−B_k`.
    pub(crate) fn dynamics_value(
        &self,
        curvature: &StageCurvature<'_>,
        row: usize,
        col: usize,
    ) -> f64 {
        let (nx, nu) = (self.layout.state_dimension, self.layout.input_dimension);
        let n = self.inputs();
        let (k, r) = (row / nx, row % nx);
        if col < n {
            -curvature.input(k)[(col % nu) * nx + r] / self.scale[r]
        } else if col - n == row {
            1.0
        } else {
            let c = (col - n) % nx;
            -curvature.transition(k)[c * nx + r] * self.scale[c] / self.scale[r]
        }
    }

    /// Whether curvature entry `(r, c)` of block `k` of `R` (`Block::Input`), `S` or `Q` is in
    /// the pattern (for a symmetric block, either triangle's entry being nonzero keeps both).
    fn hessian_kept(&self, block: Block, k: usize, r: usize, c: usize) -> bool {
        let StageLayout {
            stages,
            state_dimension: nx,
            input_dimension: nu,
        } = self.layout;
        let flag = |offset: usize, size: usize, row: usize, col: usize| {
            self.hessian_pattern[offset + col * size + row]
        };
        match block {
            Block::Input => r == c || flag(k * nu * nu, nu, r, c) || flag(k * nu * nu, nu, c, r),
            Block::Cross => self.hessian_pattern[stages * nu * nu + k * nu * nx + c * nu + r],
            Block::State => {
                let offset = stages * nu * (nu + nx) + (k - 1) * nx * nx;
                flag(offset, nx, r, c) || flag(offset, nx, c, r)
            }
        }
    }

    /// The upper triangle of the stage blocks' nonzero entries as CSC `(colptr, rowval)`: `R_k`
    /// on the inputs (its diagonal always, for the shift), `S_k` between `δu_k` and `δx_k`
    /// (k ≥ 1), `Q_k` on `δx_k`.
    pub(crate) fn hessian_pattern(&self) -> (Vec<usize>, Vec<usize>) {
        let (nx, nu, stages) = (
            self.layout.state_dimension,
            self.layout.input_dimension,
            self.layout.stages,
        );
        let n = self.inputs();
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        for col in 0..self.variables() {
            if col < n {
                let (k, c) = (col / nu, col % nu);
                rowval.extend(
                    (0..=c)
                        .filter(|&r| self.hessian_kept(Block::Input, k, r, c))
                        .map(|r| k * nu + r),
                );
            } else {
                let (k, c) = ((col - n) / nx + 1, (col - n) % nx);
                if k < stages {
                    rowval.extend(
                        (0..nu)
                            .filter(|&r| self.hessian_kept(Block::Cross, k, r, c))
                            .map(|r| k * nu + r),
                    );
                }
                let first = n + (k - 1) * nx;
                rowval.extend(
                    (0..=c)
                        .filter(|&r| self.hessian_kept(Block::State, k, r, c))
                        .map(|r| first + r),
                );
            }
            colptr.push(rowval.len());
        }
        (colptr, rowval)
    }

    /// The value of the curvature at `(row, col)` of the pattern of
    /// [`MultipleShooting::hessian_pattern`].
    pub(crate) fn hessian_value(
        &self,
        curvature: &StageCurvature<'_>,
        row: usize,
        col: usize,
    ) -> f64 {
        let (nx, nu) = (self.layout.state_dimension, self.layout.input_dimension);
        let n = self.inputs();
        let model = curvature.model;
        if col < n {
            let (k, c, r) = (col / nu, col % nu, row % nu);
            model.input_hessian(k)[c * nu + r] + if r == c { curvature.shift } else { 0.0 }
        } else {
            let (k, c) = ((col - n) / nx + 1, (col - n) % nx);
            if row < n {
                model.cross_hessian(k)[c * nu + row % nu] * self.scale[c]
            } else {
                let r = (row - n) % nx;
                model.state_hessian(k)[c * nx + r] * self.scale[c] * self.scale[r]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use mpc_core::{Constraints, DenseMatrix, LinearConstraints, StageLayout, StageModel};

    use super::*;
    use crate::clarabel_qp::{subproblem_settings, ClarabelOutcome, ClarabelQp, QpCurvature};

    const STAGES: usize = 4;
    const DT: f64 = 0.1;

    /// A double integrator over four stages with coupled stage costs.
    fn double_integrator() -> (DenseMatrix, DenseMatrix, StageModel) {
        let a = DenseMatrix::from_rows(&[&[1.0, DT], &[0.0, 1.0]], 2).unwrap();
        let b = DenseMatrix::from_rows(&[&[0.5 * DT * DT], &[DT]], 1).unwrap();
        let layout = StageLayout {
            stages: STAGES,
            state_dimension: 2,
            input_dimension: 1,
        };
        let mut model = StageModel::new(layout);
        for k in 1..=STAGES {
            let weight = if k == STAGES { 5.0 } else { 2.0 };
            model
                .state_hessian_mut(k)
                .copy_from_slice(&[weight, 0.3, 0.3, 1.0]);
        }
        for k in 0..STAGES {
            model.input_hessian_mut(k)[0] = 0.5 + 0.1 * k as f64;
            if k > 0 {
                model.cross_hessian_mut(k).copy_from_slice(&[0.2, -0.1]);
            }
        }
        (a, b, model)
    }

    /// `∂x_k/∂µ` (2 × N, column-major) of the double integrator, k = 1 … N.
    fn sensitivities(a: &DenseMatrix, b: &DenseMatrix) -> Vec<DenseMatrix> {
        let mut phi = vec![DenseMatrix::zeros(2, STAGES); STAGES + 1];
        for k in 0..STAGES {
            for col in 0..STAGES {
                for r in 0..2 {
                    let from_state: f64 = (0..2).map(|c| a.get(r, c) * phi[k].get(c, col)).sum();
                    let from_input = if col == k { b.get(r, 0) } else { 0.0 };
                    phi[k + 1].set(r, col, from_state + from_input);
                }
            }
        }
        phi
    }

    /// The condensed `H` of the stage model (column-major N × N).
    fn condensed_hessian(model: &StageModel, phi: &[DenseMatrix]) -> Vec<f64> {
        let mut h = vec![0.0; STAGES * STAGES];
        for i in 0..STAGES {
            for j in 0..STAGES {
                let mut value = if i == j {
                    model.input_hessian(i)[0]
                } else {
                    0.0
                };
                for (k, phi_k) in phi.iter().enumerate().skip(1) {
                    let q = model.state_hessian(k);
                    for r in 0..2 {
                        for c in 0..2 {
                            value += phi_k.get(r, i) * q[c * 2 + r] * phi_k.get(c, j);
                        }
                    }
                    if k < STAGES {
                        let s = model.cross_hessian(k);
                        let cross_i = if i == k {
                            (0..2).map(|c| s[c] * phi_k.get(c, j)).sum()
                        } else {
                            0.0
                        };
                        let cross_j = if j == k {
                            (0..2).map(|c| s[c] * phi_k.get(c, i)).sum()
                        } else {
                            0.0
                        };
                        value += cross_i + cross_j;
                    }
                }
                h[j * STAGES + i] = value;
            }
        }
        h
    }

    /// Bounds `|µ_i| ≤ 1` and three rows: `x_2[0] ≤ 0.004 − x`, `x_4[1] ≥ 0.05`, `µ_0 + µ_3 ≤ 0.1`
    /// (the first two written on the inputs, as a condensed problem writes state bounds).
    fn constraints(phi: &[DenseMatrix]) -> Constraints {
        let dense: Vec<f64> = vec![1.0, 0.0, 0.0, 1.0];
        let rows: Vec<Vec<f64>> = vec![
            (0..STAGES).map(|j| phi[2].get(0, j)).collect(),
            (0..STAGES).map(|j| phi[4].get(1, j)).collect(),
            dense,
        ];
        let matrix =
            DenseMatrix::from_rows(&rows.iter().map(Vec::as_slice).collect::<Vec<_>>(), STAGES)
                .unwrap();
        let linear = LinearConstraints::new(
            matrix,
            vec![0.001, 0.0, 0.0],
            vec![f64::NEG_INFINITY, 0.05, f64::NEG_INFINITY],
            vec![0.004, f64::INFINITY, 0.1],
        )
        .unwrap();
        Constraints::with_bounds(vec![-1.0; STAGES], vec![1.0; STAGES])
            .unwrap()
            .with_linear(linear)
            .unwrap()
    }

    /// The rows of `set` in the order `order` (row `i` of the result is row `order[i]`).
    fn reordered(set: &Constraints, order: [usize; 3]) -> Constraints {
        let linear = set.linear().unwrap();
        let rows: Vec<Vec<f64>> = order
            .iter()
            .map(|&r| (0..STAGES).map(|j| linear.matrix().get(r, j)).collect())
            .collect();
        let matrix =
            DenseMatrix::from_rows(&rows.iter().map(Vec::as_slice).collect::<Vec<_>>(), STAGES)
                .unwrap();
        let pick = |values: &[f64]| order.iter().map(|&r| values[r]).collect::<Vec<_>>();
        let linear = LinearConstraints::new(
            matrix,
            pick(linear.offset()),
            pick(linear.lower()),
            pick(linear.upper()),
        )
        .unwrap();
        Constraints::with_bounds(set.lower().to_vec(), set.upper().to_vec())
            .unwrap()
            .with_linear(linear)
            .unwrap()
    }

    /// `model` with the dynamics `A`, `B` at every stage ([`StageModel::with_dynamics`]).
    fn with_dynamics(model: &StageModel, a: &DenseMatrix, b: &DenseMatrix) -> StageModel {
        let mut copy = StageModel::with_dynamics(model.layout());
        for k in 0..=STAGES {
            copy.state_hessian_mut(k)
                .copy_from_slice(model.state_hessian(k));
            if k < STAGES {
                copy.cross_hessian_mut(k)
                    .copy_from_slice(model.cross_hessian(k));
                copy.input_hessian_mut(k)
                    .copy_from_slice(model.input_hessian(k));
                copy.state_transition_mut(k)
                    .unwrap()
                    .copy_from_slice(a.as_slice());
                copy.input_matrix_mut(k)
                    .unwrap()
                    .copy_from_slice(b.as_slice());
            }
        }
        copy
    }

    fn solve(
        qp: &mut ClarabelQp,
        set: &Constraints,
        curvature: QpCurvature<'_>,
        gradient: &[f64],
    ) -> (Vec<f64>, Vec<f64>, f64) {
        let mu = [0.1, -0.2, 0.05, 0.0];
        let outcome = qp.solve(
            set,
            &mu,
            curvature,
            gradient,
            &subproblem_settings(1e-11, 100),
        );
        assert_eq!(outcome, ClarabelOutcome::Solved);
        let mut multipliers = vec![0.0; set.linear_rows()];
        qp.row_multipliers(&mut multipliers);
        let mut work = vec![0.0; STAGES];
        let residual = qp.kkt_residual_at_origin(gradient, &mut work);
        (qp.solution().to_vec(), multipliers, residual)
    }

    /// The double integrator, its constraints and gradient, and the condensed QP's step,
    /// multipliers and KKT residual.
    struct Fixture {
        a: DenseMatrix,
        b: DenseMatrix,
        model: StageModel,
        set: Constraints,
        gradient: [f64; STAGES],
        condensed: (Vec<f64>, Vec<f64>, f64),
    }

    fn fixture() -> Fixture {
        let (a, b, model) = double_integrator();
        let phi = sensitivities(&a, &b);
        let hessian = condensed_hessian(&model, &phi);
        let set = constraints(&phi);
        let gradient = [-3.0, 1.0, -2.0, 0.5];
        let matrix = &hessian;
        let curvature = QpCurvature::Condensed { matrix, shift: 0.0 };
        let condensed = solve(&mut ClarabelQp::new(), &set, curvature, &gradient);
        Fixture {
            a,
            b,
            model,
            set,
            gradient,
            condensed,
        }
    }

    fn entry(stage: usize, component: usize) -> Option<StateEntry> {
        Some(StateEntry { stage, component })
    }

    fn assert_close(actual: &[f64], expected: &[f64], tolerance: f64) {
        for (a, e) in actual.iter().zip(expected) {
            assert!((a - e).abs() <= tolerance, "{actual:?} vs {expected:?}");
        }
    }

    #[test]
    fn the_multiple_shooting_qp_is_the_condensed_one() {
        let Fixture {
            a,
            b,
            model,
            set,
            gradient,
            condensed: (step, multipliers, residual),
        } = fixture();
        let claims = [entry(2, 0), entry(4, 1), None];
        assert!(
            multipliers.iter().all(|y| y.abs() > 1e-3),
            "every row active: {multipliers:?}"
        );
        let time_varying = with_dynamics(&model, &a, &b);
        for (model, dynamics) in [
            (&model, StageDynamics::Constant(&a, &b)),
            (&time_varying, StageDynamics::FromModel),
        ] {
            let mut qp = ClarabelQp::new();
            let stages = StageCurvature {
                model,
                dynamics,
                state_rows: &claims,
                shift: 0.0,
            };
            let (ms_step, ms_multipliers, ms_residual) =
                solve(&mut qp, &set, QpCurvature::Stages(stages), &gradient);
            assert_close(&ms_step, &step, 1e-8);
            assert_close(&ms_multipliers, &multipliers, 1e-6);
            assert!(
                (ms_residual - residual).abs() <= 1e-7,
                "{ms_residual} {residual}"
            );
            let form = qp.multiple_shooting().expect("multiple-shooting form");
            assert_eq!(form.state_row(0), claims[0]);
            assert_eq!(form.state_row(1), claims[1]);
        }
    }

    /// A state row whose index equals its variable's offset among the states (here row 2 and
    /// `x_2[0]`, offset (2 − 1)·2 + 0) is still written with its state scale.
    #[test]
    fn a_state_row_whose_index_matches_its_variable_is_scaled() {
        let Fixture {
            a,
            b,
            model,
            set,
            gradient,
            condensed: (step, multipliers, _),
        } = fixture();
        let order = [2, 1, 0];
        let set = reordered(&set, order);
        let claims = [None, entry(4, 1), entry(2, 0)];
        let mut qp = ClarabelQp::new();
        let stages = StageCurvature {
            model: &model,
            dynamics: StageDynamics::Constant(&a, &b),
            state_rows: &claims,
            shift: 0.0,
        };
        let (ms_step, ms_multipliers, _) =
            solve(&mut qp, &set, QpCurvature::Stages(stages), &gradient);
        assert_close(&ms_step, &step, 1e-8);
        let expected: Vec<f64> = order.iter().map(|&r| multipliers[r]).collect();
        assert_close(&ms_multipliers, &expected, 1e-6);
        let form = qp.multiple_shooting().expect("multiple-shooting form");
        assert_eq!(form.state_row(2), claims[2]);
        assert!(
            form.state_scale(form.inputs() + 2) < 1.0,
            "the state is scaled"
        );
    }

    /// A rebuild (for a new row layout, say) keeps the entries that were nonzero before, so an
    /// entry that passes through zero does not make the next solve rebuild again.
    #[test]
    fn a_rebuilt_pattern_keeps_earlier_nonzeros() {
        let Fixture {
            a, b, model, set, ..
        } = fixture();
        let claims = [entry(2, 0), entry(4, 1), None];
        let curvature = |model| StageCurvature {
            model,
            dynamics: StageDynamics::Constant(&a, &b),
            state_rows: &claims,
            shift: 0.0,
        };
        let mut sparser = model.clone();
        sparser.state_hessian_mut(2)[1] = 0.0;
        sparser.state_hessian_mut(2)[2] = 0.0;
        let mut form = MultipleShooting::new(&curvature(&model), set.linear());
        form.rebuild(&curvature(&sparser), set.linear());
        assert!(form.covers(&curvature(&model), set.linear()));
        let mut fresh = MultipleShooting::new(&curvature(&sparser), set.linear());
        assert!(!fresh.covers(&curvature(&model), set.linear()));
        fresh.rebuild(&curvature(&model), set.linear());
        assert!(fresh.covers(&curvature(&sparser), set.linear()));
        assert_eq!(fresh.state_row(0), claims[0]);
    }

    #[test]
    fn a_wrong_state_row_claim_is_an_ordinary_row() {
        let Fixture {
            a,
            b,
            model,
            set,
            gradient,
            condensed: (step, ..),
        } = fixture();
        let wrong = [entry(3, 0), entry(4, 1), entry(9, 0)];
        let mut qp = ClarabelQp::new();
        let stages = StageCurvature {
            model: &model,
            dynamics: StageDynamics::Constant(&a, &b),
            state_rows: &wrong,
            shift: 0.0,
        };
        let (ms_step, ..) = solve(&mut qp, &set, QpCurvature::Stages(stages), &gradient);
        assert_close(&ms_step, &step, 1e-8);
        let form = qp.multiple_shooting().expect("multiple-shooting form");
        assert_eq!(form.state_row(0), None);
        assert_eq!(form.state_row(1), wrong[1]);
        assert_eq!(form.state_row(2), None);
    }
}
