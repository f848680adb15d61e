//! The gradient-check suite: every problem of the workspace registers a [`GradientCase`], and
//! `tests/tests/gradient_checks.rs` runs every case over many seeds.
//!
//! A case draws a random problem instance and point from its seed (for problems with
//! [`DiscreteModes`], also a random mode assignment, see [`random_modes`]), then runs
//! [`check_point`]: [`mpc_solvers::check_gradient`] with its per-term checks, and
//! [`mpc_solvers::check_gauss_newton`] / [`mpc_solvers::check_curvature`] /
//! [`mpc_solvers::check_constraint_jacobian`] where the problem offers those
//! capabilities. A failure is a message
//! naming the case, the sample (seed), the point, and — through the checkers' reports — the
//! faulty term and component.
//!
//! # Registering a problem
//! Add one line to [`registry`], usually a [`ProblemCase`] whose closure builds the problem and
//! draws the point from the case's random generator:
//!
//! ```
//! use mpc_core::Problem;
//! use mpc_tests::gradient_suite::{sample_in_bounds, GradientCase, ProblemCase};
//! use mpc_tests::rosenbrock::Rosenbrock;
//!
//! // In `registry()`: `cases.push(Box::new(ProblemCase::new("my problem", |rng| { … })));`
//! let case = ProblemCase::new("rosenbrock n=3", |rng| {
//!     let problem = Rosenbrock::new(3).map_err(|e| e.to_string())?;
//!     let mu = sample_in_bounds(problem.constraints(), &problem.start(), 1.0, 0.0, rng);
//!     Ok((problem, mu))
//! });
//! assert_eq!(case.name(), "rosenbrock n=3");
//! for seed in 0..5 {
//!     case.check(seed)?;
//! }
//! # Ok::<(), String>(())
//! ```
//!
//! For a problem with discrete modes, call [`random_modes`] on the problem inside the closure
//! before returning it. A problem that needs more than a closure (e.g. its own sample kinds) can
//! implement [`GradientCase`] directly and call [`check_point`].

use mpc_core::{ConstraintKind, DiscreteModes, Problem, SoftRow, Softened};
pub use mpc_solvers::sample_in_bounds;
use mpc_solvers::{DerivativeSuite, GradientCheckOptions};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::hock_schittkowski;
use crate::rosenbrock::Rosenbrock;

/// One problem of the suite, checked at a random sample per seed.
pub trait GradientCase {
    /// A name that identifies the case in failure messages.
    fn name(&self) -> String;

    /// Draws sample `seed` and checks every derivative the problem offers there.
    ///
    /// # Errors
    /// A readable message naming the case, the sample, the point, and the failing check with
    /// its term and component.
    fn check(&self, seed: u64) -> Result<(), String>;
}

/// Draws a problem instance and a point µ from a seeded random generator.
type Generator<P> = Box<dyn Fn(&mut ChaCha8Rng) -> Result<(P, Vec<f64>), String>>;

/// A [`GradientCase`] made from a closure that builds a problem and a point from a
/// [`ChaCha8Rng`] seeded with the sample's seed.
pub struct ProblemCase<P> {
    name: String,
    generate: Generator<P>,
    options: GradientCheckOptions,
}

impl<P: Problem> ProblemCase<P> {
    /// A case named `name` whose samples `generate` draws, checked with the default
    /// [`GradientCheckOptions`].
    pub fn new(
        name: impl Into<String>,
        generate: impl Fn(&mut ChaCha8Rng) -> Result<(P, Vec<f64>), String> + 'static,
    ) -> Self {
        Self {
            name: name.into(),
            generate: Box::new(generate),
            options: GradientCheckOptions::default(),
        }
    }

    /// Checks with `options` instead of the defaults.
    pub fn with_options(mut self, options: GradientCheckOptions) -> Self {
        self.options = options;
        self
    }
}

