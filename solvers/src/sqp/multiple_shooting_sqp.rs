//! SQP in multiple-shooting form on an [`OcpModel`]: states and inputs are the variables, the
//! dynamics are equality rows, and every subproblem is an [`OcpQp`] solved by the Riccati
//! interior point.

use mpc_core::ocp::{OcpDimensions, OcpModel, StageJacobians};
use mpc_core::{CoreError, DenseMatrix, SolveStatus, SolverSettings};

use super::ocp_sqp_report::OcpSqpReport;
use crate::qp::ocp::{
    OcpQp, OcpQpDimensions, OcpQpIpm, OcpQpIpmSettings, OcpQpSolution, OcpQpStatus,
};
use crate::vectors::norm_inf;

/// The Armijo constant and the shortest step of the merit line search.
const ARMIJO: f64 = 1e-4;
const SHORTEST_STEP: f64 = 1e-8;

/// Gauss-Newton SQP in multiple-shooting form (acados' SQP with HPIPM, in spirit):
///
/// - the variables are `u_0 … u_{N−1}` and `x_1 … x_N`; x_0 is the measurement;
/// - each iteration linearises every stage (dynamics `A_k`, `B_k` and the shooting gap
///   `f(x_k, u_k) − x_{k+1}`, the Gauss-Newton blocks `JᵀJ`, `Jᵀr` of the residuals, the path rows
///   `h_k` and the bounds) into an [`OcpQp`] and solves it with [`OcpQpIpm`]: the cost of an
///   iteration is O(N), and no matrix of the horizon's size is formed;
/// - the step is globalised by a backtracking line search on the ℓ1 merit
///   `f + ν (‖gaps‖₁ + Σ violations)`, `ν` at least 1.1 times the largest QP multiplier (as
///   acados' merit backtracking; no second-order correction yet, so the Maratos effect can stall
///   it near an optimum with an active nonlinear row, see [`SolveStatus::Stalled`]);
/// - a path row of stage 0 that does not depend on u_0 (at the iterate) cannot be changed by the
///   controller (x_0 is measured): it is left out of the QP, the merit and the reported
///   infeasibility.
///
/// The state guess is kept between solves ([`MultipleShootingSqp::shift`] moves it one stage on
/// for the next cycle): the gaps let the iterate leave the rollout of a poor input guess (zero
/// inputs on the book's `ToGoal` converge within 40 iterations at N = 25 … 100).
///
/// # Allocation
/// [`MultipleShootingSqp::new`] allocates; a solve allocates nothing.
pub struct MultipleShootingSqp<M: OcpModel> {
    dimensions: OcpDimensions,
    workspace: M::Workspace,
    qp: OcpQp,
    ipm: OcpQpIpm,
    step: OcpQpSolution,
    /// The iterate: x_0 … x_N, u_0 … u_{N−1}; and the line search's trial point.
    states: Vec<f64>,
    inputs: Vec<f64>,
    trial_states: Vec<f64>,
    trial_inputs: Vec<f64>,
    /// Stage scratch: residuals and their Jacobians, the next state and the dynamics Jacobians,
    /// the path rows and their Jacobians.
    residuals: Vec<f64>,
    residual_state: DenseMatrix,
    residual_input: DenseMatrix,
    terminal_jacobian: DenseMatrix,
    /// The terminal stage's input Jacobian: no columns.
    no_input: DenseMatrix,
    next: Vec<f64>,
    dynamics_state: DenseMatrix,
    dynamics_input: DenseMatrix,
    rows: Vec<f64>,
    row_state: DenseMatrix,
    row_input: DenseMatrix,
    /// Per path row: whether stage 0's row is left out (it does not depend on u_0).
    fixed_rows: Vec<bool>,
    /// The cost and violation at the linearisation [`MultipleShootingSqp::prepare`] filled the
    /// QP at, until a feedback uses it.
    prepared: Option<(f64, f64)>,
    penalty: f64,
}

