//! Dense Cholesky factorisation `B + δI = L Lᵀ` on faer, with buffers owned across solves, and a
//! pivot test relative to the matrix scale.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    cholesky_in_place, cholesky_in_place_scratch, LltRegularization,
};
use faer::linalg::triangular_inverse::invert_lower_triangular;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{MatMut, MatRef, Par};

/// The Cholesky factor `L` of a symmetric positive definite `n × n` matrix.
///
/// # Allocation
/// [`DenseCholesky::resize`] allocates when the dimension changes; everything else is
/// allocation-free.
pub(crate) struct DenseCholesky {
    dimension: usize,
    /// Column-major `n × n`; the lower triangle holds `L`, the strict upper triangle is unused.
    factor: Vec<f64>,
    scratch: MemBuffer,
}

impl DenseCholesky {
    /// An empty factorisation of dimension 0.
    pub(crate) fn new() -> Self {
        Self {
            dimension: 0,
            factor: Vec::new(),
            scratch: MemBuffer::new(cholesky_in_place_scratch::<f64>(
                0,
                Par::Seq,
                Default::default(),
            )),
        }
    }

    /// Sizes the buffers for `dimension × dimension` matrices (allocates only on a change).
    pub(crate) fn resize(&mut self, dimension: usize) {
        if dimension != self.dimension || self.factor.len() != dimension * dimension {
            self.dimension = dimension;
            self.factor.clear();
            self.factor.resize(dimension * dimension, 0.0);
            self.scratch = MemBuffer::new(cholesky_in_place_scratch::<f64>(
                dimension,
                Par::Seq,
                Default::default(),
            ));
        }
    }

    /// The dimension `n`.
    pub(crate) fn dimension(&self) -> usize {
        self.dimension
    }

    /// Factors `matrix + shift · I` (column-major `n × n`, lower triangle read).
    ///
    /// Returns `false` when the shifted matrix holds a non-finite entry or is not numerically
    /// positive definite: some pivot `Lⱼⱼ²` (the diagonal entry left after eliminating the
    /// earlier columns) is below `min_pivot` — a positive pivot that small is what rounding
    /// leaves of a zero one, and the step it gives is meaningless. The factor is then unusable.
    pub(crate) fn factor(&mut self, matrix: &[f64], shift: f64, min_pivot: f64) -> bool {
        let n = self.dimension;
        debug_assert_eq!(matrix.len(), n * n);
        if matrix.iter().any(|v| !v.is_finite()) || !shift.is_finite() {
            return false;
        }
        self.factor.copy_from_slice(matrix);
        for i in 0..n {
            self.factor[i * n + i] += shift;
        }
        let view = MatMut::from_column_major_slice_mut(&mut self.factor, n, n);
        let factored = cholesky_in_place(
            view,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.scratch),
            Default::default(),
        )
        .is_ok();
        factored
            && (0..n).all(|i| {
                let root = self.factor[i * n + i];
                root.is_finite() && root > 0.0 && root * root >= min_pivot
            })
    }

    fn lower(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.factor, self.dimension, self.dimension)
    }

    /// Overwrites `rhs` (n entries) with `(L Lᵀ)⁻¹ rhs`.
    pub(crate) fn solve_in_place(&self, rhs: &mut [f64]) {
        let n = self.dimension;
        let lower = self.lower();
        solve_lower_triangular_in_place(
            lower,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
        );
        solve_upper_triangular_in_place(
            lower.transpose(),
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
        );
    }

    /// Writes `L⁻ᵀ` (upper triangular, column-major `n × n`) into `out`.
    pub(crate) fn inverse_transpose_into(&self, out: &mut [f64]) {
        let n = self.dimension;
        out.fill(0.0);
        invert_lower_triangular(
            MatMut::from_column_major_slice_mut(out, n, n),
            self.lower(),
            Par::Seq,
        );
        for col in 0..n {
            for row in col + 1..n {
                out.swap(col * n + row, row * n + col);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPD: [f64; 9] = [4.0, 2.0, 0.0, 2.0, 5.0, 1.0, 0.0, 1.0, 3.0];

    #[test]
    fn solves_a_symmetric_positive_definite_system() {
        let mut cholesky = DenseCholesky::new();
        cholesky.resize(3);
        assert!(cholesky.factor(&SPD, 0.0, 1e-9));
        // B · (1, 2, 3) = (8, 15, 11)
        let mut rhs = [8.0, 15.0, 11.0];
        cholesky.solve_in_place(&mut rhs);
        for (x, expected) in rhs.iter().zip([1.0, 2.0, 3.0]) {
            assert!((x - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn inverse_transpose_whitens_the_matrix() {
        let mut cholesky = DenseCholesky::new();
        cholesky.resize(3);
        assert!(cholesky.factor(&SPD, 0.5, 1e-9));
        let mut j = [0.0; 9];
        cholesky.inverse_transpose_into(&mut j);
        // Jᵀ (B + 0.5 I) J = I
        for a in 0..3 {
            for b in 0..3 {
                let mut value = 0.0;
                for r in 0..3 {
                    for c in 0..3 {
                        let entry = SPD[c * 3 + r] + if r == c { 0.5 } else { 0.0 };
                        value += j[a * 3 + r] * entry * j[b * 3 + c];
                    }
                }
                let expected = if a == b { 1.0 } else { 0.0 };
                assert!((value - expected).abs() < 1e-12, "({a}, {b}) = {value}");
            }
        }
    }

    #[test]
    fn rejects_indefinite_and_non_finite_matrices() {
        let mut cholesky = DenseCholesky::new();
        cholesky.resize(2);
        assert!(!cholesky.factor(&[1.0, 2.0, 2.0, 1.0], 0.0, 0.0));
        assert!(cholesky.factor(&[1.0, 2.0, 2.0, 1.0], 1.5, 1e-9));
        assert!(!cholesky.factor(&[f64::NAN, 0.0, 0.0, 1.0], 0.0, 0.0));
        assert_eq!(cholesky.dimension(), 2);
    }

    #[test]
    fn a_tiny_positive_pivot_is_rejected_against_the_threshold() {
        let mut cholesky = DenseCholesky::new();
        cholesky.resize(2);
        // [[1, 1], [1, 1 + 1e-11]]: the second pivot is 1e-11, positive but negligible.
        let nearly_singular = [1.0, 1.0, 1.0, 1.0 + 1e-11];
        assert!(cholesky.factor(&nearly_singular, 0.0, 0.0));
        assert!(!cholesky.factor(&nearly_singular, 0.0, 1e-9));
        assert!(cholesky.factor(&nearly_singular, 1e-8, 1e-9));
    }
}
