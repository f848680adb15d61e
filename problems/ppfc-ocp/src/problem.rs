//! The OCP (14) of the decoupled PPFC as an mpc-core problem.

use std::sync::Arc;

use mpc_core::{
    Constraints, CoreError, CostTerms, Curvature, CurvatureKind, DenseMatrix, DiscreteModes,
    GaussNewton, LinearConstraints, NonlinearConstraints, Problem, Shift, StageLayout, StageModel,
    StageStructure, StateEntry, TermSelection,
};
use mpc_kinematics::{Chain, JointLimits, KinematicsWorkspace};
use nalgebra::Vector3;

use crate::cost_term::{CostTerm, TermMask};
use crate::error::PpfcError;
use crate::position_cache::next_generation;
use crate::prediction::Prediction;
use crate::workspace::{PpfcWorkspace, NONLINEAR_ROWS};
use crate::{DesiredPath, PpfcParameters};

/// The decoupled PPFC's optimal control problem (14): minimise the cost (3) over
/// µ = [u_1; …; u_hp] (joint accelerations, rad/s²) subject to the joint position and velocity
/// limits (14b,c) on the predicted states (linear in µ through (2)) and, optionally, bounds on u
/// from the robot's acceleration limits.
///
/// The segment indices K̂ = (k̂_1 … k̂_hp) are the problem's discrete modes
/// ([`DiscreteModes`]): frozen during a solve, recomputed by Algorithm 1 chained along the
/// horizon (k̂_1 = Alg1(p_1, k0), k̂_i = Alg1(p_i, k̂_{i−1})), so mpc-core's
/// [`mpc_core::ModeLoop`] (Algorithm 2) drives any solver.
///
/// Capabilities: the analytic gradient of Section IV-B (corrected per the errata), named
/// [`CostTerms`] (see [`CostTerm`]), [`GaussNewton`] residuals (the cost is a sum of squares up
/// to the constant −k_a h_p — −k_a (h_p − 1 + w_N) with a terminal weight — since
/// −(nᵀn_d)² = ‖n × n_d‖² − 1 for unit vectors), a
/// structured Gauss-Newton [`Curvature`], and the same Gauss-Newton matrix in stage form
/// ([`StageStructure`]: x_k = [q_k; q̇_k; u_{k−1}], the prediction (1)–(2) as
/// x_{k+1} = A x_k + B u_k) for Riccati solvers.
///
/// Units and frames: SI, robot base frame.
#[derive(Debug, Clone)]
pub struct PpfcProblem {
    chain: Chain,
    path: Arc<DesiredPath>,
    parameters: PpfcParameters,
    prediction: Prediction,
    constraints: Constraints,
    constant_curvature: DenseMatrix,
    state_transition: DenseMatrix,
    input_matrix: DenseMatrix,
    q0: Vec<f64>,
    qdot0: Vec<f64>,
    u0: Vec<f64>,
    k0: usize,
    modes: Vec<usize>,
    desired_speeds: Vec<f64>,
    state_offset: Vec<f64>,
    measurement: KinematicsWorkspace,
    /// Names the data the predicted positions depend on: new on every change
    /// ([`next_generation`]), so a workspace's cached positions are used only for this data.
    generation: u64,
    /// Sides of the tilt-cone rows (`cos α_max` and `+∞`, one per stage), empty when the cone
    /// is off.
    pub(crate) tilt_lower: Vec<f64>,
    pub(crate) tilt_upper: Vec<f64>,
    /// Names of the tilt-cone rows ("tilt cone, step i").
    pub(crate) tilt_names: Vec<String>,
}

impl PpfcProblem {
    /// Sets up the OCP for a robot chain (n ≥ 6 joints, with position and velocity limits), a
    /// desired path and the parameters. The state starts at rest at the middle of the joint
    /// ranges; call [`PpfcProblem::set_state`] before solving.
    ///
    /// # Errors
    /// [`PpfcError::TooFewJoints`], [`PpfcError::TooManyJoints`] (see [`MAX_JOINTS`]),
    /// [`PpfcError::InvalidParameter`] (also for more than [`MAX_VARIABLES`] decision variables).
    pub fn new(
        chain: Chain,
        path: Arc<DesiredPath>,
        parameters: PpfcParameters,
    ) -> Result<Self, PpfcError> {
        parameters.validate()?;
        let n = chain.dof();
        check_joint_count(n)?;
        let hp = parameters.horizon;
        if hp * n > MAX_VARIABLES {
            return Err(PpfcError::InvalidParameter {
                field: "horizon",
                reason: format!(
                    "h_p · n = {hp} · {n} = {} decision variables, more than the {MAX_VARIABLES} \
                     a solve handles within a control cycle: choose h_p ≤ {}",
                    hp * n,
                    MAX_VARIABLES / n
                ),
            });
        }
        let prediction = Prediction {
            horizon: hp,
            dof: n,
            dt: parameters.dt,
        };
        let limits = chain.limits().clone();
        let HorizonBounds {
            lower,
            upper,
            state_lower,
            state_upper,
        } = HorizonBounds::new(&limits, hp, parameters.acceleration_limits);
        let q0: Vec<f64> = limits
            .position_min
            .iter()
            .zip(&limits.position_max)
            .map(|(lo, hi)| mid_range(*lo, *hi))
            .collect();
        let mut state_offset = vec![0.0; 2 * hp * n];
        prediction.free_response(&q0, &vec![0.0; n], &mut state_offset);
        let linear = LinearConstraints::new(
            prediction.state_matrix(),
            state_offset.clone(),
            state_lower,
            state_upper,
        )?;
        let constraints = Constraints::with_bounds(lower, upper)?.with_linear(linear)?;
        let measurement = chain.workspace();
        let mut problem = Self {
            constant_curvature: constant_curvature(&parameters, n),
            state_transition: state_transition(parameters.dt, n),
            input_matrix: input_matrix(parameters.dt, n),
            chain,
            path,
            parameters,
            prediction,
            constraints,
            q0,
            qdot0: vec![0.0; n],
            u0: vec![0.0; n],
            k0: 0,
            modes: vec![0; hp],
            desired_speeds: vec![parameters.desired_speed; hp],
            state_offset,
            measurement,
            generation: next_generation(),
            tilt_lower: parameters
                .tilt_cone_deg
                .map_or(Vec::new(), |a| vec![a.to_radians().cos(); hp]),
            tilt_upper: parameters
                .tilt_cone_deg
                .map_or(Vec::new(), |_| vec![f64::INFINITY; hp]),
            tilt_names: parameters.tilt_cone_deg.map_or(Vec::new(), |_| {
                (1..=hp).map(|i| format!("tilt cone, step {i}")).collect()
            }),
        };
        let (q0, qdot0, u0) = (
            problem.q0.clone(),
            problem.qdot0.clone(),
            problem.u0.clone(),
        );
        problem.set_state(&q0, &qdot0, &u0, 0)?;
        Ok(problem)
    }

