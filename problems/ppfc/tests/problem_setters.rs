//! Changing a built OCP without rebuilding it: its joint limits, and the cost of a chosen set of
//! its named terms in one evaluation.

#[path = "support/straight_controller.rs"]
mod straight;

use std::sync::Arc;

use mpc_core::{Problem, TermSelection};
use mpc_kinematics::JointLimits;
use mpc_kinematics::{Chain, PANDA_READY};
use nalgebra::{Isometry3, Vector3};
use ppfc::{CostTerm, DesiredPath, PpfcError, PpfcParameters, PpfcProblem};
use straight::straight_controller;

fn problem() -> PpfcProblem {
    problem_with(PpfcParameters {
        acceleration_limits: true,
        ..PpfcParameters::default()
    })
}

fn problem_with(parameters: PpfcParameters) -> PpfcProblem {
    let chain = Chain::panda().with_tool(Isometry3::translation(0.0, 0.0, 0.1));
    let mut ws = chain.workspace();
    chain.update(&PANDA_READY, &mut ws).unwrap();
    let start = *ws.position();
    let normal = ws.tool_axis();
    let points = (0..40)
        .map(|k| start + Vector3::y() * (2.5e-4 * k as f64))
        .collect();
    let path = Arc::new(DesiredPath::new(points, vec![normal; 40]).unwrap());
    let mut problem = PpfcProblem::new(chain, path, parameters).unwrap();
    problem
        .set_state(&PANDA_READY, &[0.1; 7], &[0.0; 7], 0)
        .unwrap();
    problem
}

#[test]
fn joint_limits_are_set_on_the_problem_without_rebuilding_the_chain() {
    let mut problem = problem();
    let (n, hp) = (problem.dof(), problem.horizon());
    let chain_limits = problem.chain().limits().clone();
    let mut limits = chain_limits.clone();
    limits.position_max[3] = PANDA_READY[3] + 0.005;
    limits.position_min[6] = f64::NEG_INFINITY;
    limits.position_max[6] = f64::INFINITY;
    limits.velocity_max[1] = 0.5;
    limits.acceleration_max[2] = 1.0;
    problem.set_joint_limits(&limits).unwrap();

    let constraints = problem.constraints();
    let linear = constraints.linear().unwrap();
    for i in 0..hp {
        assert_eq!(linear.upper()[i * n + 3], PANDA_READY[3] + 0.005);
        assert_eq!(linear.lower()[i * n + 6], f64::NEG_INFINITY);
        assert_eq!(linear.upper()[i * n + 6], f64::INFINITY);
        assert_eq!(linear.upper()[hp * n + i * n + 1], 0.5);
        assert_eq!(linear.lower()[hp * n + i * n + 1], -0.5);
        assert_eq!(constraints.upper()[i * n + 2], 1.0);
        assert_eq!(constraints.lower()[i * n + 2], -1.0);
    }
    assert_eq!(
        problem.chain().limits(),
        &chain_limits,
        "the chain is unchanged"
    );
    // The free response and the new sides agree: q̇₀ = 0.1 rad/s on every joint moves joint 3
    // beyond its new upper limit within the horizon at µ = 0.
    let zero = vec![0.0; problem.dimension()];
    assert!(problem.constraints().max_violation(&zero) > 0.0);
}

#[test]
fn bad_joint_limits_are_errors_naming_the_table_and_joint() {
    let mut problem = problem();
    let good = problem.chain().limits().clone();
    type Spoil = fn(&mut JointLimits);
    let cases: [(Spoil, &str, &str); 5] = [
        (
            |l| l.position_max.truncate(6),
            "limits.position_max",
            "expected 7",
        ),
        (
            |l| l.position_min[2] = f64::NAN,
            "limits.position_min",
            "joint 2",
        ),
        (
            |l| l.position_min[4] = l.position_max[4],
            "limits.position_min",
            "joint 4",
        ),
        (
            |l| l.velocity_max[5] = 0.0,
            "limits.velocity_max",
            "joint 5",
        ),
        (
            |l| l.acceleration_max[0] = f64::NAN,
            "limits.acceleration_max",
            "joint 0",
        ),
    ];
    let before = problem.constraints().clone();
    for (spoil, field, names) in cases {
        let mut limits = good.clone();
        spoil(&mut limits);
        match problem.set_joint_limits(&limits) {
            Err(PpfcError::InvalidParameter { field: f, reason }) => {
                assert_eq!(f, field, "{reason}");
                assert!(reason.contains(names), "{reason}");
            }
            other => panic!("{field}: expected an error, got {other:?}"),
        }
        assert_eq!(
            problem.constraints(),
            &before,
            "a refused table changes nothing"
        );
    }
}

