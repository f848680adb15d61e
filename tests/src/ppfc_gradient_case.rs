//! The PPFC in the gradient-check suite: five random cases per seed, cycling through every
//! [`crate::ppfc_cases::kinds`] (horizons 1, 2, 8, 32; straight and curved paths; normals varying by up
//! to > 60°; points near, at and past segment ends, behind the first segment, past the last).

use mpc_core::Problem;
use mpc_solvers::{DifferenceMethod, GradientCheckOptions};

use crate::gradient_suite::{check_point, GradientCase};
use crate::ppfc_cases::{kinds, random_case};

/// Random PPFC cases drawn per seed.
pub const CASES_PER_SEED: u64 = 5;

/// The PPFC's [`GradientCase`].
///
/// The cost carries the constant −k_a h_p (≈ −4.8e4 with Table I), so difference quotients of
/// the total and of the alignment term lose about five digits to rounding: the check uses the
/// Richardson quotient with a 1e-3 relative step, `rtol` 1e-6 and an absolute floor of
/// 1e-10·max(1, |f|) (2e-7 on the alignment term of a typical sample, whose gradient entries are
/// 1e-3 to 10).
pub struct PpfcGradientCase;

impl GradientCase for PpfcGradientCase {
    fn name(&self) -> String {
        "ppfc (Panda, Table I)".to_owned()
    }

    fn check(&self, seed: u64) -> Result<(), String> {
        let options = GradientCheckOptions {
            method: DifferenceMethod::Richardson,
            step: Some(1e-3),
            relative_tolerance: 1e-6,
            absolute_tolerance: 1e-10,
            scale_absolute_tolerance: true,
            respect_bounds: false,
            ..GradientCheckOptions::default()
        };
        let all = kinds();
        for sub in 0..CASES_PER_SEED {
            let sample = seed * CASES_PER_SEED + sub;
            let kind = all[(sample % all.len() as u64) as usize];
            let case = random_case(sample, kind);
            let mut ws = case.problem.workspace();
            check_point(&case.problem, &mut ws, &case.mu, &options)
                .map_err(|e| format!("ppfc sample {sample} ({kind:?}): {e}"))?;
        }
        Ok(())
    }
}
