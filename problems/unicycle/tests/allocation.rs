//! The OCP layer allocates nothing after its workspace: every evaluation of the assembled
//! unicycle problem (cost, gradient, Gauss-Newton residuals, stage model, obstacle rows with the
//! dense and the sparse Jacobian, named terms) and the receding-horizon runner's cycles after the
//! first (a counting global allocator).

use mpc_core::{DenseMatrix, Problem, RecedingHorizon, SolverSettings, StageModel, TermSelection};
use mpc_solvers::PgSqp;
use mpc_test_problems::{allocations, CountingAllocator};
use mpc_unicycle::Unicycle;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const HORIZON: usize = 12;

#[test]
fn shooting_problem_evaluations_do_not_allocate() {
    let problem = Unicycle::new(HORIZON, 0.1)
        .and_then(|u| u.shooting(&[1.0, 0.0, std::f64::consts::FRAC_PI_2]))
        .expect("valid OCP");
    let m = problem.dimension();
    let mut workspace = problem.workspace();
    let gauss_newton = problem.gauss_newton().expect("offers residuals");
    let rows = problem
        .nonlinear_constraints()
        .expect("has the obstacle rows");
    let stages = problem.stage_structure().expect("has a stage layout");
    let terms = problem.cost_terms().expect("names its terms");
    let pattern = rows.jacobian_pattern().expect("a sparse pattern");
    let (r, p) = (gauss_newton.residual_count(), rows.constraint_count());
    let (mut gradient, mut scratch) = (vec![0.0; m], vec![0.0; m]);
    let mut residuals = vec![0.0; r];
    let mut residual_jacobian = DenseMatrix::zeros(r, m);
    let mut values = vec![0.0; p];
    let mut jacobian = DenseMatrix::zeros(p, m);
    let mut sparse = vec![0.0; pattern.nonzeros()];
    let mut model = StageModel::with_dynamics(stages.stage_layout());
    let selection = TermSelection::all(terms.term_count());
    let mu: Vec<f64> = (0..m).map(|i| 0.4 + 0.1 * (i as f64).sin()).collect();

    let before = allocations();
    let mut sink = problem.cost(&mut workspace, &mu);
    sink += problem.cost_gradient(&mut workspace, &mu, &mut gradient);
    gauss_newton.residuals(&mut workspace, &mu, &mut residuals, &mut residual_jacobian);
    sink += stages.cost_gradient_stage_model(&mut workspace, &mu, &mut gradient, &mut model);
    rows.values(&mut workspace, &mu, &mut values);
    rows.values_jacobian(&mut workspace, &mu, &mut values, &mut jacobian);
    rows.values_sparse_jacobian(&mut workspace, &mu, &mut values, &mut sparse);
    sink +=
        terms.selected_cost_gradient(&mut workspace, selection, &mu, &mut gradient, &mut scratch);
    sink += terms.term_cost_gradient(&mut workspace, 0, &mu, &mut gradient);
    assert_eq!(allocations() - before, 0, "{sink}");
}

#[test]
fn receding_horizon_cycles_do_not_allocate_after_the_first() {
    let mut problem = Unicycle::new(HORIZON, 0.1)
        .and_then(|u| u.shooting(&[1.0, 0.0, std::f64::consts::FRAC_PI_2]))
        .expect("valid OCP");
    let mut workspace = problem.workspace();
    let settings = SolverSettings::default().with_max_iterations(100);
    let mut runner = RecedingHorizon::new(PgSqp::new(), settings);
    let mut state = problem.initial_state().to_vec();
    let mut cycle = |problem: &mut mpc_core::ocp::ShootingProblem<Unicycle>, k: usize| {
        problem.model_mut().set_time(k as f64 * 0.1);
        problem.set_initial_state(&state).expect("a finite state");
        let report = runner.step(problem, &mut workspace).expect("set up");
        let u = runner.input();
        state[0] += 0.1 * u[0] * state[2].cos();
        state[1] += 0.1 * u[0] * state[2].sin();
        state[2] += 0.1 * u[1];
        report
    };
    for k in 0..3 {
        cycle(&mut problem, k);
    }
    let before = allocations();
    for k in 3..8 {
        let report = cycle(&mut problem, k);
        assert!(!report.fell_back, "cycle {k}: {report:?}");
    }
    assert_eq!(allocations() - before, 0);
}
