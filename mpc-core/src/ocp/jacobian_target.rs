//! Where the shooting problem writes the constraint Jacobian: a dense matrix, or the values of
//! its block lower-triangular sparse-row pattern.

use crate::{DenseMatrix, JacobianPattern};

/// The Jacobian being written by a shooting problem's row evaluation.
///
/// In single shooting every row of stage k depends on u_0 … u_k only (a state row of x_k on
/// u_0 … u_{k−1}), so each row's nonzeros are a prefix of the columns: the entry (row, col) of
/// the sparse form sits at `pattern.row_start(row) + col`.
pub(super) enum JacobianTarget<'a> {
    /// Every entry of the `rows × m` matrix.
    Dense(&'a mut DenseMatrix),
    /// The values of a prefix-row pattern, row by row.
    Prefix {
        /// The pattern (every row a prefix `0 … w−1` of the columns).
        pattern: &'a JacobianPattern,
        /// One value per structural nonzero.
        values: &'a mut [f64],
    },
}

impl JacobianTarget<'_> {
    /// Sets every entry to zero.
    pub(super) fn clear(&mut self) {
        match self {
            Self::Dense(matrix) => matrix.fill_zero(),
            Self::Prefix { values, .. } => values.fill(0.0),
        }
    }

    /// Writes `column` into rows `row … row + column.len() − 1` of column `col`.
    pub(super) fn set_column_segment(&mut self, row: usize, col: usize, column: &[f64]) {
        match self {
            Self::Dense(matrix) => {
                matrix.column_mut(col)[row..row + column.len()].copy_from_slice(column);
            }
            Self::Prefix { pattern, values } => {
                for (i, &value) in column.iter().enumerate() {
                    values[pattern.row_start(row + i) + col] = value;
                }
            }
        }
    }

    /// Writes one entry.
    pub(super) fn set(&mut self, row: usize, col: usize, value: f64) {
        match self {
            Self::Dense(matrix) => matrix.set(row, col, value),
            Self::Prefix { pattern, values } => values[pattern.row_start(row) + col] = value,
        }
    }
}