impl<M: OcpModel> MultipleShootingSqp<M> {
    /// A solver sized for `model`, with zero as the input and state guess (replace it by
    /// [`MultipleShootingSqp::set_guess`]).
    pub fn new(model: &M) -> Result<Self, CoreError> {
        let d = model.dimensions();
        check_model(model, &d)?;
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let qp_dimensions = OcpQpDimensions::uniform(n, nx, nu, d.path_constraints, 0);
        let qp = OcpQp::new(qp_dimensions.clone())?;
        let mut ipm = OcpQpIpm::new(OcpQpIpmSettings {
            warm_start: true,
            ..OcpQpIpmSettings::default()
        })?;
        ipm.resize(&qp);
        let residual_rows = d.stage_residuals.max(d.terminal_residuals);
        Ok(Self {
            dimensions: d,
            workspace: model.workspace(),
            step: OcpQpSolution::new(&qp_dimensions),
            qp,
            ipm,
            states: vec![0.0; (n + 1) * nx],
            inputs: vec![0.0; n * nu],
            trial_states: vec![0.0; (n + 1) * nx],
            trial_inputs: vec![0.0; n * nu],
            residuals: vec![0.0; residual_rows],
            residual_state: DenseMatrix::zeros(d.stage_residuals, nx),
            residual_input: DenseMatrix::zeros(d.stage_residuals, nu),
            terminal_jacobian: DenseMatrix::zeros(d.terminal_residuals, nx),
            no_input: DenseMatrix::zeros(d.terminal_residuals, 0),
            next: vec![0.0; nx],
            dynamics_state: DenseMatrix::zeros(nx, nx),
            dynamics_input: DenseMatrix::zeros(nx, nu),
            rows: vec![0.0; d.path_constraints],
            row_state: DenseMatrix::zeros(d.path_constraints, nx),
            row_input: DenseMatrix::zeros(d.path_constraints, nu),
            fixed_rows: vec![false; d.path_constraints],
            prepared: None,
            penalty: 0.0,
        })
    }

    /// The QP solver's settings (the interior point's tolerances and limits).
    pub fn qp_settings(&self) -> &OcpQpIpmSettings {
        self.ipm.settings()
    }

    /// Replaces the QP solver's settings (checked).
    pub fn set_qp_settings(&mut self, settings: OcpQpIpmSettings) -> Result<(), CoreError> {
        self.ipm.set_settings(settings)
    }

    /// The states x_0 … x_N of the iterate ((N + 1) · nx entries).
    pub fn states(&self) -> &[f64] {
        &self.states
    }

    /// The inputs u_0 … u_{N−1} of the iterate (N · nu entries).
    pub fn inputs(&self) -> &[f64] {
        &self.inputs
    }

    /// Sets the initial guess: `inputs` (N · nu) and, when given, `states` (x_0 … x_N,
    /// (N + 1) · nx; x_0 is replaced by the measurement at the solve). Without states every
    /// state is guessed equal to the current x_0 (the gaps then carry the dynamics).
    pub fn set_guess(&mut self, inputs: &[f64], states: Option<&[f64]>) -> Result<(), CoreError> {
        check("input guess", inputs, self.inputs.len())?;
        if let Some(states) = states {
            check("state guess", states, self.states.len())?;
            self.states.copy_from_slice(states);
        } else {
            let nx = self.dimensions.state;
            let (first, rest) = self.states.split_at_mut(nx);
            for chunk in rest.chunks_mut(nx) {
                chunk.copy_from_slice(first);
            }
        }
        self.inputs.copy_from_slice(inputs);
        Ok(())
    }

    /// Refuses a model of other dimensions than the solver was built for, or with bad bounds.
    fn check_same_model(&self, model: &M) -> Result<(), CoreError> {
        if model.dimensions() != self.dimensions {
            return Err(CoreError::InvalidSetting {
                field: "OCP dimensions",
                reason: format!(
                    "the solver was built for {:?}, the model has {:?}",
                    self.dimensions,
                    model.dimensions()
                ),
            });
        }
        check_model(model, &self.dimensions)
    }

    /// Moves the iterate one stage on for the next control cycle: x_k ← x_{k+1}, u_k ← u_{k+1},
    /// the last stage repeated.
    pub fn shift(&mut self) {
        let (nx, nu) = (self.dimensions.state, self.dimensions.input);
        self.states.copy_within(nx.., 0);
        let s = self.states.len();
        self.states.copy_within(s - 2 * nx..s - nx, s - nx);
        self.inputs.copy_within(nu.., 0);
        let i = self.inputs.len();
        self.inputs.copy_within(i - 2 * nu..i - nu, i - nu);
    }

