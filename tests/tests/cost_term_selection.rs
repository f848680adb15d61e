//! `CostTerms::selected_cost_gradient`'s provided evaluation (a problem that does not override
//! it): the sum of the selected terms, value and gradient.

use mpc_core::{Problem, TermSelection};

#[test]
fn the_provided_selection_is_the_sum_of_its_terms() {
    let mut problem = mpc_reach::ReachConfig::new(vec![0.5, 0.4, 0.3], vec![[0.6, 0.3]])
        .with_horizon(5)
        .build()
        .unwrap();
    problem
        .set_state(&[0.2, -0.4, 0.9], &[0.1, 0.0, -0.2])
        .unwrap();
    let m = problem.dimension();
    let mu: Vec<f64> = (0..m).map(|i| ((i as f64) * 1.3).cos()).collect();
    let mut ws = problem.workspace();
    let terms = problem.cost_terms().unwrap();
    let count = terms.term_count();
    assert!(count >= 2, "the test needs two terms to combine");
    let mut scratch = vec![0.0; m];
    let mut single = vec![0.0; m];
    for selection in [
        TermSelection::single(0) | TermSelection::single(count - 1),
        TermSelection::all(count),
        TermSelection::all(count) | TermSelection::single(63),
        TermSelection::NONE,
    ] {
        let (mut expected, mut expected_gradient) = (0.0, vec![0.0; m]);
        for term in selection.iter().filter(|t| *t < count) {
            expected += terms.term_cost_gradient(&mut ws, term, &mu, &mut single);
            for (e, s) in expected_gradient.iter_mut().zip(&single) {
                *e += s;
            }
        }
        let mut gradient = vec![f64::NAN; m];
        let value =
            terms.selected_cost_gradient(&mut ws, selection, &mu, &mut gradient, &mut scratch);
        assert_eq!(value, expected, "{selection:?}");
        assert_eq!(gradient, expected_gradient, "{selection:?}");
    }
    let mut gradient = vec![0.0; m];
    let full = problem.cost_gradient(&mut ws, &mu, &mut gradient);
    let mut selected_gradient = vec![0.0; m];
    let selected = terms.selected_cost_gradient(
        &mut ws,
        TermSelection::all(count),
        &mu,
        &mut selected_gradient,
        &mut scratch,
    );
    assert!((full - selected).abs() <= 1e-12 * full.abs().max(1.0));
    for (g, s) in gradient.iter().zip(&selected_gradient) {
        assert!((g - s).abs() <= 1e-12 * g.abs().max(1.0));
    }
}
