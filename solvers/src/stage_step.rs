//! The SQP step of a problem with a [`StageStructure`]: its stage model factored by the Riccati
//! recursion, used when the unconstrained minimiser of the QP subproblem is feasible.

use mpc_core::{Constraints, Problem, StageModel};

use crate::riccati::Riccati;
use crate::vectors::{diagonal_norm_inf, norm_inf};
use crate::violation_cache::ViolationCache;
use crate::CurvatureSettings;

/// The stage model of the current iterate and its Riccati factorisation.
///
/// # Allocation
/// [`StageStep::prepare`] allocates when the stage layout changes; nothing else does.
pub(crate) struct StageStep {
    /// Boxed, as the Riccati factors, so that the variants of `AnySolver` have similar sizes.
    model: Option<Box<StageModel>>,
    /// Boxed so that the variants of `AnySolver` have similar sizes.
    riccati: Box<Riccati>,
    active: bool,
    /// Whether the step is off for the rest of this solve (a Riccati step was infeasible).
    suspended: bool,
    /// Whether the Riccati factors hold a successful factorisation of this solve.
    factored: bool,
}

impl StageStep {
    /// No model; inactive.
    pub(crate) fn new() -> Self {
        Self {
            model: None,
            riccati: Box::new(Riccati::new()),
            active: false,
            suspended: false,
            factored: false,
        }
    }

    /// Deactivates the step (before a solve has prepared it).
    pub(crate) fn reset(&mut self) {
        self.active = false;
        self.suspended = false;
        self.factored = false;
    }

    /// Turns the step off for the rest of the solve: once the unconstrained minimiser has left
    /// the feasible set, the constraints are active and the dense QP decides the remaining steps,
    /// so evaluating the stage model as well would only cost time.
    pub(crate) fn suspend(&mut self) {
        self.suspended = true;
        self.factored = false;
    }

    /// Activates the step for `problem` when `enabled` and the problem offers a stage structure
    /// whose layout has states and inputs and matches its dimension and whose `A` (nx × nx) and
    /// `B` (nx × nu) have the layout's sizes (or which is time-varying: its model then carries
    /// `A_k`, `B_k`), and sizes the model.
    pub(crate) fn prepare<P: Problem>(&mut self, problem: &P, enabled: bool) {
        self.active = false;
        self.suspended = false;
        self.factored = false;
        let Some(stages) = problem.stage_structure().filter(|_| enabled) else {
            return;
        };
        let layout = stages.stage_layout();
        let (nx, nu) = (layout.state_dimension, layout.input_dimension);
        let time_varying = stages.time_varying();
        let constant_sizes_fit = || {
            let (a, b) = (stages.state_transition(), stages.input_matrix());
            (a.rows(), a.cols(), b.rows(), b.cols()) == (nx, nx, nx, nu)
        };
        if nx == 0
            || nu == 0
            || layout.stages * nu != problem.dimension()
            || !(time_varying || constant_sizes_fit())
        {
            return;
        }
        let fits = self
            .model
            .as_ref()
            .is_some_and(|m| m.layout() == layout && m.has_dynamics() == time_varying);
        if !fits {
            self.model = Some(Box::new(if time_varying {
                StageModel::with_dynamics(layout)
            } else {
                StageModel::new(layout)
            }));
        }
        self.active = true;
    }

    /// Whether the last [`StageStep::prepare`] activated the step and it is not suspended.
    pub(crate) fn is_active(&self) -> bool {
        self.active && !self.suspended
    }

    /// Whether the last [`StageStep::prepare`] activated the step (suspended since or not).
    pub(crate) fn was_prepared(&self) -> bool {
        self.active
    }

    /// Evaluates `f(µ)` (returned), `∇f(µ)` into `gradient` and the stage model. Call only when
    /// active.
    pub(crate) fn evaluate<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        match (problem.stage_structure(), self.model.as_mut()) {
            (Some(stages), Some(model)) => {
                stages.cost_gradient_stage_model(workspace, mu, gradient, model)
            }
            _ => f64::NAN,
        }
    }

    /// The stage model of the last [`StageStep::evaluate`] (`None` before a problem with a stage
    /// structure was prepared).
    pub(crate) fn model(&self) -> Option<&StageModel> {
        self.model.as_deref()
    }

    /// The shift `δ = semidefinite_shift · (largest diagonal entry of the Q_k and R_k, 1 if 0)`
    /// added to the stage model's curvature (0 without a model).
    pub(crate) fn shift(&self, settings: &CurvatureSettings) -> f64 {
        let Some(model) = self.model.as_ref() else {
            return 0.0;
        };
        let layout = model.layout();
        let (nx, nu) = (layout.state_dimension, layout.input_dimension);
        let mut scale = 0.0_f64;
        for k in 0..=layout.stages {
            let q = model.state_hessian(k);
            scale = scale.max(diagonal_norm_inf(q, nx));
            if k < layout.stages {
                scale = scale.max(diagonal_norm_inf(model.input_hessian(k), nu));
            }
        }
        settings.semidefinite_shift * crate::curvature_model::relative_scale(scale)
    }

    /// The minimiser `d = −(H + δI)⁻¹ g` of the QP without its constraints, into `step`, with
    /// `δ` of [`StageStep::shift`] and the
    /// settings' semidefinite pivot tolerance for the stage blocks (the stage model is
    /// Gauss-Newton). Returns `false` when the factorisation
    /// fails.
    pub(crate) fn unconstrained_step<P: Problem>(
        &mut self,
        problem: &P,
        settings: &CurvatureSettings,
        gradient: &[f64],
        step: &mut [f64],
    ) -> bool {
        let shift = self.shift(settings);
        let (Some(stages), Some(model)) = (problem.stage_structure(), self.model.as_ref()) else {
            return false;
        };
        self.factored = self
            .riccati
            .set_pivot_tolerance(settings.semidefinite_pivot_tolerance())
            .is_ok()
            && self.riccati.factor(
                stages.state_transition(),
                stages.input_matrix(),
                model,
                shift,
            );
        self.reused_step(gradient, step)
    }

    /// The step `d = −(H_prev + δI)⁻¹ g` with the factors of the last successful
    /// [`StageStep::unconstrained_step`] of this solve (whose stage model may be older than `g`),
    /// into `step`. Returns `false` when there are none or the step is not finite.
    pub(crate) fn reused_step(&mut self, gradient: &[f64], step: &mut [f64]) -> bool {
        if !self.factored {
            return false;
        }
        self.riccati.solve(gradient, step);
        step.iter().all(|d| d.is_finite())
    }
}

/// Whether `µ + d` (written into `trial`) satisfies every constraint of `set` to
/// `tolerance · (1 + ‖µ + d‖∞)`: then the unconstrained minimiser is the QP's solution. The
/// violation at `µ + d` is recorded in `violations`.
pub(crate) fn step_is_feasible(
    set: &Constraints,
    mu: &[f64],
    step: &[f64],
    trial: &mut [f64],
    tolerance: f64,
    violations: &mut ViolationCache,
) -> bool {
    for ((t, m), d) in trial.iter_mut().zip(mu).zip(step) {
        *t = m + d;
    }
    let violation = set.max_violation(trial);
    violations.record(trial, violation);
    violation <= tolerance * (1.0 + norm_inf(trial))
}
