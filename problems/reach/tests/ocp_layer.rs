//! The reach problem on the OCP layer against the hand-written one: the same cost, gradient and
//! state rows at every point, the same modes, and the same optimum through the mode loop on the
//! same states.

use mpc_core::ocp::ShootingProblem;
use mpc_core::{DiscreteModes, ModeLoop, ModeLoopSettings, Problem, SolverSettings};
use mpc_reach::{Limits, ReachConfig, ReachOcp, ReachProblem, Weights};
use mpc_solvers::{
    check_derivatives_with_modes, AnySolver, ClarabelSqp, ClarabelSqpSettings, DerivativeSuite,
    QpForm, SolverKind,
};

fn config() -> ReachConfig {
    ReachConfig::new(vec![0.5, 0.4, 0.3], vec![[0.75, 0.8], [-0.8, 0.6]])
        .with_horizon(10)
        .with_dt(0.05)
        .with_weights(Weights {
            goal: 10.0,
            velocity: 0.05,
            input: 0.001,
        })
        .with_limits(Limits::uniform(3, [-2.8, 2.8], 3.0, 8.0))
}

/// The states the comparisons run at: (q₀, q̇₀).
const STATES: [([f64; 3], [f64; 3]); 3] = [
    ([0.2, 0.6, 0.3], [2.5, 0.5, 0.0]),
    ([1.2, -0.4, 0.9], [-1.0, 0.8, 2.0]),
    ([-0.5, 1.5, -1.0], [0.0, -2.9, 1.0]),
];

fn pair(q: &[f64], qd: &[f64]) -> (ReachProblem, ShootingProblem<ReachOcp>) {
    let mut hand = config().build().unwrap();
    hand.set_state(q, qd).unwrap();
    let layer = ReachOcp::new(config()).unwrap().shooting(q, qd).unwrap();
    (hand, layer)
}

fn inputs(seed: f64) -> Vec<f64> {
    (0..30)
        .map(|i| 6.0 * (0.7 * i as f64 + seed).sin())
        .collect()
}

