//! The OCP data of one control cycle.

/// Everything the OCP of one control cycle was solved from, as the controller set it
/// ([`crate::PpfcProblem::set_state`] and the warm start), plus the controller's solution.
///
/// Units: rad, rad/s, rad/s² (the horizon of `warm_start` and `solution` is the recording's).
#[derive(Debug, Clone, PartialEq)]
pub struct OcpSnapshot {
    /// The control cycle (0 is the first).
    pub cycle: usize,
    /// The measured joint positions q₀.
    pub q0: Vec<f64>,
    /// The initial joint velocity q̇₀: the controller's PPFC velocity q̇_f of the previous cycle.
    pub qdot0: Vec<f64>,
    /// The previously applied input u₀.
    pub u0: Vec<f64>,
    /// The tracked segment k₀.
    pub k0: usize,
    /// The warm start µ: the previous solution shifted by one stage.
    pub warm_start: Vec<f64>,
    /// The solution µ* the controller applied (after its fallback, if any).
    pub solution: Vec<f64>,
}

impl OcpSnapshot {
    /// The warm start for horizon `horizon`: the recorded one truncated, or extended by
    /// repeating its last stage (`dof` joints per stage).
    pub fn warm_start_for(&self, horizon: usize, dof: usize) -> Vec<f64> {
        extend_stages(&self.warm_start, horizon, dof)
    }

    /// The solution, truncated or extended to `horizon` stages like
    /// [`OcpSnapshot::warm_start_for`].
    pub fn solution_for(&self, horizon: usize, dof: usize) -> Vec<f64> {
        extend_stages(&self.solution, horizon, dof)
    }
}

/// `stages` (stage-major, `dof` per stage) truncated or padded with its last stage to `horizon`.
fn extend_stages(stages: &[f64], horizon: usize, dof: usize) -> Vec<f64> {
    let recorded = stages.len() / dof.max(1);
    (0..horizon)
        .flat_map(|stage| {
            let source = stage.min(recorded.saturating_sub(1));
            stages[source * dof..(source + 1) * dof].iter().copied()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warm_starts_are_truncated_or_padded_with_the_last_stage() {
        let snapshot = OcpSnapshot {
            cycle: 1,
            q0: vec![0.0; 2],
            qdot0: vec![0.0; 2],
            u0: vec![0.0; 2],
            k0: 0,
            warm_start: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            solution: vec![0.5; 6],
        };
        assert_eq!(snapshot.warm_start_for(2, 2), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(
            snapshot.warm_start_for(4, 2),
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 5.0, 6.0]
        );
        assert_eq!(snapshot.solution_for(1, 2), [0.5, 0.5]);
    }
}
