//! The SQP subproblem as a Clarabel QP, with the solver and its sparsity pattern reused.
//!
//! `min ½dᵀPd + qᵀd` s.t. `A d + s = b`, `s ∈ {0}ᵉ × R₊ᵏ`, where `P` is the full upper triangle
//! of the (shifted) curvature, and the rows are, equalities first: `dᵢ = hiᵢ − µᵢ` for fixed
//! variables, `aⱼd = uⱼ − (Aµ + c)ⱼ` for equality rows; then `dᵢ ≤ hiᵢ − µᵢ`, `−dᵢ ≤ µᵢ − loᵢ`,
//! `aⱼd ≤ uⱼ − (Aµ + c)ⱼ`, `−aⱼd ≤ (Aµ + c)ⱼ − lⱼ` for every side below [`INFINITE_BOUND`] in
//! magnitude (a larger one is taken as infinite, as Clarabel's presolve would) — except the sides of
//! linear rows that no step within the bounds reaches (`max{aⱼd : lo − µ ≤ d ≤ hi − µ} ≤
//! uⱼ − (Aµ + c)ⱼ`, and likewise below). Those are redundant (their multipliers are zero), and an
//! MPC state-limit row usually is one: PPFC's position rows have coefficients of order ∆t² and
//! slacks of order 0.1–10 rad, so dropping them halves the KKT system (hp 8: 112 instead of 336
//! rows). The layout, and with it the solver, changes when a side becomes reachable.
//!
//! The pattern of `A` holds the nonzero entries of the (dense-stored) constraint matrix, not all
//! of them: the rows of an MPC prediction map are block-triangular and mostly zero (PPFC: at most
//! 8 of 56 entries per row), and a dense pattern makes Clarabel's KKT factor dense — about 0.7 ms
//! per interior-point iteration instead of a few µs. Entries that were nonzero once stay in the
//! pattern (as explicit zeros when they vanish), so a matrix that changes its values but not its
//! sparsity keeps the solver.
//!
//! With a stage model ([`QpCurvature::Stages`]) the same QP is written in multiple-shooting form
//! instead ([`crate::multiple_shooting`]): the states join the variables, the dynamics join the
//! rows (after every constraint row, so the multipliers of the constraint rows keep their
//! indices), and `P` holds the stage blocks.
//!
//! Clarabel 0.11 allows `update_P`, `update_q`, `update_A`, `update_b` on an existing solver when
//! presolve is off and structural zeros are kept; the solver is therefore built once per row
//! layout and pattern and updated in place afterwards.
//!
//! Clarabel's Ruiz equilibration is off. On the PPFC subproblems it scales the ∆t²-sized
//! state-limit rows up by its 10⁴ cap against slacks of order 1, which gives an initial point with
//! a barrier parameter near 10⁸; with the SQP's 10⁻¹⁰ tolerances the iterates then trip Clarabel's
//! "residuals going backwards" test around the eighth iteration, and the QP ends in
//! `InsufficientProgress` far from its solution (4 of 50 bench states fail so at hp 4, 21 at hp 32). Without
//! it the same QPs solve in about 8 iterations instead of 14.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use mpc_core::Constraints;

use crate::multiple_shooting::{MultipleShooting, StageCurvature};

/// Largest relative distance `|b − d| / (1 + |b|)` over which a step entry is moved onto a bound
/// its QP holds active: well above an interior-point solution's distance to its active bounds
/// (its gap tolerance), well below any step the SQP needs.
const SNAP_DISTANCE: f64 = 1e-6;

/// Magnitude from which a bound or row side counts as infinite and is left out of the QP: a slack
/// of order 1e300 in an interior point without presolve and equilibration makes its first
/// iterate overflow (`numerical failure` on a one-variable QP beside x ∈ [−1e300, 1e300]).
/// Clarabel's own presolve takes 1e20 as infinity.
pub(crate) const INFINITE_BOUND: f64 = 1e20;

/// Which side of which constraint a Clarabel row encodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    /// `n d ≤ upper − value` (also used for equalities).
    Upper,
    /// `−n d ≤ value − lower`.
    Lower,
}

/// One Clarabel row: constraint `index` (a bound for `index < n`, else linear row `index − n`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Row {
    index: usize,
    side: Side,
}

