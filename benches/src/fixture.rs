//! The recorded states every benchmark runs on.

use crate::bench::{BenchError, BenchOptions, HorizonCase};
use mpc_core::{ModeLoopSettings, SolverSettings};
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

/// At every benchmarked horizon, the default scenario's closed loop at that horizon recorded with
/// PG-SQP and the OCP on `states` states spread over it. Deterministic: the scenario is seeded
/// and the recordings have no wall-time budget. Setting up runs one whole closed loop per horizon
/// (about 20,000 cycles each; seconds at h_p = 32 in a release build).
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
    /// Records the default scenario at each of `horizons` and prepares `states` states of each.
    ///
    /// # Errors
    /// [`BenchError::InvalidOption`] for no horizon, [`BenchError::TooFewCycles`] for a recording
    /// of fewer than two cycles; what a recording returns.
    pub fn new(horizons: &[usize], states: usize) -> Result<Self, BenchError> {
        Self::with_options(&BenchOptions::default(), horizons, states)
    }

    /// As [`Fixture::new`] on the scenario `options` describe (its `--config`, `--seed` and
    /// `--tilt-cone-deg`; its horizons and state count are not used).
    ///
    /// # Errors
    /// As [`Fixture::new`], and an invalid option or scenario.
    pub fn with_options(
        options: &BenchOptions,
        horizons: &[usize],
        states: usize,
    ) -> Result<Self, BenchError> {
        options.validate()?;
        let mut settings = None;
        let mut prepared = Vec::with_capacity(horizons.len());
        for &horizon in horizons {
            let recording = options.record_at(horizon)?;
            settings.get_or_insert_with(|| options.solver_settings(&recording));
            let case = HorizonCase::new(&recording, &recording.select(states))?;
            prepared.push(HorizonStates {
                horizon,
                problems: (0..case.len())
                    .map(|i| case.problem_at(&recording, i))
                    .collect::<Result<_, _>>()?,
                warm_starts: (0..case.len())
                    .map(|i| case.warm_start(i).to_vec())
                    .collect(),
            });
        }
        let Some((settings, loop_settings)) = settings else {
            return Err(BenchError::InvalidOption {
                option: "horizons",
                reason: "give at least one horizon".into(),
            });
        };
        Ok(Self {
            settings,
            loop_settings,
            horizons: prepared,
        })
    }
}