    /// Sets the measured state x_0 = [q0; qdot0] (rad, rad/s), the previously applied input u0
    /// (rad/s², data of the OCP, not a decision variable) and the last tracked segment k0.
    /// Updates the free response of the state constraints, the desired speed of every stage
    /// (ramped down before the end of the path) and freezes every mode at k0. No allocation.
    ///
    /// # Errors
    /// [`PpfcError::InvalidState`] for a wrong length or a non-finite entry.
    pub fn set_state(
        &mut self,
        q0: &[f64],
        qdot0: &[f64],
        u0: &[f64],
        k0: usize,
    ) -> Result<(), PpfcError> {
        self.generation = next_generation();
        let n = self.dof();
        for (what, values) in [("q0", q0), ("qdot0", qdot0), ("u0", u0)] {
            if values.len() != n {
                return Err(PpfcError::InvalidState {
                    what,
                    reason: format!("expected {n} entries, found {}", values.len()),
                });
            }
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(PpfcError::InvalidState {
                    what,
                    reason: format!("entry {i} is not finite ({})", values[i]),
                });
            }
        }
        self.q0.copy_from_slice(q0);
        self.qdot0.copy_from_slice(qdot0);
        self.u0.copy_from_slice(u0);
        self.k0 = k0.min(self.path.segment_count() - 1);
        self.modes.fill(self.k0);
        self.prediction
            .free_response(q0, qdot0, &mut self.state_offset);
        if let Some(linear) = self.constraints.linear_mut() {
            linear.set_offset(&self.state_offset)?;
        }
        let remaining = match self.chain.update(q0, &mut self.measurement) {
            Ok(()) => {
                let p = *self.measurement.position();
                let lambda = self.path.segment(self.k0).abscissa(&p);
                self.path.length() - self.path.arc_length(self.k0, lambda)
            }
            Err(_) => self.path.length(),
        };
        let step = self.parameters.desired_speed * self.parameters.dt;
        for (i, speed) in self.desired_speeds.iter_mut().enumerate() {
            *speed = self
                .parameters
                .speed_before_end(remaining - (i + 1) as f64 * step);
        }
        Ok(())
    }

    /// Replaces the joint limits the OCP enforces, without rebuilding the chain: positions
    /// (14b) within `[position_min, position_max]` (rad, ±∞ for a continuous joint), velocities
    /// (14c) within `±velocity_max` (rad/s) and, when the parameters' `acceleration_limits` is on,
    /// the inputs within `±acceleration_max` (rad/s²); `jerk_max` is not used by the OCP. The
    /// chain's own limits are unchanged: a controller's limit stage and measurement checks keep
    /// them, so to change the limits of a running controller use
    /// `ppfc::PpfcController::set_joint_limits`, which changes all three. Allocates the new
    /// bound vectors: a set-up call, not one per cycle.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] naming the table and joint for a wrong length, a NaN, an
    /// empty position range, or a velocity or acceleration limit that is not > 0.
    pub fn set_joint_limits(&mut self, limits: &JointLimits) -> Result<(), PpfcError> {
        check_ocp_limits(limits, self.dof())?;
        self.generation = next_generation();
        let HorizonBounds {
            lower,
            upper,
            state_lower,
            state_upper,
        } = HorizonBounds::new(limits, self.horizon(), self.parameters.acceleration_limits);
        self.constraints.set_bounds(&lower, &upper)?;
        if let Some(linear) = self.constraints.linear_mut() {
            linear.set_bounds(&state_lower, &state_upper)?;
        }
        Ok(())
    }

    /// The robot chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The desired path.
    pub fn path(&self) -> &Arc<DesiredPath> {
        &self.path
    }

    /// The parameters.
    pub fn parameters(&self) -> &PpfcParameters {
        &self.parameters
    }

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.prediction.dof
    }

    /// Horizon h_p.
    pub fn horizon(&self) -> usize {
        self.prediction.horizon
    }

    /// The prediction (1)–(2) used by the problem.
    pub fn prediction(&self) -> &Prediction {
        &self.prediction
    }

    /// The last tracked segment k0 set by [`PpfcProblem::set_state`].
    pub fn tracked_segment(&self) -> usize {
        self.k0
    }

    /// ṗ_d per stage (m/s) after the end-of-path ramp.
    pub fn desired_speeds(&self) -> &[f64] {
        &self.desired_speeds
    }

    /// The cost of the selected terms at µ, with their gradient when `gradient` is given.
    ///
    /// This is the single evaluation routine behind every capability. No allocation.
    pub fn evaluate(
        &self,
        ws: &mut PpfcWorkspace,
        mu: &[f64],
        gradient: Option<&mut [f64]>,
        terms: TermMask,
    ) -> f64 {
        self.evaluate_stages(ws, mu, gradient, terms, false)
    }

    /// Predicted tool positions p_i (m, base frame) under µ, written into `positions` (h_p).
    pub fn predicted_tool_positions(
        &self,
        ws: &mut PpfcWorkspace,
        mu: &[f64],
        positions: &mut [Vector3<f64>],
    ) {
        self.prediction
            .states(&self.q0, &self.qdot0, mu, &mut ws.q, &mut ws.qdot);
        let n = self.dof();
        for (s, p) in positions.iter_mut().enumerate().take(self.horizon()) {
            *p = match self
                .chain
                .update(&ws.q[s * n..(s + 1) * n], &mut ws.kinematics)
            {
                Ok(()) => *ws.kinematics.position(),
                Err(_) => Vector3::repeat(f64::NAN),
            };
        }
    }

    fn evaluate_stages(
        &self,
        ws: &mut PpfcWorkspace,
        mu: &[f64],
        mut gradient: Option<&mut [f64]>,
        terms: TermMask,
        residual_blocks: bool,
    ) -> f64 {
        let (n, hp) = (self.dof(), self.horizon());
        let p = &self.parameters;
        self.prediction
            .states(&self.q0, &self.qdot0, mu, &mut ws.q, &mut ws.qdot);
        let with_gradient = gradient.is_some();
        if let Some(g) = gradient.as_deref_mut() {
            g.fill(0.0);
            ws.state_gradient_q.fill(0.0);
            ws.state_gradient_qdot.fill(0.0);
        }
        let derivatives = with_gradient || residual_blocks;
        ws.positions.invalidate();
        let mut cost = 0.0;
        for s in 0..hp {
            let stage = s * n..(s + 1) * n;
            if terms.needs_kinematics() {
                let Some(stage_cost) =
                    self.geometric_stage(ws, s, terms, derivatives, residual_blocks)
                else {
                    return f64::NAN;
                };
                cost += stage_cost;
            }
            if terms.contains(CostTerm::JointVelocity) {
                let qdot = &ws.qdot[stage.clone()];
                cost += p.k_qdot * qdot.iter().map(|v| v * v).sum::<f64>();
                if with_gradient {
                    for (w, v) in ws.state_gradient_qdot[stage.clone()].iter_mut().zip(qdot) {
                        *w += 2.0 * p.k_qdot * v;
                    }
                }
            }
            let u = &mu[stage.clone()];
            if terms.contains(CostTerm::Input) {
                cost += p.k_u * u.iter().map(|v| v * v).sum::<f64>();
                if let Some(g) = gradient.as_deref_mut() {
                    for (g, u) in g[stage.clone()].iter_mut().zip(u) {
                        *g += 2.0 * p.k_u * u;
                    }
                }
            }
            if terms.contains(CostTerm::InputRate) {
                let previous = if s == 0 {
                    &self.u0[..]
                } else {
                    &mu[stage.start - n..stage.start]
                };
                for l in 0..n {
                    let rate = u[l] - previous[l];
                    cost += p.k_du * rate * rate;
                    if let Some(g) = gradient.as_deref_mut() {
                        // Errata 3–4: the factor 2 applies to both blocks.
                        g[stage.start + l] += 2.0 * p.k_du * rate;
                        if s > 0 {
                            g[stage.start - n + l] -= 2.0 * p.k_du * rate;
                        }
                    }
                }
            }
        }
        if let Some(g) = gradient {
            self.prediction
                .add_state_gradient(&ws.state_gradient_q, &ws.state_gradient_qdot, g);
        }
        if terms.needs_kinematics() {
            ws.positions.complete(self.generation, mu);
        }
        cost
    }

    /// The weight of the path terms (12), (13) at stage `s` (0-based): the terminal weight at
    /// the last step, 1 elsewhere.
    fn stage_weight(&self, s: usize) -> f64 {
        if s + 1 == self.horizon() {
            self.parameters.terminal_weight
        } else {
            1.0
        }
    }

    /// ℓ_g (12) and ℓ_v (13) of stage `s` (scaled by its [`PpfcProblem::stage_weight`]) with
    /// their derivatives (18), (19a,b) with respect to
    /// q_s and q̇_s, and, when `residual_blocks`, the Gauss-Newton residual rows of the stage.
    /// Returns `None` when the kinematics cannot be evaluated.
    fn geometric_stage(
        &self,
        ws: &mut PpfcWorkspace,
        s: usize,
        terms: TermMask,
        derivatives: bool,
        residual_blocks: bool,
    ) -> Option<f64> {
        let p = &self.parameters;
        let weight = self.stage_weight(s);
        let (k_d, k_a, k_v) = (weight * p.k_d, weight * p.k_a, weight * p.k_v);
        let n = self.dof();
        let stage = s * n..(s + 1) * n;
        self.chain
            .update(&ws.q[stage.clone()], &mut ws.kinematics)
            .ok()?;
        let velocity_term = terms.contains(CostTerm::TangentialVelocity);
        let rate_derivative = derivatives && velocity_term;
        if rate_derivative {
            self.chain
                .jacobian_rate_derivative(&ws.qdot[stage.clone()], &mut ws.kinematics)
                .ok()?;
        }
        let kin = &ws.kinematics;
        let position = *kin.position();
        ws.positions.set(s, position);
        let axis = kin.tool_axis();
        let jp = kin.linear_jacobian_columns();
        let jr = kin.angular_jacobian_columns();
        let tool_velocity = if rate_derivative {
            *kin.linear_velocity()
        } else {
            jp.iter()
                .zip(&ws.qdot[stage.clone()])
                .map(|(column, rate)| column * *rate)
                .sum()
        };
        let segment = self.path.segment(self.modes[s]);
        let offset = position - segment.start;
        let distance = segment.plane_normal.dot(&offset);
        let lambda = segment.direction.dot(&offset);
        let desired_normal = segment.interpolated_normal(lambda);
        let alignment = axis.dot(&desired_normal);
        let speed_error = segment.direction.dot(&tool_velocity) - self.desired_speeds[s];

        let mut cost = 0.0;
        if terms.contains(CostTerm::PlaneDistance) {
            cost += k_d * distance * distance;
        }
        if terms.contains(CostTerm::Alignment) {
            cost -= k_a * alignment * alignment;
        }
        if velocity_term {
            cost += k_v * speed_error * speed_error;
        }
        if !derivatives {
            return Some(cost);
        }
        // ∂n_{d,t}/∂q = c_k (r_k × n_{d,t}) e_kᵀ J_p (λ unclamped), ∂n/∂q column l = j_{r,l} × n.
        let normal_rate = segment.axis.cross(&desired_normal) * segment.angle_rate;
        let axis_cross_desired = axis.cross(&desired_normal);
        let rate = kin.linear_rate_derivative();
        let (root_d, root_a, root_v) = ((2.0 * k_d).sqrt(), (2.0 * k_a).sqrt(), (2.0 * k_v).sqrt());
        for l in 0..n {
            // eᵀ j_{p,l}, νᵀ j_{p,l} and eᵀ ∂(J_p q̇)/∂q_l: the pieces every derivative below uses.
            let along = segment.direction.dot(&jp[l]);
            let across = segment.plane_normal.dot(&jp[l]);
            let rate_along = if velocity_term {
                segment.direction.x * rate[(0, l)]
                    + segment.direction.y * rate[(1, l)]
                    + segment.direction.z * rate[(2, l)]
            } else {
                0.0
            };
            let mut dq = 0.0;
            let mut dqdot = 0.0;
            if terms.contains(CostTerm::PlaneDistance) {
                // Errata 2: 2 k_d (p − p_Π)ᵀ J_p, with p − p_Π = ν νᵀ (p − p_{d,k}).
                dq += 2.0 * k_d * distance * across;
            }
            if terms.contains(CostTerm::Alignment) {
                // (18): −2 k_a (nᵀn_{d,t}) (nᵀ ∂n_{d,t}/∂q + n_{d,t}ᵀ ∂n/∂q).
                dq -= 2.0
                    * k_a
                    * alignment
                    * (axis.dot(&normal_rate) * along + jr[l].dot(&axis_cross_desired));
            }
            if velocity_term {
                // (19b) and (19a).
                dq += 2.0 * k_v * speed_error * rate_along;
                dqdot += 2.0 * k_v * speed_error * along;
            }
            ws.state_gradient_q[stage.start + l] += dq;
            ws.state_gradient_qdot[stage.start + l] += dqdot;
            if residual_blocks {
                let alignment_row =
                    (jr[l].cross(&axis)).cross(&desired_normal) + axis.cross(&normal_rate) * along;
                let base = (stage.start + l) * NONLINEAR_ROWS;
                let jq = &mut ws.residual_jacobian_q[base..base + NONLINEAR_ROWS];
                jq[0] = root_d * across;
                jq[1] = root_a * alignment_row.x;
                jq[2] = root_a * alignment_row.y;
                jq[3] = root_a * alignment_row.z;
                jq[4] = root_v * rate_along;
                let jqdot = &mut ws.residual_jacobian_qdot[base..base + NONLINEAR_ROWS];
                jqdot[..4].fill(0.0);
                jqdot[4] = root_v * along;
            }
        }
        if residual_blocks {
            let values = &mut ws.residual_values[s * NONLINEAR_ROWS..(s + 1) * NONLINEAR_ROWS];
            values[0] = root_d * distance;
            let scaled = axis_cross_desired * root_a;
            values[1] = scaled.x;
            values[2] = scaled.y;
            values[3] = scaled.z;
            values[4] = root_v * speed_error;
        }
        Some(cost)
    }

    /// The tilt-cone values `n_iᵀ n_{d,t,i}` of every predicted stage i (the cosine of the angle
    /// between the predicted tool axis and the desired normal (7) at the predicted position, with
    /// the frozen modes) into `values`, and with `jacobian` their derivatives with respect to µ:
    /// `∂(nᵀn_{d,t})/∂q_i` column l is `nᵀ ∂n_{d,t}/∂q_l + n_{d,t}ᵀ ∂n/∂q_l` as in (18)
    /// (`∂n_{d,t}/∂q = c_k (r_k × n_{d,t}) e_kᵀ J_p`, `∂n/∂q_l = j_{r,l} × n`), taken through the
    /// prediction (2). A stage whose kinematics cannot be evaluated gets NaN. No allocation.
    pub(crate) fn tilt_rows(
        &self,
        ws: &mut PpfcWorkspace,
        mu: &[f64],
        values: &mut [f64],
        mut jacobian: Option<&mut DenseMatrix>,
    ) {
        let (n, hp) = (self.dof(), self.horizon());
        self.prediction
            .states(&self.q0, &self.qdot0, mu, &mut ws.q, &mut ws.qdot);
        for (s, value) in values.iter_mut().enumerate().take(hp) {
            let stage = s * n..(s + 1) * n;
            if self
                .chain
                .update(&ws.q[stage.clone()], &mut ws.kinematics)
                .is_err()
            {
                *value = f64::NAN;
                if let Some(j) = jacobian.as_deref_mut() {
                    for col in 0..j.cols() {
                        j.set(s, col, f64::NAN);
                    }
                }
                continue;
            }
            let kin = &ws.kinematics;
            let axis = kin.tool_axis();
            let segment = self.path.segment(self.modes[s]);
            let lambda = segment.direction.dot(&(*kin.position() - segment.start));
            let desired_normal = segment.interpolated_normal(lambda);
            *value = axis.dot(&desired_normal);
            let Some(j) = jacobian.as_deref_mut() else {
                continue;
            };
            let normal_rate = segment.axis.cross(&desired_normal) * segment.angle_rate;
            let axis_cross_desired = axis.cross(&desired_normal);
            let (jp, jr) = (
                kin.linear_jacobian_columns(),
                kin.angular_jacobian_columns(),
            );
            ws.tilt_state_gradient.fill(0.0);
            for l in 0..n {
                let along = segment.direction.dot(&jp[l]);
                ws.tilt_state_gradient[stage.start + l] =
                    axis.dot(&normal_rate) * along + jr[l].dot(&axis_cross_desired);
            }
            ws.tilt_row.fill(0.0);
            ws.state_gradient_qdot.fill(0.0);
            self.prediction.add_state_gradient(
                &ws.tilt_state_gradient,
                &ws.state_gradient_qdot,
                &mut ws.tilt_row,
            );
            for (col, entry) in ws.tilt_row.iter().enumerate() {
                j.set(s, col, *entry);
            }
        }
    }

    /// Adds the nonlinear stages' Gauss-Newton blocks Σᵢ Zᵢᵀ Zᵢ to `hessian`, where Zᵢ is the
    /// Jacobian of stage i's nonlinear residuals with respect to µ: block j ≤ i is
    /// α_ij G_i + ∆t K_i with α_ij = ∆t² (i − j + ½), G_i, K_i the residual Jacobians with respect
    /// to q_i and q̇_i. Writing α_ij = β_i − γ_j (β_i = ∆t² (i + ½), γ_j = ∆t² j), each block is a
    /// combination of suffix sums over i ≥ max(j, k) of β²GᵀG, βGᵀG, GᵀG, βGᵀK, GᵀK and KᵀK, built
    /// in one backward pass; for t = max(j, k) every block is P0(t) + γ_o P1(t) with o = min(j, k).
    /// O(h_p² n²), no allocation.
    fn add_stage_curvature(&self, ws: &mut PpfcWorkspace, hessian: &mut DenseMatrix) {
        let (n, hp, dt) = (self.dof(), self.horizon(), self.parameters.dt);
        let nn = n * n;
        ws.suffix_sums.fill(0.0);
        let dt2 = dt * dt;
        for t in (0..hp).rev() {
            let beta = dt2 * (t as f64 + 0.5);
            for a in 0..n {
                for b in 0..n {
                    let (gg, gk, kk) = ws.residual_products(n, t, a, b);
                    let e = a * n + b;
                    let sums = &mut ws.suffix_sums;
                    sums[e] += beta * beta * gg;
                    sums[nn + e] += beta * gg;
                    sums[2 * nn + e] += gg;
                    sums[3 * nn + e] += beta * gk;
                    sums[4 * nn + e] += gk;
                    sums[5 * nn + e] += kk;
                }
            }
            // Every block (t, o ≤ t) is P0 + γ_o P1 with P0, P1 depending on t only.
            let gamma_t = dt2 * t as f64;
            let (sums, combined) = ws.suffix_sums.split_at_mut(6 * nn);
            let (p0, p1) = combined.split_at_mut(nn);
            for a in 0..n {
                for b in 0..n {
                    let e = a * n + b;
                    let et = b * n + a;
                    p0[e] = sums[e] - gamma_t * sums[nn + e]
                        + dt * (sums[3 * nn + e] - gamma_t * sums[4 * nn + e])
                        + dt * sums[3 * nn + et]
                        + dt2 * sums[5 * nn + e];
                    p1[e] = -sums[nn + e] + gamma_t * sums[2 * nn + e] - dt * sums[4 * nn + et];
                }
            }
            let m = hessian.rows();
            let data = hessian.as_mut_slice();
            for other in 0..=t {
                let gamma_o = dt2 * other as f64;
                for b in 0..n {
                    let column = other * n + b;
                    for a in 0..n {
                        let row = t * n + a;
                        let v = p0[a * n + b] + gamma_o * p1[a * n + b];
                        data[column * m + row] += v;
                        if other != t {
                            data[row * m + column] += v;
                        }
                    }
                }
            }
        }
    }
}

