//! QP solvers by the structure they exploit: [`ocp`] for the stage-wise OCP-QP.

pub mod ocp;
