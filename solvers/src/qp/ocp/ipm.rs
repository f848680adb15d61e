//! A primal-dual interior point on the [`OcpQp`] whose Newton systems are solved by a Riccati
//! recursion: O(N (nx + nu)³) per iteration (HPIPM's `ocp_qp_ipm`).

use mpc_core::CoreError;

use super::inequality_sides::{SideTarget, Sides};
use super::ipm_settings::{OcpQpIpmSettings, OcpQpReport, OcpQpResiduals, OcpQpStatus};
use super::lq_riccati::{LqBlocks, LqRiccati};
use super::ocp_qp::{OcpQp, OcpQpDimensions};
use super::small_dense::{add_matrix_vector, add_transpose_vector};
use super::solution::OcpQpSolution;
use crate::vectors::norm_inf;

/// The smallest pivot accepted in `R̄_k`, relative to the largest diagonal entry of the QP's own
/// `Q_k` and `R_k`: rounding level.
const PIVOT_RELATIVE: f64 = f64::EPSILON;

/// The least slack and multiplier of a warm start ([`OcpQpIpmSettings::warm_start`]): on the
/// book's `ToGoal` in multiple-shooting SQP, 0.1 took the fewest interior-point iterations of
/// 1e-4 … 1 (a third fewer than a cold start at N = 25 … 100).
const WARM_FLOOR: f64 = 0.1;

/// Barrier weights `λ/t` above this make the Newton system ill-conditioned enough for one step
/// of iterative refinement to pay.
const REFINE_ABOVE: f64 = 1e8;

/// Mehrotra's predictor-corrector interior point on an [`OcpQp`].
///
/// Every bound and row side `s_i(z) = σ_i(a_iᵀz − bound_i) ≥ 0` gets a slack `t_i > 0` and a
/// multiplier `λ_i > 0`. Eliminating them from the Newton system leaves an LQ problem whose
/// blocks carry the barrier terms — `λ/t` on the bounded diagonal entries of `R_k`, `Q_k`, and
/// `Cᵀ W C`, `Dᵀ W C`, `Dᵀ W D` for the rows — which a Riccati recursion factors stage by stage.
/// One factorisation serves the predictor and the corrector.
///
/// # Allocation
/// The first solve of a given size allocates; then a solve allocates nothing.
///
/// # Example
/// ```
/// use mpc_solvers::{OcpQp, OcpQpDimensions, OcpQpIpm, OcpQpSolution, OcpQpStatus};
/// // x_{k+1} = x_k + u_k from x_0 = 1, cost ½ Σ (x_k² + u_k²), |u_k| ≤ 0.3, two stages.
/// let dimensions = OcpQpDimensions::uniform(2, 1, 1, 0, 0);
/// let mut qp = OcpQp::new(dimensions.clone())?;
/// qp.initial_state_mut()[0] = 1.0;
/// for k in 0..=2 {
///     let stage = qp.stage_mut(k);
///     stage.q_matrix[0] = 1.0;
///     if k < 2 {
///         (stage.r_matrix[0], stage.a_matrix[0], stage.b_matrix[0]) = (1.0, 1.0, 1.0);
///         (stage.u_lower[0], stage.u_upper[0]) = (-0.3, 0.3);
///     }
/// }
/// let mut ipm = OcpQpIpm::new(Default::default())?;
/// let mut solution = OcpQpSolution::new(&dimensions);
/// let report = ipm.solve(&qp, &mut solution)?;
/// assert_eq!(report.status, OcpQpStatus::Solved);
/// assert!((solution.input(0)[0] + 0.3).abs() < 1e-8); // the lower bound holds u_0
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub struct OcpQpIpm {
    settings: OcpQpIpmSettings,
    sized_for: Option<OcpQpDimensions>,
    sides: Sides,
    riccati: LqRiccati,
    blocks: LqBlocks,
    /// Per side: slack t, multiplier λ, primal residual s(z) − t, the steps, the affine steps.
    slack: Vec<f64>,
    dual: Vec<f64>,
    primal_residual: Vec<f64>,
    slack_step: Vec<f64>,
    dual_step: Vec<f64>,
    affine_slack: Vec<f64>,
    affine_dual: Vec<f64>,
    /// Per side, the right-hand-side weight `w = (λ r_p − r_c) / t` (or `σ λ` in the residual).
    weight: Vec<f64>,
    /// The iterate: x_0 … x_N, u_0 … u_{N−1}, π_1 … π_N.
    states: Vec<f64>,
    inputs: Vec<f64>,
    multipliers: Vec<f64>,
    /// The step.
    state_step: Vec<f64>,
    input_step: Vec<f64>,
    multiplier_step: Vec<f64>,
    /// Stationarity residuals per input and state entry, the dynamics residuals.
    input_residual: Vec<f64>,
    state_residual: Vec<f64>,
    dynamics_residual: Vec<f64>,
    /// Stacked rows: values `C x + D u`, the step's values, and per-row sums.
    row_values: Vec<f64>,
    row_step: Vec<f64>,
    row_sum: Vec<f64>,
    row_weight: Vec<f64>,
    /// Iterative refinement: the LQ residual (input, state, gap parts) and the correction.
    refine_input: Vec<f64>,
    refine_state: Vec<f64>,
    refine_gap: Vec<f64>,
    correction_input: Vec<f64>,
    correction_state: Vec<f64>,
    correction_multiplier: Vec<f64>,
    /// The iterate kept once the residuals converged, in case rounding takes over after it.
    kept_states: Vec<f64>,
    kept_inputs: Vec<f64>,
    kept_multipliers: Vec<f64>,
    kept_slack: Vec<f64>,
    kept_dual: Vec<f64>,
    /// The largest barrier weight `λ/t` of the current Newton system.
    largest_weight: f64,
    /// The sides of the last solve, for [`OcpQpIpmSettings::warm_start`].
    warm_pattern: Vec<(usize, SideTarget, f64)>,
}