impl<P: Problem> GradientCase for ProblemCase<P> {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn check(&self, seed: u64) -> Result<(), String> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (problem, mu) = (self.generate)(&mut rng)
            .map_err(|e| format!("{}, sample {seed}: cannot draw the sample: {e}", self.name))?;
        let mut workspace = problem.workspace();
        check_point(&problem, &mut workspace, &mu, &self.options)
            .map_err(|e| format!("{}, sample {seed}, µ = {mu:?}:\n{e}", self.name))
    }
}

/// Runs every check `problem` offers at `mu` ([`mpc_solvers::check_point`]): the gradient (with
/// its cost terms), the Gauss-Newton residuals, the curvature and the nonlinear constraints'
/// Jacobian.
///
/// # Errors
/// The failure with every failing component and the failing checks' reports, or the checker's
/// error for a bad `mu`.
pub fn check_point<P: Problem>(
    problem: &P,
    workspace: &mut P::Workspace,
    mu: &[f64],
    options: &GradientCheckOptions,
) -> Result<(), String> {
    let suite = DerivativeSuite {
        options: *options,
        ..DerivativeSuite::default()
    };
    match mpc_solvers::check_point(problem, workspace, mu, &suite) {
        Ok(None) => Ok(()),
        Ok(Some(failure)) => Err(failure.to_string()),
        Err(error) => Err(error.to_string()),
    }
}

/// Freezes a random mode assignment, every mode uniform on `0..values`.
///
/// # Errors
/// `values = 0`, or the problem's rejection of the assignment.
pub fn random_modes<P: DiscreteModes>(
    problem: &mut P,
    values: usize,
    rng: &mut ChaCha8Rng,
) -> Result<(), String> {
    if values == 0 {
        return Err("random_modes needs at least one mode value".into());
    }
    let modes: Vec<usize> = (0..problem.mode_count())
        .map(|_| rng.random_range(0..values))
        .collect();
    problem.set_modes(&modes).map_err(|e| e.to_string())
}

/// A Hock–Schittkowski problem sampled around its start, away from its bounds.
fn hock_schittkowski_case(
    problem: hock_schittkowski::HsProblem,
) -> ProblemCase<hock_schittkowski::HsProblem> {
    let name = problem.name().to_owned();
    ProblemCase::new(name, move |rng| {
        let mu = sample_in_bounds(problem.constraints(), problem.start(), 1.0, 0.05, rng);
        Ok((problem.clone(), mu))
    })
}

/// A Rosenbrock problem sampled in `[−2, 2]ⁿ` intersected with its bounds.
fn rosenbrock_case(
    name: &str,
    build: impl Fn() -> Result<Rosenbrock, mpc_core::CoreError> + 'static,
) -> ProblemCase<Rosenbrock> {
    ProblemCase::new(name, move |rng| {
        let problem = build().map_err(|e| e.to_string())?;
        let centre = vec![0.0; problem.dimension()];
        let mu = sample_in_bounds(problem.constraints(), &centre, 2.0, 0.0, rng);
        Ok((problem, mu))
    })
}

/// Every registered case: all Hock–Schittkowski problems (with and without nonlinear
/// constraints) and Rosenbrock variants (the robot and tutorial problems are added here by their
/// authors, one line each).
pub fn registry() -> Vec<Box<dyn GradientCase>> {
    let mut cases: Vec<Box<dyn GradientCase>> = Vec::new();
    for problem in hock_schittkowski::all()
        .into_iter()
        .chain(hock_schittkowski::nonlinear())
    {
        cases.push(Box::new(hock_schittkowski_case(problem)));
    }
    cases.push(Box::new(rosenbrock_case(
        "rosenbrock n=2, exact Hessian",
        || Ok(Rosenbrock::new(2)?.with_exact_hessian()),
    )));
    cases.push(Box::new(rosenbrock_case(
        "rosenbrock n=7, µ ≤ 0.5",
        || Rosenbrock::bounded(7, 0.5),
    )));
    cases.push(Box::new(rosenbrock_case(
        "rosenbrock n=12, no Gauss-Newton",
        || Ok(Rosenbrock::new(12)?.without_gauss_newton()),
    )));
    cases.push(Box::new(crate::ppfc_gradient_case::PpfcGradientCase));
    cases.push(Box::new(reach_case()));
    cases.push(Box::new(softened_case()));
    cases.push(Box::new(unicycle_case()));
    cases.push(Box::new(cart_pole_case()));
    cases
}

