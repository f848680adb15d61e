//! Damped BFGS approximation of the Hessian (Powell damping, Nocedal & Wright §18.3).

use crate::vectors::dot;

/// A dense BFGS matrix `B` (column-major `n × n`), kept positive definite by Powell damping.
///
/// # Allocation
/// [`DampedBfgs::reset`] allocates when the dimension changes; updates do not.
pub(crate) struct DampedBfgs {
    n: usize,
    matrix: Vec<f64>,
    product: Vec<f64>,
    correction: Vec<f64>,
    updated: bool,
}

impl DampedBfgs {
    /// An empty approximation of dimension 0.
    pub(crate) fn new() -> Self {
        Self {
            n: 0,
            matrix: Vec::new(),
            product: Vec::new(),
            correction: Vec::new(),
            updated: false,
        }
    }

    /// Restarts from `B = scale · I` of dimension `n`; the first update rescales to
    /// `(yᵀy / sᵀy) · I` before updating (Shanno–Phua).
    pub(crate) fn reset(&mut self, n: usize, scale: f64) {
        if n != self.n || self.matrix.len() != n * n {
            self.n = n;
            self.matrix.clear();
            self.matrix.resize(n * n, 0.0);
            self.product.clear();
            self.product.resize(n, 0.0);
            self.correction.clear();
            self.correction.resize(n, 0.0);
        }
        self.set_identity(scale);
        self.updated = false;
    }

    fn set_identity(&mut self, scale: f64) {
        self.matrix.fill(0.0);
        for i in 0..self.n {
            self.matrix[i * self.n + i] = scale;
        }
    }

    /// The matrix `B`, column-major.
    pub(crate) fn matrix(&self) -> &[f64] {
        &self.matrix
    }

    /// Updates `B` with the step `s` and gradient change `y`; `damping` is Powell's threshold
    /// (`sᵀy ≥ damping · sᵀBs` keeps the plain update). Returns whether `B` changed.
    pub(crate) fn update(&mut self, s: &[f64], y: &[f64], damping: f64) -> bool {
        let n = self.n;
        let sy = dot(s, y);
        let ss = dot(s, s);
        if !self.updated && sy > 0.0 && ss > 0.0 {
            let yy = dot(y, y);
            let scale = yy / sy;
            if scale.is_finite() && scale > 0.0 {
                self.set_identity(scale);
            }
        }
        for (row, p) in self.product.iter_mut().enumerate() {
            *p = (0..n).map(|col| self.matrix[col * n + row] * s[col]).sum();
        }
        let sbs = dot(s, &self.product);
        if !(sbs.is_finite() && sbs > f64::MIN_POSITIVE && sy.is_finite()) {
            return false;
        }
        let theta = if sy >= damping * sbs {
            1.0
        } else {
            (1.0 - damping) * sbs / (sbs - sy)
        };
        for ((r, yi), bsi) in self.correction.iter_mut().zip(y).zip(&self.product) {
            *r = theta * yi + (1.0 - theta) * bsi;
        }
        let sr = dot(s, &self.correction);
        if !(sr.is_finite() && sr > 0.0) {
            return false;
        }
        for col in 0..n {
            for row in 0..n {
                self.matrix[col * n + row] += self.correction[row] * self.correction[col] / sr
                    - self.product[row] * self.product[col] / sbs;
            }
        }
        self.updated = true;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn satisfies_the_secant_equation_without_damping() {
        let mut bfgs = DampedBfgs::new();
        bfgs.reset(2, 1.0);
        // y = H s for H = diag(2, 4).
        assert!(bfgs.update(&[1.0, 0.0], &[2.0, 0.0], 0.2));
        assert!(bfgs.update(&[0.0, 1.0], &[0.0, 4.0], 0.2));
        let b = bfgs.matrix();
        // B s = y for the last pair.
        assert!((b[2] * 1.0 - 0.0).abs() < 1e-12 && (b[3] - 4.0).abs() < 1e-12);
    }

    #[test]
    fn damping_keeps_the_matrix_positive_definite() {
        let mut bfgs = DampedBfgs::new();
        bfgs.reset(2, 1.0);
        assert!(bfgs.update(&[1.0, 0.0], &[1.0, 0.0], 0.2));
        // Negative curvature pair: sᵀy < 0.
        assert!(bfgs.update(&[1.0, 1.0], &[-1.0, -0.5], 0.2));
        let b = bfgs.matrix();
        let det = b[0] * b[3] - b[1] * b[2];
        assert!(b[0] > 0.0 && det > 0.0, "{b:?}");
        assert!(!bfgs.update(&[0.0, 0.0], &[1.0, 1.0], 0.2));
    }
}
