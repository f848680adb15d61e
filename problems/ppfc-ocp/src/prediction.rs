//! The double-integrator prediction (1)–(2) and its transposed products (20)–(21).

use mpc_core::DenseMatrix;

/// The linear prediction of eqs. (1)–(2): state x = [q; q̇], input u = q̈, period ∆t (s).
///
/// q_i = q_0 + i ∆t q̇_0 + ∆t² Σ_{j≤i} (i − j + ½) u_j and q̇_i = q̇_0 + ∆t Σ_{j≤i} u_j for
/// i = 1 … h_p, with µ = [u_1; …; u_hp].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Horizon h_p (steps).
    pub horizon: usize,
    /// Number of joints n.
    pub dof: usize,
    /// Period ∆t (s).
    pub dt: f64,
}

impl Prediction {
    /// Predicted joint positions and velocities (h_p · n entries each, stage-major) from
    /// x_0 = [q0; qdot0] under µ. O(h_p · n), no allocation.
    pub fn states(&self, q0: &[f64], qdot0: &[f64], mu: &[f64], q: &mut [f64], qdot: &mut [f64]) {
        let (n, dt) = (self.dof, self.dt);
        for i in 0..self.horizon {
            let block = i * n..(i + 1) * n;
            for l in 0..n {
                let (q_prev, qdot_prev) = if i == 0 {
                    (q0[l], qdot0[l])
                } else {
                    (q[block.start - n + l], qdot[block.start - n + l])
                };
                let u = mu[block.start + l];
                q[block.start + l] = q_prev + qdot_prev * dt + 0.5 * dt * dt * u;
                qdot[block.start + l] = qdot_prev + dt * u;
            }
        }
    }

    /// The prediction map A of (2), restricted to positions and velocities: rows
    /// `[q_1; …; q_hp; q̇_1; …; q̇_hp]` (2 h_p n) by columns µ (h_p n), so that the stacked states
    /// are `A µ + c` with `c` from [`Prediction::free_response`].
    pub fn state_matrix(&self) -> DenseMatrix {
        let (n, hp, dt) = (self.dof, self.horizon, self.dt);
        let mut a = DenseMatrix::zeros(2 * hp * n, hp * n);
        for i in 0..hp {
            for j in 0..=i {
                let position_weight = dt * dt * ((i - j) as f64 + 0.5);
                for l in 0..n {
                    a.set(i * n + l, j * n + l, position_weight);
                    a.set(hp * n + i * n + l, j * n + l, dt);
                }
            }
        }
        a
    }

    /// The free response c of the stacked states (µ = 0): q_0 + i ∆t q̇_0 and q̇_0.
    pub fn free_response(&self, q0: &[f64], qdot0: &[f64], c: &mut [f64]) {
        let (n, hp) = (self.dof, self.horizon);
        for i in 0..hp {
            for l in 0..n {
                c[i * n + l] = q0[l] + (i + 1) as f64 * self.dt * qdot0[l];
                c[hp * n + i * n + l] = qdot0[l];
            }
        }
    }

    /// Adds Σᵢ v_iᵀ ∂q_i/∂µ + w_iᵀ ∂q̇_i/∂µ to `gradient`, eqs. (20)–(21), for stage-major
    /// `v` = ∂ℓ/∂q_i and `w` = ∂ℓ/∂q̇_i, by a backward recursion in O(h_p · n) (no dense matrix).
    ///
    /// With V_j = Σ_{i≥j} v_i, B_j = Σ_{i≥j} (i − j) v_i and W_j = Σ_{i≥j} w_i, block j of the
    /// gradient is ∆t² (B_j + ½ V_j) + ∆t W_j, and B_j = B_{j+1} + V_{j+1}.
    pub fn add_state_gradient(&self, v: &[f64], w: &[f64], gradient: &mut [f64]) {
        let (n, dt) = (self.dof, self.dt);
        for l in 0..n {
            let (mut sum_v, mut weighted_v, mut sum_w) = (0.0, 0.0, 0.0);
            for j in (0..self.horizon).rev() {
                weighted_v += sum_v;
                sum_v += v[j * n + l];
                sum_w += w[j * n + l];
                gradient[j * n + l] += dt * dt * (weighted_v + 0.5 * sum_v) + dt * sum_w;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    #[test]
    fn the_state_matrix_agrees_with_the_recursion_1() {
        let prediction = Prediction {
            horizon: 5,
            dof: 3,
            dt: 0.01,
        };
        let mut seed = 7;
        for _ in 0..50 {
            let q0: Vec<f64> = (0..3).map(|_| lcg(&mut seed)).collect();
            let qd0: Vec<f64> = (0..3).map(|_| lcg(&mut seed)).collect();
            let mu: Vec<f64> = (0..15).map(|_| 10.0 * lcg(&mut seed)).collect();
            let (mut q, mut qd) = (vec![0.0; 15], vec![0.0; 15]);
            prediction.states(&q0, &qd0, &mu, &mut q, &mut qd);
            let a = prediction.state_matrix();
            let mut c = vec![0.0; 30];
            prediction.free_response(&q0, &qd0, &mut c);
            let mut stacked = vec![0.0; 30];
            a.mul_vec(&mu, &mut stacked);
            for (r, (s, c)) in stacked.iter().zip(&c).enumerate() {
                let expected = if r < 15 { q[r] } else { qd[r - 15] };
                assert!((s + c - expected).abs() < 1e-14, "row {r}");
            }
        }
    }

    #[test]
    fn the_backward_recursion_is_the_transposed_map_20_21() {
        let prediction = Prediction {
            horizon: 6,
            dof: 2,
            dt: 0.02,
        };
        let mut seed = 3;
        let v: Vec<f64> = (0..12).map(|_| lcg(&mut seed)).collect();
        let w: Vec<f64> = (0..12).map(|_| lcg(&mut seed)).collect();
        let mut gradient = vec![0.0; 12];
        prediction.add_state_gradient(&v, &w, &mut gradient);
        let stacked: Vec<f64> = v.iter().chain(&w).copied().collect();
        let mut expected = vec![0.0; 12];
        prediction
            .state_matrix()
            .mul_transpose_vec(&stacked, &mut expected);
        for (g, e) in gradient.iter().zip(&expected) {
            assert!((g - e).abs() < 1e-15);
        }
    }
}
