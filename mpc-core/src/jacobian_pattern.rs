//! The sparse-row structure of a constraint Jacobian.

use crate::CoreError;

/// The structural nonzeros of a `rows × cols` Jacobian, row by row (compressed sparse rows):
/// row `i` has nonzeros in the columns `columns()[starts()[i]..starts()[i + 1]]`, increasing.
///
/// # Example
/// ```
/// use mpc_core::JacobianPattern;
/// // Row 0 touches µ₀ and µ₂, row 1 only µ₁.
/// let pattern = JacobianPattern::new(3, vec![vec![0, 2], vec![1]])?;
/// assert_eq!((pattern.rows(), pattern.nonzeros()), (2, 3));
/// assert_eq!(pattern.row(0), &[0, 2]);
/// assert!(JacobianPattern::new(3, vec![vec![2, 0]]).is_err());
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JacobianPattern {
    cols: usize,
    starts: Vec<usize>,
    columns: Vec<usize>,
}

impl JacobianPattern {
    /// The pattern whose row `i` has its nonzeros in the columns `rows[i]`.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] when a row's columns are not strictly increasing or one is
    /// `cols` or beyond.
    pub fn new(cols: usize, rows: Vec<Vec<usize>>) -> Result<Self, CoreError> {
        let mut starts = Vec::with_capacity(rows.len() + 1);
        let mut columns = Vec::new();
        for (row, entries) in rows.iter().enumerate() {
            starts.push(columns.len());
            let increasing = entries.windows(2).all(|w| w[0] < w[1]);
            if !increasing || entries.last().is_some_and(|&c| c >= cols) {
                return Err(CoreError::InvalidSetting {
                    field: "Jacobian pattern",
                    reason: format!(
                        "row {row}: columns {entries:?} must increase strictly and be below {cols}"
                    ),
                });
            }
            columns.extend_from_slice(entries);
        }
        starts.push(columns.len());
        Ok(Self {
            cols,
            starts,
            columns,
        })
    }

    /// The dense pattern: every entry of a `rows × cols` matrix.
    pub fn dense(rows: usize, cols: usize) -> Self {
        Self {
            cols,
            starts: (0..=rows).map(|r| r * cols).collect(),
            columns: (0..rows).flat_map(|_| 0..cols).collect(),
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.starts.len() - 1
    }

    /// Number of columns (the dimension of µ).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of structural nonzeros.
    pub fn nonzeros(&self) -> usize {
        self.columns.len()
    }

    /// The columns of row `row`'s nonzeros, increasing.
    pub fn row(&self, row: usize) -> &[usize] {
        &self.columns[self.starts[row]..self.starts[row + 1]]
    }

    /// Where row `row`'s entries start in a values array of [`JacobianPattern::nonzeros`]
    /// entries (`row_start(rows())` is the total).
    pub fn row_start(&self, row: usize) -> usize {
        self.starts[row]
    }
}
