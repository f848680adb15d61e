//! PG-SQP on a problem with a stage structure: Riccati steps while the unconstrained step is
//! feasible, the dense QP when a state limit becomes active, reused Riccati factors on a
//! nonlinear cost, and the same optimum as the dense solver in every case.

use mpc_core::{
    Constraints, Curvature, CurvatureKind, DenseMatrix, LinearConstraints, Problem, Solver,
    SolverSettings, StageLayout, StageModel, StageStructure,
};
use mpc_solvers::{
    check_curvature, check_gradient, GradientCheckOptions, PgSqp, PgSqpSettings, Riccati,
};

const STAGES: usize = 12;
const DT: f64 = 0.1;

/// A double integrator x = [position; velocity] driven by accelerations µ = [u_0 … u_{N−1}] from
/// rest at 0: cost Σ_k ½ w (p_k − 1)² + ½ b sin²(p_k) + ½ r u_k², positions limited to
/// `p_k ≤ limit`, |u| ≤ 100. With `b = 0` the cost is quadratic and its curvature exact and
/// constant; otherwise the curvature is the Gauss-Newton one of the residuals √b sin(p_k).
struct Reach {
    constraints: Constraints,
    positions: DenseMatrix,
    bend: f64,
    hessian: DenseMatrix,
    linear_term: Vec<f64>,
    offset: f64,
    a: DenseMatrix,
    b: DenseMatrix,
    weight: f64,
    input_weight: f64,
}

impl Reach {
    fn new(limit: f64) -> Self {
        Self::bent(limit, 0.0)
    }

    fn bent(limit: f64, bend: f64) -> Self {
        let (weight, input_weight) = (10.0, 0.01);
        let a = DenseMatrix::from_rows(&[&[1.0, DT], &[0.0, 1.0]], 2).unwrap();
        let b = DenseMatrix::from_rows(&[&[0.5 * DT * DT], &[DT]], 1).unwrap();
        // Position p_k (k = 1 … N) = Σ_{j<k} DT² (k − j − ½) u_j.
        let mut positions = DenseMatrix::zeros(STAGES, STAGES);
        for k in 1..=STAGES {
            for j in 0..k {
                positions.set(k - 1, j, DT * DT * ((k - j) as f64 - 0.5));
            }
        }
        let mut hessian = DenseMatrix::zeros(STAGES, STAGES);
        let mut linear_term = vec![0.0; STAGES];
        for (i, term) in linear_term.iter_mut().enumerate() {
            for j in 0..STAGES {
                let value: f64 = (0..STAGES)
                    .map(|k| weight * positions.get(k, i) * positions.get(k, j))
                    .sum();
                hessian.set(i, j, value + if i == j { input_weight } else { 0.0 });
            }
            *term = -(0..STAGES)
                .map(|k| weight * positions.get(k, i))
                .sum::<f64>();
        }
        let linear = LinearConstraints::new(
            positions.clone(),
            vec![0.0; STAGES],
            vec![f64::NEG_INFINITY; STAGES],
            vec![limit; STAGES],
        )
        .unwrap();
        let constraints = Constraints::with_bounds(vec![-100.0; STAGES], vec![100.0; STAGES])
            .unwrap()
            .with_linear(linear)
            .unwrap();
        Self {
            constraints,
            positions,
            bend,
            hessian,
            linear_term,
            offset: 0.5 * weight * STAGES as f64,
            a,
            b,
            weight,
            input_weight,
        }
    }
}

impl Problem for Reach {
    type Workspace = Vec<f64>;

    fn dimension(&self) -> usize {
        STAGES
    }

    fn workspace(&self) -> Vec<f64> {
        vec![0.0; STAGES]
    }

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    fn cost(&self, ws: &mut Vec<f64>, mu: &[f64]) -> f64 {
        self.hessian.mul_vec(mu, ws);
        let quadratic: f64 = ws.iter().zip(mu).map(|(h, m)| h * m).sum();
        let linear: f64 = self.linear_term.iter().zip(mu).map(|(b, m)| b * m).sum();
        self.positions.mul_vec(mu, ws);
        let bend: f64 = ws.iter().map(|p| p.sin().powi(2)).sum();
        0.5 * quadratic + linear + self.offset + 0.5 * self.bend * bend
    }

