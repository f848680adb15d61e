//! The curvature restricted to the constraints active at the current iterate: the reduced
//! Hessian `ZᵀBZ` embedded as `B̃ = P_Z B P_Z + σ P_N`, used when `B` itself is not positive
//! definite.
//!
//! `P_N = QQᵀ` projects onto the span of the active constraints' normals (`Q` orthonormal) and
//! `P_Z = I − P_N` onto their null space. On the face `{d : Nᵀd = 0}` the model `½dᵀB̃d` equals
//! `½dᵀBd`, so when the QP's solution keeps these constraints active it is the QP's solution with
//! the exact curvature (an SQP step on the face: superlinear near a strict minimiser); and `B̃` is
//! positive definite exactly when the reduced Hessian `ZᵀBZ` is. Moving off the face has curvature
//! `σ`. For bounds alone, `B̃` is `B` with the rows and columns of the active variables replaced by
//! `σ` on the diagonal (exactly, in floating point).

use mpc_core::Constraints;

/// A normal whose part orthogonal to the earlier ones is below this fraction of its length is
/// taken as linearly dependent on them and left out.
const DEPENDENCE: f64 = 1e-8;

/// The active constraints' orthonormal normals and the reduced curvature `B̃`.
///
/// # Allocation
/// [`ActiveSetCurvature::resize`] allocates when the problem size changes; nothing else does.
pub(crate) struct ActiveSetCurvature {
    n: usize,
    /// Orthonormal normals, column-major `n × rank` (in an `n × n` buffer).
    basis: Vec<f64>,
    rank: usize,
    /// `Aµ + c` of the linear rows.
    row_values: Vec<f64>,
    /// A normal being orthogonalised (n entries).
    normal: Vec<f64>,
    /// `P_Z B` (n × n), then `B̃`.
    reduced: Vec<f64>,
    /// `P_Z B Q` (n × rank, in an `n × n` buffer).
    product: Vec<f64>,
}

impl ActiveSetCurvature {
    /// Empty buffers.
    pub(crate) fn new() -> Self {
        Self {
            n: 0,
            basis: Vec::new(),
            rank: 0,
            row_values: Vec::new(),
            normal: Vec::new(),
            reduced: Vec::new(),
            product: Vec::new(),
        }
    }

    /// Sizes the buffers for `n` variables and `rows` linear rows (allocates only on a change).
    pub(crate) fn resize(&mut self, n: usize, rows: usize) {
        self.n = n;
        self.rank = 0;
        for (buffer, len) in [
            (&mut self.basis, n * n),
            (&mut self.reduced, n * n),
            (&mut self.product, n * n),
            (&mut self.normal, n),
            (&mut self.row_values, rows),
        ] {
            if buffer.len() != len {
                buffer.clear();
                buffer.resize(len, 0.0);
            }
        }
    }

    /// Collects the constraints active at `mu` and orthonormalises their normals; returns how
    /// many independent normals there are.
    ///
    /// A bound is active when `mu` is within `tolerance · (1 + |bound|)` of it (or beyond it) and
    /// the gradient pushes against it (`gᵢ > 0` at a lower, `gᵢ < 0` at an upper bound), or when
    /// the variable is fixed; a linear row side when `Aµ + c` is within `tolerance · (1 + |side|)`
    /// of it or beyond it (every equality row).
    pub(crate) fn load(
        &mut self,
        set: &Constraints,
        mu: &[f64],
        gradient: &[f64],
        tolerance: f64,
    ) -> usize {
        self.rank = 0;
        let n = self.n;
        let near = |distance: f64, side: f64| distance <= tolerance * (1.0 + side.abs());
        for i in 0..n {
            if self.rank == n {
                return self.rank;
            }
            let (lower, upper) = (set.lower()[i], set.upper()[i]);
            let fixed = lower == upper;
            let at_lower = lower.is_finite() && near(mu[i] - lower, lower) && gradient[i] > 0.0;
            let at_upper = upper.is_finite() && near(upper - mu[i], upper) && gradient[i] < 0.0;
            if fixed || at_lower || at_upper {
                self.normal.fill(0.0);
                self.normal[i] = 1.0;
                self.append_normal();
            }
        }
        let Some(linear) = set.linear() else {
            return self.rank;
        };
        linear.apply(mu, &mut self.row_values);
        for row in 0..linear.rows() {
            if self.rank == n {
                break;
            }
            let (value, lower, upper) = (
                self.row_values[row],
                linear.lower()[row],
                linear.upper()[row],
            );
            let active = (lower.is_finite() && near(value - lower, lower))
                || (upper.is_finite() && near(upper - value, upper));
            if active {
                for (col, entry) in self.normal.iter_mut().enumerate() {
                    *entry = linear.matrix().get(row, col);
                }
                self.append_normal();
            }
        }
        self.rank
    }

    /// Orthogonalises `self.normal` against the basis (twice, for stability) and appends it when
    /// it is independent of it.
    fn append_normal(&mut self) {
        let n = self.n;
        let length = norm(&self.normal);
        if length == 0.0 || !length.is_finite() {
            return;
        }
        for _ in 0..2 {
            for column in self.basis.chunks_exact(n).take(self.rank) {
                let projection = dot(column, &self.normal);
                for (v, q) in self.normal.iter_mut().zip(column) {
                    *v -= projection * q;
                }
            }
        }
        let remainder = norm(&self.normal);
        if remainder <= DEPENDENCE * length {
            return;
        }
        let target = &mut self.basis[self.rank * n..(self.rank + 1) * n];
        for (q, v) in target.iter_mut().zip(&self.normal) {
            *q = v / remainder;
        }
        self.rank += 1;
    }