/// The OCP layer's cart-pole example (`mpc-cart-pole`): random horizons, initial states and
/// forces within the bound.
fn cart_pole_case() -> ProblemCase<mpc_core::ocp::ShootingProblem<mpc_cart_pole::CartPole>> {
    ProblemCase::new("cart-pole (OCP layer, RK4, cart bound)", |rng| {
        let model = mpc_cart_pole::CartPole::new(rng.random_range(1..=15), 0.05)
            .map_err(|e| e.to_string())?;
        let x0 = [
            rng.random_range(-0.9..0.9),
            rng.random_range(-4.0..4.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-5.0..5.0),
        ];
        let problem = model.shooting(&x0).map_err(|e| e.to_string())?;
        let centre = vec![0.0; problem.dimension()];
        let mu = sample_in_bounds(problem.constraints(), &centre, 10.0, 0.0, rng);
        Ok((problem, mu))
    })
}

/// The OCP layer's unicycle example (`mpc-unicycle`): random horizons, times on the reference,
/// initial states and inputs within the bounds.
fn unicycle_case() -> ProblemCase<mpc_core::ocp::ShootingProblem<mpc_unicycle::Unicycle>> {
    ProblemCase::new("unicycle (OCP layer, RK4, obstacle)", |rng| {
        let mut model = mpc_unicycle::Unicycle::new(rng.random_range(1..=12), 0.1)
            .map_err(|e| e.to_string())?;
        model.set_time(rng.random_range(0.0..20.0));
        let x0 = [
            rng.random_range(-1.5..1.5),
            rng.random_range(-1.5..1.5),
            rng.random_range(-4.0..4.0),
        ];
        let problem = model.shooting(&x0).map_err(|e| e.to_string())?;
        let centre = vec![0.0; problem.dimension()];
        let mu = sample_in_bounds(problem.constraints(), &centre, 2.0, 0.0, rng);
        Ok((problem, mu))
    })
}

/// [`Softened`] Hock–Schittkowski problems with nonlinear constraints: per sample a problem of
/// the collection (its exact Hessian when offered), each nonlinear or linear row and each bound
/// with a finite side soft with probability ½ under random ℓ1 and quadratic weights, and a point
/// whose slacks are drawn in [0, 2].
fn softened_case() -> ProblemCase<Softened<hock_schittkowski::HsProblem>> {
    ProblemCase::new("softened Hock–Schittkowski rows", |rng| {
        let collection = hock_schittkowski::nonlinear();
        let case = &collection[rng.random_range(0..collection.len())];
        let problem = case
            .offering(hock_schittkowski::Offer::ExactHessian)
            .unwrap_or_else(|| case.clone());
        let set = problem.constraints();
        let finite_bound = |i: usize| set.lower()[i].is_finite() || set.upper()[i].is_finite();
        let candidates: Vec<(ConstraintKind, usize)> = (0..problem.dimension())
            .filter(|&i| finite_bound(i))
            .map(|i| (ConstraintKind::Bound, i))
            .chain((0..set.linear_rows()).map(|j| (ConstraintKind::Linear, j)))
            .chain(
                (0..problem
                    .nonlinear_constraints()
                    .map_or(0, |g| g.constraint_count()))
                    .map(|j| (ConstraintKind::Nonlinear, j)),
            )
            .collect();
        let mut soft = Vec::new();
        for (kind, index) in candidates {
            if rng.random_bool(0.5) {
                let l1_weight = rng.random_range(0.0..10.0);
                soft.push(
                    SoftRow::new(kind, index, l1_weight).with_quadratic(rng.random_range(0.1..5.0)),
                );
            }
        }
        let mu = sample_in_bounds(problem.constraints(), problem.start(), 1.0, 0.05, rng);
        let softened = Softened::new(problem, soft).map_err(|e| e.to_string())?;
        let mut z = mu;
        z.extend((0..softened.soft_rows().len()).map(|_| rng.random_range(0.0..2.0)));
        Ok((softened, z))
    })
}

