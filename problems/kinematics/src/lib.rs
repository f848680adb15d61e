//! Serial-chain kinematics from URDF for NMPC: forward kinematics of a tool
//! frame, its geometric Jacobian and the derivative of J(q) q̇ with respect
//! to q, evaluated without allocation. The Franka Emika Panda is embedded
//! ([`Chain::panda`]).
//!
//! # Conventions
//! - **Units**: SI. Joint coordinates in rad (revolute, continuous) or m
//!   (prismatic), positions in m, velocities in rad/s and m/s.
//! - **Frames**: every result is expressed in the frame of the chain's base
//!   link. The tool frame is the tip link's frame followed by the fixed tool
//!   transform ([`Chain::with_tool`]); p is its origin (the tool point),
//!   R its orientation (columns: tool x, y, z in the base frame) and the tool
//!   axis n = R e_z its z axis.
//! - **Joints**: indices 0 … n−1 run from base to tip over the movable
//!   (revolute, continuous, prismatic) joints; fixed joints are folded into
//!   constant transforms. Axes are normalised.
//! - **Jacobian**: J = [Jp; Jr] is 6 × n, linear rows 0–2 first, angular rows
//!   3–5 after, so that [v; ω] = J q̇ with v the tool point's velocity and ω
//!   the tool frame's angular velocity. Column j is
//!   j_{p,j} = z_j × (p − o_j), j_{r,j} = z_j for a rotational joint and
//!   j_{p,j} = z_j, j_{r,j} = 0 for a prismatic joint, with z_j, o_j the
//!   joint's axis and origin in the base frame.
//!
//! # Loading URDF safely
//! [`Chain::from_urdf_str`] and [`Chain::from_urdf_file`] pre-scan the text
//! in one linear pass before urdf-rs sees it: text over [`URDF_MAX_BYTES`],
//! elements nested deeper than [`URDF_MAX_DEPTH`] and XML structure the scan
//! cannot follow are errors ([`KinematicsError::UrdfTooLarge`],
//! [`KinematicsError::UrdfTooDeep`], [`KinematicsError::UrdfSyntax`]), never
//! a stack overflow or a quadratic parse. The same scan reads `<limit
//! acceleration deceleration jerk>` whatever the URDF's `version` (urdf-rs
//! keeps them only from version 1.2). A chain whose joints are the Panda's
//! gets the Panda's published acceleration and jerk tables where its URDF
//! gives none; [`Chain::limit_sources`] says for every limit whether it came
//! from the URDF, a known robot, a stated default
//! ([`Chain::with_default_rate_limits`]) or the caller, or is unknown
//! ([`Chain::has_unknown_rate_limits`]).
//!
//! # Derivative of J(q) q̇
//! [`Chain::jacobian_rate_derivative`] returns the 3 × n matrices
//! ∂(Jp q̇)/∂q = Σ_j (∂j_{p,j}/∂q) q̇_j and ∂(Jr q̇)/∂q, whose column l is the
//! derivative with respect to q_l. Index convention: j is the Jacobian column
//! being differentiated, l the joint it is differentiated with respect to.
//! - ∂j_{p,j}/∂q_l = j_{r,l} × j_{p,j} if j ≥ l (joint l turns everything
//!   from joint j to the tool point), and j_{r,j} × j_{p,l} if j < l (joint l
//!   only moves the tool point, by j_{p,l}).
//! - ∂j_{r,j}/∂q_l = j_{r,l} × j_{r,j} if l < j, and 0 if l ≥ j.
//!
//! These rules hold unchanged for prismatic joints because their j_r is 0:
//! a prismatic joint l translates the whole subchain, changing no direction
//! and no difference p − o_j for j > l (so it contributes 0 for j ≥ l),
//! while for j < l it moves the tool point by j_{p,l} = z_l, giving
//! j_{r,j} × z_l; a prismatic column j (j_{p,j} = z_j) only turns with the
//! joints l < j before it. Summed with q̇, column l of ∂(Jp q̇)/∂q is
//! j_{r,l} × Σ_{j≥l} q̇_j j_{p,j} + (Σ_{j<l} q̇_j j_{r,j}) × j_{p,l}, which
//! the crate evaluates with running sums in O(n).
//!
//! # Evaluation without allocation
//! A [`Chain`] is immutable. [`Chain::workspace`] allocates a
//! [`KinematicsWorkspace`] once; [`Chain::update`] (pose and Jacobian) and
//! [`Chain::jacobian_rate_derivative`] then overwrite its fixed-size,
//! preallocated buffers and never allocate. Both check the lengths of their
//! slices (two integer comparisons) and return
//! [`KinematicsError::WrongLength`] instead of panicking; no function of the
//! crate panics on user input.
//!
//! # Example
//! ```
//! use mpc_kinematics::{Chain, PANDA_READY};
//!
//! let chain = Chain::panda();
//! let mut ws = chain.workspace();
//! chain.update(&PANDA_READY, &mut ws)?;
//! let p = ws.position();
//! assert!((p.x - 0.307).abs() < 1e-3 && p.y.abs() < 1e-12 && (p.z - 0.590).abs() < 1e-3);
//! # Ok::<(), mpc_kinematics::KinematicsError>(())
//! ```

#![warn(missing_docs)]

mod chain;
mod chain_ends;
mod error;
mod evaluation;
mod joint;
mod limit_source;
mod limits;
mod panda;
mod transform;
mod urdf_chain;
mod urdf_scan;
mod urdf_tree;
mod workspace;

pub use chain::{Chain, MAX_CHAIN_REACH};
pub use chain_ends::{find_chain_ends, ChainEnds, EndChoice};
pub use error::{ChainCandidate, KinematicsError, LimitKind, LinkRole, UrdfSource};
pub use joint::JointKind;
pub use limit_source::{LimitSource, LimitSources};
pub use limits::JointLimits;
pub use panda::{
    PANDA_ACCELERATION_MAX, PANDA_BASE_LINK, PANDA_DOF, PANDA_JERK_MAX, PANDA_READY,
    PANDA_ROBOT_NAME, PANDA_TIP_LINK, PANDA_URDF,
};
pub use urdf_scan::{URDF_MAX_BYTES, URDF_MAX_DEPTH};
pub use workspace::KinematicsWorkspace;
