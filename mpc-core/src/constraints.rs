//! Constraints in the one general form `lo ≤ µ ≤ hi`, `l ≤ A µ + c ≤ u`.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::{CoreError, DenseMatrix, JacobianPattern};

/// The source of [`LinearConstraints::matrix_generation`] numbers.
static MATRIX_GENERATIONS: AtomicU64 = AtomicU64::new(1);

/// Linear two-sided constraints `l ≤ A µ + c ≤ u`.
///
/// `A` is fixed during a solve; the offset `c`, the sides and (for a set built with a structural
/// pattern, [`LinearConstraints::with_pattern`]) the values of `A` may change between solves (in
/// the PPFC the offset is the free response of the prediction (2) from the measured state). Rows
/// with `l = u` are equalities; an infinite `l` or `u` leaves that side free.
#[derive(Debug, Clone)]
pub struct LinearConstraints {
    matrix: DenseMatrix,
    /// Names the current values of `A` ([`LinearConstraints::matrix_generation`]).
    matrix_generation: u64,
    /// Start of each row's nonzeros in `row_columns` / `row_values`, and the end (rows + 1).
    row_starts: Vec<usize>,
    /// Column of each nonzero of `A`, row by row (compressed sparse rows).
    row_columns: Vec<usize>,
    /// Value of each nonzero of `A`, row by row.
    row_values: Vec<f64>,
    offset: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl LinearConstraints {
    /// Builds `l ≤ A µ + c ≤ u`.
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] when `c`, `l` or `u` do not have one entry per row of `A`;
    /// [`CoreError::NonFinite`] for a non-finite entry of `A` or `c`, or a NaN bound;
    /// [`CoreError::EmptyInterval`] when `l > u` on some row.
    pub fn new(
        matrix: DenseMatrix,
        offset: Vec<f64>,
        lower: Vec<f64>,
        upper: Vec<f64>,
    ) -> Result<Self, CoreError> {
        let rows = matrix.rows();
        check_len("linear constraint offset", rows, offset.len())?;
        check_finite("linear constraint matrix", matrix.as_slice())?;
        check_finite("linear constraint offset", &offset)?;
        check_interval("linear constraints", &lower, &upper, rows)?;
        let mut row_starts = Vec::with_capacity(rows + 1);
        let mut row_columns = Vec::new();
        let mut row_values = Vec::new();
        for row in 0..rows {
            row_starts.push(row_columns.len());
            for col in 0..matrix.cols() {
                let value = matrix.get(row, col);
                if value != 0.0 {
                    row_columns.push(col);
                    row_values.push(value);
                }
            }
        }
        row_starts.push(row_columns.len());
        Ok(Self {
            matrix,
            matrix_generation: MATRIX_GENERATIONS.fetch_add(1, Ordering::Relaxed),
            row_starts,
            row_columns,
            row_values,
            offset,
            lower,
            upper,
        })
    }