/// The constant part of the Gauss-Newton matrix: the terms of (4) that are quadratic in µ
/// (k_u ‖u_i‖², k_du ‖u_i − u_{i−1}‖², k_q̇ ‖q̇_i‖² with q̇_i linear in µ). Built once.
fn constant_curvature(parameters: &PpfcParameters, n: usize) -> DenseMatrix {
    let hp = parameters.horizon;
    let dt2 = parameters.dt * parameters.dt;
    let mut h = DenseMatrix::zeros(hp * n, hp * n);
    for j in 0..hp {
        for k in 0..hp {
            let mut diagonal = 2.0 * parameters.k_qdot * dt2 * (hp - j.max(k)) as f64;
            if j == k {
                let rate_neighbours = if j + 1 < hp { 2.0 } else { 1.0 };
                diagonal += 2.0 * parameters.k_u + 2.0 * parameters.k_du * rate_neighbours;
            } else if j.abs_diff(k) == 1 {
                diagonal -= 2.0 * parameters.k_du;
            }
            for l in 0..n {
                h.set(j * n + l, k * n + l, diagonal);
            }
        }
    }
    h
}

/// `A` of x_{k+1} = A x_k + B u_k with x = [q; q̇; u_prev] (3n): q ← q + ∆t q̇, q̇ ← q̇, the
/// stored input is replaced.
fn state_transition(dt: f64, n: usize) -> DenseMatrix {
    let mut a = DenseMatrix::zeros(3 * n, 3 * n);
    for l in 0..n {
        a.set(l, l, 1.0);
        a.set(l, n + l, dt);
        a.set(n + l, n + l, 1.0);
    }
    a
}