    /// Solves the OCP from the measured `initial_state`, starting at the current iterate.
    ///
    /// Errors only on set-up mistakes (a state of the wrong length or not finite, settings out
    /// of range, a model of other dimensions than the solver was built for, bounds or sides of
    /// the wrong length, NaN or empty); how the solve ended is the report's status (a model
    /// that returns NaN or ∞ ends it as [`SolveStatus::NumericalFailure`]).
    pub fn solve(
        &mut self,
        model: &M,
        initial_state: &[f64],
        settings: &SolverSettings,
    ) -> Result<OcpSqpReport, CoreError> {
        settings.validate()?;
        self.check_same_model(model)?;
        let nx = self.dimensions.state;
        check("initial state", initial_state, nx)?;
        self.states[..nx].copy_from_slice(initial_state);
        self.prepared = None;
        let started = std::time::Instant::now();
        let mut report = OcpSqpReport {
            status: SolveStatus::IterationLimit,
            iterations: 0,
            qp_iterations: 0,
            cost: 0.0,
            infeasibility: 0.0,
            stationarity: f64::INFINITY,
        };
        let mut gradient_scale = None;
        loop {
            let (cost, infeasibility, gradient) = self.linearise(model);
            report.cost = cost;
            report.infeasibility = infeasibility;
            if !cost.is_finite() || !infeasibility.is_finite() {
                report.status = SolveStatus::NumericalFailure;
                return Ok(report);
            }
            let scale = *gradient_scale.get_or_insert(gradient.max(1.0));
            // The QP refuses only what the model wrote: NaN or ∞ in a Jacobian.
            let Ok(qp) = self.ipm.solve(&self.qp, &mut self.step) else {
                report.status = SolveStatus::NumericalFailure;
                return Ok(report);
            };
            report.qp_iterations += qp.iterations;
            if let Some(status) = unusable(qp.status) {
                report.status = status;
                return Ok(report);
            }
            report.stationarity = self.curvature_step_norm() / scale;
            let step = self.step_norm();
            // `−H d` is the stationarity only for a QP solved to its tolerance.
            let exact = qp.status != OcpQpStatus::IterationLimit;
            if exact
                && infeasibility <= settings.constraint_tolerance
                && (report.stationarity <= settings.tolerance || step <= settings.step_tolerance)
            {
                report.status = SolveStatus::Converged;
                return Ok(report);
            }
            if report.iterations >= settings.max_iterations {
                report.status = SolveStatus::IterationLimit;
                return Ok(report);
            }
            if settings
                .time_limit
                .is_some_and(|limit| started.elapsed() >= limit)
            {
                report.status = SolveStatus::TimeLimit;
                return Ok(report);
            }
            report.iterations += 1;
            if !self.line_search(model, cost) {
                report.status = SolveStatus::Stalled;
                return Ok(report);
            }
        }
    }

    /// The preparation phase of a real-time iteration (Diehl's RTI, acados' `SQP_RTI` phase 1):
    /// linearises every stage at the current iterate (after [`MultipleShootingSqp::shift`], with
    /// x_0 the state the last feedback expected) and fills the QP, without a measurement. Returns
    /// the cost at the iterate.
    pub fn prepare(&mut self, model: &M) -> Result<f64, CoreError> {
        self.check_same_model(model)?;
        let (cost, infeasibility, _) = self.linearise(model);
        self.prepared =
            (cost.is_finite() && infeasibility.is_finite()).then_some((cost, infeasibility));
        Ok(cost)
    }