    fn cost_gradient(&self, ws: &mut Vec<f64>, mu: &[f64], gradient: &mut [f64]) -> f64 {
        self.hessian.mul_vec(mu, gradient);
        for (g, b) in gradient.iter_mut().zip(&self.linear_term) {
            *g += b;
        }
        self.positions.mul_vec(mu, ws);
        for (k, p) in ws.iter().enumerate() {
            let slope = self.bend * p.sin() * p.cos();
            for (j, g) in gradient.iter_mut().enumerate() {
                *g += slope * self.positions.get(k, j);
            }
        }
        self.cost(ws, mu)
    }

    fn curvature(&self) -> Option<&dyn Curvature<Workspace = Vec<f64>>> {
        Some(self)
    }

    fn stage_structure(&self) -> Option<&dyn StageStructure<Workspace = Vec<f64>>> {
        Some(self)
    }
}

impl Curvature for Reach {
    type Workspace = Vec<f64>;

    fn curvature_kind(&self) -> CurvatureKind {
        if self.bend == 0.0 {
            CurvatureKind::Exact
        } else {
            CurvatureKind::PositiveSemidefinite
        }
    }

    fn cost_gradient_curvature(
        &self,
        ws: &mut Vec<f64>,
        mu: &[f64],
        gradient: &mut [f64],
        hessian: &mut DenseMatrix,
    ) -> f64 {
        hessian
            .as_mut_slice()
            .copy_from_slice(self.hessian.as_slice());
        self.positions.mul_vec(mu, ws);
        for (k, p) in ws.iter().enumerate() {
            let weight = self.bend * p.cos().powi(2);
            for i in 0..STAGES {
                for j in 0..STAGES {
                    let value = hessian.get(i, j)
                        + weight * self.positions.get(k, i) * self.positions.get(k, j);
                    hessian.set(i, j, value);
                }
            }
        }
        self.cost_gradient(ws, mu, gradient)
    }
}

impl StageStructure for Reach {
    type Workspace = Vec<f64>;

    fn stage_layout(&self) -> StageLayout {
        StageLayout {
            stages: STAGES,
            state_dimension: 2,
            input_dimension: 1,
        }
    }

    fn state_transition(&self) -> &DenseMatrix {
        &self.a
    }

    fn input_matrix(&self) -> &DenseMatrix {
        &self.b
    }

    fn cost_gradient_stage_model(
        &self,
        ws: &mut Vec<f64>,
        mu: &[f64],
        gradient: &mut [f64],
        model: &mut StageModel,
    ) -> f64 {
        model.clear();
        self.positions.mul_vec(mu, ws);
        for (k, p) in ws.iter().enumerate() {
            model.input_hessian_mut(k)[0] = self.input_weight;
            model.state_hessian_mut(k + 1)[0] = self.weight + self.bend * p.cos().powi(2);
        }
        self.cost_gradient(ws, mu, gradient)
    }
}

fn solve(problem: &Reach, stage_structure: bool) -> (Vec<f64>, PgSqp) {
    solve_with(
        problem,
        PgSqpSettings::default().with_stage_structure(stage_structure),
    )
}

fn solve_with(problem: &Reach, settings: PgSqpSettings) -> (Vec<f64>, PgSqp) {
    let mut solver = PgSqp::with_settings(settings).unwrap();
    let mut mu = vec![0.0; STAGES];
    let mut ws = problem.workspace();
    let report = solver
        .solve(
            problem,
            &mut ws,
            &mut mu,
            &SolverSettings::default().with_tolerance(1e-10),
        )
        .unwrap();
    assert!(report.status.is_converged(), "{report:?}");
    assert!(report.max_violation <= 1e-9, "{report:?}");
    (mu, solver)
}