    /// Builds `l ≤ A µ + c ≤ u` whose `A` may later change its values within `pattern`
    /// ([`LinearConstraints::set_matrix`]): the structural nonzeros are those of `pattern` (an
    /// entry of the pattern may be zero now and nonzero later), not the current nonzeros of `A`.
    ///
    /// # Errors
    /// As [`LinearConstraints::new`]; [`CoreError::DimensionMismatch`] when `pattern` is not of
    /// the size of `A`; [`CoreError::InvalidSetting`] for a nonzero of `A` outside `pattern`.
    ///
    /// # Example
    /// ```
    /// use mpc_core::{DenseMatrix, JacobianPattern, LinearConstraints};
    /// // A corridor row re-linearised around each warm start: µ₀ + a µ₁ ≤ 1, with a changing.
    /// let pattern = JacobianPattern::new(2, vec![vec![0, 1]])?;
    /// let a = DenseMatrix::from_rows(&[&[1.0, 0.0]], 2)?;
    /// let mut row = LinearConstraints::with_pattern(a, &pattern, vec![0.0], vec![f64::NEG_INFINITY], vec![1.0])?;
    /// row.set_matrix(&DenseMatrix::from_rows(&[&[1.0, 2.0]], 2)?)?;
    /// assert_eq!(row.row_value(0, &[1.0, 1.0]), 3.0);
    /// assert!(row.set_matrix(&DenseMatrix::zeros(2, 2)).is_err());
    /// # Ok::<(), mpc_core::CoreError>(())
    /// ```
    pub fn with_pattern(
        matrix: DenseMatrix,
        pattern: &JacobianPattern,
        offset: Vec<f64>,
        lower: Vec<f64>,
        upper: Vec<f64>,
    ) -> Result<Self, CoreError> {
        let mut built = Self::new(matrix, offset, lower, upper)?;
        check_len(
            "linear constraint pattern rows",
            built.rows(),
            pattern.rows(),
        )?;
        check_len(
            "linear constraint pattern columns",
            built.matrix.cols(),
            pattern.cols(),
        )?;
        built.row_starts.clear();
        built.row_columns.clear();
        built.row_values.clear();
        for row in 0..pattern.rows() {
            built.row_starts.push(built.row_columns.len());
            built.row_columns.extend_from_slice(pattern.row(row));
            built.row_values.resize(built.row_columns.len(), 0.0);
        }
        built.row_starts.push(built.row_columns.len());
        let matrix = built.matrix.clone();
        built.set_matrix(&matrix)?;
        Ok(built)
    }