/// The curvature of a subproblem, in the form its QP is built in.
#[derive(Clone, Copy)]
pub(crate) enum QpCurvature<'a> {
    /// The condensed `B` (column-major n × n) plus `shift · I`: `P` is its dense upper triangle.
    Condensed { matrix: &'a [f64], shift: f64 },
    /// The stage model: the QP in multiple-shooting form ([`crate::multiple_shooting`]).
    Stages(StageCurvature<'a>),
}

/// Outcome of one QP solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ClarabelOutcome {
    /// Solved (possibly to reduced accuracy); the step and multipliers are available.
    Solved,
    /// The constraints are infeasible.
    Infeasible,
    /// Clarabel ran out of time.
    TimeLimit,
    /// Any other failure (iteration cap, numerical error, unboundedness, setup error).
    Failed,
}

/// The Clarabel QP of an SQP iteration, with its buffers and (cached) solver.
///
/// # Allocation
/// Building the layout, the CSC matrices and the Clarabel solver allocates; it happens when the
/// problem size or the set of finite constraint sides changes. A solve with an unchanged layout
/// updates the existing solver in place (Clarabel itself still allocates a little per solve, e.g.
/// for its settings and timers).
pub(crate) struct ClarabelQp {
    n: usize,
    layout: Vec<Row>,
    scratch_layout: Vec<Row>,
    equalities: usize,
    p: CscMatrix<f64>,
    a: CscMatrix<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    row_values: Vec<f64>,
    /// For each linear row, the smallest and largest change of its value over the steps that
    /// satisfy the bounds.
    reach: Vec<(f64, f64)>,
    /// Column-major `rows × n` flags: whether entry `(row, col)` of the linear constraint matrix
    /// is in the pattern of `A`.
    linear_pattern: Vec<bool>,
    /// The multiple-shooting form the pattern was built for (`None`: condensed).
    stages: Option<Box<MultipleShooting>>,
    /// The dynamics rows' multipliers of [`ClarabelQp::kkt_residual_at_origin`].
    costates: Vec<f64>,
    /// Boxed: Clarabel's solver is large, and the owning solver lives inside `AnySolver`.
    solver: Option<Box<DefaultSolver<f64>>>,
    setups: usize,
}

impl ClarabelQp {
    /// An empty QP.
    pub(crate) fn new() -> Self {
        Self {
            n: 0,
            layout: Vec::new(),
            scratch_layout: Vec::new(),
            equalities: 0,
            p: CscMatrix::zeros((0, 0)),
            a: CscMatrix::zeros((0, 0)),
            q: Vec::new(),
            b: Vec::new(),
            row_values: Vec::new(),
            reach: Vec::new(),
            linear_pattern: Vec::new(),
            stages: None,
            costates: Vec::new(),
            solver: None,
            setups: 0,
        }
    }

    /// Number of Clarabel solver constructions so far.
    pub(crate) fn setups(&self) -> usize {
        self.setups
    }

    /// The step `d` of the last successful solve (the input steps, in multiple-shooting form).
    pub(crate) fn solution(&self) -> &[f64] {
        self.solver
            .as_ref()
            .map_or(&[], |s| &s.solution.x[..self.n.min(s.solution.x.len())])
    }

    /// The multiple-shooting form of the pattern (`None`: condensed).
    #[cfg(test)]
    pub(crate) fn multiple_shooting(&self) -> Option<&MultipleShooting> {
        self.stages.as_deref()
    }

    /// The multipliers of the constraint rows of the layout (without the dynamics rows).
    fn multipliers(&self) -> &[f64] {
        self.solver.as_ref().map_or(&[], |s| {
            &s.solution.z[..self.layout.len().min(s.solution.z.len())]
        })
    }

    /// Whether the pattern was built for the form of `curvature` and still serves it.
    fn form_fits(&self, set: &Constraints, curvature: &QpCurvature<'_>) -> bool {
        match (curvature, &self.stages) {
            (QpCurvature::Condensed { .. }, None) => true,
            (QpCurvature::Stages(stages), Some(form)) => form.covers(stages, set.linear()),
            _ => false,
        }
    }