    /// The feedback phase of a real-time iteration: one QP at the prepared linearisation with
    /// the measured `initial_state` (its difference from the prepared x_0 enters as the QP's
    /// fixed δx_0), and the full step taken. The QP is the whole Riccati interior point, as an
    /// RTI feedback with HPIPM is. The report gives the cost and violation at the linearisation,
    /// one iteration, and `IterationLimit` (one iteration is the budget). Without a preceding
    /// [`MultipleShootingSqp::prepare`] (or after one that met a non-finite value, or a
    /// [`MultipleShootingSqp::solve`] since) the report is a `NumericalFailure` and nothing
    /// moves.
    pub fn feedback(&mut self, initial_state: &[f64]) -> Result<OcpSqpReport, CoreError> {
        let nx = self.dimensions.state;
        check("initial state", initial_state, nx)?;
        let mut report = OcpSqpReport {
            status: SolveStatus::NumericalFailure,
            iterations: 0,
            qp_iterations: 0,
            cost: f64::NAN,
            infeasibility: f64::NAN,
            stationarity: f64::NAN,
        };
        let Some((cost, infeasibility)) = self.prepared.take() else {
            return Ok(report);
        };
        (report.cost, report.infeasibility) = (cost, infeasibility);
        for (d, (measured, prepared)) in self
            .qp
            .initial_state_mut()
            .iter_mut()
            .zip(initial_state.iter().zip(&self.states[..nx]))
        {
            *d = measured - prepared;
        }
        let solved = self.ipm.solve(&self.qp, &mut self.step);
        self.qp.initial_state_mut().fill(0.0);
        let Ok(qp) = solved else {
            return Ok(report);
        };
        report.qp_iterations = qp.iterations;
        if let Some(status) = unusable(qp.status) {
            report.status = status;
            return Ok(report);
        }
        for (x, dx) in self.states.iter_mut().zip(&self.step.states) {
            *x += dx;
        }
        for (u, du) in self.inputs.iter_mut().zip(&self.step.inputs) {
            *u += du;
        }
        self.states[..nx].copy_from_slice(initial_state);
        report.iterations = 1;
        report.status = SolveStatus::IterationLimit;
        Ok(report)
    }

    /// Evaluates every stage at the iterate with its Jacobians and fills the QP; returns the cost,
    /// the largest violation and `‖∇f‖∞`.
    fn linearise(&mut self, model: &M) -> (f64, f64, f64) {
        let d = self.dimensions;
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let (u_lo, u_hi) = model.input_bounds();
        let (x_lo, x_hi) = model.state_bounds();
        let (h_lo, h_hi) = model.path_bounds();
        let mut cost = 0.0;
        let mut violation: f64 = 0.0;
        let mut gradient: f64 = 0.0;
        for k in 0..=n {
            let x = &self.states[k * nx..(k + 1) * nx];
            let stage = self.qp.stage_mut(k);
            if k < n {
                let u = &self.inputs[k * nu..(k + 1) * nu];
                let r = &mut self.residuals[..d.stage_residuals];
                model.stage_residuals(
                    &mut self.workspace,
                    k,
                    x,
                    u,
                    r,
                    Some(StageJacobians {
                        state: &mut self.residual_state,
                        input: &mut self.residual_input,
                    }),
                );
                cost += 0.5 * r.iter().map(|v| v * v).sum::<f64>();
                gauss_newton(&self.residual_state, &self.residual_input, r, stage);
                model.dynamics(
                    &mut self.workspace,
                    k,
                    x,
                    u,
                    &mut self.next,
                    Some(StageJacobians {
                        state: &mut self.dynamics_state,
                        input: &mut self.dynamics_input,
                    }),
                );
                stage
                    .a_matrix
                    .copy_from_slice(self.dynamics_state.as_slice());
                stage
                    .b_matrix
                    .copy_from_slice(self.dynamics_input.as_slice());
                let following = &self.states[(k + 1) * nx..(k + 2) * nx];
                for ((g, f), x_next) in stage.gap.iter_mut().zip(&self.next).zip(following) {
                    *g = f - x_next;
                    violation = violation.max(g.abs());
                }
                for i in 0..nu {
                    stage.u_lower[i] = u_lo[i] - u[i];
                    stage.u_upper[i] = u_hi[i] - u[i];
                    violation = violation.max(stage.u_lower[i]).max(-stage.u_upper[i]);
                }
                if d.path_constraints > 0 {
                    model.path_constraints(
                        &mut self.workspace,
                        k,
                        x,
                        u,
                        &mut self.rows,
                        Some(StageJacobians {
                            state: &mut self.row_state,
                            input: &mut self.row_input,
                        }),
                    );
                    stage.c_matrix.copy_from_slice(self.row_state.as_slice());
                    stage.d_matrix.copy_from_slice(self.row_input.as_slice());
                    for j in 0..d.path_constraints {
                        let (lower, upper) = (h_lo[j] - self.rows[j], h_hi[j] - self.rows[j]);
                        let fixed = k == 0 && (0..nu).all(|c| self.row_input.get(j, c) == 0.0);
                        if k == 0 {
                            self.fixed_rows[j] = fixed;
                        }
                        (stage.g_lower[j], stage.g_upper[j]) = if fixed {
                            (f64::NEG_INFINITY, f64::INFINITY)
                        } else {
                            violation = violation.max(lower).max(-upper);
                            (lower, upper)
                        };
                    }
                }
            } else {
                let r = &mut self.residuals[..d.terminal_residuals];
                model.terminal_residuals(
                    &mut self.workspace,
                    x,
                    r,
                    Some(&mut self.terminal_jacobian),
                );
                cost += 0.5 * r.iter().map(|v| v * v).sum::<f64>();
                gauss_newton(&self.terminal_jacobian, &self.no_input, r, stage);
            }
            if k > 0 && !x_lo.is_empty() {
                for i in 0..nx {
                    stage.x_lower[i] = x_lo[i] - x[i];
                    stage.x_upper[i] = x_hi[i] - x[i];
                    violation = violation.max(stage.x_lower[i]).max(-stage.x_upper[i]);
                }
            }
            gradient = gradient
                .max(norm_inf(&stage.q_vector))
                .max(norm_inf(&stage.r_vector));
        }
        (cost, violation.max(0.0), gradient)
    }