/// `B` of x_{k+1} = A x_k + B u_k: q gains ½∆t² u, q̇ gains ∆t u (2), and u is stored.
fn input_matrix(dt: f64, n: usize) -> DenseMatrix {
    let mut b = DenseMatrix::zeros(3 * n, n);
    for l in 0..n {
        b.set(l, l, 0.5 * dt * dt);
        b.set(n + l, l, dt);
        b.set(2 * n + l, l, 1.0);
    }
    b
}

impl Problem for PpfcProblem {
    type Workspace = PpfcWorkspace;

    fn dimension(&self) -> usize {
        self.horizon() * self.dof()
    }

    fn workspace(&self) -> PpfcWorkspace {
        PpfcWorkspace::new(self.chain.workspace(), self.horizon(), self.dof())
    }

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    fn cost(&self, ws: &mut PpfcWorkspace, mu: &[f64]) -> f64 {
        self.evaluate(ws, mu, None, TermMask::ALL)
    }

    fn cost_gradient(&self, ws: &mut PpfcWorkspace, mu: &[f64], gradient: &mut [f64]) -> f64 {
        self.evaluate(ws, mu, Some(gradient), TermMask::ALL)
    }

    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = PpfcWorkspace>> {
        Some(self)
    }

    fn curvature(&self) -> Option<&dyn Curvature<Workspace = PpfcWorkspace>> {
        Some(self)
    }