    /// Writes `B̃ = P_Z B P_Z + σ QQᵀ` (symmetric, column-major `n × n`) for the normals of the
    /// last [`ActiveSetCurvature::load`] and returns it.
    pub(crate) fn reduce(&mut self, matrix: &[f64], sigma: f64) -> &[f64] {
        let (n, k) = (self.n, self.rank);
        let basis = &self.basis[..n * k];
        // P_Z B = B − Q (Qᵀ B), column by column.
        self.reduced.copy_from_slice(matrix);
        for column in self.reduced.chunks_exact_mut(n) {
            for q in basis.chunks_exact(n) {
                let projection = dot(q, column);
                for (c, qi) in column.iter_mut().zip(q) {
                    *c -= projection * qi;
                }
            }
        }
        // V = (P_Z B) Q, then B̃ = P_Z B − V Qᵀ + σ Q Qᵀ = P_Z B + (σQ − V) Qᵀ.
        for (target, q) in self.product.chunks_exact_mut(n).zip(basis.chunks_exact(n)) {
            target.fill(0.0);
            for (column, &weight) in self.reduced.chunks_exact(n).zip(q) {
                if weight != 0.0 {
                    for (t, c) in target.iter_mut().zip(column) {
                        *t += weight * c;
                    }
                }
            }
            for (t, qi) in target.iter_mut().zip(q) {
                *t = sigma * qi - *t;
            }
        }
        for (v, q) in self.product.chunks_exact(n).zip(basis.chunks_exact(n)) {
            for (column, &weight) in self.reduced.chunks_exact_mut(n).zip(q) {
                if weight != 0.0 {
                    for (c, vi) in column.iter_mut().zip(v) {
                        *c += weight * vi;
                    }
                }
            }
        }
        for col in 0..n {
            for row in col + 1..n {
                let mean = 0.5 * (self.reduced[col * n + row] + self.reduced[row * n + col]);
                self.reduced[col * n + row] = mean;
                self.reduced[row * n + col] = mean;
            }
        }
        &self.reduced
    }

    /// `B̃` of the last [`ActiveSetCurvature::reduce`].
    pub(crate) fn matrix(&self) -> &[f64] {
        &self.reduced
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_core::{DenseMatrix, LinearConstraints};

    const INF: f64 = f64::INFINITY;

    #[test]
    fn active_bounds_are_decoupled_exactly() {
        let set = Constraints::with_bounds(vec![0.0, -INF, -INF], vec![INF; 3]).unwrap();
        let mut reduction = ActiveSetCurvature::new();
        reduction.resize(3, 0);
        // x₀ on its lower bound with the gradient pushing down: active.
        assert_eq!(
            reduction.load(&set, &[0.0, 1.0, 2.0], &[1.0, 0.0, 0.0], 1e-8),
            1
        );
        let b = [1.0, 2.0, 3.0, 2.0, -4.0, 5.0, 3.0, 5.0, 6.0];
        let reduced = reduction.reduce(&b, 7.0);
        assert_eq!(reduced, &[7.0, 0.0, 0.0, 0.0, -4.0, 5.0, 0.0, 5.0, 6.0]);
        // The gradient pulling it off the bound: not active.
        assert_eq!(
            reduction.load(&set, &[0.0, 1.0, 2.0], &[-1.0, 0.0, 0.0], 1e-8),
            0
        );
    }

    #[test]
    fn an_active_row_keeps_the_curvature_on_its_plane() {
        let row = LinearConstraints::new(
            DenseMatrix::from_rows(&[&[1.0, 1.0]], 2).unwrap(),
            vec![0.0],
            vec![-INF],
            vec![2.0],
        )
        .unwrap();
        let set = Constraints::unconstrained(2).with_linear(row).unwrap();
        let mut reduction = ActiveSetCurvature::new();
        reduction.resize(2, 1);
        assert_eq!(reduction.load(&set, &[1.0, 1.0], &[0.0, 0.0], 1e-8), 1);
        // B = [[1, 0], [0, −3]]: indefinite; on the plane x₀ + x₁ = const (direction (1, −1)/√2)
        // the curvature is (1 − 3)/2 = −1, along the normal it becomes σ = 5.
        let reduced = reduction.reduce(&[1.0, 0.0, 0.0, -3.0], 5.0).to_vec();
        let along = |v: [f64; 2]| {
            let bv = [
                reduced[0] * v[0] + reduced[2] * v[1],
                reduced[1] * v[0] + reduced[3] * v[1],
            ];
            (v[0] * bv[0] + v[1] * bv[1]) / (v[0] * v[0] + v[1] * v[1])
        };
        assert!((along([1.0, -1.0]) + 1.0).abs() < 1e-12);
        assert!((along([1.0, 1.0]) - 5.0).abs() < 1e-12);
        assert_eq!(reduced[1], reduced[2]);
        // Away from the row: nothing is active.
        assert_eq!(reduction.load(&set, &[0.0, 0.0], &[0.0, 0.0], 1e-8), 0);
    }

    #[test]
    fn dependent_normals_are_left_out() {
        let rows = LinearConstraints::new(
            DenseMatrix::from_rows(&[&[1.0, 0.0], &[2.0, 0.0]], 2).unwrap(),
            vec![0.0; 2],
            vec![0.0; 2],
            vec![0.0; 2],
        )
        .unwrap();
        let set = Constraints::unconstrained(2).with_linear(rows).unwrap();
        let mut reduction = ActiveSetCurvature::new();
        reduction.resize(2, 2);
        assert_eq!(reduction.load(&set, &[0.0, 3.0], &[0.0, 0.0], 1e-8), 1);
        assert_eq!(reduction.matrix().len(), 4);
    }
}