    /// `‖H d‖∞` of the QP step: with the QP's multipliers the NLP's stationarity residual is
    /// `−H d` exactly.
    fn curvature_step_norm(&self) -> f64 {
        let d = self.dimensions;
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let mut largest: f64 = 0.0;
        for k in 0..=n {
            let stage = self.qp.stage(k);
            let dx = self.step.state(k);
            for i in 0..nx {
                let mut value: f64 = (0..nx).map(|j| stage.q_matrix[j * nx + i] * dx[j]).sum();
                if k < n {
                    let du = self.step.input(k);
                    value += (0..nu)
                        .map(|j| stage.s_matrix[i * nu + j] * du[j])
                        .sum::<f64>();
                }
                if k > 0 {
                    largest = largest.max(value.abs());
                }
            }
            if k < n {
                let du = self.step.input(k);
                for i in 0..nu {
                    let value: f64 = (0..nu)
                        .map(|j| stage.r_matrix[j * nu + i] * du[j])
                        .sum::<f64>()
                        + if k > 0 {
                            (0..nx)
                                .map(|j| stage.s_matrix[j * nu + i] * dx[j])
                                .sum::<f64>()
                        } else {
                            0.0
                        };
                    largest = largest.max(value.abs());
                }
            }
        }
        largest
    }

    /// `‖d‖∞` of the QP step, relative to `1 + ‖z‖∞`.
    fn step_norm(&self) -> f64 {
        let nx = self.dimensions.state;
        let step = norm_inf(&self.step.states[nx..]).max(norm_inf(&self.step.inputs));
        let size = norm_inf(&self.states[nx..]).max(norm_inf(&self.inputs));
        step / (1.0 + size)
    }

    /// Backtracks along the QP step on the ℓ1 merit; returns `false` when no step of length at
    /// least [`SHORTEST_STEP`] decreases it enough.
    fn line_search(&mut self, model: &M, cost: f64) -> bool {
        let multipliers = norm_inf(&self.step.dynamics_multipliers)
            .max(norm_inf(&self.step.input_bound_multipliers))
            .max(norm_inf(&self.step.state_bound_multipliers))
            .max(norm_inf(&self.step.row_multipliers));
        self.penalty = self.penalty.max(1.1 * multipliers);
        let violation = self.violation_sum(model, false);
        let merit = cost + self.penalty * violation;
        // Directional derivative of the merit along a step that satisfies the linearised rows.
        let slope = self.gradient_dot_step() - self.penalty * violation;
        let mut alpha = 1.0;
        while alpha >= SHORTEST_STEP {
            for (t, (x, dx)) in self
                .trial_states
                .iter_mut()
                .zip(self.states.iter().zip(&self.step.states))
            {
                *t = x + alpha * dx;
            }
            for (t, (u, du)) in self
                .trial_inputs
                .iter_mut()
                .zip(self.inputs.iter().zip(&self.step.inputs))
            {
                *t = u + alpha * du;
            }
            // The merit is a sum of N terms: a decrease below its rounding cannot be seen.
            let bar = merit + ARMIJO * alpha * slope.min(0.0) + 16.0 * f64::EPSILON * merit.abs();
            if self.trial_merit(model) <= bar {
                std::mem::swap(&mut self.states, &mut self.trial_states);
                std::mem::swap(&mut self.inputs, &mut self.trial_inputs);
                return true;
            }
            alpha *= 0.5;
        }
        false
    }

