//! A small sparse matrix stored as its nonzeros in column order (the `A` and `B` of a stage
//! model), with the products the Riccati recursion takes with dense padded columns.

use crate::lanes::{chunk_axpy, mul_add, Width, BLOCK, LANES};

/// One nonzero: its row and its value (its column is given by where it lies).
#[derive(Debug, Clone, Copy)]
struct Entry {
    row: usize,
    value: f64,
}

/// The nonzeros of a dense matrix, column by column.
#[derive(Debug, Clone, Default)]
pub(crate) struct SparseColumns {
    entries: Vec<Entry>,
    /// Where each column's entries start in `entries`, and the end (cols + 1).
    starts: Vec<usize>,
    cols: usize,
}

impl SparseColumns {
    /// Rebuilds the pattern of the column-major `rows × cols` matrix `values` (allocates only
    /// when the number of nonzeros grows).
    pub(crate) fn load_columns(&mut self, values: &[f64], rows: usize, cols: usize) {
        self.load(cols, rows, |col, row| values[col * rows + row]);
    }

    /// Rebuilds the pattern of the transpose of the column-major `rows × cols` matrix `values`
    /// (its rows become the columns here; allocates only when the number of nonzeros grows).
    pub(crate) fn load_rows(&mut self, values: &[f64], rows: usize, cols: usize) {
        self.load(rows, cols, |row, col| values[col * rows + row]);
    }

    /// Rebuilds the pattern of the `length × cols` matrix whose entry (row, col) is
    /// `value(col, row)`.
    fn load(&mut self, cols: usize, length: usize, value: impl Fn(usize, usize) -> f64) {
        self.entries.clear();
        self.starts.clear();
        self.cols = cols;
        for col in 0..cols {
            self.starts.push(self.entries.len());
            for row in 0..length {
                let value = value(col, row);
                if value != 0.0 {
                    self.entries.push(Entry { row, value });
                }
            }
        }
        self.starts.push(self.entries.len());
    }

    /// `(selfᵀ v)[first..first + LANES]`, zero past the last column: one chunk of
    /// [`SparseColumns::transpose_apply`], built in registers.
    #[inline(always)]
    pub(crate) fn transpose_apply_chunk<const FUSED: bool>(
        &self,
        v: &[f64],
        first: usize,
    ) -> [f64; LANES] {
        let mut chunk = [0.0; LANES];
        for (c, o) in chunk.iter_mut().enumerate() {
            if let Some(range) = self.starts.get(first + c..first + c + 2) {
                *o = self.entries[range[0]..range[1]]
                    .iter()
                    .fold(0.0, |sum, e| mul_add::<FUSED>(e.value, v[e.row], sum));
            }
        }
        chunk
    }

    /// `out = M · self` for a column-major `m` of stride `width.len()`; `out` has the same
    /// stride and `self.cols` columns, each summed in registers and stored once.
    #[inline(always)]
    pub(crate) fn right_multiply<const FUSED: bool, W: Width>(
        &self,
        width: W,
        m: &[f64],
        out: &mut [f64],
    ) {
        let stride = width.len();
        for (column, range) in out.chunks_exact_mut(stride).zip(self.starts.windows(2)) {
            combine_columns::<FUSED, W>(width, m, &self.entries[range[0]..range[1]], column);
        }
    }

    /// `out[c] = (selfᵀ v)[c]` for every column `c` (`out` holds at least `self.cols`
    /// entries; the others are not written).
    #[inline(always)]
    pub(crate) fn transpose_apply<const FUSED: bool>(&self, v: &[f64], out: &mut [f64]) {
        for (o, range) in out[..self.cols].iter_mut().zip(self.starts.windows(2)) {
            *o = self.entries[range[0]..range[1]]
                .iter()
                .fold(0.0, |sum, e| mul_add::<FUSED>(e.value, v[e.row], sum));
        }
    }
}

/// `out = Σ_e e.value · m_{e.row}` over the first `width.len()` entries, for the columns
/// `m_i` of `m` (column-major, stride `width.len()`), chunk by chunk in registers (each chunk of
/// `out` is stored once).
#[inline(always)]
fn combine_columns<const FUSED: bool, W: Width>(
    width: W,
    m: &[f64],
    terms: &[Entry],
    out: &mut [f64],
) {
    let (stride, chunks) = (width.len(), width.chunks());
    for first in (0..chunks).step_by(BLOCK) {
        let count = BLOCK.min(chunks - first);
        let mut sums = [[0.0; LANES]; BLOCK];
        for term in terms {
            let start = term.row * stride + first * LANES;
            for (sum, x) in sums
                .iter_mut()
                .zip(m[start..start + count * LANES].chunks_exact(LANES))
            {
                chunk_axpy::<FUSED>(term.value, x, sum);
            }
        }
        for (sum, chunk) in sums
            .iter()
            .zip(out[first * LANES..(first + count) * LANES].chunks_exact_mut(LANES))
        {
            chunk.copy_from_slice(sum);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_match_the_dense_matrix() {
        // S = [[1, 0], [0, 2], [3, 0]] (3 × 2), stored column-major.
        let mut s = SparseColumns::default();
        s.load_columns(&[1.0, 0.0, 3.0, 0.0, 2.0, 0.0], 3, 2);
        let v = [1.0, 2.0, 3.0];
        let mut out = [7.0; 3];
        s.transpose_apply::<false>(&v, &mut out);
        assert_eq!(out, [10.0, 4.0, 7.0]);
        // M (4 × 3, stride 4) = [e₀ e₁ e₂]: M · S is S padded to 4 rows.
        let mut m = [0.0; 12];
        for i in 0..3 {
            m[i * 4 + i] = 1.0;
        }
        let mut product = [9.0; 8];
        s.right_multiply::<true, _>(crate::lanes::Fixed::<1>, &m, &mut product);
        assert_eq!(product, [1.0, 0.0, 3.0, 0.0, 0.0, 2.0, 0.0, 0.0]);
        // Chunks of Sᵀv (two columns, zero past them) and of S w through Sᵀ's pattern.
        assert_eq!(
            s.transpose_apply_chunk::<false>(&v, 0),
            [10.0, 4.0, 0.0, 0.0]
        );
        let mut rows = SparseColumns::default();
        rows.load_rows(&[1.0, 0.0, 3.0, 0.0, 2.0, 0.0], 3, 2);
        assert_eq!(
            rows.transpose_apply_chunk::<true>(&[1.0, 1.0], 0),
            [1.0, 2.0, 3.0, 0.0]
        );
    }
}
