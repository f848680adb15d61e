//! SQP drivers on the stage-wise OCP layer: [`MultipleShootingSqp`] keeps the states as
//! variables and solves each subproblem as an [`crate::OcpQp`].

mod multiple_shooting_sqp;
mod ocp_sqp_report;

pub use multiple_shooting_sqp::MultipleShootingSqp;
pub use ocp_sqp_report::OcpSqpReport;