#[test]
fn riccati_steps_reach_the_dense_optimum_with_and_without_active_limits() {
    for (limit, active) in [(10.0, false), (0.6, true)] {
        let problem = Reach::new(limit);
        let (staged, staged_solver) = solve(&problem, true);
        let (dense, dense_solver) = solve(&problem, false);
        assert!(staged_solver.used_stage_structure());
        assert!(!dense_solver.used_stage_structure());
        assert!(dense_solver.dense_qps() >= 1);
        if active {
            assert!(
                staged_solver.dense_qps() >= 1,
                "the limit must force a dense QP"
            );
            let highest = (0..STAGES)
                .map(|k| {
                    problem
                        .constraints()
                        .linear()
                        .unwrap()
                        .row_value(k, &staged)
                })
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (highest - limit).abs() <= 1e-9,
                "limit {limit} not reached: {highest}"
            );
        } else {
            assert_eq!(staged_solver.dense_qps(), 0);
        }
        for (s, d) in staged.iter().zip(&dense) {
            assert!(
                (s - d).abs() <= 1e-7,
                "limit {limit}: {staged:?} vs {dense:?}"
            );
        }
    }
}

/// The bent problem's gradient against finite differences, its curvature's checks, and its stage
/// model against its dense curvature: the Riccati step solves `H d = −g` with the dense `H`.
#[test]
fn the_bent_problem_has_consistent_derivatives() {
    let problem = Reach::bent(10.0, 40.0);
    let mut ws = problem.workspace();
    let options = GradientCheckOptions::default();
    for offset in [0.0, 0.7, -1.3] {
        let mu: Vec<f64> = (0..STAGES)
            .map(|i| offset + 0.4 * (i as f64).sin())
            .collect();
        let report = check_gradient(&problem, &mut ws, &mu, &options).unwrap();
        assert!(report.passed, "{report}");
        let report = check_curvature(&problem, &mut ws, &mu, &options)
            .unwrap()
            .unwrap();
        assert!(report.passed, "{report}");

        let mut hessian = DenseMatrix::zeros(STAGES, STAGES);
        let mut gradient = vec![0.0; STAGES];
        problem.cost_gradient_curvature(&mut ws, &mu, &mut gradient, &mut hessian);
        let mut model = StageModel::new(problem.stage_layout());
        let mut stage_gradient = vec![0.0; STAGES];
        problem.cost_gradient_stage_model(&mut ws, &mu, &mut stage_gradient, &mut model);
        assert_eq!(stage_gradient, gradient);
        let mut riccati = Riccati::new();
        assert!(riccati.factor(&problem.a, &problem.b, &model, 0.0));
        let mut step = vec![0.0; STAGES];
        riccati.solve(&gradient, &mut step);
        let mut product = vec![0.0; STAGES];
        hessian.mul_vec(&step, &mut product);
        for (h, g) in product.iter().zip(&gradient) {
            assert!(
                (h + g).abs() <= 1e-9 * g.abs().max(1.0),
                "{product:?} vs {gradient:?}"
            );
        }
    }
}

#[test]
fn reused_factors_reach_the_dense_optimum_on_a_nonlinear_cost() {
    let mut reused = 0;
    // The bend pulls the positions down to ≈ 0.2: a limit of 0.15 is active at the optimum.
    for (limit, active) in [(10.0, false), (0.15, true)] {
        let problem = Reach::bent(limit, 40.0);
        let (fresh, fresh_solver) =
            solve_with(&problem, PgSqpSettings::default().with_factor_reuse(0.0));
        let (staged, staged_solver) = solve(&problem, true);
        let (dense, _) = solve(&problem, false);
        assert_eq!(fresh_solver.reused_factorisations(), 0);
        reused += staged_solver.reused_factorisations();
        if active {
            assert!(
                staged_solver.dense_qps() >= 1,
                "the limit must force a dense QP"
            );
        }
        for ((s, f), d) in staged.iter().zip(&fresh).zip(&dense) {
            assert!(
                (s - d).abs() <= 1e-7 && (f - d).abs() <= 1e-7,
                "limit {limit}: {staged:?} / {fresh:?} vs {dense:?}"
            );
        }
    }
    assert!(reused > 0, "no factorisation was reused");
}

