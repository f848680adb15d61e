//! Soft constraints ([`Softened`]): exactness of the ℓ1 penalty on problems with a known answer,
//! the Hock–Schittkowski HS71 optimum kept when its rows are softened with large weights, a
//! receding-horizon corridor MPC that starts outside its corridor and moves back into it (where
//! the hard problem has no feasible point), the softened derivatives checked against finite
//! differences, and the declaration errors.

use mpc_core::{
    ConstraintKind, ConstraintRow, Constraints, Problem, RecedingHorizon, SoftRow, Softened,
    SolveStatus, Solver, SolverSettings,
};
use mpc_solvers::{
    check_constraint_jacobian, check_curvature, check_gradient, AnySolver, GradientCheckOptions,
    PgSqp, SolverKind,
};
use mpc_tests::corridor::{Corridor, CORRIDOR, DT, N};
use mpc_tests::hock_schittkowski::{self, Offer};

const SOLVERS: [SolverKind; 2] = [SolverKind::PgSqp, SolverKind::ClarabelSqp];

fn settings() -> SolverSettings {
    SolverSettings::default()
        .with_tolerance(1e-9)
        .with_max_iterations(200)
}

/// `min ½(µ − 3)²` subject to the bound `µ ≤ 1` (multiplier 2 at the hard optimum µ = 1).
#[derive(Debug)]
struct Square {
    constraints: Constraints,
}

impl Square {
    fn new() -> Self {
        let constraints =
            Constraints::with_bounds(vec![f64::NEG_INFINITY], vec![1.0]).expect("valid bounds");
        Self { constraints }
    }
}

impl Problem for Square {
    type Workspace = ();
    fn dimension(&self) -> usize {
        1
    }
    fn workspace(&self) {}
    fn constraints(&self) -> &Constraints {
        &self.constraints
    }
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        0.5 * (mu[0] - 3.0).powi(2)
    }
    fn cost_gradient(&self, _: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        gradient[0] = mu[0] - 3.0;
        self.cost(&mut (), mu)
    }
}

#[test]
fn a_soft_bound_holds_once_the_l1_weight_exceeds_its_multiplier() {
    // min ½(µ − 3)² + ρ max(µ − 1, 0) + ½ w max(µ − 1, 0)²: for ρ ≥ 2 the minimiser is µ = 1;
    // below, µ = 1 + (2 − ρ)/(1 + w).
    for (rho, w, expected) in [
        (10.0, 0.0, 1.0),
        (2.5, 0.0, 1.0),
        (1.0, 0.0, 2.0),
        (1.0, 1.0, 1.5),
        (0.0, 3.0, 1.5),
    ] {
        let soft = Softened::new(
            Square::new(),
            vec![SoftRow::bound(0, rho).with_quadratic(w)],
        )
        .expect("valid soft row");
        for kind in SOLVERS {
            let mut z = vec![0.0; soft.dimension()];
            let mut workspace = soft.workspace();
            soft.lift(&mut workspace, &[4.0], &mut z);
            assert_eq!(z, [4.0, 3.0], "the slack starts at the violation");
            let report = AnySolver::new(kind)
                .solve(&soft, &mut workspace, &mut z, &settings())
                .expect("valid arguments");
            assert!(
                report.status.is_converged(),
                "{kind} ρ {rho} w {w}: {report:?}"
            );
            assert!(
                (z[0] - expected).abs() < 1e-7,
                "{kind} ρ {rho} w {w}: µ = {} (expected {expected})",
                z[0]
            );
            let violation = (z[0] - 1.0).max(0.0);
            assert!(
                (soft.slacks(&z)[0] - violation).abs() < 1e-7,
                "{kind}: the slack {} is the violation {violation}",
                z[1]
            );
        }
    }
}

