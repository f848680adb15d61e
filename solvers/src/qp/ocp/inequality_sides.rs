//! The finite sides of an [`OcpQp`](super::OcpQp)'s bounds and rows, one entry each, as the
//! interior point sees them: `s_i(z) = σ_i (a_iᵀz − bound_i) ≥ 0`, `σ_i = +1` for a lower side and
//! `−1` for an upper one.

use super::ocp_qp::OcpQp;

/// What a side bounds: an input entry, a state entry or a general row of its stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SideTarget {
    Input(usize),
    State(usize),
    Row(usize),
}

/// One finite side of a bound or a row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Side {
    pub(crate) stage: usize,
    pub(crate) target: SideTarget,
    /// σ: +1 for a lower side, −1 for an upper one.
    pub(crate) sign: f64,
    pub(crate) bound: f64,
}

/// The sides of a QP and the offsets of each stage's rows.
///
/// # Allocation
/// [`Sides::resize`] allocates; [`Sides::collect`] then does not.
#[derive(Debug, Clone, Default)]
pub(crate) struct Sides {
    pub(crate) sides: Vec<Side>,
    /// The first row of stage k in the stacked rows (N + 2 entries).
    pub(crate) row_offset: Vec<usize>,
}

impl Sides {
    /// Reserves room for every side a QP of these sizes can have.
    pub(crate) fn resize(&mut self, qp: &OcpQp) {
        let d = qp.dimensions();
        let rows: usize = d.rows.iter().sum();
        let most = 2 * (d.horizon * d.input + d.horizon * d.state + rows);
        self.sides.reserve(most.saturating_sub(self.sides.len()));
        self.row_offset.clear();
        let mut offset = 0;
        for count in &d.rows {
            self.row_offset.push(offset);
            offset += count;
        }
        self.row_offset.push(offset);
    }

    /// Collects the finite sides of `qp` (input bounds of stages 0 … N−1, state bounds of stages
    /// 1 … N, rows of stages 0 … N), in stage order.
    pub(crate) fn collect(&mut self, qp: &OcpQp) {
        self.sides.clear();
        for (stage, data) in qp.stages().iter().enumerate() {
            let mut push = |target, lower: f64, upper: f64| {
                if lower.is_finite() {
                    self.sides.push(Side {
                        stage,
                        target,
                        sign: 1.0,
                        bound: lower,
                    });
                }
                if upper.is_finite() {
                    self.sides.push(Side {
                        stage,
                        target,
                        sign: -1.0,
                        bound: upper,
                    });
                }
            };
            for (i, (l, u)) in data.u_lower.iter().zip(&data.u_upper).enumerate() {
                push(SideTarget::Input(i), *l, *u);
            }
            if stage > 0 {
                for (i, (l, u)) in data.x_lower.iter().zip(&data.x_upper).enumerate() {
                    push(SideTarget::State(i), *l, *u);
                }
            }
            for (i, (l, u)) in data.g_lower.iter().zip(&data.g_upper).enumerate() {
                push(SideTarget::Row(i), *l, *u);
            }
        }
    }

    /// `a_iᵀz` of side `side`, from the stage's `states`, `inputs` and stacked `rows` values.
    pub(crate) fn value(
        &self,
        side: &Side,
        nx: usize,
        nu: usize,
        states: &[f64],
        inputs: &[f64],
        rows: &[f64],
    ) -> f64 {
        match side.target {
            SideTarget::Input(i) => inputs[side.stage * nu + i],
            SideTarget::State(i) => states[side.stage * nx + i],
            SideTarget::Row(i) => rows[self.row_offset[side.stage] + i],
        }
    }
}