#[test]
fn reach_on_the_layer_has_the_hand_written_cost_gradient_and_rows() {
    for (q, qd) in STATES {
        let (mut hand, mut layer) = pair(&q, &qd);
        let modes = [0, 1, 1, 0, 1, 0, 0, 1, 1, 1];
        hand.set_modes(&modes).unwrap();
        layer.set_modes(&modes).unwrap();
        let (mut hw, mut lw) = (hand.workspace(), layer.workspace());
        for seed in [0.0, 1.3, 2.9] {
            let mu = inputs(seed);
            let (mut gh, mut gl) = (vec![0.0; 30], vec![0.0; 30]);
            let (ch, cl) = (
                hand.cost_gradient(&mut hw, &mu, &mut gh),
                layer.cost_gradient(&mut lw, &mu, &mut gl),
            );
            assert!(
                (ch - cl).abs() <= 1e-12 * ch.abs().max(1.0),
                "cost {ch} vs {cl}"
            );
            for (a, b) in gh.iter().zip(&gl) {
                assert!(
                    (a - b).abs() <= 1e-11 * a.abs().max(1.0),
                    "gradient {a} vs {b}"
                );
            }
            let (rows_hand, rows_layer) = (
                hand.constraints().linear().unwrap(),
                layer.constraints().linear().unwrap(),
            );
            assert_eq!(rows_hand.rows(), rows_layer.rows());
            for row in 0..rows_hand.rows() {
                let (a, b) = (
                    rows_hand.row_value(row, &mu),
                    rows_layer.row_value(row, &mu),
                );
                assert!(
                    (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                    "row {row}: {a} vs {b}"
                );
                assert_eq!(rows_hand.lower()[row], rows_layer.lower()[row]);
                assert_eq!(rows_hand.upper()[row], rows_layer.upper()[row]);
            }
            assert!(
                layer.nonlinear_constraints().is_none(),
                "the joint limits are linear rows"
            );
            let (mut mh, mut ml) = (vec![0; 10], vec![0; 10]);
            hand.modes_for(&mut hw, &mu, &mut mh);
            layer.modes_for(&mut lw, &mu, &mut ml);
            assert_eq!(mh, ml);
        }
    }
}

/// The mode loop's optimum of `problem` from zero inputs with `kind`.
fn optimum<P: DiscreteModes>(problem: &mut P, kind: SolverKind, what: &str) -> Vec<f64> {
    let settings = SolverSettings::default().with_tolerance(1e-10);
    let mut workspace = problem.workspace();
    let mut mu = vec![0.0; problem.dimension()];
    let report = ModeLoop::new()
        .run(
            problem,
            &mut workspace,
            &mut AnySolver::new(kind),
            &mut mu,
            &settings,
            &ModeLoopSettings::default(),
        )
        .unwrap();
    assert!(
        report.solve.status.is_converged(),
        "{kind} {what}: {report:?}"
    );
    mu
}

#[test]
fn reach_on_the_layer_reaches_the_hand_written_optimum() {
    for kind in [SolverKind::PgSqp, SolverKind::ClarabelSqp] {
        for (q, qd) in STATES {
            let (mut hand, mut layer) = pair(&q, &qd);
            let mu_hand = optimum(&mut hand, kind, "hand-written");
            let mu_layer = optimum(&mut layer, kind, "layer");
            assert_eq!(hand.modes(), layer.modes(), "{kind}");
            let gap = mu_hand
                .iter()
                .zip(&mu_layer)
                .fold(0.0_f64, |g, (a, b)| g.max((a - b).abs()));
            assert!(
                gap <= 1e-8,
                "{kind} at {q:?}, {qd:?}: the optima differ by {gap}"
            );
        }
    }
}

#[test]
fn reach_on_the_layer_passes_the_derivative_suite_with_random_modes() {
    let (q, qd) = STATES[1];
    let (mut hand, mut layer) = pair(&q, &qd);
    let suite = DerivativeSuite::default()
        .with_samples(20)
        .with_sampling(5.0, 0.0)
        .with_input_dimension(3);
    let centre = vec![0.0; 30];
    let mut workspace = layer.workspace();
    let modes = layer.modes().to_vec();
    let report = check_derivatives_with_modes(&mut layer, &mut workspace, &centre, 2, &suite);
    assert!(
        report.as_ref().is_ok_and(|r| r.passed() && r.samples == 20),
        "{report:?}"
    );
    assert_eq!(
        layer.modes(),
        modes,
        "the suite restores the problem's modes"
    );
    let mut workspace = hand.workspace();
    let report = check_derivatives_with_modes(&mut hand, &mut workspace, &centre, 2, &suite);
    assert!(report.as_ref().is_ok_and(|r| r.passed()), "{report:?}");
    let mut workspace = layer.workspace();
    let error = check_derivatives_with_modes(&mut layer, &mut workspace, &centre, 0, &suite);
    assert!(error.is_err(), "no mode value to draw");
}

/// The layer's linear state rows claim their state entries ([`mpc_core::StageStructure::state_row`]):
/// Clarabel-SQP with every QP in multiple-shooting form (the rows on the state variables) reaches
/// the optimum of the condensed form.
#[test]
fn clarabel_sqp_in_multiple_shooting_form_reaches_the_condensed_optimum() {
    let solve = |form: QpForm, q: &[f64], qd: &[f64]| {
        let (_, mut layer) = pair(q, qd);
        let settings = ClarabelSqpSettings::default()
            .with_qp_form(form)
            .with_unconstrained_steps(false);
        let mut solver = ClarabelSqp::with_settings(settings).unwrap();
        let mut workspace = layer.workspace();
        let mut mu = vec![0.0; layer.dimension()];
        let report = ModeLoop::new()
            .run(
                &mut layer,
                &mut workspace,
                &mut solver,
                &mut mu,
                &SolverSettings::default(),
                &ModeLoopSettings::default(),
            )
            .unwrap();
        assert!(report.solve.status.is_converged(), "{form:?}: {report:?}");
        (mu, report.solve.cost, report.solve.max_violation)
    };
    for (q, qd) in STATES {
        let (condensed, condensed_cost, _) = solve(QpForm::Condensed, &q, &qd);
        let (shooting, cost, violation) = solve(QpForm::MultipleShooting, &q, &qd);
        // Both stop at the default optimality tolerance 1e-8; along the input weight's flat
        // directions (curvature of order 1e-3) that leaves the inputs ~1e-5 apart.
        let gap = condensed
            .iter()
            .zip(&shooting)
            .fold(0.0_f64, |g, (a, b)| g.max((a - b).abs()));
        assert!(
            (cost - condensed_cost).abs() <= 1e-9 * condensed_cost.abs().max(1.0)
                && gap <= 1e-5
                && violation <= 1e-9,
            "at {q:?}, {qd:?}: costs {cost} vs {condensed_cost}, gap {gap}, violation {violation}"
        );
    }
}
