//! The stage-wise QP of one SQP iteration of an optimal control problem (HPIPM's `ocp_qp`).

use mpc_core::CoreError;

/// The error for OCP-QP data that do not fit its dimensions.
pub(crate) fn invalid_qp(reason: String) -> CoreError {
    CoreError::InvalidSetting {
        field: "OCP-QP",
        reason,
    }
}

/// The sizes of an [`OcpQp`]: `horizon` stages of `state` and `input` entries, and the general
/// rows of each stage k = 0 … N (`rows[N]` are the terminal rows on x_N).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OcpQpDimensions {
    /// N: inputs u_0 … u_{N−1}, states x_0 (fixed) … x_N.
    pub horizon: usize,
    /// nx, the entries of every state.
    pub state: usize,
    /// nu, the entries of every input u_k (k < N).
    pub input: usize,
    /// ng_k, the general rows `C_k x_k + D_k u_k` of stage k (N + 1 entries).
    pub rows: Vec<usize>,
}

impl OcpQpDimensions {
    /// `horizon` stages with the same `rows` at stages 0 … N−1 and `terminal_rows` at stage N.
    pub fn uniform(
        horizon: usize,
        state: usize,
        input: usize,
        rows: usize,
        terminal_rows: usize,
    ) -> Self {
        let mut per_stage = vec![rows; horizon + 1];
        per_stage[horizon] = terminal_rows;
        Self {
            horizon,
            state,
            input,
            rows: per_stage,
        }
    }

    /// Checks that the sizes describe a QP: N ≥ 1, nx ≥ 1, nu ≥ 1 and N + 1 row counts.
    pub fn validate(&self) -> Result<(), CoreError> {
        let invalid = |reason: String| Err(invalid_qp(reason));
        if self.horizon == 0 {
            return invalid("the OCP-QP needs a horizon of at least one stage".into());
        }
        if self.state == 0 || self.input == 0 {
            return invalid(format!(
                "the OCP-QP needs at least one state and one input entry (state {}, input {})",
                self.state, self.input
            ));
        }
        if self.rows.len() != self.horizon + 1 {
            return invalid(format!(
                "the OCP-QP row counts give {} stages, the horizon needs {} (stages 0 … N)",
                self.rows.len(),
                self.horizon + 1
            ));
        }
        Ok(())
    }
}

/// One stage k of an [`OcpQp`], every matrix column-major:
///
/// cost `½ [u; x]ᵀ [R S; Sᵀ Q] [u; x] + rᵀu + qᵀx`, dynamics `x_{k+1} = A x_k + B u_k + b`
/// (k < N), bounds `u_lower ≤ u_k ≤ u_upper` and `x_lower ≤ x_k ≤ x_upper` (`±∞` frees a side;
/// the state bounds of stage 0 are not used, x_0 is fixed), and general rows
/// `g_lower ≤ C x_k + D u_k ≤ g_upper`. At stage N every input block has zero columns.
///
/// The sizes are set by [`OcpQp::new`]; a block of another length is refused by the solver
/// with an error naming it.
#[derive(Debug, Clone, PartialEq)]
pub struct OcpQpStage {
    /// `Q` (nx × nx, symmetric, both triangles written).
    pub q_matrix: Vec<f64>,
    /// `S` (nu × nx).
    pub s_matrix: Vec<f64>,
    /// `R` (nu × nu, symmetric, both triangles written).
    pub r_matrix: Vec<f64>,
    /// `q` (nx).
    pub q_vector: Vec<f64>,
    /// `r` (nu).
    pub r_vector: Vec<f64>,
    /// `A` (nx × nx; empty at stage N).
    pub a_matrix: Vec<f64>,
    /// `B` (nx × nu; empty at stage N).
    pub b_matrix: Vec<f64>,
    /// `b`, the shooting gap (nx; empty at stage N).
    pub gap: Vec<f64>,
    /// Lower input bounds (nu).
    pub u_lower: Vec<f64>,
    /// Upper input bounds (nu).
    pub u_upper: Vec<f64>,
    /// Lower state bounds (nx).
    pub x_lower: Vec<f64>,
    /// Upper state bounds (nx).
    pub x_upper: Vec<f64>,
    /// `C` (ng × nx).
    pub c_matrix: Vec<f64>,
    /// `D` (ng × nu).
    pub d_matrix: Vec<f64>,
    /// Lower row sides (ng).
    pub g_lower: Vec<f64>,
    /// Upper row sides (ng).
    pub g_upper: Vec<f64>,
}

impl OcpQpStage {
    fn zeros(nx: usize, nu: usize, ng: usize, dynamics: bool) -> Self {
        let next = if dynamics { nx } else { 0 };
        Self {
            q_matrix: vec![0.0; nx * nx],
            s_matrix: vec![0.0; nu * nx],
            r_matrix: vec![0.0; nu * nu],
            q_vector: vec![0.0; nx],
            r_vector: vec![0.0; nu],
            a_matrix: vec![0.0; next * nx],
            b_matrix: vec![0.0; next * nu],
            gap: vec![0.0; next],
            u_lower: vec![f64::NEG_INFINITY; nu],
            u_upper: vec![f64::INFINITY; nu],
            x_lower: vec![f64::NEG_INFINITY; nx],
            x_upper: vec![f64::INFINITY; nx],
            c_matrix: vec![0.0; ng * nx],
            d_matrix: vec![0.0; ng * nu],
            g_lower: vec![f64::NEG_INFINITY; ng],
            g_upper: vec![f64::INFINITY; ng],
        }
    }

