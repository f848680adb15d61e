//! A minimal column-major dense matrix, the exchange format between problems and solvers.

use crate::CoreError;

/// A dense `rows × cols` matrix of `f64`, stored column by column.
///
/// It carries no linear algebra of its own: solvers view its storage through their library of
/// choice (e.g. `faer::MatRef::from_column_major_slice`), problems fill it entry by entry.
///
/// # Example
/// ```
/// use mpc_core::DenseMatrix;
/// let mut a = DenseMatrix::zeros(2, 3);
/// a.set(1, 2, 4.0);
/// assert_eq!(a.get(1, 2), 4.0);
/// assert_eq!(a.column(2), &[0.0, 4.0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DenseMatrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl DenseMatrix {
    /// A `rows × cols` matrix of zeros.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// Builds a matrix from its entries given row by row (`rows[i][j]` is entry `(i, j)`).
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] when the rows do not all have `cols` entries.
    pub fn from_rows(rows: &[&[f64]], cols: usize) -> Result<Self, CoreError> {
        let mut matrix = Self::zeros(rows.len(), cols);
        for (i, row) in rows.iter().enumerate() {
            if row.len() != cols {
                return Err(CoreError::DimensionMismatch {
                    what: "matrix row length",
                    expected: cols,
                    found: row.len(),
                });
            }
            for (j, value) in row.iter().enumerate() {
                matrix.set(i, j, *value);
            }
        }
        Ok(matrix)
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Entry `(row, col)`.
    ///
    /// # Panics
    /// When the index is out of range (a programming error, not user input).
    #[inline]
    pub fn get(&self, row: usize, col: usize) -> f64 {
        debug_assert!(row < self.rows && col < self.cols);
        self.data[col * self.rows + row]
    }

    /// Sets entry `(row, col)`.
    #[inline]
    pub fn set(&mut self, row: usize, col: usize, value: f64) {
        debug_assert!(row < self.rows && col < self.cols);
        self.data[col * self.rows + row] = value;
    }

    /// Adds `value` to entry `(row, col)`.
    #[inline]
    pub fn add(&mut self, row: usize, col: usize, value: f64) {
        debug_assert!(row < self.rows && col < self.cols);
        self.data[col * self.rows + row] += value;
    }

    /// Column `col` as a slice of `rows` entries.
    #[inline]
    pub fn column(&self, col: usize) -> &[f64] {
        &self.data[col * self.rows..(col + 1) * self.rows]
    }

    /// Column `col` as a mutable slice.
    #[inline]
    pub fn column_mut(&mut self, col: usize) -> &mut [f64] {
        &mut self.data[col * self.rows..(col + 1) * self.rows]
    }

    /// The column-major storage (`rows * cols` entries).
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// The column-major storage, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.data
    }

    /// Sets every entry to zero (no allocation).
    pub fn fill_zero(&mut self) {
        self.data.fill(0.0);
    }

    /// Resizes to `rows × cols` and zeroes every entry; allocates only when the size grows.
    pub fn resize_zeroed(&mut self, rows: usize, cols: usize) {
        self.rows = rows;
        self.cols = cols;
        self.data.clear();
        self.data.resize(rows * cols, 0.0);
    }

    /// `out = self · x` (`x` has `cols` entries, `out` has `rows`).
    pub fn mul_vec(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.cols);
        debug_assert_eq!(out.len(), self.rows);
        out.fill(0.0);
        for (col, xj) in x.iter().enumerate() {
            if *xj != 0.0 {
                for (o, a) in out.iter_mut().zip(self.column(col)) {
                    *o += a * xj;
                }
            }
        }
    }

    /// `out = selfᵀ · y` (`y` has `rows` entries, `out` has `cols`).
    pub fn mul_transpose_vec(&self, y: &[f64], out: &mut [f64]) {
        debug_assert_eq!(y.len(), self.rows);
        debug_assert_eq!(out.len(), self.cols);
        for (col, o) in out.iter_mut().enumerate() {
            *o = self.column(col).iter().zip(y).map(|(a, b)| a * b).sum();
        }
    }

    /// Row `row` dotted with `x`.
    pub fn row_dot(&self, row: usize, x: &[f64]) -> f64 {
        x.iter()
            .enumerate()
            .map(|(col, xj)| self.data[col * self.rows + row] * xj)
            .sum()
    }
}
