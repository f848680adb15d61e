//! PPFC: the analytic gradient, Gauss-Newton residuals and structured curvature against finite
//! differences and against each other, term by term, on random cases of every kind.

use mpc_core::{
    CostTerms, Curvature, DenseMatrix, GaussNewton, Problem, StageModel, StageStructure,
};
use mpc_solvers::Riccati;
use mpc_tests::ppfc_cases::{kinds, random_case};

/// Richardson-extrapolated central difference of `f` along coordinate `i` (error O(h⁴)).
fn richardson(f: &mut dyn FnMut(&[f64]) -> f64, mu: &[f64], i: usize, h: f64) -> f64 {
    let mut x = mu.to_vec();
    let mut at = |offset: f64| {
        x[i] = mu[i] + offset;
        f(&x)
    };
    let (p1, m1, p2, m2) = (at(h), at(-h), at(2.0 * h), at(-2.0 * h));
    (8.0 * (p1 - m1) - (p2 - m2)) / (12.0 * h)
}

#[test]
fn every_term_and_the_total_match_finite_differences() {
    let mut worst: f64 = 0.0;
    for (index, kind) in kinds().into_iter().enumerate() {
        for sample in 0..3 {
            let case = random_case(1000 * index as u64 + sample, kind);
            let problem = &case.problem;
            let mut ws = problem.workspace();
            let m = problem.dimension();
            let mut analytic = vec![0.0; m];
            for term in 0..=problem.term_count() {
                let mut evaluate = |mu: &[f64], g: &mut [f64]| {
                    if term == problem.term_count() {
                        problem.cost_gradient(&mut ws, mu, g)
                    } else {
                        problem.term_cost_gradient(&mut ws, term, mu, g)
                    }
                };
                evaluate(&case.mu, &mut analytic);
                let mut scratch = vec![0.0; m];
                let scale = analytic.iter().fold(0.0f64, |a, g| a.max(g.abs()));
                for (i, (&exact, &at)) in analytic.iter().zip(&case.mu).enumerate() {
                    let h = 1e-3 * at.abs().max(1.0);
                    let numeric = richardson(&mut |x| evaluate(x, &mut scratch), &case.mu, i, h);
                    let error = (exact - numeric).abs() / scale.max(1e-9);
                    worst = worst.max(error);
                    let name = if term == problem.term_count() {
                        "total"
                    } else {
                        problem.term_name(term)
                    };
                    assert!(
                        error <= 1e-6 || (exact - numeric).abs() < 1e-10,
                        "{kind:?} sample {sample}, term {name}, component {i}: analytic {exact} vs numeric {numeric} (relative {error:e})"
                    );
                }
            }
        }
    }
    eprintln!("worst relative gradient error {worst:e}");
}

#[test]
fn gauss_newton_residuals_reproduce_cost_gradient_and_curvature() {
    for (index, kind) in kinds().into_iter().enumerate() {
        let case = random_case(77 + index as u64, kind);
        let problem = &case.problem;
        let mut ws = problem.workspace();
        let m = problem.dimension();
        let rows = problem.residual_count();
        let mut residuals = vec![0.0; rows];
        let mut jacobian = DenseMatrix::zeros(rows, m);
        problem.residuals(&mut ws, &case.mu, &mut residuals, &mut jacobian);
        let mut gradient = vec![0.0; m];
        let cost = problem.cost_gradient(&mut ws, &case.mu, &mut gradient);
        let half_norm: f64 = 0.5 * residuals.iter().map(|r| r * r).sum::<f64>();
        let gn_cost = half_norm + problem.cost_offset();
        assert!(
            (gn_cost - cost).abs() <= 1e-9 * cost.abs().max(1.0),
            "{kind:?}: ½‖r‖² + c = {gn_cost} but cost = {cost}"
        );
        let mut jtr = vec![0.0; m];
        jacobian.mul_transpose_vec(&residuals, &mut jtr);
        let scale = gradient
            .iter()
            .fold(0.0f64, |a, g| a.max(g.abs()))
            .max(1e-9);
        for i in 0..m {
            assert!(
                (jtr[i] - gradient[i]).abs() <= 1e-9 * scale,
                "{kind:?}: Jᵀr[{i}] = {} vs gradient {}",
                jtr[i],
                gradient[i]
            );
        }
        // The structured curvature equals JᵀJ of the residual Jacobian.
        let mut hessian = DenseMatrix::zeros(m, m);
        let mut g2 = vec![0.0; m];
        let c2 = problem.cost_gradient_curvature(&mut ws, &case.mu, &mut g2, &mut hessian);
        assert_eq!(c2, cost);
        let mut h_scale: f64 = 0.0;
        for a in 0..m {
            for b in 0..m {
                h_scale = h_scale.max(hessian.get(a, b).abs());
            }
        }
        for a in 0..m {
            for b in 0..m {
                let jtj: f64 = jacobian
                    .column(a)
                    .iter()
                    .zip(jacobian.column(b))
                    .map(|(x, y)| x * y)
                    .sum();
                assert!(
                    (jtj - hessian.get(a, b)).abs() <= 1e-10 * h_scale,
                    "{kind:?}: H[{a},{b}] = {} vs JᵀJ {jtj}",
                    hessian.get(a, b)
                );
            }
        }
        // Residual Jacobian against finite differences of the residuals.
        let mut plus = vec![0.0; rows];
        let mut minus = vec![0.0; rows];
        let mut scratch = DenseMatrix::zeros(rows, m);
        let j_scale = jacobian
            .as_slice()
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        for i in (0..m).step_by(5) {
            let h = 1e-5;
            let mut x = case.mu.clone();
            x[i] += h;
            problem.residuals(&mut ws, &x, &mut plus, &mut scratch);
            x[i] -= 2.0 * h;
            problem.residuals(&mut ws, &x, &mut minus, &mut scratch);
            for r in 0..rows {
                let numeric = (plus[r] - minus[r]) / (2.0 * h);
                assert!(
                    (numeric - jacobian.get(r, i)).abs() <= 1e-6 * j_scale,
                    "{kind:?}: ∂r[{r}]/∂µ[{i}] = {} vs numeric {numeric}",
                    jacobian.get(r, i)
                );
            }
        }
    }
}