/// The tutorial problem `mpc-reach`: random arms (1–4 links), horizons, goals, states, points and
/// goal assignments.
fn reach_case() -> ProblemCase<mpc_reach::ReachProblem> {
    ProblemCase::new("reach (planar arm, nearest goal)", |rng| {
        let joints = rng.random_range(1..=4);
        let links = (0..joints).map(|_| rng.random_range(0.2..1.0)).collect();
        let goals: Vec<[f64; 2]> = (0..rng.random_range(1..=3))
            .map(|_| [rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)])
            .collect();
        let goal_count = goals.len();
        let mut problem = mpc_reach::ReachConfig::new(links, goals)
            .with_horizon(rng.random_range(1..=6))
            .build()
            .map_err(|e| e.to_string())?;
        let position: Vec<f64> = (0..joints).map(|_| rng.random_range(-3.0..3.0)).collect();
        let velocity: Vec<f64> = (0..joints).map(|_| rng.random_range(-1.0..1.0)).collect();
        problem
            .set_state(&position, &velocity)
            .map_err(|e| e.to_string())?;
        random_modes(&mut problem, goal_count, rng)?;
        let mu = (0..problem.dimension())
            .map(|_| rng.random_range(-5.0..5.0))
            .collect();
        Ok((problem, mu))
    })
}

#[cfg(test)]
mod tests {
    use mpc_core::{Constraints, CoreError, DenseMatrix, GaussNewton};

    use super::*;

