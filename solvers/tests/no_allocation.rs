//! The projected-gradient SQP allocates nothing on a second solve of the same size, for every
//! curvature source, with active bounds and linear constraints (a counting global allocator).

use mpc_core::{Solver, SolverSettings};
use mpc_solvers::{CurvatureChoice, CurvatureSettings, CurvatureSource, PgSqp, PgSqpSettings};
use mpc_test_problems::{allocations, CountingAllocator, Offer, Quartic};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const M: usize = Quartic::DIMENSION;

/// The curvature source each offer of the problem gives.
fn source(offer: Offer) -> CurvatureSource {
    match offer {
        Offer::Gradient => CurvatureSource::Bfgs,
        Offer::ExactHessian => CurvatureSource::ExactHessian,
        Offer::GaussNewton => CurvatureSource::GaussNewton,
    }
}

#[test]
fn second_solve_of_the_same_size_does_not_allocate() {
    for offer in [Offer::Gradient, Offer::ExactHessian, Offer::GaussNewton] {
        let source = source(offer);
        let problem = Quartic::new(offer);
        let mut solver = PgSqp::new();
        let settings = SolverSettings::default().with_tolerance(1e-10);
        let mut first = [0.9; M];
        let report = solver
            .solve(&problem, &mut (), &mut first, &settings)
            .unwrap();
        assert!(report.status.is_converged(), "{source}: {report:?}");
        assert_eq!(solver.curvature_source(), Some(source));
        assert!(report.max_violation <= 1e-9);

        let mut second = [0.1; M];
        let before = allocations();
        let report = solver
            .solve(&problem, &mut (), &mut second, &settings)
            .unwrap();
        let allocated = allocations() - before;
        assert!(report.status.is_converged(), "{source}: {report:?}");
        assert_eq!(allocated, 0, "{source}: {allocated} allocations");
        for (a, b) in first.iter().zip(&second) {
            assert!((a - b).abs() < 1e-7, "{first:?} vs {second:?}");
        }
    }
}

#[test]
fn forced_bfgs_does_not_allocate_either() {
    let problem = Quartic::new(Offer::ExactHessian);
    let settings = PgSqpSettings::default()
        .with_curvature(CurvatureSettings::default().with_choice(CurvatureChoice::Bfgs));
    let mut solver = PgSqp::with_settings(settings).unwrap();
    let mut mu = [0.5; M];
    solver
        .solve(&problem, &mut (), &mut mu, &SolverSettings::default())
        .unwrap();
    let before = allocations();
    let mut mu = [0.3; M];
    let report = solver
        .solve(&problem, &mut (), &mut mu, &SolverSettings::default())
        .unwrap();
    assert_eq!(allocations() - before, 0);
    assert!(report.status.is_converged(), "{report:?}");
    assert_eq!(solver.curvature_source(), Some(CurvatureSource::Bfgs));
}