    /// Replaces the values of `A` (no allocation). Every nonzero must lie in the structural
    /// pattern: the nonzeros `A` was built with ([`LinearConstraints::new`]) or the pattern given
    /// to [`LinearConstraints::with_pattern`].
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] for a matrix of another size, [`CoreError::NonFinite`]
    /// for a non-finite entry, [`CoreError::InvalidSetting`] naming the first nonzero outside the
    /// pattern; `A` is then unchanged.
    pub fn set_matrix(&mut self, matrix: &DenseMatrix) -> Result<(), CoreError> {
        check_len("linear constraint matrix rows", self.rows(), matrix.rows())?;
        check_len(
            "linear constraint matrix columns",
            self.matrix.cols(),
            matrix.cols(),
        )?;
        check_finite("linear constraint matrix", matrix.as_slice())?;
        for row in 0..self.rows() {
            let columns = &self.row_columns[self.row_starts[row]..self.row_starts[row + 1]];
            let mut next = columns.iter().peekable();
            for col in 0..matrix.cols() {
                if next.peek() == Some(&&col) {
                    next.next();
                } else if matrix.get(row, col) != 0.0 {
                    return Err(CoreError::InvalidSetting {
                        field: "linear constraint matrix",
                        reason: format!(
                            "entry ({row}, {col}) = {} lies outside the row's structural pattern",
                            matrix.get(row, col)
                        ),
                    });
                }
            }
        }
        self.matrix
            .as_mut_slice()
            .copy_from_slice(matrix.as_slice());
        self.matrix_generation = MATRIX_GENERATIONS.fetch_add(1, Ordering::Relaxed);
        for row in 0..self.rows() {
            for entry in self.row_starts[row]..self.row_starts[row + 1] {
                self.row_values[entry] = matrix.get(row, self.row_columns[entry]);
            }
        }
        Ok(())
    }

    /// A number naming the current values of `A`: new whenever `A` is built or changed
    /// ([`LinearConstraints::set_matrix`]), shared by clones (their `A` is the same) and kept by
    /// [`LinearConstraints::set_offset`] and [`LinearConstraints::set_bounds`]. A solver may keep
    /// what it derived from `A` while the number stays the same.
    pub fn matrix_generation(&self) -> u64 {
        self.matrix_generation
    }

    /// Number of rows of `A`.
    pub fn rows(&self) -> usize {
        self.matrix.rows()
    }

    /// The matrix `A` (rows × dimension), column-major.
    pub fn matrix(&self) -> &DenseMatrix {
        &self.matrix
    }

    /// The nonzeros of row `row` of `A`: their columns (increasing) and values.
    pub fn sparse_row(&self, row: usize) -> (&[usize], &[f64]) {
        let range = self.row_starts[row]..self.row_starts[row + 1];
        (&self.row_columns[range.clone()], &self.row_values[range])
    }

    /// `(A µ)_row + c_row`, from the nonzeros of the row (summed in four interleaved partial
    /// sums, so the additions need not wait for one another).
    pub fn row_value(&self, row: usize, mu: &[f64]) -> f64 {
        let (columns, values) = self.sparse_row(row);
        let mut partial = [0.0; 4];
        let (column_chunks, value_chunks) = (columns.chunks_exact(4), values.chunks_exact(4));
        let tail: f64 = column_chunks
            .remainder()
            .iter()
            .zip(value_chunks.remainder())
            .map(|(&col, a)| a * mu[col])
            .sum();
        for (cols, vals) in column_chunks.zip(value_chunks) {
            for lane in 0..4 {
                partial[lane] += vals[lane] * mu[cols[lane]];
            }
        }
        (partial[0] + partial[1]) + (partial[2] + partial[3]) + tail + self.offset[row]
    }

    /// The offset `c`.
    pub fn offset(&self) -> &[f64] {
        &self.offset
    }

    /// The lower bounds `l` (may hold `-∞`).
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// The upper bounds `u` (may hold `+∞`).
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Replaces the offset `c` (no allocation).
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] or [`CoreError::NonFinite`] for a bad `c`.
    pub fn set_offset(&mut self, offset: &[f64]) -> Result<(), CoreError> {
        check_len("linear constraint offset", self.rows(), offset.len())?;
        check_finite("linear constraint offset", offset)?;
        self.offset.copy_from_slice(offset);
        Ok(())
    }

    /// Replaces the bounds `l` and `u` (no allocation).
    ///
    /// # Errors
    /// As [`LinearConstraints::new`] for the bounds.
    pub fn set_bounds(&mut self, lower: &[f64], upper: &[f64]) -> Result<(), CoreError> {
        check_interval("linear constraints", lower, upper, self.rows())?;
        self.lower.copy_from_slice(lower);
        self.upper.copy_from_slice(upper);
        Ok(())
    }

    /// `out = A µ + c`.
    pub fn apply(&self, mu: &[f64], out: &mut [f64]) {
        self.matrix.mul_vec(mu, out);
        for (o, c) in out.iter_mut().zip(&self.offset) {
            *o += c;
        }
    }

    /// `out = Aᵀ y`.
    pub fn apply_transpose(&self, y: &[f64], out: &mut [f64]) {
        self.matrix.mul_transpose_vec(y, out);
    }

    /// Largest violation `max(l − (Aµ + c), (Aµ + c) − u, 0)` over the rows, from the nonzeros
    /// of `A` (no allocation).
    pub fn max_violation(&self, mu: &[f64]) -> f64 {
        (0..self.rows())
            .map(|row| {
                interval_violation(self.row_value(row, mu), self.lower[row], self.upper[row])
            })
            .fold(0.0, f64::max)
    }
}

/// Equal when `A`, `c` and the sides are (whatever their [`LinearConstraints::matrix_generation`]).
impl PartialEq for LinearConstraints {
    fn eq(&self, other: &Self) -> bool {
        self.matrix == other.matrix
            && self.row_starts == other.row_starts
            && self.row_columns == other.row_columns
            && self.row_values == other.row_values
            && self.offset == other.offset
            && self.lower == other.lower
            && self.upper == other.upper
    }
}

/// The constraint set of a problem: bounds on µ and optional linear constraints.
///
/// # Example
/// ```
/// use mpc_core::{Constraints, DenseMatrix, LinearConstraints};
/// // 0 ≤ µ ≤ 1 and µ₀ + µ₁ ≤ 1.5
/// let a = DenseMatrix::from_rows(&[&[1.0, 1.0]], 2)?;
/// let linear = LinearConstraints::new(a, vec![0.0], vec![f64::NEG_INFINITY], vec![1.5])?;
/// let set = Constraints::with_bounds(vec![0.0, 0.0], vec![1.0, 1.0])?.with_linear(linear)?;
/// assert_eq!(set.max_violation(&[1.0, 1.0]), 0.5);
/// assert!(set.is_feasible(&[0.5, 1.0], 1e-12));
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Constraints {
    lower: Vec<f64>,
    upper: Vec<f64>,
    linear: Option<LinearConstraints>,
}