    #[test]
    fn samples_stay_in_the_shrunk_window_and_are_reproducible() {
        let constraints = Constraints::with_bounds(
            vec![0.0, f64::NEG_INFINITY, 2.0, 1.0],
            vec![10.0, f64::INFINITY, 2.0, 3.0],
        )
        .unwrap();
        let centre = [20.0, -5.0, 2.0, 2.0];
        let draw = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            sample_in_bounds(&constraints, &centre, 1.0, 0.1, &mut rng)
        };
        for seed in 0..50 {
            let mu = draw(seed);
            assert_eq!(mu, draw(seed));
            // Window [0, 10] (centre clamped to 10, radius 10), shrunk by 1 at both ends.
            assert!((1.0..=9.0).contains(&mu[0]), "{mu:?}");
            assert!((-9.0..=-1.0).contains(&mu[1]), "{mu:?}");
            assert_eq!(mu[2], 2.0);
            assert!((1.2..=2.8).contains(&mu[3]), "{mu:?}");
        }
        assert_ne!(draw(0), draw(1));
    }

    #[test]
    fn the_registry_has_unique_names_and_every_problem() {
        let names: Vec<String> = registry().iter().map(|c| c.name()).collect();
        let mut unique = names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), names.len());
        for problem in hock_schittkowski::all() {
            assert!(
                names.iter().any(|n| n == problem.name()),
                "{}",
                problem.name()
            );
        }
        assert_eq!(
            names.iter().filter(|n| n.starts_with("rosenbrock")).count(),
            3
        );
    }

    /// ½(µ₀µ₁ − 1)², with a Jacobian wrong in entry (0, 1).
    struct WrongJacobian(Constraints);

    impl Problem for WrongJacobian {
        type Workspace = ();
        fn dimension(&self) -> usize {
            2
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.0
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            0.5 * (mu[0] * mu[1] - 1.0).powi(2)
        }
        fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
            let r = mu[0] * mu[1] - 1.0;
            g[0] = r * mu[1];
            g[1] = r * mu[0];
            self.cost(ws, mu)
        }
        fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
            Some(self)
        }
    }

    impl GaussNewton for WrongJacobian {
        type Workspace = ();
        fn residual_count(&self) -> usize {
            1
        }
        fn cost_offset(&self) -> f64 {
            0.0
        }
        fn residuals(&self, _: &mut (), mu: &[f64], r: &mut [f64], j: &mut DenseMatrix) {
            r[0] = mu[0] * mu[1] - 1.0;
            j.set(0, 0, mu[1]);
            j.set(0, 1, 2.0 * mu[0]);
        }
    }

    #[test]
    fn a_failing_case_names_itself_the_sample_and_the_entry() {
        let case = ProblemCase::new("wrong jacobian", |rng| {
            let problem = WrongJacobian(Constraints::unconstrained(2));
            let mu = sample_in_bounds(problem.constraints(), &[1.0, 1.0], 1.0, 0.1, rng);
            Ok((problem, mu))
        });
        let message = case.check(7).unwrap_err();
        assert!(
            message.starts_with("wrong jacobian, sample 7, µ = ["),
            "{message}"
        );
        assert!(message.contains("Gauss-Newton check FAILED"), "{message}");
        assert!(message.contains("entry (0, 1)"), "{message}");
        let failing = ProblemCase::new(
            "no sample",
            |_| -> Result<(WrongJacobian, Vec<f64>), String> { Err("nothing to draw".into()) },
        );
        assert!(failing
            .check(0)
            .unwrap_err()
            .contains("cannot draw the sample"));
        let wrong_length = ProblemCase::new("wrong length", |_| {
            Ok((WrongJacobian(Constraints::unconstrained(2)), vec![1.0]))
        });
        assert!(wrong_length
            .check(0)
            .unwrap_err()
            .contains("dimension mismatch"));
    }

    /// A problem with one mode per variable, each selecting a target 0..3.
    struct Targets {
        constraints: Constraints,
        modes: Vec<usize>,
    }

    impl Problem for Targets {
        type Workspace = ();
        fn dimension(&self) -> usize {
            self.modes.len()
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.constraints
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            mu.iter()
                .zip(&self.modes)
                .map(|(m, k)| (m - *k as f64).powi(2))
                .sum()
        }
        fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
            for ((g, m), k) in g.iter_mut().zip(mu).zip(&self.modes) {
                *g = 2.0 * (m - *k as f64);
            }
            self.cost(ws, mu)
        }
    }

    impl DiscreteModes for Targets {
        fn mode_count(&self) -> usize {
            self.modes.len()
        }
        fn modes(&self) -> &[usize] {
            &self.modes
        }
        fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError> {
            if let Some(index) = modes.iter().position(|m| *m > 2) {
                return Err(CoreError::InvalidMode {
                    index,
                    value: modes[index],
                    reason: "only targets 0..3".into(),
                });
            }
            self.modes.copy_from_slice(modes);
            Ok(())
        }
        fn modes_for(&self, _: &mut (), mu: &[f64], modes: &mut [usize]) {
            for (k, m) in modes.iter_mut().zip(mu) {
                *k = m.round().clamp(0.0, 2.0) as usize;
            }
        }
    }

    #[test]
    fn random_modes_cover_the_values_and_report_rejections() {
        let mut problem = Targets {
            constraints: Constraints::unconstrained(40),
            modes: vec![0; 40],
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        random_modes(&mut problem, 3, &mut rng).unwrap();
        for value in 0..3 {
            assert!(problem.modes().contains(&value));
        }
        assert!(random_modes(&mut problem, 0, &mut rng).is_err());
        let error = random_modes(&mut problem, 50, &mut rng).unwrap_err();
        assert!(error.contains("invalid value"), "{error}");
        let case = ProblemCase::new("targets", |rng| {
            let mut problem = Targets {
                constraints: Constraints::unconstrained(4),
                modes: vec![0; 4],
            };
            random_modes(&mut problem, 3, rng)?;
            let mu = sample_in_bounds(problem.constraints(), &[1.0; 4], 2.0, 0.0, rng);
            Ok((problem, mu))
        })
        .with_options(GradientCheckOptions::richardson());
        for seed in 0..20 {
            case.check(seed).unwrap();
        }
    }
}