#[test]
fn a_selection_of_terms_is_their_sum_in_one_evaluation() {
    let problem = problem();
    let mut ws = problem.workspace();
    let m = problem.dimension();
    let mu: Vec<f64> = (0..m).map(|i| 0.3 * ((i as f64) * 0.7).sin()).collect();
    let terms = problem.cost_terms().unwrap();
    let mut scratch = vec![0.0; m];
    let all = TermSelection::all(terms.term_count());
    for selection in [
        TermSelection::single(0) | TermSelection::single(1),
        TermSelection::single(2) | TermSelection::single(5),
        all,
        TermSelection::NONE,
    ] {
        let mut expected_gradient = vec![0.0; m];
        let mut single = vec![0.0; m];
        let mut expected = 0.0;
        for term in selection.iter() {
            expected += terms.term_cost_gradient(&mut ws, term, &mu, &mut single);
            for (e, s) in expected_gradient.iter_mut().zip(&single) {
                *e += s;
            }
        }
        let mut gradient = vec![f64::NAN; m];
        let value =
            terms.selected_cost_gradient(&mut ws, selection, &mu, &mut gradient, &mut scratch);
        let scale = expected.abs().max(1.0);
        assert!(
            (value - expected).abs() <= 1e-12 * scale,
            "{selection:?}: {value} vs {expected}"
        );
        for (g, e) in gradient.iter().zip(&expected_gradient) {
            assert!(
                (g - e).abs() <= 1e-12 * e.abs().max(1.0),
                "{selection:?}: {g} vs {e}"
            );
        }
    }
    let mut gradient = vec![0.0; m];
    let full = problem.cost_gradient(&mut ws, &mu, &mut gradient);
    let selected = terms.selected_cost_gradient(&mut ws, all, &mu, &mut gradient, &mut scratch);
    assert!((full - selected).abs() <= 1e-12 * full.abs().max(1.0));
    let mask = CostTerm::PlaneDistance.bit() | CostTerm::Alignment.bit();
    let pair = problem.evaluate(&mut ws, &mu, None, mask);
    let from_selection = terms.selected_cost_gradient(
        &mut ws,
        TermSelection::single(0) | TermSelection::single(1),
        &mu,
        &mut gradient,
        &mut scratch,
    );
    assert_eq!(pair, from_selection);
}

#[test]
fn the_terminal_weight_scales_the_last_steps_path_terms_only() {
    // f_w − f_1 = (w − 1) ℓ_g,v(last step): the difference between horizons h and h − 1 of the
    // same inputs' path terms is that last step (the prediction of the first h − 1 steps does not
    // depend on the last input).
    let with = |horizon, terminal_weight| {
        problem_with(PpfcParameters {
            horizon,
            terminal_weight,
            ..PpfcParameters::default()
        })
    };
    let path_terms = CostTerm::PlaneDistance.bit()
        | CostTerm::Alignment.bit()
        | CostTerm::TangentialVelocity.bit();
    let mu: Vec<f64> = (0..56).map(|i| 0.3 * ((i as f64) * 0.7).sin()).collect();
    let cost = |problem: &PpfcProblem, mu: &[f64]| {
        problem.evaluate(&mut problem.workspace(), mu, None, path_terms)
    };
    let last = cost(&with(8, 1.0), &mu) - cost(&with(7, 1.0), &mu[..49]);
    let weighted = cost(&with(8, 4.0), &mu);
    let expected = cost(&with(8, 1.0), &mu) + 3.0 * last;
    assert!(
        (weighted - expected).abs() <= 1e-9 * expected.abs(),
        "{weighted} vs {expected}"
    );
    let others = CostTerm::Input.bit() | CostTerm::InputRate.bit() | CostTerm::JointVelocity.bit();
    let unweighted = with(8, 1.0).evaluate(&mut with(8, 1.0).workspace(), &mu, None, others);
    assert_eq!(
        with(8, 4.0).evaluate(&mut with(8, 4.0).workspace(), &mu, None, others),
        unweighted
    );
}

/// The controller's limits change together: a tighter velocity limit on one joint holds in
/// every command the limit stage lets out, and the OCP's bounds move with it.
#[test]
fn a_controller_takes_new_joint_limits_in_its_ocp_limit_stage_and_guard() {
    let mut controller = straight_controller(Chain::panda(), 200, 8);
    let mut limits = controller.problem().chain().limits().clone();
    let slow = 0.01;
    for l in 0..7 {
        limits.velocity_max[l] = slow;
    }
    controller.set_joint_limits(&limits).unwrap();
    let n = 7;
    let hp = controller.problem().horizon();
    let linear = controller.problem().constraints().linear().unwrap();
    assert_eq!(linear.upper()[hp * n], slow);
    let mut q = PANDA_READY.to_vec();
    let dt = controller.problem().parameters().dt;
    for _ in 0..60 {
        controller.step(&q, Some(0.8e-3)).unwrap();
        for (l, v) in controller.command().iter().enumerate() {
            assert!(v.abs() <= slow * (1.0 + 1e-12), "joint {l}: {v} rad/s");
            q[l] += v * dt;
        }
    }
    let mut bad = limits.clone();
    bad.jerk_max[3] = -1.0;
    let before = controller.problem().constraints().clone();
    assert!(controller.set_joint_limits(&bad).is_err());
    assert_eq!(controller.problem().constraints(), &before);
}
