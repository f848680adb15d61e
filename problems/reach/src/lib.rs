//! # mpc-reach
//!
//! A planar arm of N revolute links reaching for the nearest of several goal points, posed as a
//! nonlinear model-predictive-control (NMPC) problem for the framework's solvers. It is the
//! problem the book's first tutorial ("define your own problem") builds step by step, and it uses
//! every part of [`mpc_core`]: a [`Problem`](mpc_core::Problem) with analytic gradient,
//! [`GaussNewton`](mpc_core::GaussNewton) residuals, named [`CostTerms`](mpc_core::CostTerms),
//! [`LinearConstraints`](mpc_core::LinearConstraints) and
//! [`DiscreteModes`](mpc_core::DiscreteModes) for [`ModeLoop`](mpc_core::ModeLoop).
//!
//! Units are SI (m, s, rad); positions are in the arm's base frame, x and y in the plane of motion.
//!
//! ## Formulation
//!
//! **Arm.** Joint angles `q ∈ Rᴺ` (rad), link lengths `l₁ … l_N` (m). With the absolute link
//! angles `θᵢ = q₁ + … + qᵢ` the end-effector is
//!
//! ```text
//! p(q) = Σᵢ lᵢ (cos θᵢ, sin θᵢ),      ∂p/∂q_j = Σ_{i≥j} lᵢ (−sin θᵢ, cos θᵢ).
//! ```
//!
//! **Prediction.** Every joint is a double integrator driven by its acceleration `u = q̈`, sampled
//! with period `∆t` over a horizon of `hp` steps from the measured state `(q₀, q̇₀)`:
//!
//! ```text
//! q̇ᵢ = q̇ᵢ₋₁ + ∆t uᵢ,     qᵢ = qᵢ₋₁ + ∆t q̇ᵢ₋₁ + ½∆t² uᵢ,     i = 1 … hp,
//! ```
//!
//! that is, in closed form, `qᵢ = q₀ + i∆t q̇₀ + ∆t² Σ_{j≤i} (i − j + ½) uⱼ` and
//! `q̇ᵢ = q̇₀ + ∆t Σ_{j≤i} uⱼ`. The decision vector is `µ = [u₁; …; u_hp]` (`m = N·hp`).
//!
//! **Modes.** Given goals `g₁ … g_W`, the discrete mode of step `i` is the goal the predicted
//! end-effector is assigned to, the nearest one (lowest index on ties):
//! `kᵢ = argmin_w ‖p(qᵢ) − g_w‖`. The modes are frozen during a solve and recomputed from µ
//! between solves ([`DiscreteModes::modes_for`](mpc_core::DiscreteModes::modes_for)), so
//! [`ModeLoop`](mpc_core::ModeLoop) switches goals when the predicted arm swings past the
//! bisector between two of them.
//!
//! **Cost.** Three named terms ([`TERM_NAMES`]), with weights `w` ([`Weights`]):
//!
//! ```text
//! f(µ) = Σᵢ  w_goal ‖p(qᵢ) − g_{kᵢ}‖²  +  w_vel ‖q̇ᵢ‖²  +  w_input ‖uᵢ‖²
//!           "goal distance"          "joint velocity"   "input"
//! ```
//!
//! **Gradient.** The adjoint of the prediction, from the last step back to the first, with
//! `eᵢ = p(qᵢ) − g_{kᵢ}`, `J = ∂p/∂q` and `λ_{hp+1} = ν_{hp+1} = 0`:
//!
//! ```text
//! νᵢ = νᵢ₊₁ + ∆t λᵢ₊₁ + 2 w_vel q̇ᵢ,    λᵢ = λᵢ₊₁ + 2 w_goal J(qᵢ)ᵀ eᵢ,
//! ∂f/∂uᵢ = ½∆t² λᵢ + ∆t νᵢ + 2 w_input uᵢ,
//! ```
//!
//! where `λᵢ`, `νᵢ` are the sensitivities of the cost of steps `i … hp` to `qᵢ` and `q̇ᵢ`. It
//! costs O(hp·N) and allocates nothing.
//!
//! **Gauss-Newton.** The cost is a sum of squares, `f = ½‖r‖²` with, per step,
//! `r = [√(2w_goal) eᵢ; √(2w_vel) q̇ᵢ; √(2w_input) uᵢ]` (cost offset 0).
//!
//! **Constraints.** Joint position and velocity limits on the predicted states `i = 1 … hp` are
//! linear in µ: `l ≤ A µ + c ≤ u` with `A` the prediction map above and `c` the free response
//! `(q₀ + i∆t q̇₀, q̇₀)`, updated by [`ReachProblem::set_state`]. Input limits `|u| ≤ u_max` are
//! bounds on µ.
//!
//! ## Example
//!
//! ```
//! use mpc_core::Problem;
//! use mpc_reach::{Limits, ReachConfig};
//!
//! // Two links of 0.5 m and 0.4 m, two candidate grasp points.
//! let config = ReachConfig::new(vec![0.5, 0.4], vec![[0.6, 0.3], [-0.2, 0.7]])
//!     .with_horizon(10)
//!     .with_dt(0.05)
//!     .with_limits(Limits::uniform(2, [-2.8, 2.8], 2.0, 15.0));
//! let mut problem = config.build()?;
//! problem.set_state(&[0.3, 0.5], &[0.0, 0.0])?;
//!
//! let mut ws = problem.workspace();
//! let mu = vec![0.0; problem.dimension()];
//! let mut gradient = vec![0.0; problem.dimension()];
//! let cost = problem.cost_gradient(&mut ws, &mu, &mut gradient);
//! assert!((cost - problem.cost(&mut ws, &mu)).abs() < 1e-12);
//! assert!(gradient.iter().all(|g| g.is_finite()));
//! // At rest the cost is the goal distance alone.
//! let p = problem.end_effector(&[0.3, 0.5]);
//! let g = problem.goals()[0];
//! let distance2 = (p[0] - g[0]).powi(2) + (p[1] - g[1]).powi(2);
//! assert!((cost - 10.0 * distance2).abs() < 1e-12);
//! # Ok::<(), mpc_reach::ReachError>(())
//! ```
//!
//! `examples/reach.rs` runs the problem in closed loop with [`ModeLoop`](mpc_core::ModeLoop) and
//! the SQP solvers of `mpc-solvers`.

#![warn(missing_docs)]

mod arm;
mod config;
mod error;
mod ocp;
mod problem;

pub use config::{Limits, ReachConfig, Weights};
pub use error::ReachError;
pub use ocp::{ReachOcp, ReachOcpWorkspace};
pub use problem::{ReachProblem, ReachWorkspace, TERM_NAMES};