    fn cost_terms(&self) -> Option<&dyn CostTerms<Workspace = PpfcWorkspace>> {
        Some(self)
    }

    fn nonlinear_constraints(
        &self,
    ) -> Option<&dyn NonlinearConstraints<Workspace = PpfcWorkspace>> {
        (!self.tilt_lower.is_empty()).then_some(self as _)
    }

    fn stage_structure(&self) -> Option<&dyn StageStructure<Workspace = PpfcWorkspace>> {
        Some(self)
    }
}

impl StageStructure for PpfcProblem {
    type Workspace = PpfcWorkspace;

    fn stage_layout(&self) -> StageLayout {
        StageLayout {
            stages: self.horizon(),
            state_dimension: 3 * self.dof(),
            input_dimension: self.dof(),
        }
    }

    fn state_transition(&self) -> &DenseMatrix {
        &self.state_transition
    }

    fn input_matrix(&self) -> &DenseMatrix {
        &self.input_matrix
    }

    /// The rows of [`Prediction::state_matrix`]: row `i·n + l` bounds `q_{i+1}[l]` and row
    /// `h_p·n + i·n + l` bounds `q̇_{i+1}[l]` (components `l` and `n + l` of `x_{i+1}`).
    fn state_row(&self, row: usize) -> Option<StateEntry> {
        let (n, hp) = (self.dof(), self.horizon());
        let (block, within) = (row / (hp * n), row % (hp * n));
        (block < 2).then(|| StateEntry {
            stage: within / n + 1,
            component: block * n + within % n,
        })
    }

