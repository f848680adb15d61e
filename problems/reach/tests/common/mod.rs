//! Shared helpers of the integration tests: seeded random problems, states, modes and inputs.

#![allow(dead_code)]

use mpc_core::DiscreteModes;
use mpc_reach::{Limits, ReachConfig, ReachProblem, Weights};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded generator, so every failure is reproducible.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A random arm (1–4 links), horizon (1–6), period, weights and goals (1–4), with a random
/// state and random frozen modes.
pub fn random_problem(rng: &mut ChaCha8Rng) -> ReachProblem {
    let joints = rng.random_range(1..=4);
    let link_lengths = (0..joints).map(|_| rng.random_range(0.2..1.0)).collect();
    let goals = (0..rng.random_range(1..=4))
        .map(|_| [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)])
        .collect();
    let config = ReachConfig::new(link_lengths, goals)
        .with_horizon(rng.random_range(1..=6))
        .with_dt(rng.random_range(0.02..0.2))
        .with_weights(Weights {
            goal: rng.random_range(0.1..10.0),
            velocity: rng.random_range(0.0..1.0),
            input: rng.random_range(0.0..0.1),
        })
        .with_limits(Limits::uniform(joints, [-3.0, 3.0], 5.0, 50.0));
    let mut problem = config.build().expect("valid random config");
    let position = random_vector(rng, joints, 3.0);
    let velocity = random_vector(rng, joints, 2.0);
    problem.set_state(&position, &velocity).unwrap();
    let modes: Vec<usize> = (0..problem.horizon())
        .map(|_| rng.random_range(0..problem.goals().len()))
        .collect();
    problem.set_modes(&modes).unwrap();
    problem
}

/// `len` entries uniform in `[−scale, scale]`.
pub fn random_vector(rng: &mut ChaCha8Rng, len: usize, scale: f64) -> Vec<f64> {
    (0..len).map(|_| rng.random_range(-scale..scale)).collect()
}