#[test]
fn hs71_keeps_its_optimum_with_every_kind_of_row_softened() {
    // HS71: the product row g₁ ≥ 25 (multiplier ≈ 0.55), the sphere g₂ = 40 (≈ 0.16) and the
    // bound x₁ ≥ 1 (≈ 1.09) are active at x*; ρ = 100 exceeds every multiplier, so the
    // softened problem has the same minimiser, with zero slacks.
    let case = hock_schittkowski::by_name("HS71").expect("in the collection");
    let x_star = case.optimum_point().expect("published").to_vec();
    for offer in [Offer::ExactHessian, Offer::Gradient] {
        let problem = case.offering(offer).expect("offered");
        let start = problem.start().to_vec();
        let soft = Softened::new(
            problem,
            vec![
                SoftRow::nonlinear(0, 100.0),
                SoftRow::nonlinear(1, 100.0).with_quadratic(1.0),
                SoftRow::bound(0, 100.0),
            ],
        )
        .expect("valid soft rows");
        for kind in SOLVERS {
            let mut workspace = soft.workspace();
            let mut z = vec![0.0; soft.dimension()];
            soft.lift(&mut workspace, &start, &mut z);
            let report = AnySolver::new(kind)
                .solve(&soft, &mut workspace, &mut z, &settings())
                .expect("valid arguments");
            assert!(report.status.is_converged(), "{kind} {offer:?}: {report:?}");
            assert!(report.max_violation <= 1e-8, "{kind} {offer:?}: {report:?}");
            for (x, reference) in soft.variables(&z).iter().zip(&x_star) {
                assert!(
                    (x - reference).abs() <= 1e-6 * reference.abs().max(1.0),
                    "{kind} {offer:?}: x = {:?}, x* = {x_star:?}",
                    soft.variables(&z)
                );
            }
            assert!(
                soft.slacks(&z).iter().all(|s| s.abs() <= 1e-8),
                "{kind} {offer:?}: slacks {:?}",
                soft.slacks(&z)
            );
        }
    }
}

#[test]
fn hs71_with_a_cheap_product_row_trades_it_for_cost() {
    // ρ = 0.01 is below g₁'s multiplier: the product row is given up in part, the cost falls
    // below f*, and the slack is exactly the row's violation.
    let case = hock_schittkowski::by_name("HS71").expect("in the collection");
    let problem = case.offering(Offer::ExactHessian).expect("offered");
    let start = problem.start().to_vec();
    let soft = Softened::new(problem, vec![SoftRow::nonlinear(0, 0.01)]).expect("valid");
    for kind in SOLVERS {
        let mut workspace = soft.workspace();
        let mut z = vec![0.0; soft.dimension()];
        soft.lift(&mut workspace, &start, &mut z);
        let report = AnySolver::new(kind)
            .solve(&soft, &mut workspace, &mut z, &settings())
            .expect("valid arguments");
        assert!(report.status.is_converged(), "{kind}: {report:?}");
        let x = soft.variables(&z);
        let product = x.iter().product::<f64>();
        let slack = soft.slacks(&z)[0];
        assert!(
            slack > 1e-3,
            "{kind}: the row is given up in part (slack {slack})"
        );
        assert!(
            (slack - (25.0 - product)).abs() < 1e-7,
            "{kind}: slack {slack}, product {product}"
        );
        let cost = soft.inner().cost(&mut (), x);
        assert!(cost < case.optimum_value() - 1e-3, "{kind}: f = {cost}");
    }
}