/// The stage model (x_k = [q_k; q̇_k; u_{k−1}]) is the dense Gauss-Newton curvature in stage form:
/// its Riccati solve of (H + δI) d = −g leaves a residual at rounding level under the dense H,
/// and it returns the same cost and gradient.
#[test]
fn stage_model_is_the_dense_curvature_in_stage_form() {
    for (index, kind) in kinds().into_iter().enumerate() {
        let case = random_case(313 + index as u64, kind);
        let problem = &case.problem;
        let mut ws = problem.workspace();
        let m = problem.dimension();
        let mut hessian = DenseMatrix::zeros(m, m);
        let mut gradient = vec![0.0; m];
        let cost = problem.cost_gradient_curvature(&mut ws, &case.mu, &mut gradient, &mut hessian);
        let mut model = StageModel::new(problem.stage_layout());
        let mut stage_gradient = vec![0.0; m];
        let stage_cost =
            problem.cost_gradient_stage_model(&mut ws, &case.mu, &mut stage_gradient, &mut model);
        assert_eq!(stage_cost, cost, "{kind:?}");
        assert_eq!(stage_gradient, gradient, "{kind:?}");
        let h_scale = hessian
            .as_slice()
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        let shift = 1e-6 * h_scale;
        let mut riccati = Riccati::new();
        assert!(
            riccati.factor(
                problem.state_transition(),
                problem.input_matrix(),
                &model,
                shift
            ),
            "{kind:?}"
        );
        let mut step = vec![0.0; m];
        riccati.solve(&gradient, &mut step);
        let mut product = vec![0.0; m];
        hessian.mul_vec(&step, &mut product);
        let step_scale = step.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for i in 0..m {
            let residual = product[i] + shift * step[i] + gradient[i];
            assert!(
                residual.abs() <= 1e-9 * h_scale * step_scale,
                "{kind:?}: row {i} of (H + δI)d + g = {residual} (‖H‖ {h_scale}, ‖d‖ {step_scale})"
            );
        }
    }
}

/// Errata item 3: the printed ∂ℓ_u,1/∂µ misses the factor 2 on the k_du term. With h_p = 1 the
/// input-rate term is k_du ‖u_1 − u_0‖²; finite differences agree with 2 k_du (u_1 − u_0) (ours)
/// and not with the printed k_du (u_1 − u_0).
#[test]
fn the_printed_input_rate_gradient_is_wrong_and_ours_is_right() {
    let kind = kinds()
        .into_iter()
        .find(|k| k.horizon == 1)
        .expect("a horizon-1 kind");
    let case = random_case(5, kind);
    let problem = &case.problem;
    let mut ws = problem.workspace();
    let term = ppfc::CostTerm::ALL
        .iter()
        .position(|t| *t == ppfc::CostTerm::InputRate)
        .unwrap();
    let mut ours = vec![0.0; problem.dimension()];
    problem.term_cost_gradient(&mut ws, term, &case.mu, &mut ours);
    let mut scratch = vec![0.0; problem.dimension()];
    for (i, &exact) in ours.iter().enumerate() {
        let numeric = richardson(
            &mut |x| problem.term_cost_gradient(&mut ws, term, x, &mut scratch),
            &case.mu,
            i,
            1e-3,
        );
        let printed = 0.5 * exact;
        assert!((exact - numeric).abs() <= 1e-9 * numeric.abs().max(1.0));
        if numeric.abs() > 1e-6 {
            assert!((printed - numeric).abs() > 0.4 * numeric.abs());
        }
    }
}
