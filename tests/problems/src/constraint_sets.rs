//! Small constraint sets with known structure: an equality, redundant rows, an empty set, a box.
//! Their data are constants, so they cannot fail (the `unwrap`s hold by construction).

use mpc_core::{Constraints, DenseMatrix, LinearConstraints};

/// `+∞`, for readable bounds.
pub const INF: f64 = f64::INFINITY;

/// `0 ≤ µ ≤ 10` with `µ₀ + µ₁ = 1` (an equality `l = u`).
pub fn simplex_equality() -> Constraints {
    let a = DenseMatrix::from_rows(&[&[1.0, 1.0]], 2).unwrap();
    let linear = LinearConstraints::new(a, vec![0.0], vec![1.0], vec![1.0]).unwrap();
    Constraints::with_bounds(vec![0.0; 2], vec![10.0; 2])
        .unwrap()
        .with_linear(linear)
        .unwrap()
}

/// `µ₀ + µ₁ ≥ 3` stated four ways (twice, scaled by 2, as `−µ₀ − µ₁ ≤ −3`), plus the
/// equality `µ₀ − µ₁ = 0` twice.
pub fn redundant_rows() -> Constraints {
    let a = DenseMatrix::from_rows(
        &[
            &[1.0, 1.0],
            &[1.0, 1.0],
            &[2.0, 2.0],
            &[-1.0, -1.0],
            &[1.0, -1.0],
            &[1.0, -1.0],
        ],
        2,
    )
    .unwrap();
    let linear = LinearConstraints::new(
        a,
        vec![0.0; 6],
        vec![3.0, 3.0, 6.0, -INF, 0.0, 0.0],
        vec![INF, INF, INF, -3.0, 0.0, 0.0],
    )
    .unwrap();
    Constraints::unconstrained(2).with_linear(linear).unwrap()
}

/// `µ ≥ 0`, `µ₀ + µ₁ ≥ 2` and `µ₀ + µ₁ ≤ 1`: an empty set.
pub fn empty_set() -> Constraints {
    let a = DenseMatrix::from_rows(&[&[1.0, 1.0], &[1.0, 1.0]], 2).unwrap();
    let linear = LinearConstraints::new(a, vec![0.0; 2], vec![2.0, -INF], vec![INF, 1.0]).unwrap();
    Constraints::with_bounds(vec![0.0; 2], vec![INF; 2])
        .unwrap()
        .with_linear(linear)
        .unwrap()
}

/// The box `[lo, hi]ⁿ`.
///
/// # Panics
/// When `lo > hi` or either is NaN.
pub fn cube(n: usize, lo: f64, hi: f64) -> Constraints {
    Constraints::with_bounds(vec![lo; n], vec![hi; n]).unwrap()
}