    /// Fills `q`, `b`, the values of `P` (the curvature, upper triangle) and `A` at `mu`, and
    /// solves, reusing the cached solver when the row layout and the form are unchanged.
    pub(crate) fn solve(
        &mut self,
        set: &Constraints,
        mu: &[f64],
        curvature: QpCurvature<'_>,
        gradient: &[f64],
        settings: &DefaultSettings<f64>,
    ) -> ClarabelOutcome {
        let n = mu.len();
        let same_size = self.n == n && self.row_values.len() == set.linear_rows();
        self.build_layout(set, mu);
        let reuse = self.solver.is_some()
            && same_size
            && self.scratch_layout == self.layout
            && self.pattern_covers(set)
            && self.form_fits(set, &curvature);
        if !reuse {
            std::mem::swap(&mut self.layout, &mut self.scratch_layout);
            self.n = n;
            match (curvature, self.stages.as_mut()) {
                (QpCurvature::Condensed { .. }, _) => self.stages = None,
                (QpCurvature::Stages(stages), Some(form)) => form.rebuild(&stages, set.linear()),
                (QpCurvature::Stages(stages), None) => {
                    self.stages = Some(Box::new(MultipleShooting::new(&stages, set.linear())));
                }
            }
            self.build_patterns(set, same_size);
        }
        if let (Some(form), QpCurvature::Stages(stages)) = (self.stages.as_mut(), &curvature) {
            form.set_scale(stages);
        }
        self.fill_values(set, mu, &curvature, gradient);
        let updated = reuse
            && self.solver.as_mut().is_some_and(|solver| {
                solver.update_P(&self.p.nzval).is_ok()
                    && solver.update_q(&self.q).is_ok()
                    && solver.update_A(&self.a.nzval).is_ok()
                    && solver.update_b(&self.b).is_ok()
                    && solver.update_settings(settings.clone()).is_ok()
            });
        if updated {
            // Without equilibration an updated solver solves exactly the problem a fresh one would.
            return self.run(false);
        }
        let dynamics_rows = self.stages.as_ref().map_or(0, |form| form.dynamics_rows());
        let cones = [
            SupportedConeT::ZeroConeT(self.equalities),
            SupportedConeT::NonnegativeConeT(self.layout.len() - self.equalities),
            SupportedConeT::ZeroConeT(dynamics_rows),
        ];
        self.setups += 1;
        self.solver =
            DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &cones, settings.clone())
                .ok()
                .map(Box::new);
        self.run(true)
    }

    /// Runs the current solver (`fresh`: built in this call) and classifies its status.
    ///
    /// Clarabel 0.11 checks `time_limit` against the sum of its top-level timers, and only resets
    /// the `solve` one at each solve: the `setup` time of an updated solver was spent in an earlier
    /// call, and the `post-process` timer accumulates over every solve of the solver (about 1 µs
    /// each, which after tens of thousands of closed-loop solves exceeds a millisecond budget and
    /// makes every solve stop at `MaxTime` after no iteration). Both are reset so that the limit
    /// bounds the time spent in this call.
    fn run(&mut self, fresh: bool) -> ClarabelOutcome {
        let Some(solver) = self.solver.as_mut() else {
            return ClarabelOutcome::Failed;
        };
        if let Some(timers) = solver.timers.as_mut() {
            timers.reset_timer("post-process");
            if !fresh {
                timers.reset_timer("setup");
            }
        }
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved
                if solver.solution.x.iter().all(|x| x.is_finite()) =>
            {
                ClarabelOutcome::Solved
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                ClarabelOutcome::Infeasible
            }
            SolverStatus::MaxTime => ClarabelOutcome::TimeLimit,
            _ => ClarabelOutcome::Failed,
        }
    }

    /// Writes the row layout of `set` at `mu` into `scratch_layout`, and `Aµ + c` into
    /// `row_values`.
    fn build_layout(&mut self, set: &Constraints, mu: &[f64]) {
        let n = mu.len();
        self.compute_reach(set, mu);
        let reach = &self.reach;
        let row_values = &self.row_values;
        // A side of a linear row that no step within the bounds can reach is redundant: its
        // multiplier is zero and leaving it out does not change the QP.
        let reachable = |index: usize, side: Side| {
            index < n || {
                let (value, (low, high)) = (row_values[index - n], reach[index - n]);
                let (lower, upper) = set
                    .linear()
                    .map_or((0.0, 0.0), |l| (l.lower()[index - n], l.upper()[index - n]));
                match side {
                    Side::Upper => value + high > upper,
                    Side::Lower => value + low < lower,
                }
            }
        };
        let layout = &mut self.scratch_layout;
        layout.clear();
        let intervals = || {
            let bounds = set.lower().iter().zip(set.upper()).map(|(l, u)| (*l, *u));
            let rows = set
                .linear()
                .into_iter()
                .flat_map(|linear| linear.lower().iter().zip(linear.upper()))
                .map(|(l, u)| (*l, *u));
            bounds.chain(rows).enumerate()
        };
        for (index, (lower, upper)) in intervals() {
            if lower == upper {
                layout.push(Row {
                    index,
                    side: Side::Upper,
                });
            }
        }
        self.equalities = layout.len();
        for (index, (lower, upper)) in intervals() {
            if lower == upper {
                continue;
            }
            if upper < INFINITE_BOUND && reachable(index, Side::Upper) {
                layout.push(Row {
                    index,
                    side: Side::Upper,
                });
            }
            if lower > -INFINITE_BOUND && reachable(index, Side::Lower) {
                layout.push(Row {
                    index,
                    side: Side::Lower,
                });
            }
        }
        debug_assert!(layout.iter().all(|row| row.index < n + set.linear_rows()));
    }

    /// Fills `row_values` with `Aµ + c` and `reach` with the range of `A d` over the steps `d`
    /// with `lo − µ ≤ d ≤ hi − µ` (infinite when a coefficient multiplies an unbounded step).
    fn compute_reach(&mut self, set: &Constraints, mu: &[f64]) {
        let rows = set.linear_rows();
        self.row_values.resize(rows, 0.0);
        self.reach.clear();
        self.reach.resize(rows, (0.0, 0.0));
        let Some(linear) = set.linear() else {
            return;
        };
        linear.apply(mu, &mut self.row_values);
        let columns = linear.matrix().as_slice().chunks_exact(rows.max(1));
        for (column, ((m, lo), hi)) in columns.zip(mu.iter().zip(set.lower()).zip(set.upper())) {
            let (down, up) = (lo - m, hi - m);
            for ((low, high), a) in self.reach.iter_mut().zip(column) {
                if *a > 0.0 {
                    *low += a * down;
                    *high += a * up;
                } else if *a < 0.0 {
                    *low += a * up;
                    *high += a * down;
                }
            }
        }
    }

    /// Whether every nonzero entry of the linear constraint matrix is in the pattern of `A`.
    fn pattern_covers(&self, set: &Constraints) -> bool {
        set.linear().is_none_or(|linear| {
            linear
                .matrix()
                .as_slice()
                .iter()
                .zip(&self.linear_pattern)
                .all(|(value, &kept)| kept || *value == 0.0)
        })
    }

    /// Builds the CSC patterns of `P` and `A` for the current layout and form. Condensed: `P` is
    /// the dense upper triangle, `A` the nonzero entries of the linear constraint matrix (with
    /// the previous pattern when `keep_pattern`: same sizes). Multiple shooting: `P` the stage
    /// blocks, `A` the same rows with each checked state row on its state variable, and the
    /// dynamics rows.
    fn build_patterns(&mut self, set: &Constraints, keep_pattern: bool) {
        let n = self.n;
        let linear_rows = set.linear_rows();
        if !keep_pattern || self.linear_pattern.len() != linear_rows * n {
            self.linear_pattern.clear();
            self.linear_pattern.resize(linear_rows * n, false);
        }
        if let Some(linear) = set.linear() {
            for (kept, value) in self
                .linear_pattern
                .iter_mut()
                .zip(linear.matrix().as_slice())
            {
                *kept |= *value != 0.0;
            }
        }
        let form = self.stages.as_deref();
        let (p_colptr, p_rowval) = match form {
            Some(form) => form.hessian_pattern(),
            None => {
                let mut colptr = Vec::with_capacity(n + 1);
                let mut rowval = Vec::with_capacity(n * (n + 1) / 2);
                colptr.push(0);
                for col in 0..n {
                    rowval.extend(0..=col);
                    colptr.push(rowval.len());
                }
                (colptr, rowval)
            }
        };
        let variables = form.map_or(n, MultipleShooting::variables);
        let nnz = p_rowval.len();
        self.p = CscMatrix::new(variables, variables, p_colptr, p_rowval, vec![0.0; nnz]);

        let rows = self.layout.len();
        let state_row = |index: usize| {
            form.and_then(|form| index.checked_sub(n).and_then(|row| form.state_row(row)))
        };
        // (variable, layout row) of every checked state row, in column order.
        let mut on_states: Vec<(usize, usize)> = self
            .layout
            .iter()
            .enumerate()
            .filter_map(|(r, row)| Some((form?.state_variable(state_row(row.index)?), r)))
            .collect();
        on_states.sort_unstable();
        let mut on_states = on_states.into_iter().peekable();
        let mut colptr = Vec::with_capacity(variables + 1);
        let mut rowval = Vec::new();
        colptr.push(0);
        for col in 0..variables {
            if col < n {
                for (r, row) in self.layout.iter().enumerate() {
                    let kept = if row.index < n {
                        row.index == col
                    } else {
                        state_row(row.index).is_none()
                            && self.linear_pattern[col * linear_rows + row.index - n]
                    };
                    if kept {
                        rowval.push(r);
                    }
                }
            }
            while let Some((_, r)) = on_states.next_if(|(variable, _)| *variable == col) {
                rowval.push(r);
            }
            if let Some(form) = form {
                form.dynamics_rows_of(col, rows, &mut rowval);
            }
            colptr.push(rowval.len());
        }
        let dynamics_rows = form.map_or(0, MultipleShooting::dynamics_rows);
        let nnz = rowval.len();
        self.a = CscMatrix::new(
            rows + dynamics_rows,
            variables,
            colptr,
            rowval,
            vec![0.0; nnz],
        );
        self.q = vec![0.0; variables];
        self.b = vec![0.0; rows + dynamics_rows];
        self.costates = vec![0.0; dynamics_rows];
        self.solver = None;
    }

    /// Writes the values of `P`, `q`, `A` and `b` at `mu` into the patterns.
    fn fill_values(
        &mut self,
        set: &Constraints,
        mu: &[f64],
        curvature: &QpCurvature<'_>,
        gradient: &[f64],
    ) {
        let n = self.n;
        let form = self.stages.as_deref();
        for col in 0..self.p.n {
            for k in self.p.colptr[col]..self.p.colptr[col + 1] {
                let row = self.p.rowval[k];
                self.p.nzval[k] = match (curvature, form) {
                    (QpCurvature::Stages(stages), Some(form)) => {
                        form.hessian_value(stages, row, col)
                    }
                    (QpCurvature::Condensed { matrix, shift }, _) => {
                        matrix[col * n + row] + if row == col { *shift } else { 0.0 }
                    }
                    (QpCurvature::Stages(_), None) => 0.0,
                };
            }
        }
        self.q[..n].copy_from_slice(gradient);
        self.q[n..].fill(0.0);
        let rows = self.layout.len();
        for col in 0..self.a.n {
            for k in self.a.colptr[col]..self.a.colptr[col + 1] {
                let r = self.a.rowval[k];
                self.a.nzval[k] = match self.layout.get(r) {
                    Some(row) => {
                        let sign = match row.side {
                            Side::Upper => 1.0,
                            Side::Lower => -1.0,
                        };
                        // A state column holds only state rows (whose index may equal the
                        // column's); an input column its bound row and dense rows.
                        if let Some(form) = form.filter(|_| col >= n) {
                            sign * form.state_scale(col)
                        } else if row.index == col {
                            sign
                        } else {
                            let coefficient = set
                                .linear()
                                .map_or(0.0, |linear| linear.matrix().get(row.index - n, col));
                            sign * coefficient
                        }
                    }
                    None => match (curvature, form) {
                        (QpCurvature::Stages(stages), Some(form)) => {
                            form.dynamics_value(stages, r - rows, col)
                        }
                        _ => 0.0,
                    },
                };
            }
        }
        for (b, row) in self.b.iter_mut().zip(&self.layout) {
            let (lower, upper, value) = if row.index < n {
                (
                    set.lower()[row.index],
                    set.upper()[row.index],
                    mu[row.index],
                )
            } else {
                let linear_row = row.index - n;
                let linear = set.linear();
                (
                    linear.map_or(0.0, |l| l.lower()[linear_row]),
                    linear.map_or(0.0, |l| l.upper()[linear_row]),
                    self.row_values[linear_row],
                )
            };
            *b = match row.side {
                Side::Upper => upper - value,
                Side::Lower => value - lower,
            };
        }
        self.b[rows..].fill(0.0);
    }

    /// Moves the entries of `step` (the last solution) onto the bounds the QP holds active: bound
    /// rows within [`SNAP_DISTANCE`] (relative) of the step whose multiplier exceeds their slack
    /// (complementarity `z·s ≈ 0` read as "active"; the distance test keeps a large slack from
    /// being snapped whatever the multipliers' scale). An interior-point solution stops a tolerance
    /// short of its active bounds; without this, a variable held on its bound drifts off it by
    /// that tolerance at every iteration, and near a solution the merit function's rise from the
    /// drift outweighs the decrease from the free variables, so the line search fails.
    pub(crate) fn snap_to_active_bounds(&self, step: &mut [f64]) {
        let z = self.multipliers();
        for ((row, b), z) in self.layout.iter().zip(&self.b).zip(z).skip(self.equalities) {
            if row.index >= self.n {
                continue;
            }
            let target = match row.side {
                Side::Upper => *b,
                Side::Lower => -*b,
            };
            let slack = (target - step[row.index]).abs();
            if slack <= SNAP_DISTANCE * (1.0 + target.abs()) && *z > slack {
                step[row.index] = target;
            }
        }
    }

    /// The last solve's multipliers `y` of the linear rows of the set it was given, in the sign
    /// convention `∇f + B d = Σ_rows y_r a_r + (bound terms)` (`y_r > 0` when the lower side
    /// holds the row, `< 0` for the upper side); `out` has one entry per row, zero for rows not
    /// in the QP.
    pub(crate) fn row_multipliers(&self, out: &mut [f64]) {
        out.fill(0.0);
        for (row, z) in self.layout.iter().zip(self.multipliers()) {
            if row.index >= self.n {
                out[row.index - self.n] += match row.side {
                    Side::Upper => -z,
                    Side::Lower => *z,
                };
            }
        }
    }

    /// `‖z‖∞` of the last solve's multipliers.
    pub(crate) fn multiplier_norm(&self) -> f64 {
        self.multipliers().iter().fold(0.0, |m, z| m.max(z.abs()))
    }

    /// First-order residual at `d = 0` with the last solve's multipliers `z`:
    /// `max(‖g + Cᵀz‖∞, max_r min(z_r, max(b_r, 0)))` over the inequality rows, `C` the rows on
    /// the inputs (condensed); `work` needs `n` entries. In multiple-shooting form the rows on
    /// states are condensed through the costates `λ` of `E_xᵀλ = −A_xᵀz` (`E_x` the dynamics
    /// rows' state columns: unit block lower bidiagonal, solved backwards over the stages), and
    /// `Cᵀz = A_uᵀz + E_uᵀλ`. No allocation.
    pub(crate) fn kkt_residual_at_origin(&mut self, gradient: &[f64], work: &mut [f64]) -> f64 {
        let Some(solver) = self.solver.as_ref() else {
            return f64::INFINITY;
        };
        let z = &solver.solution.z;
        let (n, rows) = (self.n, self.layout.len());
        let a = &self.a;
        let costates = &mut self.costates;
        for col in (n..a.n).rev() {
            let own = rows + col - n;
            let mut sum = 0.0;
            for k in a.colptr[col]..a.colptr[col + 1] {
                let r = a.rowval[k];
                if r < rows {
                    sum += a.nzval[k] * z[r];
                } else if r != own {
                    sum += a.nzval[k] * costates[r - rows];
                }
            }
            costates[own - rows] = -sum;
        }
        work.copy_from_slice(gradient);
        for (col, w) in work.iter_mut().enumerate() {
            for k in a.colptr[col]..a.colptr[col + 1] {
                let r = a.rowval[k];
                let multiplier = if r < rows { z[r] } else { costates[r - rows] };
                *w += a.nzval[k] * multiplier;
            }
        }
        let complementarity = z[..rows]
            .iter()
            .zip(&self.b)
            .skip(self.equalities)
            .fold(0.0_f64, |m, (z, b)| m.max(z.min(b.max(0.0))));
        work.iter().fold(complementarity, |m, w| m.max(w.abs()))
    }
}

