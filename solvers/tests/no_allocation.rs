//! The projected-gradient SQP allocates nothing on a second solve of the same size, for every
//! curvature source, with active bounds and linear constraints (a counting global allocator).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use mpc_core::{
    Constraints, Curvature, CurvatureKind, DenseMatrix, GaussNewton, LinearConstraints, Problem,
    Solver, SolverSettings,
};
use mpc_solvers::{CurvatureChoice, CurvatureSettings, CurvatureSource, PgSqp, PgSqpSettings};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: every call is forwarded to the system allocator unchanged; the counter is a
// thread-local `Cell` that never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

const M: usize = 12;

/// `f(µ) = Σ ½eᵢ² + ⅛eᵢ⁴` with `e = µ − t`, as residuals `(eᵢ, ½eᵢ²)`, with its exact Hessian,
/// or gradient only; `0 ≤ µ ≤ 1` and rows `µᵢ + µᵢ₊₁ ≤ 1.2` for even `i`, `Σµ = 4` (equality).
struct Quartic {
    constraints: Constraints,
    target: [f64; M],
    offer: CurvatureSource,
}

impl Quartic {
    fn new(offer: CurvatureSource) -> Self {
        let mut rows = Vec::new();
        for i in (0..M).step_by(2) {
            let mut row = [0.0; M];
            row[i] = 1.0;
            row[i + 1] = 1.0;
            rows.push(row);
        }
        rows.push([1.0; M]);
        let refs: Vec<&[f64]> = rows.iter().map(|r| &r[..]).collect();
        let count = rows.len();
        let mut lower = vec![f64::NEG_INFINITY; count];
        let mut upper = vec![1.2; count];
        lower[count - 1] = 4.0;
        upper[count - 1] = 4.0;
        let linear = LinearConstraints::new(
            DenseMatrix::from_rows(&refs, M).unwrap(),
            vec![0.0; count],
            lower,
            upper,
        )
        .unwrap();
        let mut target = [0.0; M];
        for (i, t) in target.iter_mut().enumerate() {
            *t = 1.5 * ((i as f64) * 0.7).sin();
        }
        Self {
            constraints: Constraints::with_bounds(vec![0.0; M], vec![1.0; M])
                .unwrap()
                .with_linear(linear)
                .unwrap(),
            target,
            offer,
        }
    }
}

impl Problem for Quartic {
    type Workspace = ();
    fn dimension(&self) -> usize {
        M
    }
    fn workspace(&self) {}
    fn constraints(&self) -> &Constraints {
        &self.constraints
    }
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        mu.iter()
            .zip(&self.target)
            .map(|(m, t)| 0.5 * (m - t).powi(2) + 0.125 * (m - t).powi(4))
            .sum()
    }
    fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        for ((g, m), t) in gradient.iter_mut().zip(mu).zip(&self.target) {
            let e = m - t;
            *g = e + 0.5 * e.powi(3);
        }
        self.cost(ws, mu)
    }
    fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> {
        (self.offer == CurvatureSource::ExactHessian).then_some(self as _)
    }
    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
        (self.offer == CurvatureSource::GaussNewton).then_some(self as _)
    }
}

impl Curvature for Quartic {
    type Workspace = ();
    fn curvature_kind(&self) -> CurvatureKind {
        CurvatureKind::Exact
    }
    fn cost_gradient_curvature(
        &self,
        ws: &mut (),
        mu: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64 {
        hessian.fill_zero();
        for (i, (m, t)) in mu.iter().zip(&self.target).enumerate() {
            hessian.set(i, i, 1.0 + 1.5 * (m - t).powi(2));
        }
        self.cost_gradient(ws, mu, gradient)
    }
}

impl GaussNewton for Quartic {
    type Workspace = ();
    fn residual_count(&self) -> usize {
        2 * M
    }
    fn cost_offset(&self) -> f64 {
        0.0
    }
    fn residuals(&self, _: &mut (), mu: &[f64], r: &mut [f64], j: &mut DenseMatrix) {
        j.fill_zero();
        for (i, (m, t)) in mu.iter().zip(&self.target).enumerate() {
            let e = m - t;
            r[i] = e;
            r[M + i] = 0.5 * e * e;
            j.set(i, i, 1.0);
            j.set(M + i, i, e);
        }
    }
}

#[test]
fn second_solve_of_the_same_size_does_not_allocate() {
    for source in [
        CurvatureSource::Bfgs,
        CurvatureSource::ExactHessian,
        CurvatureSource::GaussNewton,
    ] {
        let problem = Quartic::new(source);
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
    let problem = Quartic::new(CurvatureSource::ExactHessian);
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