impl Constraints {
    /// No constraint on a µ of `dimension` entries.
    pub fn unconstrained(dimension: usize) -> Self {
        Self {
            lower: vec![f64::NEG_INFINITY; dimension],
            upper: vec![f64::INFINITY; dimension],
            linear: None,
        }
    }

    /// Bounds `lower ≤ µ ≤ upper` (infinite entries leave that side free).
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] for different lengths, [`CoreError::NonFinite`] for a NaN,
    /// [`CoreError::EmptyInterval`] for `lower > upper`.
    pub fn with_bounds(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, CoreError> {
        check_interval("bounds", &lower, &upper, lower.len())?;
        Ok(Self {
            lower,
            upper,
            linear: None,
        })
    }

    /// Adds linear constraints (replacing any present).
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] when `A` does not have one column per entry of µ.
    pub fn with_linear(mut self, linear: LinearConstraints) -> Result<Self, CoreError> {
        check_len(
            "linear constraint matrix columns",
            self.dimension(),
            linear.matrix().cols(),
        )?;
        self.linear = Some(linear);
        Ok(self)
    }

    /// Number of entries of µ.
    pub fn dimension(&self) -> usize {
        self.lower.len()
    }

    /// Lower bounds on µ.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds on µ.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Replaces the bounds on µ (no allocation).
    ///
    /// # Errors
    /// As [`Constraints::with_bounds`].
    pub fn set_bounds(&mut self, lower: &[f64], upper: &[f64]) -> Result<(), CoreError> {
        check_interval("bounds", lower, upper, self.dimension())?;
        self.lower.copy_from_slice(lower);
        self.upper.copy_from_slice(upper);
        Ok(())
    }

    /// The linear constraints, if any.
    pub fn linear(&self) -> Option<&LinearConstraints> {
        self.linear.as_ref()
    }

    /// The linear constraints, mutable (to update the offset or bounds between solves).
    pub fn linear_mut(&mut self) -> Option<&mut LinearConstraints> {
        self.linear.as_mut()
    }

    /// Number of linear constraint rows (0 when there are none).
    pub fn linear_rows(&self) -> usize {
        self.linear.as_ref().map_or(0, LinearConstraints::rows)
    }

    /// Whether the set is all of Rᵐ: every bound infinite and no linear constraint.
    pub fn is_unconstrained(&self) -> bool {
        self.linear.is_none()
            && self.lower.iter().all(|l| *l == f64::NEG_INFINITY)
            && self.upper.iter().all(|u| *u == f64::INFINITY)
    }

    /// Largest violation of the bounds alone.
    pub fn bound_violation(&self, mu: &[f64]) -> f64 {
        mu.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(m, (l, u))| interval_violation(*m, *l, *u))
            .fold(0.0, f64::max)
    }

    /// Largest violation over bounds and linear constraints (0 when feasible; no allocation).
    pub fn max_violation(&self, mu: &[f64]) -> f64 {
        let linear = self.linear.as_ref().map_or(0.0, |l| l.max_violation(mu));
        self.bound_violation(mu).max(linear)
    }

    /// Whether µ satisfies every constraint to within `tolerance`.
    pub fn is_feasible(&self, mu: &[f64], tolerance: f64) -> bool {
        self.max_violation(mu) <= tolerance
    }

    /// Clamps µ into its bounds (the Euclidean projection onto the box).
    pub fn project_onto_bounds(&self, mu: &mut [f64]) {
        for (m, (l, u)) in mu.iter_mut().zip(self.lower.iter().zip(&self.upper)) {
            *m = m.clamp(*l, *u);
        }
    }
}

