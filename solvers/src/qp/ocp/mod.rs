//! The OCP-QP family (after HPIPM's `ocp_qp_*`): the stage-wise QP of one SQP iteration
//! ([`OcpQp`]), its stage-wise solution ([`OcpQpSolution`]) and a Riccati interior point that
//! solves it in O(N) per iteration ([`OcpQpIpm`]).

mod inequality_sides;
mod ipm;
mod ipm_settings;
mod lq_riccati;
mod ocp_qp;
mod small_dense;
mod solution;

pub use ipm::OcpQpIpm;
pub use ipm_settings::{OcpQpIpmSettings, OcpQpReport, OcpQpResiduals, OcpQpStatus};
pub use ocp_qp::{OcpQp, OcpQpDimensions, OcpQpStage};
pub use solution::OcpQpSolution;

#[cfg(test)]
mod tests;
