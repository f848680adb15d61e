//! Products of the small column-major stage blocks (a few to a few tens of rows), written as
//! plain loops: at these sizes a call into a general matrix-multiply kernel costs more than the
//! arithmetic.

/// `c (m × n) += alpha · a (m × k) · b (k × n)`.
pub(crate) fn add_product(c: &mut [f64], alpha: f64, a: &[f64], b: &[f64], m: usize, k: usize) {
    let n = if m == 0 || k == 0 { 0 } else { c.len() / m };
    for j in 0..n {
        let column = &mut c[j * m..(j + 1) * m];
        for l in 0..k {
            let factor = alpha * b[j * k + l];
            if factor != 0.0 {
                for (ci, ai) in column.iter_mut().zip(&a[l * m..(l + 1) * m]) {
                    *ci += factor * ai;
                }
            }
        }
    }
}

/// `y (m) += alpha · a (m × n) · x`.
pub(crate) fn add_matrix_vector(y: &mut [f64], alpha: f64, a: &[f64], x: &[f64]) {
    let m = y.len();
    for (j, xj) in x.iter().enumerate() {
        let factor = alpha * xj;
        if factor != 0.0 {
            for (yi, ai) in y.iter_mut().zip(&a[j * m..(j + 1) * m]) {
                *yi += factor * ai;
            }
        }
    }
}

/// `y (n) += alpha · aᵀ x` with `a` (m × n) and `x` (m).
pub(crate) fn add_transpose_vector(y: &mut [f64], alpha: f64, a: &[f64], x: &[f64]) {
    let m = x.len();
    for (j, yj) in y.iter_mut().enumerate() {
        let dot: f64 = a[j * m..(j + 1) * m]
            .iter()
            .zip(x)
            .map(|(p, q)| p * q)
            .sum();
        *yj += alpha * dot;
    }
}

/// Overwrites the lower triangle of the column-major `n × n` matrix `m` with its Cholesky factor
/// `L` (`m = L Lᵀ`), the strict upper triangle with zeros. The leading `definite` columns must
/// have pivots `Lⱼⱼ²` that are finite and above `min_pivot` (else `false`: not numerically
/// positive definite); a later column whose pivot is below `min_pivot` or at rounding level of
/// its diagonal entry is set to zero (a positive semidefinite trailing block, as the cost-to-go
/// of a state entry without cost has).
pub(crate) fn cholesky_in_place(m: &mut [f64], n: usize, definite: usize, min_pivot: f64) -> bool {
    for j in 0..n {
        let diagonal = m[j * n + j];
        let pivot = diagonal - (0..j).map(|l| m[l * n + j] * m[l * n + j]).sum::<f64>();
        if !pivot.is_finite() {
            return false;
        }
        for i in 0..j {
            m[j * n + i] = 0.0;
        }
        if j >= definite && pivot <= min_pivot.max(16.0 * f64::EPSILON * diagonal.abs()) {
            for i in j..n {
                m[j * n + i] = 0.0;
            }
            continue;
        }
        if !(pivot > min_pivot && pivot > 0.0) {
            return false;
        }
        let root = pivot.sqrt();
        m[j * n + j] = root;
        for i in j + 1..n {
            let sum: f64 = (0..j).map(|l| m[l * n + i] * m[l * n + j]).sum();
            m[j * n + i] = (m[j * n + i] - sum) / root;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_match_the_definitions() {
        // a = [[1, 2], [3, 4], [5, 6]] (3 × 2), b = [[1, 0], [2, 1]] (2 × 2).
        let a = [1.0, 3.0, 5.0, 2.0, 4.0, 6.0];
        let b = [1.0, 2.0, 0.0, 1.0];
        let mut c = [0.0; 6];
        add_product(&mut c, 1.0, &a, &b, 3, 2);
        assert_eq!(c, [5.0, 11.0, 17.0, 2.0, 4.0, 6.0]);
        let mut y = [0.0; 3];
        add_matrix_vector(&mut y, 2.0, &a, &[1.0, -1.0]);
        assert_eq!(y, [-2.0, -2.0, -2.0]);
        let mut z = [0.0; 2];
        add_transpose_vector(&mut z, 1.0, &a, &[1.0, 1.0, 1.0]);
        assert_eq!(z, [9.0, 12.0]);
        // [[4, 2], [2, 5]] = L Lᵀ with L = [[2, 0], [1, 2]]; [[1, 2], [2, 1]] is indefinite.
        let mut spd = [4.0, 2.0, 2.0, 5.0];
        assert!(cholesky_in_place(&mut spd, 2, 2, 0.0));
        assert_eq!(spd, [2.0, 1.0, 0.0, 2.0]);
        assert!(!cholesky_in_place(&mut [1.0, 2.0, 2.0, 1.0], 2, 2, 0.0));
        // [[4, 2], [2, 1]] is semidefinite: its second column is dropped when it may be.
        let mut semidefinite = [4.0, 2.0, 2.0, 1.0];
        assert!(!cholesky_in_place(&mut semidefinite.clone(), 2, 2, 0.0));
        assert!(cholesky_in_place(&mut semidefinite, 2, 1, 0.0));
        assert_eq!(semidefinite, [2.0, 1.0, 0.0, 0.0]);
    }
}