    /// The Gauss-Newton matrix of [`Curvature`] in stage form: Q_{s+1} holds ZᵀZ of stage s's
    /// nonlinear residuals Z = [G_s K_s] (∂/∂q_s, ∂/∂q̇_s), 2k_q̇ on q̇ and, but for the last
    /// stage, 2k_du on the stored input (the rate term of u_{s+1}); R_s = 2(k_u + k_du) I and
    /// S_s = −2k_du between u_s and the stored u_{s−1}. O(h_p n²), no allocation.
    fn cost_gradient_stage_model(
        &self,
        ws: &mut PpfcWorkspace,
        mu: &[f64],
        gradient: &mut [f64],
        model: &mut StageModel,
    ) -> f64 {
        let (n, hp) = (self.dof(), self.horizon());
        let p = &self.parameters;
        let cost = self.evaluate_stages(ws, mu, Some(gradient), TermMask::ALL, true);
        let nx = 3 * n;
        model.state_hessian_mut(0).fill(0.0);
        for s in 0..hp {
            let q = model.state_hessian_mut(s + 1);
            q.fill(0.0);
            for a in 0..n {
                for b in 0..n {
                    let (gk, kk) = ws.velocity_products(n, s, a, b);
                    q[(n + b) * nx + a] = gk;
                    q[a * nx + n + b] = gk;
                    if b <= a {
                        // GᵀG and KᵀK are symmetric: their entries (a, b) and (b, a) are equal.
                        let gg = ws.position_product(n, s, a, b);
                        q[b * nx + a] = gg;
                        q[a * nx + b] = gg;
                        q[(n + b) * nx + n + a] = kk;
                        q[(n + a) * nx + n + b] = kk;
                    }
                }
            }
            for a in 0..n {
                q[(n + a) * nx + n + a] += 2.0 * p.k_qdot;
                if s + 1 < hp {
                    q[(2 * n + a) * nx + 2 * n + a] = 2.0 * p.k_du;
                }
            }
            let r = model.input_hessian_mut(s);
            r.fill(0.0);
            for l in 0..n {
                r[l * n + l] = 2.0 * (p.k_u + p.k_du);
            }
            let cross = model.cross_hessian_mut(s);
            cross.fill(0.0);
            for l in 0..n {
                cross[(2 * n + l) * n + l] = -2.0 * p.k_du;
            }
        }
        cost
    }
}

impl Curvature for PpfcProblem {
    type Workspace = PpfcWorkspace;