/// What `scatter` adds side terms into: the input-sized and state-sized vectors of all stages.
struct Targets<'a> {
    inputs: &'a mut [f64],
    states: &'a mut [f64],
}

impl OcpQpIpm {
    /// A solver with `settings` (checked).
    pub fn new(settings: OcpQpIpmSettings) -> Result<Self, CoreError> {
        settings.validate()?;
        Ok(Self {
            settings,
            sized_for: None,
            sides: Sides::default(),
            riccati: LqRiccati::default(),
            blocks: LqBlocks::default(),
            slack: Vec::new(),
            dual: Vec::new(),
            primal_residual: Vec::new(),
            slack_step: Vec::new(),
            dual_step: Vec::new(),
            affine_slack: Vec::new(),
            affine_dual: Vec::new(),
            weight: Vec::new(),
            states: Vec::new(),
            inputs: Vec::new(),
            multipliers: Vec::new(),
            state_step: Vec::new(),
            input_step: Vec::new(),
            multiplier_step: Vec::new(),
            input_residual: Vec::new(),
            state_residual: Vec::new(),
            dynamics_residual: Vec::new(),
            row_values: Vec::new(),
            row_step: Vec::new(),
            row_sum: Vec::new(),
            row_weight: Vec::new(),
            refine_input: Vec::new(),
            refine_state: Vec::new(),
            refine_gap: Vec::new(),
            correction_input: Vec::new(),
            correction_state: Vec::new(),
            correction_multiplier: Vec::new(),
            kept_states: Vec::new(),
            kept_inputs: Vec::new(),
            kept_multipliers: Vec::new(),
            kept_slack: Vec::new(),
            kept_dual: Vec::new(),
            largest_weight: 0.0,
            warm_pattern: Vec::new(),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &OcpQpIpmSettings {
        &self.settings
    }

    /// Replaces the settings (checked).
    pub fn set_settings(&mut self, settings: OcpQpIpmSettings) -> Result<(), CoreError> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// Sizes every buffer for QPs of `qp`'s dimensions, so that the first solve of that size does
    /// not allocate either (allocates only on a change of size).
    pub(crate) fn resize(&mut self, qp: &OcpQp) {
        let d = qp.dimensions();
        if self.sized_for.as_ref() == Some(d) {
            return;
        }
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let rows: usize = d.rows.iter().sum();
        self.sides.resize(qp);
        self.warm_pattern.clear();
        let most = 2 * (n * nu + n * nx + rows);
        for v in [
            &mut self.slack,
            &mut self.dual,
            &mut self.primal_residual,
            &mut self.slack_step,
            &mut self.dual_step,
            &mut self.affine_slack,
            &mut self.affine_dual,
            &mut self.weight,
            &mut self.kept_slack,
            &mut self.kept_dual,
        ] {
            *v = vec![0.0; most];
        }
        self.warm_pattern.reserve(most);
        self.riccati.resize(n, nx, nu);
        self.blocks.resize(n, nx, nu);
        for (v, len) in [
            (&mut self.states, (n + 1) * nx),
            (&mut self.state_step, (n + 1) * nx),
            (&mut self.state_residual, (n + 1) * nx),
            (&mut self.inputs, n * nu),
            (&mut self.input_step, n * nu),
            (&mut self.input_residual, n * nu),
            (&mut self.multipliers, n * nx),
            (&mut self.multiplier_step, n * nx),
            (&mut self.dynamics_residual, n * nx),
            (&mut self.row_values, rows),
            (&mut self.row_step, rows),
            (&mut self.row_sum, rows),
            (&mut self.row_weight, rows),
            (&mut self.refine_input, (n + 1) * nu),
            (&mut self.refine_state, (n + 1) * nx),
            (&mut self.refine_gap, n * nx),
            (&mut self.correction_input, n * nu),
            (&mut self.correction_state, (n + 1) * nx),
            (&mut self.correction_multiplier, n * nx),
            (&mut self.kept_states, (n + 1) * nx),
            (&mut self.kept_inputs, n * nu),
            (&mut self.kept_multipliers, n * nx),
        ] {
            *v = vec![0.0; len];
        }
        self.sized_for = Some(d.clone());
    }

    /// Solves `qp` into `solution` (sized for the QP's dimensions, else an error).
    ///
    /// Refuses data that do not fit the dimensions or hold NaN (an error naming the stage and
    /// block); how the solve itself ended is the report's [`OcpQpStatus`]. The solution holds the
    /// last iterate whatever the status.
    pub fn solve(
        &mut self,
        qp: &OcpQp,
        solution: &mut OcpQpSolution,
    ) -> Result<OcpQpReport, CoreError> {
        qp.validate()?;
        let d = qp.dimensions();
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let rows: usize = d.rows.iter().sum();
        for (what, found, expected) in [
            (
                "OCP-QP solution states",
                solution.states.len(),
                (n + 1) * nx,
            ),
            ("OCP-QP solution inputs", solution.inputs.len(), n * nu),
            (
                "OCP-QP solution dynamics multipliers",
                solution.dynamics_multipliers.len(),
                n * nx,
            ),
            (
                "OCP-QP solution input bound multipliers",
                solution.input_bound_multipliers.len(),
                n * nu,
            ),
            (
                "OCP-QP solution state bound multipliers",
                solution.state_bound_multipliers.len(),
                (n + 1) * nx,
            ),
            (
                "OCP-QP solution row multipliers",
                solution.row_multipliers.len(),
                rows,
            ),
        ] {
            if found != expected {
                return Err(CoreError::DimensionMismatch {
                    what,
                    expected,
                    found,
                });
            }
        }
        self.resize(qp);
        self.sides.collect(qp);
        let warm = self.settings.warm_start && self.warm_pattern_matches();
        let mut report = self.iterate(qp, warm);
        if warm
            && !matches!(
                report.status,
                OcpQpStatus::Solved | OcpQpStatus::AccuracyLimit
            )
        {
            // A warm start can leave the iterate badly centred: start once more, cold.
            let cold = self.iterate(qp, false);
            report = OcpQpReport {
                iterations: report.iterations + cold.iterations,
                ..cold
            };
        }
        self.write_solution(solution);
        Ok(report)
    }

    /// Iterates from a cold start, or from the last solve's slacks and multipliers (`warm`).
    /// A warm start whose complementarity collapses below a thousandth of its tolerance while
    /// the stationarity has not converged is stopped early (`IterationLimit`): its multipliers
    /// sit at the wrong sides.
    fn iterate(&mut self, qp: &OcpQp, warm: bool) -> OcpQpReport {
        let d = qp.dimensions();
        let (nx, nu) = (d.state, d.input);
        let m = self.sides.sides.len();
        let scales = Scales::of(qp);
        self.states.fill(0.0);
        self.states[..nx].copy_from_slice(qp.initial_state());
        self.inputs.fill(0.0);
        self.multipliers.fill(0.0);
        self.row_values_of(qp, false);
        for i in 0..m {
            let side = self.sides.sides[i];
            let value =
                self.sides
                    .value(&side, nx, nu, &self.states, &self.inputs, &self.row_values);
            let distance = side.sign * (value - side.bound);
            if warm {
                self.slack[i] = distance.max(WARM_FLOOR);
                self.dual[i] = self.dual[i].max(WARM_FLOOR);
            } else {
                self.slack[i] = distance.max(1.0);
                self.dual[i] = 1.0;
            }
        }
        self.warm_pattern.clear();
        self.warm_pattern
            .extend(self.sides.sides.iter().map(|s| (s.stage, s.target, s.sign)));
        let mut iterations = 0;
        let mut kept: Option<OcpQpResiduals> = None;
        loop {
            let residuals = self.residuals(qp, &scales);
            let values = [
                residuals.stationarity,
                residuals.dynamics,
                residuals.inequality,
            ];
            let converged = values.iter().all(|v| *v <= self.settings.tolerance);
            // Once the residuals have converged and the complementarity is within a hundred
            // times its tolerance, a step that takes the residuals back above their tolerance is
            // rounding in the barrier terms taking over: return the point kept before it.
            if let Some(previous) = kept {
                if !converged
                    && previous.largest_complementarity
                        <= 100.0 * self.settings.complementarity_tolerance
                {
                    self.restore_kept();
                    return OcpQpReport {
                        status: OcpQpStatus::AccuracyLimit,
                        iterations,
                        residuals: previous,
                    };
                }
            }
            kept = None;
            if converged && residuals.largest_complementarity.is_finite() {
                self.keep();
                kept = Some(residuals);
            }
            let status = if values.iter().any(|v| !v.is_finite())
                || !residuals.largest_complementarity.is_finite()
            {
                Some(OcpQpStatus::NumericalFailure)
            } else if converged
                && residuals.largest_complementarity <= self.settings.complementarity_tolerance
            {
                Some(OcpQpStatus::Solved)
            } else if residuals.inequality > self.settings.tolerance
                && self.dual[..m]
                    .iter()
                    .any(|l| *l > self.settings.divergence_limit)
            {
                Some(OcpQpStatus::Infeasible)
            } else if iterations >= self.settings.max_iterations
                || (warm
                    && residuals.complementarity < 1e-3 * self.settings.complementarity_tolerance
                    && residuals.stationarity > self.settings.tolerance)
            {
                Some(OcpQpStatus::IterationLimit)
            } else {
                None
            };
            if let Some(status) = status {
                return OcpQpReport {
                    status,
                    iterations,
                    residuals,
                };
            }
            iterations += 1;
            self.assemble_hessian(qp);
            if let Err(stage) = self.riccati.factor(
                qp.stages(),
                &self.blocks,
                self.settings.regularisation,
                PIVOT_RELATIVE * scales.diagonal,
            ) {
                return OcpQpReport {
                    status: OcpQpStatus::NotConvex { stage },
                    iterations,
                    residuals,
                };
            }
            let mu = residuals.complementarity;
            // Predictor: r_c = −λt, so w = λ (r_p + t) / t.
            for i in 0..m {
                self.weight[i] =
                    self.dual[i] * (self.primal_residual[i] + self.slack[i]) / self.slack[i];
            }
            self.newton_step(qp, false);
            for i in 0..m {
                self.affine_slack[i] = self.slack_step[i];
                self.affine_dual[i] =
                    -self.dual[i] - self.dual[i] * self.slack_step[i] / self.slack[i];
                self.dual_step[i] = self.affine_dual[i];
            }
            let alpha = self.step_to_boundary(1.0);
            let affine_mu = if m == 0 {
                0.0
            } else {
                (0..m)
                    .map(|i| {
                        (self.slack[i] + alpha * self.affine_slack[i])
                            * (self.dual[i] + alpha * self.affine_dual[i])
                    })
                    .sum::<f64>()
                    / m as f64
            };
            let centring = if mu > 0.0 {
                (affine_mu / mu).powi(3).min(1.0)
            } else {
                0.0
            };
            // Corrector: r_c = σμ − λt − Δt_aff Δλ_aff, the target σμ no lower than a tenth of
            // the complementarity tolerance: far below it the barrier terms only add rounding.
            // Where the second-order term makes the step raise µ (Mehrotra's corrector can
            // cycle), the step is recomputed without it, centred at least halfway.
            let floor = 0.1 * self.settings.complementarity_tolerance;
            self.corrector(qp, (centring * mu).max(floor), true);
            let mut alpha = self.step_to_boundary(self.settings.fraction_to_boundary);
            if m > 0 && self.complementarity_after(alpha) > mu {
                self.corrector(qp, (centring.max(0.5) * mu).max(floor), false);
                alpha = self.step_to_boundary(self.settings.fraction_to_boundary);
            }
            for (x, dx) in self.states.iter_mut().zip(&self.state_step) {
                *x += alpha * dx;
            }
            for (u, du) in self.inputs.iter_mut().zip(&self.input_step) {
                *u += alpha * du;
            }
            for (p, dp) in self.multipliers.iter_mut().zip(&self.multiplier_step) {
                *p += alpha * dp;
            }
            for i in 0..m {
                self.slack[i] += alpha * self.slack_step[i];
                self.dual[i] += alpha * self.dual_step[i];
            }
            self.row_values_of(qp, false);
        }
    }

    /// The corrector step for the complementarity `target` (σµ), with Mehrotra's second-order
    /// term `Δt_aff Δλ_aff` when `second_order`.
    fn corrector(&mut self, qp: &OcpQp, target: f64, second_order: bool) {
        let m = self.sides.sides.len();
        for i in 0..m {
            let mut complementarity = target - self.dual[i] * self.slack[i];
            if second_order {
                complementarity -= self.affine_slack[i] * self.affine_dual[i];
            }
            self.weight[i] =
                (self.dual[i] * self.primal_residual[i] - complementarity) / self.slack[i];
            self.dual_step[i] = complementarity;
        }
        self.newton_step(qp, true);
        for i in 0..m {
            let complementarity = self.dual_step[i];
            self.dual_step[i] =
                (complementarity - self.dual[i] * self.slack_step[i]) / self.slack[i];
        }
    }

    /// The mean complementarity `Σ (t + αΔt)(λ + αΔλ) / m` after a step of length `alpha`.
    fn complementarity_after(&self, alpha: f64) -> f64 {
        let m = self.sides.sides.len();
        (0..m)
            .map(|i| {
                (self.slack[i] + alpha * self.slack_step[i])
                    * (self.dual[i] + alpha * self.dual_step[i])
            })
            .sum::<f64>()
            / m as f64
    }

    /// Copies the iterate aside (see [`OcpQpIpm::restore_kept`]).
    fn keep(&mut self) {
        let m = self.sides.sides.len();
        self.kept_states.copy_from_slice(&self.states);
        self.kept_inputs.copy_from_slice(&self.inputs);
        self.kept_multipliers.copy_from_slice(&self.multipliers);
        self.kept_slack[..m].copy_from_slice(&self.slack[..m]);
        self.kept_dual[..m].copy_from_slice(&self.dual[..m]);
    }

    /// Returns to the iterate kept by [`OcpQpIpm::keep`].
    fn restore_kept(&mut self) {
        let m = self.sides.sides.len();
        self.states.copy_from_slice(&self.kept_states);
        self.inputs.copy_from_slice(&self.kept_inputs);
        self.multipliers.copy_from_slice(&self.kept_multipliers);
        self.slack[..m].copy_from_slice(&self.kept_slack[..m]);
        self.dual[..m].copy_from_slice(&self.kept_dual[..m]);
    }

    /// Whether the sides of this solve are those of the last one (same stage, target and sign in
    /// the same order), so that its slacks and multipliers can seed this one.
    fn warm_pattern_matches(&self) -> bool {
        self.warm_pattern.len() == self.sides.sides.len()
            && self
                .warm_pattern
                .iter()
                .zip(&self.sides.sides)
                .all(|(p, s)| *p == (s.stage, s.target, s.sign))
    }

    /// The largest step in (0, 1] that keeps `t + α Δt` and `λ + α Δλ` at least `1 − τ` of the
    /// way from zero (`τ = 1`: to the boundary).
    fn step_to_boundary(&self, fraction: f64) -> f64 {
        let m = self.sides.sides.len();
        let mut alpha: f64 = 1.0;
        for i in 0..m {
            if self.slack_step[i] < 0.0 {
                alpha = alpha.min(-fraction * self.slack[i] / self.slack_step[i]);
            }
            if self.dual_step[i] < 0.0 {
                alpha = alpha.min(-fraction * self.dual[i] / self.dual_step[i]);
            }
        }
        alpha
    }

    /// `C x + D u` of every row (of the iterate, or of the step when `step`; the step's x_0 is 0).
    fn row_values_of(&mut self, qp: &OcpQp, step: bool) {
        let d = qp.dimensions();
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let (states, inputs, out) = if step {
            (&self.state_step, &self.input_step, &mut self.row_step)
        } else {
            (&self.states, &self.inputs, &mut self.row_values)
        };
        for (k, stage) in qp.stages().iter().enumerate() {
            let rows = &mut out[self.sides.row_offset[k]..self.sides.row_offset[k + 1]];
            rows.fill(0.0);
            if rows.is_empty() {
                continue;
            }
            add_matrix_vector(rows, 1.0, &stage.c_matrix, &states[k * nx..(k + 1) * nx]);
            if k < n {
                add_matrix_vector(rows, 1.0, &stage.d_matrix, &inputs[k * nu..(k + 1) * nu]);
            }
        }
    }

    /// Adds `Σ_i σ_i v_i a_i` over the sides into the stage vectors of `targets` (v = `weight`).
    fn scatter(&mut self, qp: &OcpQp, coefficient: f64, targets: Targets<'_>) {
        let d = qp.dimensions();
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        self.row_sum.fill(0.0);
        for (side, v) in self.sides.sides.iter().zip(&self.weight) {
            let value = coefficient * side.sign * v;
            match side.target {
                SideTarget::Input(i) => targets.inputs[side.stage * nu + i] += value,
                SideTarget::State(i) => targets.states[side.stage * nx + i] += value,
                SideTarget::Row(i) => self.row_sum[self.sides.row_offset[side.stage] + i] += value,
            }
        }
        for (k, stage) in qp.stages().iter().enumerate() {
            let sums = &self.row_sum[self.sides.row_offset[k]..self.sides.row_offset[k + 1]];
            if sums.is_empty() {
                continue;
            }
            add_transpose_vector(
                &mut targets.states[k * nx..(k + 1) * nx],
                1.0,
                &stage.c_matrix,
                sums,
            );
            if k < n {
                add_transpose_vector(
                    &mut targets.inputs[k * nu..(k + 1) * nu],
                    1.0,
                    &stage.d_matrix,
                    sums,
                );
            }
        }
    }

    /// The residuals of the iterate, into the residual buffers and the primal residuals of the
    /// sides; returns them scaled.
    fn residuals(&mut self, qp: &OcpQp, scales: &Scales) -> OcpQpResiduals {
        let d = qp.dimensions();
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let m = self.sides.sides.len();
        for (k, stage) in qp.stages().iter().enumerate() {
            let x = &self.states[k * nx..(k + 1) * nx];
            let rx = &mut self.state_residual[k * nx..(k + 1) * nx];
            rx.copy_from_slice(&stage.q_vector);
            add_matrix_vector(rx, 1.0, &stage.q_matrix, x);
            if k > 0 {
                for (r, p) in rx.iter_mut().zip(&self.multipliers[(k - 1) * nx..k * nx]) {
                    *r -= p;
                }
            }
            if k < n {
                let u = &self.inputs[k * nu..(k + 1) * nu];
                let next_pi = &self.multipliers[k * nx..(k + 1) * nx];
                add_transpose_vector(rx, 1.0, &stage.s_matrix, u);
                add_transpose_vector(rx, 1.0, &stage.a_matrix, next_pi);
                let ru = &mut self.input_residual[k * nu..(k + 1) * nu];
                ru.copy_from_slice(&stage.r_vector);
                add_matrix_vector(ru, 1.0, &stage.r_matrix, u);
                add_matrix_vector(ru, 1.0, &stage.s_matrix, x);
                add_transpose_vector(ru, 1.0, &stage.b_matrix, next_pi);
                let rd = &mut self.dynamics_residual[k * nx..(k + 1) * nx];
                rd.copy_from_slice(&stage.gap);
                add_matrix_vector(rd, 1.0, &stage.a_matrix, x);
                add_matrix_vector(rd, 1.0, &stage.b_matrix, u);
                for (r, next) in rd.iter_mut().zip(&self.states[(k + 1) * nx..(k + 2) * nx]) {
                    *r -= next;
                }
            }
        }
        self.weight[..m].copy_from_slice(&self.dual[..m]);
        let mut input_residual = std::mem::take(&mut self.input_residual);
        let mut state_residual = std::mem::take(&mut self.state_residual);
        self.scatter(
            qp,
            -1.0,
            Targets {
                inputs: &mut input_residual,
                states: &mut state_residual,
            },
        );
        self.input_residual = input_residual;
        self.state_residual = state_residual;
        let (mut complementarity, mut largest) = (0.0, 0.0_f64);
        for i in 0..m {
            let side = self.sides.sides[i];
            let value =
                self.sides
                    .value(&side, nx, nu, &self.states, &self.inputs, &self.row_values);
            self.primal_residual[i] = side.sign * (value - side.bound) - self.slack[i];
            complementarity += self.slack[i] * self.dual[i];
            largest = largest.max(self.slack[i] * self.dual[i]);
        }
        OcpQpResiduals {
            stationarity: norm_inf(&self.input_residual).max(norm_inf(&self.state_residual[nx..]))
                / scales.cost,
            dynamics: norm_inf(&self.dynamics_residual) / scales.dynamics,
            inequality: norm_inf(&self.primal_residual[..m]) / scales.bounds,
            complementarity: if m == 0 {
                0.0
            } else {
                complementarity / m as f64
            },
            largest_complementarity: largest,
        }
    }

    /// The Newton Hessian blocks: the QP's `R`, `S`, `Q` plus the barrier terms `λ/t`.
    fn assemble_hessian(&mut self, qp: &OcpQp) {
        let d = qp.dimensions();
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let (nxx, nux, nuu) = (nx * nx, nu * nx, nu * nu);
        for (k, stage) in qp.stages().iter().enumerate() {
            self.blocks.q[k * nxx..(k + 1) * nxx].copy_from_slice(&stage.q_matrix);
            if k < n {
                self.blocks.r[k * nuu..(k + 1) * nuu].copy_from_slice(&stage.r_matrix);
                self.blocks.s[k * nux..(k + 1) * nux].copy_from_slice(&stage.s_matrix);
            }
        }
        self.row_weight.fill(0.0);
        self.largest_weight = 0.0;
        for (i, side) in self.sides.sides.iter().enumerate() {
            let w = self.dual[i] / self.slack[i];
            self.largest_weight = self.largest_weight.max(w);
            let k = side.stage;
            match side.target {
                SideTarget::Input(j) => self.blocks.r[k * nuu + j * nu + j] += w,
                SideTarget::State(j) => self.blocks.q[k * nxx + j * nx + j] += w,
                SideTarget::Row(j) => self.row_weight[self.sides.row_offset[k] + j] += w,
            }
        }
        for (k, stage) in qp.stages().iter().enumerate() {
            let offset = self.sides.row_offset[k];
            let ng = self.sides.row_offset[k + 1] - offset;
            let input = if k < n { nu } else { 0 };
            let (c, dm) = (&stage.c_matrix, &stage.d_matrix);
            for j in 0..ng {
                let w = self.row_weight[offset + j];
                if w == 0.0 {
                    continue;
                }
                let q = &mut self.blocks.q[k * nxx..(k + 1) * nxx];
                for col in 0..nx {
                    let wc = w * c[col * ng + j];
                    if wc != 0.0 {
                        for row in 0..nx {
                            q[col * nx + row] += wc * c[row * ng + j];
                        }
                    }
                }
                if input == 0 {
                    continue;
                }
                let r = &mut self.blocks.r[k * nuu..(k + 1) * nuu];
                for col in 0..nu {
                    let wd = w * dm[col * ng + j];
                    if wd != 0.0 {
                        for row in 0..nu {
                            r[col * nu + row] += wd * dm[row * ng + j];
                        }
                    }
                }
                let s = &mut self.blocks.s[k * nux..(k + 1) * nux];
                for col in 0..nx {
                    let wc = w * c[col * ng + j];
                    if wc != 0.0 {
                        for row in 0..nu {
                            s[col * nu + row] += wc * dm[row * ng + j];
                        }
                    }
                }
            }
        }
    }

    /// Solves the Newton system for the side weights in `weight` and writes the step (primal,
    /// dynamics multipliers, slacks; the multiplier steps are the caller's), refined once when
    /// `refine` and the barrier terms are large (the corrector's step; the predictor only sets
    /// the centring).
    fn newton_step(&mut self, qp: &OcpQp, refine: bool) {
        let d = qp.dimensions();
        let (nx, nu) = (d.state, d.input);
        let m = self.sides.sides.len();
        let nn = self.input_residual.len();
        self.blocks.r_vector[..nn].copy_from_slice(&self.input_residual);
        let ns = self.state_residual.len();
        self.blocks.q_vector[..ns].copy_from_slice(&self.state_residual);
        let mut r_vector = std::mem::take(&mut self.blocks.r_vector);
        let mut q_vector = std::mem::take(&mut self.blocks.q_vector);
        self.scatter(
            qp,
            1.0,
            Targets {
                inputs: &mut r_vector,
                states: &mut q_vector,
            },
        );
        self.blocks.r_vector = r_vector;
        self.blocks.q_vector = q_vector;
        self.riccati.solve(
            qp.stages(),
            &self.blocks,
            &self.dynamics_residual,
            &mut self.state_step,
            &mut self.input_step,
            &mut self.multiplier_step,
        );
        if refine && self.largest_weight > REFINE_ABOVE {
            self.refine(qp);
        }
        self.row_values_of(qp, true);
        for i in 0..m {
            let side = self.sides.sides[i];
            let value = self.sides.value(
                &side,
                nx,
                nu,
                &self.state_step,
                &self.input_step,
                &self.row_step,
            );
            self.slack_step[i] = side.sign * value + self.primal_residual[i];
        }
    }

    /// One step of iterative refinement of the Newton step: the residual of the LQ system at
    /// the computed step, solved with the same factorisation and added. The barrier terms of
    /// nearly active sides make the LQ blocks ill-conditioned as the complementarity falls; one
    /// refinement (once some `λ/t` exceeds [`REFINE_ABOVE`]) keeps the stationarity at rounding
    /// level of the data rather than of `λ/t`.
    fn refine(&mut self, qp: &OcpQp) {
        let d = qp.dimensions();
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let (nxx, nux, nuu) = (nx * nx, nu * nx, nu * nu);
        let b = &self.blocks;
        for (k, stage) in qp.stages().iter().enumerate() {
            let x = &self.state_step[k * nx..(k + 1) * nx];
            let rx = &mut self.refine_state[k * nx..(k + 1) * nx];
            rx.copy_from_slice(&b.q_vector[k * nx..(k + 1) * nx]);
            add_matrix_vector(rx, 1.0, &b.q[k * nxx..(k + 1) * nxx], x);
            if k > 0 {
                for (r, p) in rx
                    .iter_mut()
                    .zip(&self.multiplier_step[(k - 1) * nx..k * nx])
                {
                    *r -= p;
                }
            } else {
                rx.fill(0.0);
            }
            if k == n {
                continue;
            }
            let u = &self.input_step[k * nu..(k + 1) * nu];
            let pi = &self.multiplier_step[k * nx..(k + 1) * nx];
            let s = &b.s[k * nux..(k + 1) * nux];
            if k > 0 {
                add_transpose_vector(rx, 1.0, s, u);
                add_transpose_vector(rx, 1.0, &stage.a_matrix, pi);
            }
            let ru = &mut self.refine_input[k * nu..(k + 1) * nu];
            ru.copy_from_slice(&b.r_vector[k * nu..(k + 1) * nu]);
            add_matrix_vector(ru, 1.0, &b.r[k * nuu..(k + 1) * nuu], u);
            add_matrix_vector(ru, 1.0, s, x);
            add_transpose_vector(ru, 1.0, &stage.b_matrix, pi);
            let rd = &mut self.refine_gap[k * nx..(k + 1) * nx];
            rd.copy_from_slice(&self.dynamics_residual[k * nx..(k + 1) * nx]);
            add_matrix_vector(rd, 1.0, &stage.a_matrix, x);
            add_matrix_vector(rd, 1.0, &stage.b_matrix, u);
            for (r, next) in rd
                .iter_mut()
                .zip(&self.state_step[(k + 1) * nx..(k + 2) * nx])
            {
                *r -= next;
            }
        }
        std::mem::swap(&mut self.blocks.r_vector, &mut self.refine_input);
        std::mem::swap(&mut self.blocks.q_vector, &mut self.refine_state);
        self.riccati.solve(
            qp.stages(),
            &self.blocks,
            &self.refine_gap,
            &mut self.correction_state,
            &mut self.correction_input,
            &mut self.correction_multiplier,
        );
        std::mem::swap(&mut self.blocks.r_vector, &mut self.refine_input);
        std::mem::swap(&mut self.blocks.q_vector, &mut self.refine_state);
        for (step, c) in [
            (&mut self.state_step, &self.correction_state),
            (&mut self.input_step, &self.correction_input),
            (&mut self.multiplier_step, &self.correction_multiplier),
        ] {
            for (s, c) in step.iter_mut().zip(c.iter()) {
                *s += c;
            }
        }
    }

    fn write_solution(&self, solution: &mut OcpQpSolution) {
        solution.states.copy_from_slice(&self.states);
        solution.inputs.copy_from_slice(&self.inputs);
        solution
            .dynamics_multipliers
            .copy_from_slice(&self.multipliers);
        solution.input_bound_multipliers.fill(0.0);
        solution.state_bound_multipliers.fill(0.0);
        solution.row_multipliers.fill(0.0);
        let (nx, nu) = match &self.sized_for {
            Some(d) => (d.state, d.input),
            None => return,
        };
        for (side, lambda) in self.sides.sides.iter().zip(&self.dual) {
            let value = -side.sign * lambda;
            match side.target {
                SideTarget::Input(i) => {
                    solution.input_bound_multipliers[side.stage * nu + i] += value
                }
                SideTarget::State(i) => {
                    solution.state_bound_multipliers[side.stage * nx + i] += value
                }
                SideTarget::Row(i) => {
                    solution.row_multipliers[self.sides.row_offset[side.stage] + i] += value
                }
            }
        }
    }
}

/// The magnitudes the residuals are measured against: `max(1, ·)` of the cost's linear terms,
/// the gaps, the finite sides, and the largest diagonal entry of the QP's `Q_k` and `R_k`.
struct Scales {
    cost: f64,
    dynamics: f64,
    bounds: f64,
    diagonal: f64,
}

impl Scales {
    fn of(qp: &OcpQp) -> Self {
        let mut scales = Self {
            cost: 1.0,
            dynamics: 1.0,
            bounds: 1.0,
            diagonal: 1.0,
        };
        let finite = |v: &[f64]| {
            v.iter()
                .filter(|x| x.is_finite())
                .fold(0.0_f64, |m, x| m.max(x.abs()))
        };
        for stage in qp.stages() {
            scales.cost = scales
                .cost
                .max(norm_inf(&stage.q_vector))
                .max(norm_inf(&stage.r_vector));
            scales.dynamics = scales.dynamics.max(norm_inf(&stage.gap));
            for side in [
                &stage.u_lower,
                &stage.u_upper,
                &stage.x_lower,
                &stage.x_upper,
                &stage.g_lower,
                &stage.g_upper,
            ] {
                scales.bounds = scales.bounds.max(finite(side));
            }
            let (nx, nu) = (stage.q_vector.len(), stage.r_vector.len());
            for i in 0..nx {
                scales.diagonal = scales.diagonal.max(stage.q_matrix[i * nx + i].abs());
            }
            for i in 0..nu {
                scales.diagonal = scales.diagonal.max(stage.r_matrix[i * nu + i].abs());
            }
        }
        scales
    }
}
