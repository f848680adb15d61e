//! Small dense products for the stage recursions.

use crate::DenseMatrix;

/// `out = a · b` (column-major; `a` is r × s, `b` s × c, `out` r × c). No allocation.
pub(crate) fn multiply(a: &DenseMatrix, b: &DenseMatrix, out: &mut DenseMatrix) {
    multiply_slices(a, b.as_slice(), b.cols(), out.as_mut_slice());
}

/// `out = a · b` with `b` and `out` as column-major slices of `cols` columns.
pub(crate) fn multiply_slices(a: &DenseMatrix, b: &[f64], cols: usize, out: &mut [f64]) {
    let (rows, inner) = (a.rows(), a.cols());
    debug_assert_eq!(b.len(), inner * cols);
    debug_assert_eq!(out.len(), rows * cols);
    out.fill(0.0);
    for col in 0..cols {
        let target = &mut out[col * rows..(col + 1) * rows];
        for (l, &factor) in b[col * inner..(col + 1) * inner].iter().enumerate() {
            if factor != 0.0 {
                for (t, &entry) in target.iter_mut().zip(a.column(l)) {
                    *t += entry * factor;
                }
            }
        }
    }
}