#[test]
fn a_controller_outside_its_corridor_moves_back_into_it() {
    // At 2 m moving outwards at 0.5 m/s with |a| ≤ 1 m/s², the corridor p ≤ 1 m cannot hold at
    // the first steps: the hard problem has no feasible point; the softened one is solved every
    // cycle, brakes, and brings the state into the corridor, where it stays.
    let start = [2.0, 0.5];
    let hard = Corridor::new(start);
    for kind in SOLVERS {
        let mut mu = vec![0.0; N];
        let report = AnySolver::new(kind)
            .solve(&hard, &mut (), &mut mu, &settings())
            .expect("valid arguments");
        assert_eq!(
            report.status,
            SolveStatus::InfeasibleStart,
            "{kind}: {report:?}"
        );
        assert!(report.max_violation > 0.5, "{kind}: {report:?}");
        let worst = report
            .worst_constraint
            .expect("the report names the worst row");
        assert_eq!(
            (worst.kind, worst.index),
            (ConstraintKind::Linear, N - 1),
            "{kind}"
        );
        assert_eq!(worst.violation, report.max_violation, "{kind}");

        let mut soft = Corridor::softened(start);
        let mut workspace = soft.workspace();
        let mut state = start;
        let mut inputs = vec![0.0; N];
        let mut z = vec![0.0; soft.dimension()];
        let mut entered = None;
        for cycle in 0..80 {
            soft.update(|corridor| corridor.set_state(state))
                .expect("same structure");
            soft.lift(&mut workspace, &inputs, &mut z);
            let report = AnySolver::new(kind)
                .solve(&soft, &mut workspace, &mut z, &settings())
                .expect("valid arguments");
            assert!(
                report.status.is_converged(),
                "{kind} cycle {cycle}: {report:?}"
            );
            assert!(
                report.max_violation <= 1e-8,
                "{kind} cycle {cycle}: {report:?}"
            );
            let a = z[0];
            assert!(a.abs() <= 1.0 + 1e-9, "{kind} cycle {cycle}: a = {a}");
            state = [
                state[0] + DT * state[1] + 0.5 * DT * DT * a,
                state[1] + DT * a,
            ];
            inputs.copy_from_slice(soft.variables(&z));
            inputs.rotate_left(1);
            inputs[N - 1] = 0.0;
            if state[0] <= CORRIDOR + 1e-9 {
                entered.get_or_insert(cycle);
            } else {
                assert!(
                    entered.is_none(),
                    "{kind}: left the corridor again at cycle {cycle}"
                );
            }
        }
        let entered = entered.expect("the state enters the corridor");
        assert!(entered < 40, "{kind}: entered at cycle {entered}");
        assert!(
            state[0].abs() < 0.1,
            "{kind}: ends at {state:?}, tracking 0"
        );
    }
}

#[test]
fn the_runner_falls_back_on_the_hard_corridor_and_runs_the_soft_one() {
    // The same start under the receding-horizon runner: the hard problem's every solve is
    // InfeasibleStart, so every cycle falls back to the shifted previous inputs (zero); the
    // softened problem is solved every cycle and the state returns into the corridor.
    let advance = |state: [f64; 2], a: f64| {
        [
            state[0] + DT * state[1] + 0.5 * DT * DT * a,
            state[1] + DT * a,
        ]
    };
    let mut hard = Corridor::new([2.0, 0.5]);
    let mut runner = RecedingHorizon::new(PgSqp::new(), settings());
    let mut state = [2.0, 0.5];
    for _ in 0..5 {
        hard.set_state(state);
        let cycle = runner.step(&hard, &mut ()).unwrap();
        assert!(
            cycle.fell_back && cycle.status == SolveStatus::InfeasibleStart,
            "{cycle:?}"
        );
        assert_eq!(runner.input(), [0.0]);
        state = advance(state, runner.input()[0]);
    }
    assert_eq!(runner.statistics().fallbacks, 5);

    let mut soft = Corridor::softened([2.0, 0.5]);
    let mut workspace = soft.workspace();
    let mut runner = RecedingHorizon::new(PgSqp::new(), settings());
    let mut state = [2.0, 0.5];
    for cycle in 0..60 {
        soft.update(|corridor| corridor.set_state(state)).unwrap();
        let report = runner.step(&soft, &mut workspace).unwrap();
        assert!(!report.fell_back, "cycle {cycle}: {report:?}");
        state = advance(state, runner.input()[0]);
    }
    assert!(state[0] <= CORRIDOR, "back in the corridor: {state:?}");
}

