//! The framework's test problems, each written once, for the solvers' unit tests, the
//! integration tests, the benches and the book: the Hock–Schittkowski collection, the chained
//! Rosenbrock function, a weighted quadratic and a poisoned problem that offer each derivative
//! capability ([`Offer`]), small constraint sets, the book's `ToGoal` unicycle OCP ([`ToGoal`]), and the counting allocator of the allocation
//! tests. Depends on `mpc-core` only.

pub mod constraint_sets;
mod counting_allocator;
pub mod hock_schittkowski;
mod offer;
mod poisoned;
mod quadratic;
mod quartic;
pub mod rosenbrock;
pub mod sum_of_squares;
mod to_goal;

pub use counting_allocator::{allocations, CountingAllocator};
pub use offer::Offer;
pub use poisoned::Poisoned;
pub use quadratic::Quadratic;
pub use quartic::Quartic;
pub use rosenbrock::Rosenbrock;
pub use to_goal::{Kinematics, ToGoal};
