//! Configuration and between-solve validation: one case per error class, each naming its field.

use mpc_core::{CoreError, DiscreteModes};
use mpc_reach::{Limits, ReachConfig, ReachError, Weights};

fn valid() -> ReachConfig {
    ReachConfig::new(vec![0.5, 0.4], vec![[0.6, 0.3], [-0.2, 0.7]]).with_limits(Limits::uniform(
        2,
        [-2.5, 2.5],
        3.0,
        20.0,
    ))
}

/// Validates `config` and checks the error and that its message names `field`.
fn rejects(config: ReachConfig, expected: ReachError, field: &str) {
    let error = config.validate().unwrap_err();
    assert_eq!(error, expected);
    assert!(
        error.to_string().contains(field),
        "{error} should name {field}"
    );
    assert_eq!(config.build().unwrap_err(), expected, "build validates too");
}

#[test]
fn a_valid_config_builds() {
    let problem = valid().build().unwrap();
    assert_eq!(
        (problem.joints(), problem.horizon(), problem.dt()),
        (2, 10, 0.05)
    );
    // At rest at q = 0 the tip is at (0.9, 0), nearest to goal 0.
    assert_eq!(problem.modes(), &[0; 10]);
    assert!(ReachConfig::new(vec![1.0], vec![[1.0, 0.0]])
        .validate()
        .is_ok());
}

#[test]
fn links() {
    let mut c = valid();
    c.link_lengths.clear();
    rejects(c, ReachError::NoLinks, "link_lengths");
    let mut c = valid();
    c.link_lengths[1] = -0.1;
    rejects(
        c,
        ReachError::NonPositiveLinkLength {
            index: 1,
            value: -0.1,
        },
        "link_lengths[1]",
    );
}

#[test]
fn horizon_and_period() {
    rejects(valid().with_horizon(0), ReachError::ZeroHorizon, "horizon");
    rejects(
        valid().with_dt(-0.01),
        ReachError::NonPositiveDt { value: -0.01 },
        "dt",
    );
}

#[test]
fn weights() {
    let weights = Weights {
        velocity: -1.0,
        ..Weights::default()
    };
    rejects(
        valid().with_weights(weights),
        ReachError::NegativeWeight {
            field: "weights.velocity",
            value: -1.0,
        },
        "weights.velocity",
    );
}

#[test]
fn non_finite_values() {
    let nan = |field: &str, value: f64| ReachError::NonFinite {
        field: field.into(),
        value,
    };
    let mut c = valid();
    c.link_lengths[0] = f64::INFINITY;
    rejects(c, nan("link_lengths[0]", f64::INFINITY), "link_lengths[0]");
    rejects(
        valid().with_dt(f64::INFINITY),
        nan("dt", f64::INFINITY),
        "dt",
    );
    let mut c = valid();
    c.goals[1][0] = f64::NEG_INFINITY;
    rejects(c, nan("goals[1]", f64::NEG_INFINITY), "goals[1]");
    let mut c = valid();
    c.weights.input = f64::INFINITY;
    rejects(c, nan("weights.input", f64::INFINITY), "weights.input");
    // NaN is never a valid number (and NaN ≠ NaN, so compare by message).
    let mut c = valid();
    c.limits.position_max[1] = f64::NAN;
    let error = c.validate().unwrap_err();
    assert!(
        matches!(&error, ReachError::NonFinite { field, .. } if field == "limits.position_max[1]")
    );
    let mut c = valid();
    c.weights.goal = f64::NAN;
    assert!(
        matches!(c.validate(), Err(ReachError::NonFinite { field, .. }) if field == "weights.goal")
    );
    // Infinite limits switch a side off and are accepted.
    assert!(valid().with_limits(Limits::unlimited(2)).validate().is_ok());
}

#[test]
fn goals() {
    let mut c = valid();
    c.goals.clear();
    rejects(c, ReachError::NoGoals, "goals");
}

#[test]
fn limits() {
    let mut c = valid();
    c.limits.input_max.pop();
    rejects(
        c,
        ReachError::WrongLength {
            field: "limits.input_max",
            expected: 2,
            found: 1,
        },
        "limits.input_max",
    );
    let mut c = valid();
    c.limits.position_min[0] = 3.0;
    rejects(
        c,
        ReachError::EmptyLimit {
            field: "limits.position",
            joint: 0,
            lower: 3.0,
            upper: 2.5,
        },
        "limits.position",
    );
    let mut c = valid();
    c.limits.velocity_max[1] = -1.0;
    rejects(
        c,
        ReachError::EmptyLimit {
            field: "limits.velocity_max",
            joint: 1,
            lower: 1.0,
            upper: -1.0,
        },
        "limits.velocity_max",
    );
    let mut c = valid();
    c.limits.position_min[1] = f64::INFINITY;
    c.limits.position_max[1] = f64::INFINITY;
    assert!(matches!(
        c.validate(),
        Err(ReachError::EmptyLimit {
            field: "limits.position",
            joint: 1,
            ..
        })
    ));
}

#[test]
fn between_solves() {
    let mut problem = valid().with_horizon(3).build().unwrap();
    assert_eq!(
        problem.set_state(&[0.0], &[0.0, 0.0]),
        Err(ReachError::WrongLength {
            field: "state position",
            expected: 2,
            found: 1
        })
    );
    assert!(matches!(
        problem.set_state(&[0.0, 0.0], &[0.0, f64::NAN]),
        Err(ReachError::NonFinite { field, .. }) if field == "state velocity[1]"
    ));
    assert_eq!(problem.set_goals(&[]), Err(ReachError::NoGoals));
    assert_eq!(
        problem.set_modes(&[0, 2, 1]),
        Err(CoreError::InvalidMode {
            index: 1,
            value: 2,
            reason: "there are only 2 goals".into()
        })
    );
    assert!(matches!(
        problem.set_modes(&[0, 1]),
        Err(CoreError::DimensionMismatch {
            expected: 3,
            found: 2,
            ..
        })
    ));
    // Fewer goals: modes that no longer name a goal fall back to goal 0.
    problem.set_modes(&[1, 0, 1]).unwrap();
    problem.set_goals(&[[1.0, 1.0]]).unwrap();
    assert_eq!(problem.modes(), &[0, 0, 0]);
}