    /// The number of general rows, `g_lower.len()`.
    pub fn rows(&self) -> usize {
        self.g_lower.len()
    }

    /// Checks every block's length against (nx, nu, ng) and every entry for finiteness (sides may
    /// be infinite, not NaN, and a lower side above its upper one is refused).
    pub(crate) fn check(
        &self,
        k: usize,
        nx: usize,
        nu: usize,
        ng: usize,
        dynamics: bool,
    ) -> Result<(), CoreError> {
        let next = if dynamics { nx } else { 0 };
        let blocks: [(&str, &[f64], usize, bool); 16] = [
            ("Q", &self.q_matrix, nx * nx, true),
            ("S", &self.s_matrix, nu * nx, true),
            ("R", &self.r_matrix, nu * nu, true),
            ("q", &self.q_vector, nx, true),
            ("r", &self.r_vector, nu, true),
            ("A", &self.a_matrix, next * nx, true),
            ("B", &self.b_matrix, next * nu, true),
            ("b", &self.gap, next, true),
            ("C", &self.c_matrix, ng * nx, true),
            ("D", &self.d_matrix, ng * nu, true),
            ("u_lower", &self.u_lower, nu, false),
            ("u_upper", &self.u_upper, nu, false),
            ("x_lower", &self.x_lower, nx, false),
            ("x_upper", &self.x_upper, nx, false),
            ("g_lower", &self.g_lower, ng, false),
            ("g_upper", &self.g_upper, ng, false),
        ];
        for (name, block, length, finite) in blocks {
            if block.len() != length {
                return Err(invalid_qp(format!(
                    "OCP-QP stage {k}: {name} has {} entries, the dimensions need {length}",
                    block.len()
                )));
            }
            if let Some(i) = block
                .iter()
                .position(|v| v.is_nan() || (finite && !v.is_finite()))
            {
                return Err(invalid_qp(format!(
                    "OCP-QP stage {k}: {name}[{i}] is {}",
                    block[i]
                )));
            }
        }
        let sides = [
            ("u", &self.u_lower, &self.u_upper),
            ("x", &self.x_lower, &self.x_upper),
            ("g", &self.g_lower, &self.g_upper),
        ];
        for (name, lower, upper) in sides {
            if let Some(i) = lower.iter().zip(upper.iter()).position(|(l, u)| l > u) {
                return Err(invalid_qp(format!(
                    "OCP-QP stage {k}: {name}_lower[{i}] = {} is above {name}_upper[{i}] = {}",
                    lower[i], upper[i]
                )));
            }
        }
        Ok(())
    }
}

/// A QP in stage form (the structure HPIPM, acados and FATROP pass between their layers):
///
/// `min Σ_k stage cost` over u_0 … u_{N−1} and x_1 … x_N subject to the stages' dynamics, bounds
/// and rows (see [`OcpQpStage`]), from the fixed `x_0` ([`OcpQp::initial_state`]). Nothing in it is
/// condensed: a solver sees N + 1 small blocks, never a matrix of the horizon's size.
///
/// # Allocation
/// [`OcpQp::new`] allocates every block; refilling them does not.
#[derive(Debug, Clone, PartialEq)]
pub struct OcpQp {
    dimensions: OcpQpDimensions,
    /// Stages 0 … N.
    stages: Vec<OcpQpStage>,
    initial_state: Vec<f64>,
}

impl OcpQp {
    /// A QP of the given sizes with zero blocks, free bounds and free rows.
    pub fn new(dimensions: OcpQpDimensions) -> Result<Self, CoreError> {
        dimensions.validate()?;
        let (n, nx, nu) = (dimensions.horizon, dimensions.state, dimensions.input);
        let stages = (0..=n)
            .map(|k| {
                let input = if k < n { nu } else { 0 };
                OcpQpStage::zeros(nx, input, dimensions.rows[k], k < n)
            })
            .collect();
        Ok(Self {
            stages,
            initial_state: vec![0.0; nx],
            dimensions,
        })
    }

    /// The sizes.
    pub fn dimensions(&self) -> &OcpQpDimensions {
        &self.dimensions
    }

    /// Stage k (0 … N).
    pub fn stage(&self, k: usize) -> &OcpQpStage {
        &self.stages[k]
    }

    /// Stage k (0 … N), to refill.
    pub fn stage_mut(&mut self, k: usize) -> &mut OcpQpStage {
        &mut self.stages[k]
    }

    /// The stages 0 … N.
    pub fn stages(&self) -> &[OcpQpStage] {
        &self.stages
    }

    /// The fixed x_0 (nx).
    pub fn initial_state(&self) -> &[f64] {
        &self.initial_state
    }

    /// The fixed x_0, to set (nx entries).
    pub fn initial_state_mut(&mut self) -> &mut [f64] {
        &mut self.initial_state
    }

    /// Checks every stage's blocks (see [`OcpQpStage`]) and x_0.
    pub fn validate(&self) -> Result<(), CoreError> {
        let (n, nx, nu) = (
            self.dimensions.horizon,
            self.dimensions.state,
            self.dimensions.input,
        );
        if self.initial_state.len() != nx || self.initial_state.iter().any(|v| !v.is_finite()) {
            return Err(invalid_qp(format!(
                "OCP-QP: x_0 must hold {nx} finite entries, it holds {:?}",
                self.initial_state
            )));
        }
        for (k, stage) in self.stages.iter().enumerate() {
            let input = if k < n { nu } else { 0 };
            stage.check(k, nx, input, self.dimensions.rows[k], k < n)?;
        }
        Ok(())
    }
}