    /// The ℓ1 merit at the trial point (NaN and ∞ become ∞).
    fn trial_merit(&mut self, model: &M) -> f64 {
        let merit = self.trial_cost(model) + self.penalty * self.violation_sum(model, true);
        if merit.is_nan() {
            f64::INFINITY
        } else {
            merit
        }
    }

    /// `∇fᵀd = Σ q_kᵀδx_k + r_kᵀδu_k` (the Gauss-Newton gradient `Jᵀr` held by the QP).
    fn gradient_dot_step(&self) -> f64 {
        let n = self.dimensions.horizon;
        (0..=n)
            .map(|k| {
                let stage = self.qp.stage(k);
                let states: f64 = stage
                    .q_vector
                    .iter()
                    .zip(self.step.state(k))
                    .map(|(a, b)| a * b)
                    .sum();
                let inputs: f64 = if k < n {
                    stage
                        .r_vector
                        .iter()
                        .zip(self.step.input(k))
                        .map(|(a, b)| a * b)
                        .sum()
                } else {
                    0.0
                };
                if k > 0 {
                    states + inputs
                } else {
                    inputs
                }
            })
            .sum()
    }

    /// The cost at the trial point.
    fn trial_cost(&mut self, model: &M) -> f64 {
        let d = self.dimensions;
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let mut cost = 0.0;
        for k in 0..n {
            let r = &mut self.residuals[..d.stage_residuals];
            model.stage_residuals(
                &mut self.workspace,
                k,
                &self.trial_states[k * nx..(k + 1) * nx],
                &self.trial_inputs[k * nu..(k + 1) * nu],
                r,
                None,
            );
            cost += 0.5 * r.iter().map(|v| v * v).sum::<f64>();
        }
        let r = &mut self.residuals[..d.terminal_residuals];
        model.terminal_residuals(&mut self.workspace, &self.trial_states[n * nx..], r, None);
        cost + 0.5 * r.iter().map(|v| v * v).sum::<f64>()
    }

    /// `Σ‖gaps‖₁ + Σ` path row and bound violations at the iterate or the trial point (the
    /// stage-0 rows left out of the QP left out here too).
    fn violation_sum(&mut self, model: &M, trial: bool) -> f64 {
        let d = self.dimensions;
        let (n, nx, nu) = (d.horizon, d.state, d.input);
        let (states, inputs) = if trial {
            (&self.trial_states, &self.trial_inputs)
        } else {
            (&self.states, &self.inputs)
        };
        let (u_lo, u_hi) = model.input_bounds();
        let (x_lo, x_hi) = model.state_bounds();
        let (h_lo, h_hi) = model.path_bounds();
        let outside = |v: f64, lo: f64, hi: f64| (lo - v).max(0.0) + (v - hi).max(0.0);
        let mut sum = 0.0;
        for k in 0..n {
            let x = &states[k * nx..(k + 1) * nx];
            let u = &inputs[k * nu..(k + 1) * nu];
            model.dynamics(&mut self.workspace, k, x, u, &mut self.next, None);
            sum += self
                .next
                .iter()
                .zip(&states[(k + 1) * nx..(k + 2) * nx])
                .map(|(f, x)| (f - x).abs())
                .sum::<f64>();
            sum += u
                .iter()
                .enumerate()
                .map(|(i, v)| outside(*v, u_lo[i], u_hi[i]))
                .sum::<f64>();
            if d.path_constraints > 0 {
                model.path_constraints(&mut self.workspace, k, x, u, &mut self.rows, None);
                sum += self
                    .rows
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| k > 0 || !self.fixed_rows[*j])
                    .map(|(j, v)| outside(*v, h_lo[j], h_hi[j]))
                    .sum::<f64>();
            }
        }
        if !x_lo.is_empty() {
            for k in 1..=n {
                let x = &states[k * nx..(k + 1) * nx];
                sum += x
                    .iter()
                    .enumerate()
                    .map(|(i, v)| outside(*v, x_lo[i], x_hi[i]))
                    .sum::<f64>();
            }
        }
        sum
    }
}