/// Clarabel settings for SQP subproblems: quiet, presolve off (so data updates are allowed; chordal
/// decomposition only exists with the `sdp` feature, which this crate does not enable),
/// equilibration off (see the module documentation), the given tolerance on gaps and
/// feasibility, and an iteration cap.
pub(crate) fn subproblem_settings(tolerance: f64, max_iterations: u32) -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        presolve_enable: false,
        input_sparse_dropzeros: false,
        tol_gap_abs: tolerance,
        tol_gap_rel: tolerance,
        tol_feas: tolerance,
        tol_ktratio: tolerance.max(1e-12),
        max_iter: max_iterations,
        equilibrate_enable: false,
        ..DefaultSettings::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_test_problems::constraint_sets::{simplex_equality, INF};

    fn condensed(matrix: &[f64]) -> QpCurvature<'_> {
        QpCurvature::Condensed { matrix, shift: 0.0 }
    }

    fn solve_fresh(
        set: &Constraints,
        mu: &[f64],
        curvature: &[f64],
        gradient: &[f64],
    ) -> (Vec<f64>, ClarabelOutcome) {
        let mut qp = ClarabelQp::new();
        let settings = subproblem_settings(1e-10, 100);
        let outcome = qp.solve(set, mu, condensed(curvature), gradient, &settings);
        (qp.solution().to_vec(), outcome)
    }

    #[test]
    fn updated_solver_matches_a_fresh_one() {
        let set = simplex_equality()
            .with_linear(
                mpc_core::LinearConstraints::new(
                    mpc_core::DenseMatrix::from_rows(&[&[1.0, 1.0], &[1.0, -2.0]], 2).unwrap(),
                    vec![0.0, 0.5],
                    vec![1.0, -INF],
                    vec![1.0, 0.75],
                )
                .unwrap(),
            )
            .unwrap();
        let settings = subproblem_settings(1e-10, 100);
        let mut qp = ClarabelQp::new();
        let first = qp.solve(
            &set,
            &[0.2, 0.3],
            condensed(&[2.0, 0.5, 0.5, 1.0]),
            &[1.0, -1.0],
            &settings,
        );
        assert_eq!(first, ClarabelOutcome::Solved);
        let (mu, curvature, gradient) = ([0.6, 0.1], [3.0, -1.0, -1.0, 4.0], [-2.0, 0.5]);
        let second = qp.solve(&set, &mu, condensed(&curvature), &gradient, &settings);
        assert_eq!(second, ClarabelOutcome::Solved);
        assert_eq!(qp.setups(), 1);
        let (fresh, outcome) = solve_fresh(&set, &mu, &curvature, &gradient);
        assert_eq!(outcome, ClarabelOutcome::Solved);
        for (a, b) in qp.solution().iter().zip(&fresh) {
            assert!((a - b).abs() < 1e-8, "{:?} vs {fresh:?}", qp.solution());
        }
        // The step satisfies the equality µ₀ + d₀ + µ₁ + d₁ = 1.
        let total: f64 = mu.iter().zip(qp.solution()).map(|(m, d)| m + d).sum();
        assert!((total - 1.0).abs() < 1e-8);
        let mut work = [0.0; 2];
        assert!(qp.kkt_residual_at_origin(&gradient, &mut work).is_finite());
        assert!(qp.multiplier_norm() > 0.0);
    }

    #[test]
    fn the_pattern_of_a_holds_only_nonzero_entries_and_grows_when_needed() {
        // Two variables, two rows: [1e-4, 0] (one-sided) and [0, 0.01] (two-sided), with limits
        // that steps within the bounds reach.
        let rows = |second: f64| {
            Constraints::with_bounds(vec![-1.0; 2], vec![1.0; 2])
                .unwrap()
                .with_linear(
                    mpc_core::LinearConstraints::new(
                        mpc_core::DenseMatrix::from_rows(&[&[1e-4, 0.0], &[second, 0.01]], 2)
                            .unwrap(),
                        vec![0.0, 0.0],
                        vec![-INF, -0.005],
                        vec![1e-5, 0.005],
                    )
                    .unwrap(),
                )
                .unwrap()
        };
        let settings = subproblem_settings(1e-10, 100);
        let (curvature, gradient) = ([2.0, 0.0, 0.0, 2.0], [1.0, -1.0]);
        let mut qp = ClarabelQp::new();
        let sparse = rows(0.0);
        assert_eq!(
            qp.solve(
                &sparse,
                &[0.0; 2],
                condensed(&curvature),
                &gradient,
                &settings
            ),
            ClarabelOutcome::Solved
        );
        // 4 bound rows, 1 + 2 entries of the linear rows (zeros left out).
        assert_eq!(qp.a.nzval.len(), 4 + 3);
        // A new nonzero rebuilds with the grown pattern, and the result matches a fresh solve.
        let dense = rows(0.5);
        let outcome = qp.solve(
            &dense,
            &[0.0; 2],
            condensed(&curvature),
            &gradient,
            &settings,
        );
        assert_eq!(outcome, ClarabelOutcome::Solved);
        assert_eq!((qp.setups(), qp.a.nzval.len()), (2, 4 + 5));
        let (fresh, _) = solve_fresh(&dense, &[0.0; 2], &curvature, &gradient);
        for (a, b) in qp.solution().iter().zip(&fresh) {
            assert!((a - b).abs() < 1e-8);
        }
        // Back to the zero entry: the grown pattern is kept (an explicit zero), no rebuild.
        let outcome = qp.solve(
            &sparse,
            &[0.0; 2],
            condensed(&curvature),
            &gradient,
            &settings,
        );
        assert_eq!(outcome, ClarabelOutcome::Solved);
        assert_eq!(qp.setups(), 2);
    }

    #[test]
    fn sides_no_step_within_the_bounds_reaches_are_left_out() {
        // |d| ≤ 1; the row 1e-4 d₀ + c ≤ 1 is out of reach unless c > 1 − 1e-4.
        let set = |offset: f64| {
            Constraints::with_bounds(vec![-1.0; 2], vec![1.0; 2])
                .unwrap()
                .with_linear(
                    mpc_core::LinearConstraints::new(
                        mpc_core::DenseMatrix::from_rows(&[&[1e-4, 0.0], &[1.0, 1.0]], 2).unwrap(),
                        vec![offset, 0.0],
                        vec![-INF, -INF],
                        vec![1.0, 0.5],
                    )
                    .unwrap(),
                )
                .unwrap()
        };
        let settings = subproblem_settings(1e-10, 100);
        let (curvature, gradient) = ([2.0, 0.0, 0.0, 2.0], [-2.0, -2.0]);
        let mut qp = ClarabelQp::new();
        let far = set(0.5);
        let outcome = qp.solve(&far, &[0.0; 2], condensed(&curvature), &gradient, &settings);
        assert_eq!(outcome, ClarabelOutcome::Solved);
        assert_eq!(qp.layout.len(), 4 + 1);
        for d in qp.solution() {
            assert!((d - 0.25).abs() < 1e-8, "{:?}", qp.solution());
        }
        // g + Aᵀz = −P d at the solution, with z of the rows that are kept.
        let mut work = [0.0; 2];
        assert!((qp.kkt_residual_at_origin(&gradient, &mut work) - 0.5).abs() < 1e-7);
        // Within reach, the side is a row again (a new layout, so a new solver), and it binds.
        let near = set(1.0 - 0.5e-4);
        let gradient = [-20.0, 2.0];
        let outcome = qp.solve(
            &near,
            &[0.0; 2],
            condensed(&curvature),
            &gradient,
            &settings,
        );
        assert_eq!(outcome, ClarabelOutcome::Solved);
        assert_eq!((qp.layout.len(), qp.setups()), (4 + 2, 2));
        let (fresh, _) = solve_fresh(&near, &[0.0; 2], &curvature, &gradient);
        for (a, b) in qp.solution().iter().zip(&fresh) {
            assert!((a - b).abs() < 1e-8);
        }
        assert!((qp.solution()[0] - 0.5).abs() < 1e-6, "{:?}", qp.solution());
    }

    #[test]
    fn an_updated_solver_counts_only_its_own_solve_against_the_time_limit() {
        let set = Constraints::with_bounds(vec![-1.0; 2], vec![1.0; 2]).unwrap();
        let settings = subproblem_settings(1e-10, 100);
        let mut qp = ClarabelQp::new();
        for k in 0..300 {
            let gradient = [1.0 + f64::from(k) * 1e-3, -1.0];
            let start = std::time::Instant::now();
            let outcome = qp.solve(
                &set,
                &[0.0; 2],
                condensed(&[2.0, 0.0, 0.0, 2.0]),
                &gradient,
                &settings,
            );
            let wall = start.elapsed().as_secs_f64();
            assert_eq!(outcome, ClarabelOutcome::Solved);
            let counted = qp
                .solver
                .as_ref()
                .map_or(f64::NAN, |s| s.solution.solve_time);
            assert!(
                counted <= wall,
                "solve {k}: Clarabel counts {counted} s of {wall} s"
            );
        }
        assert_eq!(qp.setups(), 1);
    }

    #[test]
    fn unconstrained_and_infeasible_subproblems() {
        let set = Constraints::unconstrained(2);
        let (step, outcome) = solve_fresh(&set, &[0.0, 0.0], &[2.0, 0.0, 0.0, 4.0], &[2.0, -4.0]);
        assert_eq!(outcome, ClarabelOutcome::Solved);
        assert!(
            (step[0] + 1.0).abs() < 1e-8 && (step[1] - 1.0).abs() < 1e-8,
            "{step:?}"
        );

        let (_, outcome) = solve_fresh(
            &mpc_test_problems::constraint_sets::empty_set(),
            &[0.0, 0.0],
            &[1.0, 0.0, 0.0, 1.0],
            &[0.0, 0.0],
        );
        assert_eq!(outcome, ClarabelOutcome::Infeasible);
    }
}
