//! The linear constraint map `A µ + c` against the step-by-step prediction, the input bounds,
//! the state update and the warm-start shift.

mod common;

use mpc_core::Problem;
use mpc_reach::{Limits, ReachConfig};

#[test]
fn constraint_map_agrees_with_the_prediction() {
    let mut rng = common::rng(3);
    for _ in 0..200 {
        let problem = common::random_problem(&mut rng);
        let (joints, m) = (problem.joints(), problem.dimension());
        let mu = common::random_vector(&mut rng, m, 10.0);
        let mut positions = vec![0.0; m];
        let mut velocities = vec![0.0; m];
        problem.predict(&mu, &mut positions, &mut velocities);

        let linear = problem.constraints().linear().expect("state constraints");
        assert_eq!((linear.rows(), linear.matrix().cols()), (2 * m, m));
        let mut rows = vec![0.0; 2 * m];
        linear.apply(&mu, &mut rows);
        // Rows per step: N positions, then N velocities.
        for (step, block) in rows.chunks_exact(2 * joints).enumerate() {
            let states = step * joints..(step + 1) * joints;
            for (a, b) in block[..joints].iter().zip(&positions[states.clone()]) {
                assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "q: {a} vs {b}");
            }
            for (a, b) in block[joints..].iter().zip(&velocities[states]) {
                assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "q̇: {a} vs {b}");
            }
        }
    }
}

#[test]
fn limits_become_bounds_and_state_rows() {
    let limits = Limits {
        position_min: vec![-1.0, -2.0],
        position_max: vec![1.5, 2.5],
        velocity_max: vec![3.0, 4.0],
        input_max: vec![10.0, 20.0],
    };
    let problem = ReachConfig::new(vec![0.5, 0.5], vec![[0.5, 0.5]])
        .with_horizon(3)
        .with_limits(limits)
        .build()
        .unwrap();
    let set = problem.constraints();
    assert_eq!(set.upper(), &[10.0, 20.0, 10.0, 20.0, 10.0, 20.0]);
    assert_eq!(set.lower(), &[-10.0, -20.0, -10.0, -20.0, -10.0, -20.0]);
    let linear = set.linear().unwrap();
    for step in 0..3 {
        let rows = 4 * step..4 * step + 4;
        assert_eq!(&linear.lower()[rows.clone()], &[-1.0, -2.0, -3.0, -4.0]);
        assert_eq!(&linear.upper()[rows], &[1.5, 2.5, 3.0, 4.0]);
    }
    // At rest at q = 0, with zero inputs, every constraint holds.
    assert!(set.is_feasible(&[0.0; 6], 0.0));
}

#[test]
fn set_state_updates_the_free_response() {
    let mut problem = ReachConfig::new(vec![1.0, 1.0], vec![[1.0, 1.0]])
        .with_horizon(2)
        .with_dt(0.1)
        .build()
        .unwrap();
    problem.set_state(&[0.5, -1.0], &[2.0, 3.0]).unwrap();
    assert_eq!(
        (problem.position(), problem.velocity()),
        (&[0.5, -1.0][..], &[2.0, 3.0][..])
    );
    let offset = problem.constraints().linear().unwrap().offset();
    let expected = [0.7, -0.7, 2.0, 3.0, 0.9, -0.4, 2.0, 3.0];
    for (c, e) in offset.iter().zip(&expected) {
        assert!((c - e).abs() < 1e-12, "{offset:?} vs {expected:?}");
    }
}

#[test]
fn shift_warm_start_drops_the_first_block_and_repeats_the_last() {
    let problem = ReachConfig::new(vec![1.0, 1.0], vec![[1.0, 1.0]])
        .with_horizon(3)
        .build()
        .unwrap();
    let mut mu = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    problem.shift_warm_start(&mut mu);
    assert_eq!(mu, [3.0, 4.0, 5.0, 6.0, 5.0, 6.0]);

    let single = ReachConfig::new(vec![1.0], vec![[1.0, 0.0]])
        .with_horizon(1)
        .build()
        .unwrap();
    let mut mu = [7.0];
    single.shift_warm_start(&mut mu);
    assert_eq!(mu, [7.0]);
}