/// The Gauss-Newton blocks of one stage: `Q = JₓᵀJₓ`, `S = JᵤᵀJₓ`, `R = JᵤᵀJᵤ`, `q = Jₓᵀr`,
/// `r = Jᵤᵀr` (the terminal stage: `Jᵤ` without columns).
fn gauss_newton(jx: &DenseMatrix, ju: &DenseMatrix, r: &[f64], stage: &mut crate::OcpQpStage) {
    let (nx, nu, rows) = (jx.cols(), ju.cols(), r.len());
    for c in 0..nx {
        for i in 0..nx {
            stage.q_matrix[c * nx + i] = (0..rows).map(|l| jx.get(l, i) * jx.get(l, c)).sum();
        }
        stage.q_vector[c] = (0..rows).map(|l| jx.get(l, c) * r[l]).sum();
        for i in 0..nu {
            stage.s_matrix[c * nu + i] = (0..rows).map(|l| ju.get(l, i) * jx.get(l, c)).sum();
        }
    }
    for c in 0..nu {
        for i in 0..nu {
            stage.r_matrix[c * nu + i] = (0..rows).map(|l| ju.get(l, i) * ju.get(l, c)).sum();
        }
        stage.r_vector[c] = (0..rows).map(|l| ju.get(l, c) * r[l]).sum();
    }
}

/// The SQP status for a QP whose step cannot be used (`None`: solved, at its accuracy limit,
/// or at its iteration limit — a step all the same): an infeasible QP makes the NLP locally
/// infeasible, anything else is a numerical failure.
fn unusable(status: OcpQpStatus) -> Option<SolveStatus> {
    match status {
        OcpQpStatus::Solved | OcpQpStatus::AccuracyLimit | OcpQpStatus::IterationLimit => None,
        OcpQpStatus::Infeasible => Some(SolveStatus::LocallyInfeasible),
        OcpQpStatus::NotConvex { .. } | OcpQpStatus::NumericalFailure => {
            Some(SolveStatus::NumericalFailure)
        }
    }
}

/// Checks the model's bounds and sides: lengths, no NaN, lower ≤ upper (state bounds may be
/// empty: none).
fn check_model<M: OcpModel>(model: &M, d: &OcpDimensions) -> Result<(), CoreError> {
    if d.horizon == 0 || d.state == 0 || d.input == 0 {
        return Err(CoreError::InvalidSetting {
            field: "OCP dimensions",
            reason: format!("horizon, state and input must be positive, got {d:?}"),
        });
    }
    let (u_lo, u_hi) = model.input_bounds();
    check_sides("input bounds", u_lo, u_hi, d.input)?;
    let (h_lo, h_hi) = model.path_bounds();
    check_sides("path constraint sides", h_lo, h_hi, d.path_constraints)?;
    let (x_lo, x_hi) = model.state_bounds();
    if !(x_lo.is_empty() && x_hi.is_empty()) {
        check_sides("state bounds", x_lo, x_hi, d.state)?;
    }
    Ok(())
}

fn check_sides(
    what: &'static str,
    lower: &[f64],
    upper: &[f64],
    expected: usize,
) -> Result<(), CoreError> {
    for side in [lower, upper] {
        if side.len() != expected {
            return Err(CoreError::DimensionMismatch {
                what,
                expected,
                found: side.len(),
            });
        }
        if let Some(index) = side.iter().position(|v| v.is_nan()) {
            return Err(CoreError::NonFinite {
                what,
                index,
                value: side[index],
            });
        }
    }
    if let Some(index) = lower.iter().zip(upper).position(|(l, u)| l > u) {
        return Err(CoreError::EmptyInterval {
            what,
            index,
            lower: lower[index],
            upper: upper[index],
        });
    }
    Ok(())
}

fn check(what: &'static str, values: &[f64], expected: usize) -> Result<(), CoreError> {
    if values.len() != expected {
        return Err(CoreError::DimensionMismatch {
            what,
            expected,
            found: values.len(),
        });
    }
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(CoreError::NonFinite {
            what,
            index,
            value: values[index],
        });
    }
    Ok(())
}
