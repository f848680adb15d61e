//! Integration tests of `mpc-kinematics`, in one binary so that the helpers
//! and the `k` cross-check dependency are compiled once.

mod chain_ends;
mod cross_check_k;
mod errors;
mod finite_differences;
mod panda_dh;
mod support;
mod urdf_loading;
mod urdf_safety;