/// After a Riccati step the line search evaluates `f` and `∇f` together at its first trial, so
/// an iteration whose full step is accepted costs one evaluation, not a cost and then a gradient
/// (to a tolerance well above round-off, where a full step can fail the Armijo test on noise).
#[test]
fn an_accepted_full_riccati_step_is_evaluated_once() {
    let problem = Reach::bent(10.0, 40.0);
    let mut solver = PgSqp::new();
    let mut mu = vec![0.0; STAGES];
    let report = solver
        .solve(
            &problem,
            &mut problem.workspace(),
            &mut mu,
            &SolverSettings::default().with_tolerance(1e-7),
        )
        .unwrap();
    assert!(report.status.is_converged(), "{report:?}");
    assert!(solver.used_stage_structure() && solver.dense_qps() == 0);
    assert!(report.iterations >= 2, "{report:?}");
    assert_eq!(report.cost_evaluations, 0, "{report:?}");
    let (dense, _) = solve(&problem, false);
    for (s, d) in mu.iter().zip(&dense) {
        assert!((s - d).abs() <= 1e-5, "{mu:?} vs {dense:?}");
    }
}

/// Stages without states: µ = [u_0 … u_{N−1}], cost Σ_k ½ w_k (u_k − t_k)² with its exact
/// curvature, no dynamics to recurse over (nx = 0).
struct Stateless {
    constraints: Constraints,
    weights: Vec<f64>,
    targets: Vec<f64>,
    a: DenseMatrix,
    b: DenseMatrix,
}

impl Stateless {
    fn new() -> Self {
        let n = 3;
        Self {
            constraints: Constraints::with_bounds(vec![-5.0; n], vec![5.0; n]).unwrap(),
            weights: vec![1.0, 2.0, 4.0],
            targets: vec![0.5, -1.5, 2.0],
            a: DenseMatrix::zeros(0, 0),
            b: DenseMatrix::zeros(0, 1),
        }
    }
}

impl Problem for Stateless {
    type Workspace = ();

    fn dimension(&self) -> usize {
        self.weights.len()
    }

    fn workspace(&self) {}

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        (0..mu.len())
            .map(|k| 0.5 * self.weights[k] * (mu[k] - self.targets[k]).powi(2))
            .sum()
    }

    fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        for (k, g) in gradient.iter_mut().enumerate() {
            *g = self.weights[k] * (mu[k] - self.targets[k]);
        }
        self.cost(ws, mu)
    }

    fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> {
        Some(self)
    }

    fn stage_structure(&self) -> Option<&dyn StageStructure<Workspace = ()>> {
        Some(self)
    }
}

impl Curvature for Stateless {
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
        hessian.as_mut_slice().fill(0.0);
        for (k, w) in self.weights.iter().enumerate() {
            hessian.set(k, k, *w);
        }
        self.cost_gradient(ws, mu, gradient)
    }
}

impl StageStructure for Stateless {
    type Workspace = ();

    fn stage_layout(&self) -> StageLayout {
        StageLayout {
            stages: self.weights.len(),
            state_dimension: 0,
            input_dimension: 1,
        }
    }

    fn state_transition(&self) -> &DenseMatrix {
        &self.a
    }

    fn input_matrix(&self) -> &DenseMatrix {
        &self.b
    }

    fn cost_gradient_stage_model(
        &self,
        ws: &mut (),
        mu: &[f64],
        gradient: &mut [f64],
        model: &mut StageModel,
    ) -> f64 {
        model.clear();
        for (k, w) in self.weights.iter().enumerate() {
            model.input_hessian_mut(k)[0] = *w;
        }
        self.cost_gradient(ws, mu, gradient)
    }
}

/// A stage structure without states has no Riccati recursion to run: the solvers take their
/// dense path instead (they used to panic on a zero chunk size) and reach the optimum.
#[test]
fn a_stage_structure_without_states_is_solved_by_the_dense_path() {
    let problem = Stateless::new();
    let mut solver = PgSqp::new();
    let mut mu = vec![0.0; problem.dimension()];
    let report = solver
        .solve(
            &problem,
            &mut (),
            &mut mu,
            &SolverSettings::default().with_tolerance(1e-10),
        )
        .unwrap();
    assert!(report.status.is_converged(), "{report:?}");
    assert!(!solver.used_stage_structure());
    for (m, t) in mu.iter().zip(&problem.targets) {
        assert!((m - t).abs() <= 1e-8, "{mu:?}");
    }
}