/// Violation of `lower ≤ value ≤ upper`: how far `value` lies outside, 0 inside.
pub fn interval_violation(value: f64, lower: f64, upper: f64) -> f64 {
    if value.is_nan() {
        return f64::INFINITY;
    }
    (lower - value).max(value - upper).max(0.0)
}

pub(crate) fn check_len(
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), CoreError> {
    if expected == found {
        Ok(())
    } else {
        Err(CoreError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

fn check_finite(what: &'static str, values: &[f64]) -> Result<(), CoreError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(CoreError::NonFinite {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

pub(crate) fn check_interval(
    what: &'static str,
    lower: &[f64],
    upper: &[f64],
    expected: usize,
) -> Result<(), CoreError> {
    check_len(what, expected, lower.len())?;
    check_len(what, expected, upper.len())?;
    for (index, (l, u)) in lower.iter().zip(upper).enumerate() {
        if l.is_nan() || *l == f64::INFINITY {
            return Err(CoreError::NonFinite {
                what,
                index,
                value: *l,
            });
        }
        if u.is_nan() || *u == f64::NEG_INFINITY {
            return Err(CoreError::NonFinite {
                what,
                index,
                value: *u,
            });
        }
        if l > u {
            return Err(CoreError::EmptyInterval {
                what,
                index,
                lower: *l,
                upper: *u,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_matrix_generation_changes_with_the_matrix_only() {
        let a = DenseMatrix::from_rows(&[&[1.0, 1.0]], 2).unwrap();
        let mut row = LinearConstraints::new(a.clone(), vec![0.0], vec![0.0], vec![1.0]).unwrap();
        let other = LinearConstraints::new(a, vec![0.0], vec![0.0], vec![1.0]).unwrap();
        assert_ne!(row.matrix_generation(), other.matrix_generation());
        assert_eq!(row, other, "equality ignores the generation");
        let first = row.matrix_generation();
        row.set_offset(&[0.5]).unwrap();
        row.set_bounds(&[-1.0], &[1.0]).unwrap();
        assert_eq!(row.matrix_generation(), first);
        assert_eq!(row.clone().matrix_generation(), first);
        row.set_matrix(&DenseMatrix::from_rows(&[&[2.0, 1.0]], 2).unwrap())
            .unwrap();
        assert_ne!(row.matrix_generation(), first);
    }

    fn triangle() -> Constraints {
        // 0 ≤ µ ≤ 2, 1 ≤ µ₀ − µ₁ + 0.5 ≤ 1 (an equality), −∞ < µ₀ + µ₁ ≤ 3
        let a = DenseMatrix::from_rows(&[&[1.0, -1.0], &[1.0, 1.0]], 2).unwrap();
        let linear = LinearConstraints::new(
            a,
            vec![0.5, 0.0],
            vec![1.0, f64::NEG_INFINITY],
            vec![1.0, 3.0],
        )
        .unwrap();
        Constraints::with_bounds(vec![0.0; 2], vec![2.0; 2])
            .unwrap()
            .with_linear(linear)
            .unwrap()
    }

    #[test]
    fn violation_of_hand_checked_points() {
        let set = triangle();
        // µ = (1, 0.5): row 0 = 1.0 (on the equality), row 1 = 1.5: feasible.
        assert_eq!(set.max_violation(&[1.0, 0.5]), 0.0);
        // µ = (2, 2): row 0 = 0.5 (short by 0.5), row 1 = 4 (over by 1).
        assert_eq!(set.max_violation(&[2.0, 2.0]), 1.0);
        // µ = (−0.25, 0): bound violated by 0.25, row 0 = 0.25 short by 0.75.
        assert_eq!(set.bound_violation(&[-0.25, 0.0]), 0.25);
        assert_eq!(set.max_violation(&[-0.25, 0.0]), 0.75);
        assert!(set.is_feasible(&[1.0, 0.5], 0.0));
        assert!(!set.is_feasible(&[1.0, 0.6], 0.05));
        assert!(set.max_violation(&[f64::NAN, 0.0]).is_infinite());
    }

    #[test]
    fn apply_and_transpose_match_the_matrix() {
        let set = triangle();
        let linear = set.linear().unwrap();
        let mut out = [0.0; 2];
        linear.apply(&[3.0, 1.0], &mut out);
        assert_eq!(out, [2.5, 4.0]);
        let mut back = [0.0; 2];
        linear.apply_transpose(&[1.0, 2.0], &mut back);
        assert_eq!(back, [3.0, 1.0]);
    }

    #[test]
    fn sparse_rows_hold_the_nonzeros_of_the_matrix() {
        let a =
            DenseMatrix::from_rows(&[&[0.0, 2.0, 0.0], &[1.0, 0.0, -3.0], &[0.0; 3]], 3).unwrap();
        let linear =
            LinearConstraints::new(a, vec![0.5, 0.0, 1.0], vec![0.0; 3], vec![1.0; 3]).unwrap();
        assert_eq!(linear.sparse_row(0), (&[1][..], &[2.0][..]));
        assert_eq!(linear.sparse_row(1), (&[0, 2][..], &[1.0, -3.0][..]));
        assert_eq!(linear.sparse_row(2), (&[][..], &[][..]));
        let mu = [1.0, 2.0, 3.0];
        assert_eq!(linear.row_value(0, &mu), 4.5);
        assert_eq!(linear.row_value(1, &mu), -8.0);
        assert_eq!(linear.row_value(2, &mu), 1.0);
        assert_eq!(linear.max_violation(&mu), 8.0);
    }

    #[test]
    fn long_rows_sum_every_nonzero() {
        // Rows of 1 … 11 nonzeros: every length modulo the four partial sums, small integers so
        // the sums are exact.
        let n = 11;
        let rows: Vec<Vec<f64>> = (0..n)
            .map(|r| {
                (0..n)
                    .map(|c| if c <= r { (c + 1) as f64 } else { 0.0 })
                    .collect()
            })
            .collect();
        let refs: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
        let a = DenseMatrix::from_rows(&refs, n).unwrap();
        let linear =
            LinearConstraints::new(a, vec![0.25; n], vec![f64::NEG_INFINITY; n], vec![0.0; n])
                .unwrap();
        let mu: Vec<f64> = (0..n).map(|c| c as f64 - 3.0).collect();
        for (r, row) in rows.iter().enumerate() {
            let expected: f64 = row.iter().zip(&mu).map(|(a, m)| a * m).sum::<f64>() + 0.25;
            assert_eq!(linear.row_value(r, &mu), expected, "row {r}");
        }
    }

    #[test]
    fn projection_clamps_into_the_box() {
        let set = triangle();
        let mut mu = [-1.0, 5.0];
        set.project_onto_bounds(&mut mu);
        assert_eq!(mu, [0.0, 2.0]);
    }

    #[test]
    fn bad_data_is_named() {
        assert_eq!(
            Constraints::with_bounds(vec![0.0, 3.0], vec![1.0, 2.0]),
            Err(CoreError::EmptyInterval {
                what: "bounds",
                index: 1,
                lower: 3.0,
                upper: 2.0
            })
        );
        assert!(matches!(
            Constraints::with_bounds(vec![0.0], vec![1.0, 2.0]),
            Err(CoreError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            Constraints::with_bounds(vec![f64::NAN], vec![1.0]),
            Err(CoreError::NonFinite { index: 0, .. })
        ));
        let a = DenseMatrix::from_rows(&[&[1.0, f64::INFINITY]], 2).unwrap();
        let err = LinearConstraints::new(a, vec![0.0], vec![0.0], vec![1.0]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "linear constraint matrix[1] is not a valid number (inf)"
        );
        let a = DenseMatrix::from_rows(&[&[1.0, 1.0, 1.0]], 3).unwrap();
        let linear = LinearConstraints::new(a, vec![0.0], vec![0.0], vec![1.0]).unwrap();
        assert!(matches!(
            Constraints::unconstrained(2).with_linear(linear),
            Err(CoreError::DimensionMismatch {
                expected: 2,
                found: 3,
                ..
            })
        ));
    }
}
