//! The gradient-check suite: every registered problem, checked at many random samples.

use mpc_tests::gradient_suite::registry;

/// Samples per case; the whole suite stays well under a second in debug builds.
const SAMPLES: u64 = 200;

#[test]
fn every_registered_problem_passes_its_derivative_checks() {
    let cases = registry();
    assert!(!cases.is_empty());
    let mut failures = Vec::new();
    for case in &cases {
        for seed in 0..SAMPLES {
            if let Err(message) = case.check(seed) {
                failures.push(message);
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} samples failed; the first ones:\n\n{}",
        failures.len(),
        cases.len() as u64 * SAMPLES,
        failures
            .iter()
            .take(5)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n\n")
    );
}