    fn curvature_kind(&self) -> CurvatureKind {
        CurvatureKind::PositiveSemidefinite
    }

    fn cost_gradient_curvature(
        &self,
        ws: &mut PpfcWorkspace,
        mu: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64 {
        let cost = self.evaluate_stages(ws, mu, Some(gradient), TermMask::ALL, true);
        hessian
            .as_mut_slice()
            .copy_from_slice(self.constant_curvature.as_slice());
        self.add_stage_curvature(ws, hessian);
        cost
    }
}

impl GaussNewton for PpfcProblem {
    type Workspace = PpfcWorkspace;

    fn residual_count(&self) -> usize {
        self.horizon() * (NONLINEAR_ROWS + 3 * self.dof())
    }

    fn cost_offset(&self) -> f64 {
        let weights: f64 = (0..self.horizon()).map(|s| self.stage_weight(s)).sum();
        -self.parameters.k_a * weights
    }

    /// Per stage i, rows: √(2k_d) d, √(2k_a) (n × n_{d,t}) (3), √(2k_v)(eᵀṗ − ṗ_d),
    /// √(2k_u) u_i (n), √(2k_du)(u_i − u_{i−1}) (n), √(2k_q̇) q̇_i (n).
    fn residuals(
        &self,
        ws: &mut PpfcWorkspace,
        mu: &[f64],
        residuals: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        let (n, hp, dt) = (self.dof(), self.horizon(), self.parameters.dt);
        let p = &self.parameters;
        let cost = self.evaluate_stages(ws, mu, None, TermMask::ALL, true);
        jacobian.fill_zero();
        if !cost.is_finite() {
            residuals.fill(f64::NAN);
            return;
        }
        let rows = NONLINEAR_ROWS + 3 * n;
        let (root_u, root_du, root_qdot) = (
            (2.0 * p.k_u).sqrt(),
            (2.0 * p.k_du).sqrt(),
            (2.0 * p.k_qdot).sqrt(),
        );
        for s in 0..hp {
            let row0 = s * rows;
            residuals[row0..row0 + NONLINEAR_ROWS]
                .copy_from_slice(&ws.residual_values[s * NONLINEAR_ROWS..(s + 1) * NONLINEAR_ROWS]);
            for j in 0..=s {
                let alpha = dt * dt * ((s - j) as f64 + 0.5);
                for l in 0..n {
                    let base = (s * n + l) * NONLINEAR_ROWS;
                    for r in 0..NONLINEAR_ROWS {
                        jacobian.set(
                            row0 + r,
                            j * n + l,
                            alpha * ws.residual_jacobian_q[base + r]
                                + dt * ws.residual_jacobian_qdot[base + r],
                        );
                    }
                    jacobian.set(row0 + NONLINEAR_ROWS + 2 * n + l, j * n + l, root_qdot * dt);
                }
            }
            for l in 0..n {
                let u = mu[s * n + l];
                let previous = if s == 0 {
                    self.u0[l]
                } else {
                    mu[(s - 1) * n + l]
                };
                residuals[row0 + NONLINEAR_ROWS + l] = root_u * u;
                residuals[row0 + NONLINEAR_ROWS + n + l] = root_du * (u - previous);
                residuals[row0 + NONLINEAR_ROWS + 2 * n + l] = root_qdot * ws.qdot[s * n + l];
                jacobian.set(row0 + NONLINEAR_ROWS + l, s * n + l, root_u);
                jacobian.set(row0 + NONLINEAR_ROWS + n + l, s * n + l, root_du);
                if s > 0 {
                    jacobian.set(row0 + NONLINEAR_ROWS + n + l, (s - 1) * n + l, -root_du);
                }
            }
        }
    }
}

impl CostTerms for PpfcProblem {
    type Workspace = PpfcWorkspace;

    fn term_count(&self) -> usize {
        CostTerm::ALL.len()
    }

    fn term_name(&self, term: usize) -> &str {
        CostTerm::ALL.get(term).map_or("unknown term", |t| t.name())
    }

    fn term_cost_gradient(
        &self,
        ws: &mut PpfcWorkspace,
        term: usize,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        match CostTerm::ALL.get(term) {
            Some(t) => self.evaluate(ws, mu, Some(gradient), t.bit()),
            None => {
                gradient.fill(0.0);
                0.0
            }
        }
    }

    /// One pass over the horizon for every selected term (the kinematics are shared).
    fn selected_cost_gradient(
        &self,
        ws: &mut PpfcWorkspace,
        terms: TermSelection,
        mu: &[f64],
        gradient: &mut [f64],
        _scratch: &mut [f64],
    ) -> f64 {
        self.evaluate(ws, mu, Some(gradient), TermMask::from(terms))
    }
}

/// The warm start of the next control cycle is the previous solution shifted by one stage
/// (u_2 … u_hp, u_hp), the default [`Shift::shift`]; u_1 is the joint acceleration applied now.
impl Shift for PpfcProblem {
    fn input_dimension(&self) -> usize {
        self.dof()
    }
}

impl DiscreteModes for PpfcProblem {
    fn mode_count(&self) -> usize {
        self.horizon()
    }

    fn modes(&self) -> &[usize] {
        &self.modes
    }

    fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError> {
        if modes.len() != self.modes.len() {
            return Err(CoreError::DimensionMismatch {
                what: "segment indices K̂",
                expected: self.modes.len(),
                found: modes.len(),
            });
        }
        let segments = self.path.segment_count();
        if let Some(index) = modes.iter().position(|k| *k >= segments) {
            return Err(CoreError::InvalidMode {
                index,
                value: modes[index],
                reason: format!("the path has {segments} segments"),
            });
        }
        self.modes.copy_from_slice(modes);
        Ok(())
    }

