//! The benchmark's OCP on the selected recorded states.

use mpc_core::{DiscreteModes, Problem};

use crate::bench::{BenchError, StateRecording};
use ppfc::{PpfcProblem, PpfcWorkspace};

/// The recorded run's OCP, at the recording's horizon, on the selected states, each with the
/// warm start the controller had (its previous solution shifted by one stage), identical for
/// every solver.
///
/// Each horizon is benchmarked on a recording made at that horizon
/// ([`crate::bench::BenchOptions::scenario_at`]): the states are the ones a controller at that
/// horizon visits, and its warm starts are consistent with them. (A state visited at one horizon
/// is not one a controller at another horizon reaches from its own previous prediction, so a warm
/// start built for it there starts farther from the solution than the controller's would.)
#[derive(Debug, Clone)]
pub struct HorizonCase {
    problem: PpfcProblem,
    evaluator: PpfcProblem,
    workspace: PpfcWorkspace,
    states: Vec<usize>,
    warm_starts: Vec<Vec<f64>>,
    modes: Vec<usize>,
    cone_values: Vec<f64>,
}

impl HorizonCase {
    /// Builds the case on the snapshots `states` of `recording`.
    ///
    /// # Errors
    /// [`BenchError::InvalidOption`] for an index that is 0 (cycle 0 has no previous solution) or
    /// out of range; [`BenchError::Ppfc`] if the recording's problem cannot be rebuilt.
    pub fn new(recording: &StateRecording, states: &[usize]) -> Result<Self, BenchError> {
        if let Some(bad) = states
            .iter()
            .find(|s| **s == 0 || **s >= recording.snapshots().len())
        {
            return Err(BenchError::InvalidOption {
                option: "states",
                reason: format!(
                    "snapshot {bad} has no previous cycle in a recording of {} cycles",
                    recording.snapshots().len()
                ),
            });
        }
        let problem = recording.problem()?;
        let warm_starts = states
            .iter()
            .map(|&state| recording.snapshots()[state].warm_start.clone())
            .collect();
        Ok(Self {
            evaluator: problem.clone(),
            modes: vec![0; problem.horizon()],
            cone_values: Vec::new(),
            workspace: problem.workspace(),
            problem,
            states: states.to_vec(),
            warm_starts,
        })
    }

    /// The horizon h_p.
    pub fn horizon(&self) -> usize {
        self.problem.horizon()
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether the case has no state.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The snapshot index of state `i`.
    pub fn snapshot_index(&self, i: usize) -> usize {
        self.states[i]
    }

    /// The warm start of state `i`.
    pub fn warm_start(&self, i: usize) -> &[f64] {
        &self.warm_starts[i]
    }

    /// The problem (at whatever state was last set).
    pub fn problem(&self) -> &PpfcProblem {
        &self.problem
    }

    /// Sets state `i` on `problem` (a problem of this case's horizon, e.g. a clone of
    /// [`HorizonCase::problem`]).
    ///
    /// # Errors
    /// [`ppfc::PpfcError::InvalidState`] when `problem` does not belong to the recording.
    pub fn set_state(
        &self,
        recording: &StateRecording,
        problem: &mut PpfcProblem,
        i: usize,
    ) -> Result<(), BenchError> {
        recording.set_state(problem, self.states[i])?;
        Ok(())
    }

    /// A copy of the problem set to state `i`.
    ///
    /// # Errors
    /// As [`HorizonCase::set_state`].
    pub fn problem_at(
        &self,
        recording: &StateRecording,
        i: usize,
    ) -> Result<PpfcProblem, BenchError> {
        let mut problem = self.problem.clone();
        self.set_state(recording, &mut problem, i)?;
        Ok(problem)
    }

    /// The analytic cost and gradient of state `i` at its warm start, evaluated `repeats` times;
    /// returns the mean wall time of one evaluation (µs).
    ///
    /// # Errors
    /// As [`HorizonCase::set_state`].
    pub fn time_evaluation(
        &mut self,
        recording: &StateRecording,
        i: usize,
        repeats: usize,
        gradient: &mut [f64],
    ) -> Result<f64, BenchError> {
        recording.set_state(&mut self.problem, self.states[i])?;
        let mu = &self.warm_starts[i];
        let start = std::time::Instant::now();
        let mut sink = 0.0;
        for _ in 0..repeats {
            sink +=
                self.problem
                    .cost_gradient(&mut self.workspace, std::hint::black_box(mu), gradient);
        }
        std::hint::black_box(sink);
        Ok(start.elapsed().as_secs_f64() * 1e6 / repeats.max(1) as f64)
    }

    /// The cost of state `i` at `mu` under the segment indices Algorithm 1 assigns to `mu`, i.e.
    /// the OCP's cost f(µ, K̂(µ)), comparable between solvers whatever modes they stopped at.
    ///
    /// # Errors
    /// As [`HorizonCase::set_state`].
    pub fn cost_at(
        &mut self,
        recording: &StateRecording,
        i: usize,
        mu: &[f64],
    ) -> Result<f64, BenchError> {
        recording.set_state(&mut self.evaluator, self.states[i])?;
        self.evaluator
            .modes_for(&mut self.workspace, mu, &mut self.modes);
        self.evaluator.set_modes(&self.modes)?;
        Ok(self.evaluator.cost(&mut self.workspace, mu))
    }

    /// The constraint violation of `mu` at state `i`: bounds, state limits and, when the
    /// tool-tilt cone is on, its rows under the segment indices Algorithm 1 assigns to `mu` (as
    /// [`HorizonCase::cost_at`]).
    ///
    /// # Errors
    /// As [`HorizonCase::set_state`].
    pub fn violation_at(
        &mut self,
        recording: &StateRecording,
        i: usize,
        mu: &[f64],
    ) -> Result<f64, BenchError> {
        recording.set_state(&mut self.evaluator, self.states[i])?;
        let linear = self.evaluator.constraints().max_violation(mu);
        if self.evaluator.nonlinear_constraints().is_none() {
            return Ok(linear);
        }
        self.evaluator
            .modes_for(&mut self.workspace, mu, &mut self.modes);
        self.evaluator.set_modes(&self.modes)?;
        let Some(cone) = self.evaluator.nonlinear_constraints() else {
            return Ok(linear);
        };
        self.cone_values.resize(cone.constraint_count(), 0.0);
        cone.values(&mut self.workspace, mu, &mut self.cone_values);
        Ok(linear.max(cone.max_violation(&self.cone_values)))
    }
}