#[test]
fn softened_derivatives_match_finite_differences() {
    let options = GradientCheckOptions::default();
    let corridor = Corridor::softened([2.0, 0.5]);
    let z: Vec<f64> = (0..corridor.dimension())
        .map(|i| 0.3 * (i as f64).sin() + 0.5)
        .collect();
    let report = check_gradient(&corridor, &mut corridor.workspace(), &z, &options).unwrap();
    assert!(report.passed, "{report}");

    let case = hock_schittkowski::by_name("HS71").expect("in the collection");
    let problem = case.offering(Offer::ExactHessian).expect("offered");
    let soft = Softened::new(
        problem,
        vec![
            SoftRow::nonlinear(1, 3.0).with_quadratic(2.0),
            SoftRow::bound(2, 1.0),
            SoftRow::nonlinear(0, 5.0),
        ],
    )
    .unwrap();
    let z = [1.5, 4.2, 3.1, 1.7, 0.4, 0.2, 0.9];
    let mut workspace = soft.workspace();
    let gradient = check_gradient(&soft, &mut workspace, &z, &options).unwrap();
    assert!(gradient.passed, "{gradient}");
    let curvature = check_curvature(&soft, &mut workspace, &z, &options)
        .unwrap()
        .expect("offers a curvature");
    assert!(curvature.passed, "{curvature}");
    let jacobian = check_constraint_jacobian(&soft, &mut workspace, &z, &options)
        .unwrap()
        .expect("has nonlinear rows");
    assert!(jacobian.passed, "{jacobian}");
}

#[test]
fn the_softened_rows_are_laid_out_and_named() {
    let case = hock_schittkowski::by_name("HS71").expect("in the collection");
    let problem = case.offering(Offer::ExactHessian).expect("offered");
    let soft = Softened::new(
        problem,
        vec![SoftRow::nonlinear(1, 3.0), SoftRow::bound(2, 1.0)],
    )
    .unwrap();
    assert_eq!(soft.dimension(), 6);
    let rows = soft.nonlinear_constraints().expect("has rows");
    assert_eq!(
        rows.constraint_count(),
        3,
        "the sphere's upper side is appended"
    );
    // The collection states HS71's rows as x₁x₂x₃x₄ − 25 ≥ 0 and Σxᵢ² − 40 = 0.
    assert_eq!(rows.lower(), [0.0, 0.0, f64::NEG_INFINITY]);
    assert_eq!(rows.upper(), [f64::INFINITY, f64::INFINITY, 0.0]);
    assert!(rows.row_name(1).unwrap().contains("soft, lower side"));
    assert!(rows.row_name(2).unwrap().contains("soft, upper side"));
    let row = ConstraintRow {
        kind: ConstraintKind::Nonlinear,
        index: 2,
        violation: 1.0,
    };
    assert_eq!(row.name(&soft), Some("nonlinear row 1 (soft, upper side)"));
    let bound = ConstraintRow {
        kind: ConstraintKind::Bound,
        ..row
    };
    assert_eq!(bound.name(&soft), None);
    let set = soft.constraints();
    assert_eq!(
        (set.lower()[2], set.upper()[2]),
        (f64::NEG_INFINITY, f64::INFINITY)
    );
    assert_eq!(
        (set.lower()[4], set.lower()[5]),
        (0.0, 0.0),
        "slacks are non-negative"
    );
    let linear = set.linear().expect("the soft bound's two rows");
    assert_eq!(linear.rows(), 2);
    assert_eq!(linear.sparse_row(0).0, [2, 5]);
    assert_eq!((linear.lower()[0], linear.upper()[1]), (1.0, 5.0));
}

#[test]
fn bad_declarations_are_named() {
    let problem = || {
        hock_schittkowski::by_name("HS71")
            .and_then(|c| c.offering(Offer::Gradient))
            .expect("in the collection")
    };
    let cases = [
        (vec![SoftRow::nonlinear(2, 1.0)], "nonlinear row 2"),
        (vec![SoftRow::linear(0, 1.0)], "linear row 0"),
        (vec![SoftRow::bound(4, 1.0)], "bound 4"),
        (
            vec![SoftRow::bound(1, 1.0), SoftRow::bound(1, 2.0)],
            "declared soft twice",
        ),
        (vec![SoftRow::nonlinear(0, -1.0)], "non-negative"),
        (
            vec![SoftRow::new(ConstraintKind::Nonlinear, 1, 0.0)],
            "not both zero",
        ),
    ];
    for (rows, expected) in cases {
        let error = Softened::new(problem(), rows).unwrap_err().to_string();
        assert!(error.contains(expected), "{error}");
    }
    let free = Square {
        constraints: Constraints::unconstrained(1),
    };
    let error = Softened::new(free, vec![SoftRow::bound(0, 1.0)])
        .unwrap_err()
        .to_string();
    assert!(error.contains("no finite side"), "{error}");
}