    /// Algorithm 1 chained along the horizon on the predicted tool positions.
    /// From the positions of the last evaluation when it was at this µ of this problem's data
    /// (the solver's last iterate, say), else from the forward kinematics.
    fn modes_for(&self, ws: &mut PpfcWorkspace, mu: &[f64], modes: &mut [usize]) {
        if let Some(positions) = ws.positions.positions(self.generation, mu) {
            let mut previous = self.k0;
            for (mode, position) in modes.iter_mut().zip(positions) {
                previous = self.path.closest_segment(position, previous).0;
                *mode = previous;
            }
            return;
        }
        self.prediction
            .states(&self.q0, &self.qdot0, mu, &mut ws.q, &mut ws.qdot);
        let n = self.dof();
        let mut previous = self.k0;
        for (s, mode) in modes.iter_mut().enumerate() {
            if self
                .chain
                .update(&ws.q[s * n..(s + 1) * n], &mut ws.kinematics)
                .is_ok()
            {
                previous = self
                    .path
                    .closest_segment(ws.kinematics.position(), previous)
                    .0;
            }
            *mode = previous;
        }
    }
}
/// The middle of a joint's range [lo, hi] (rad), 0 for a continuous joint (an infinite side).
pub(crate) fn mid_range(lo: f64, hi: f64) -> f64 {
    if lo.is_finite() && hi.is_finite() {
        0.5 * (lo + hi)
    } else {
        0.0
    }
}

/// Most decision variables h_p·n of the OCP: its dense curvature has (h_p·n)² entries (20 MB at
/// 1600) and a dense factorisation grows with their cube, so much larger problems cannot be
/// solved within a 10 ms control cycle on the machines this project runs on. The Panda (n = 7)
/// reaches it at h_p = 228, beyond the horizon's own cap of 200.
pub const MAX_VARIABLES: usize = 1600;

/// Most joints a PPFC chain may have: the OCP has h_p·n variables and its condensed curvature
/// (h_p·n)² entries, so at h_p = 200 and 32 joints a solve already takes far longer than a
/// 10 ms cycle; a serial arm has at most a handful of redundant joints beyond six.
pub const MAX_JOINTS: usize = 32;

/// The bounds of (14) over the horizon: `±acceleration_max` on µ (or none), and the position
/// then velocity limits of every predicted state (the rows of the state constraints).
struct HorizonBounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
    state_lower: Vec<f64>,
    state_upper: Vec<f64>,
}

impl HorizonBounds {
    fn new(limits: &JointLimits, horizon: usize, acceleration_limits: bool) -> Self {
        let n = limits.position_min.len();
        let acceleration = |l: usize| {
            if acceleration_limits {
                limits.acceleration_max[l]
            } else {
                f64::INFINITY
            }
        };
        let upper: Vec<f64> = (0..horizon * n).map(|r| acceleration(r % n)).collect();
        let lower: Vec<f64> = upper.iter().map(|u| -u).collect();
        let mut state_lower = Vec::with_capacity(2 * horizon * n);
        let mut state_upper = Vec::with_capacity(2 * horizon * n);
        for _ in 0..horizon {
            state_lower.extend_from_slice(&limits.position_min);
            state_upper.extend_from_slice(&limits.position_max);
        }
        for _ in 0..horizon {
            state_lower.extend(limits.velocity_max.iter().map(|v| -v));
            state_upper.extend_from_slice(&limits.velocity_max);
        }
        Self {
            lower,
            upper,
            state_lower,
            state_upper,
        }
    }
}

/// Checks the limit tables the OCP uses for `n` joints (see [`PpfcProblem::set_joint_limits`]).
fn check_ocp_limits(limits: &JointLimits, n: usize) -> Result<(), PpfcError> {
    let invalid =
        |field: &'static str, reason: String| PpfcError::InvalidParameter { field, reason };
    for (field, table) in [
        ("limits.position_min", &limits.position_min),
        ("limits.position_max", &limits.position_max),
        ("limits.velocity_max", &limits.velocity_max),
        ("limits.acceleration_max", &limits.acceleration_max),
    ] {
        if table.len() != n {
            return Err(invalid(
                field,
                format!(
                    "expected {n} entries (one per joint), found {}",
                    table.len()
                ),
            ));
        }
    }
    for l in 0..n {
        let (lo, hi) = (limits.position_min[l], limits.position_max[l]);
        if lo.is_nan() || hi.is_nan() || lo >= hi || lo == f64::INFINITY || hi == f64::NEG_INFINITY
        {
            return Err(invalid(
                "limits.position_min",
                format!("joint {l}: the range [{lo}, {hi}] rad is not a non-empty interval"),
            ));
        }
        for (field, value, unit) in [
            ("limits.velocity_max", limits.velocity_max[l], "rad/s"),
            (
                "limits.acceleration_max",
                limits.acceleration_max[l],
                "rad/s²",
            ),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(invalid(
                    field,
                    format!("joint {l}: must be > 0 {unit} (∞ for none), got {value}"),
                ));
            }
        }
    }
    Ok(())
}

/// Checks that a chain of `dof` joints can drive the PPFC: at least six (the five task DoFs of
/// the MPC plus the translation along the tool axis owned by the external controller) and at
/// most [`MAX_JOINTS`].
///
/// # Errors
/// [`PpfcError::TooFewJoints`] or [`PpfcError::TooManyJoints`].
pub fn check_joint_count(dof: usize) -> Result<(), PpfcError> {
    if dof < 6 {
        return Err(PpfcError::TooFewJoints { dof });
    }
    if dof > MAX_JOINTS {
        return Err(PpfcError::TooManyJoints {
            dof,
            max: MAX_JOINTS,
        });
    }
    Ok(())
}
