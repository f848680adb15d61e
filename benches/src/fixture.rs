//! The recorded states every benchmark runs on.

use mpc_core::{ModeLoopSettings, SolverSettings};
use ppfc::bench::{BenchError, BenchOptions, HorizonCase, StateRecording};
use ppfc::PpfcProblem;

/// The OCP at one horizon, set to each benchmarked state, with the state's warm start.
#[derive(Debug, Clone)]
pub struct HorizonStates {
    /// The horizon h_p.
    pub horizon: usize,
    /// One problem per state (the recorded state set, modes frozen at k₀).
    pub problems: Vec<PpfcProblem>,
    /// The warm start of each state ([`HorizonCase`]'s).
    pub warm_starts: Vec<Vec<f64>>,
}

/// The default scenario's closed loop recorded with PG-SQP, `states` states spread over it, and
/// the OCP at every benchmarked horizon on them. Deterministic: the scenario is seeded and the
/// recording has no wall-time budget.
#[derive(Debug, Clone)]
pub struct Fixture {
    /// The settings of every benchmarked solve (the controller's; 1 s budget).
    pub settings: SolverSettings,
    /// The Algorithm 2 settings (the controller's).
    pub loop_settings: ModeLoopSettings,
    /// One entry per horizon, in the order given.
    pub horizons: Vec<HorizonStates>,
}

impl Fixture {
    /// Records the default scenario and prepares `states` states at each of `horizons`.
    ///
    /// # Errors
    /// What the recording or the preparation of the warm starts returns.
    pub fn new(horizons: &[usize], states: usize) -> Result<Self, BenchError> {
        let options = BenchOptions::default();
        let recording = StateRecording::record(&options.scenario()?, None)?;
        let selected = recording.select(states);
        let (settings, loop_settings) = options.solver_settings(&recording);
        let horizons = horizons
            .iter()
            .map(|&horizon| {
                let case =
                    HorizonCase::new(&recording, horizon, &selected, &settings, &loop_settings)?;
                let problems = (0..case.len())
                    .map(|i| case.problem_at(&recording, i))
                    .collect::<Result<_, _>>()?;
                Ok(HorizonStates {
                    horizon,
                    problems,
                    warm_starts: (0..case.len())
                        .map(|i| case.warm_start(i).to_vec())
                        .collect(),
                })
            })
            .collect::<Result<_, BenchError>>()?;
        Ok(Self {
            settings,
            loop_settings,
            horizons,
        })
    }
}
