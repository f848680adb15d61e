//! A [`Softened`] problem allocates nothing after its workspace: its evaluations (cost, gradient,
//! curvature, rows and Jacobian), `update` and `lift`, and a second PG-SQP solve of the softened
//! corridor MPC (a counting global allocator).

use mpc_core::{DenseMatrix, Problem, SoftRow, Softened, Solver, SolverSettings};
use mpc_solvers::PgSqp;
use mpc_test_problems::{allocations, CountingAllocator};
use mpc_tests::corridor::Corridor;
use mpc_tests::hock_schittkowski::{self, Offer};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn softened_evaluations_do_not_allocate() {
    let case = hock_schittkowski::by_name("HS71").expect("in the collection");
    let problem = case.offering(Offer::ExactHessian).expect("offered");
    let soft = Softened::new(
        problem,
        vec![
            SoftRow::nonlinear(1, 3.0).with_quadratic(2.0),
            SoftRow::bound(2, 1.0),
        ],
    )
    .expect("valid soft rows");
    let n = soft.dimension();
    let rows = soft.nonlinear_constraints().expect("has rows");
    let p = rows.constraint_count();
    let mut workspace = soft.workspace();
    let (mut z, mut gradient, mut values) = (vec![0.0; n], vec![0.0; n], vec![0.0; p]);
    let (mut hessian, mut jacobian) = (DenseMatrix::zeros(n, n), DenseMatrix::zeros(p, n));
    let weights = vec![0.5; p];
    let mu = [1.5, 4.2, 3.1, 1.7];
    let curvature = soft.curvature().expect("offers a curvature");

    let before = allocations();
    soft.lift(&mut workspace, &mu, &mut z);
    let mut sink = soft.cost(&mut workspace, &z);
    sink += soft.cost_gradient(&mut workspace, &z, &mut gradient);
    sink += curvature.cost_gradient_curvature(&mut workspace, &z, &mut gradient, &mut hessian);
    rows.values(&mut workspace, &z, &mut values);
    rows.values_jacobian(&mut workspace, &z, &mut values, &mut jacobian);
    rows.add_weighted_hessian(&mut workspace, &z, &weights, &mut hessian);
    assert_eq!(allocations() - before, 0, "{sink}");
}

#[test]
fn a_second_softened_corridor_solve_does_not_allocate() {
    let mut soft = Corridor::softened([2.0, 0.5]);
    let mut workspace = soft.workspace();
    let mut z = vec![0.0; soft.dimension()];
    let inputs = vec![0.0; soft.inner().dimension()];
    let settings = SolverSettings::default();
    let mut solver = PgSqp::new();
    soft.lift(&mut workspace, &inputs, &mut z);
    let first = solver.solve(&soft, &mut workspace, &mut z, &settings);
    assert!(first.expect("valid").status.is_converged());

    let before = allocations();
    soft.update(|corridor| corridor.set_state([1.8, 0.2]))
        .expect("same structure");
    soft.lift(&mut workspace, &inputs, &mut z);
    let second = solver.solve(&soft, &mut workspace, &mut z, &settings);
    let allocated = allocations() - before;
    assert!(second.expect("valid").status.is_converged());
    assert_eq!(allocated, 0);
}
