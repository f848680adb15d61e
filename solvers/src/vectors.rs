//! Small dense vector helpers shared by the solvers (no allocation).

/// `aᵀb` over the common length.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `‖v‖∞` (0 for an empty slice; NaN entries are skipped by `f64::max`).
pub(crate) fn norm_inf(v: &[f64]) -> f64 {
    max_abs_strided(v, 1, v.len())
}

/// The largest `|m_ii|` of the column-major `n × n` matrix `m` (0 when `n` is 0; NaN entries
/// are skipped by `f64::max`).
pub(crate) fn diagonal_norm_inf(m: &[f64], n: usize) -> f64 {
    max_abs_strided(m, n + 1, n)
}

/// The largest `|v[i · stride]|` for `i < count` (0 when `count` is 0, NaN skipped), in four
/// independent running maxima: one chain of `max` would wait on each comparison in turn.
#[inline(always)]
fn max_abs_strided(v: &[f64], stride: usize, count: usize) -> f64 {
    let mut lanes = [0.0_f64; 4];
    let whole = count - count % 4;
    for first in (0..whole).step_by(4) {
        for (lane, max) in lanes.iter_mut().enumerate() {
            *max = max.max(v[(first + lane) * stride].abs());
        }
    }
    for i in whole..count {
        lanes[0] = lanes[0].max(v[i * stride].abs());
    }
    lanes[0].max(lanes[1]).max(lanes[2].max(lanes[3]))
}

/// Whether every entry is finite.
pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers() {
        assert_eq!(dot(&[1.0, 2.0], &[3.0, 4.0]), 11.0);
        assert_eq!(norm_inf(&[1.0, -5.0, 2.0]), 5.0);
        assert_eq!(norm_inf(&[]), 0.0);
        assert_eq!(norm_inf(&[1.0, f64::NAN, -2.0, 0.5, 3.0, -7.5, 1.0]), 7.5);
        let m = [1.0, 9.0, 9.0, 9.0, -4.0, 9.0, 9.0, 9.0, 2.0];
        assert_eq!(diagonal_norm_inf(&m, 3), 4.0);
        assert_eq!(diagonal_norm_inf(&[], 0), 0.0);
        assert!(all_finite(&[1.0, 2.0]));
        assert!(!all_finite(&[1.0, f64::INFINITY]));
    }
}
