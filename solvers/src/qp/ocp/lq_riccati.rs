//! The Riccati recursion of an equality-constrained stage-wise LQ problem: the Newton system of
//! every interior-point iteration on an [`OcpQp`](super::OcpQp), with the barrier terms already
//! in its blocks.
//!
//! `min Σ_k ½ [u; x]ᵀ [R̃_k S̃_k; S̃_kᵀ Q̃_k] [u; x] + r̃_kᵀu + q̃_kᵀx` subject to
//! `x_{k+1} = A_k x_k + B_k u_k + b_k` from `x_0 = 0`. Backward from `P_N = Q̃_N`, each stage
//! factors its whole matrix at once (HPIPM's square-root form),
//!
//! `M_k = [R̃ + BᵀPB, ·; (S̃ + BᵀPA)ᵀ, Q̃ + AᵀPA] = L Lᵀ`, `L = [L_uu 0; L_xu L_xx]`,
//! `P_k = L_xx L_xxᵀ`,
//!
//! so that every `P_k` is positive semidefinite by construction: the classical update
//! `P = Q̄ − S̄ᵀR̄⁻¹S̄` loses it to cancellation once the barrier terms of active sides reach
//! `λ/t ≈ 1e14`. Per right-hand side ([`LqRiccati::solve`]): `f = p_{k+1} + P_{k+1} b_k`,
//! `v_k = L_uu⁻¹(r̃ + Bᵀf)`, `p_k = q̃ + Aᵀf − L_xu v_k`, and forward
//! `u_k = −L_uu⁻ᵀ(L_xuᵀ x_k + v_k)`, `x_{k+1} = A x_k + B u_k + b_k`, with the dynamics multipliers
//! `π_{k+1} = P_{k+1} x_{k+1} + p_{k+1}`. Each stage costs O((nx + nu)³): O(N) per factorisation.

use super::ocp_qp::OcpQpStage;
use super::small_dense::{add_matrix_vector, add_product, add_transpose_vector, cholesky_in_place};

/// The barrier-modified blocks of every stage, column-major and stored stage after stage:
/// `R̃_k` (nu × nu), `S̃_k` (nu × nx), `Q̃_k` (nx × nx), and the linear terms `r̃_k`, `q̃_k`.
#[derive(Debug, Clone, Default)]
pub(crate) struct LqBlocks {
    pub(crate) r: Vec<f64>,
    pub(crate) s: Vec<f64>,
    pub(crate) q: Vec<f64>,
    pub(crate) r_vector: Vec<f64>,
    pub(crate) q_vector: Vec<f64>,
}

impl LqBlocks {
    /// Sized for `horizon` stages (and the terminal one) of `nx` states and `nu` inputs.
    pub(crate) fn resize(&mut self, horizon: usize, nx: usize, nu: usize) {
        let stages = horizon + 1;
        self.r.resize(stages * nu * nu, 0.0);
        self.s.resize(stages * nu * nx, 0.0);
        self.q.resize(stages * nx * nx, 0.0);
        self.r_vector.resize(stages * nu, 0.0);
        self.q_vector.resize(stages * nx, 0.0);
    }
}

/// The factorisation and the last solve of [`LqRiccati`].
///
/// # Allocation
/// [`LqRiccati::resize`] allocates; [`LqRiccati::factor`] and [`LqRiccati::solve`] do not.
#[derive(Debug, Default)]
pub(crate) struct LqRiccati {
    horizon: usize,
    nx: usize,
    nu: usize,
    /// `P_k` (nx × nx), k = 0 … N.
    p_matrix: Vec<f64>,
    /// `p_k` (nx), k = 0 … N.
    p_vector: Vec<f64>,
    /// `L` of `M_k` ((nu + nx)², lower triangle), k < N.
    factor: Vec<f64>,
    /// `v_k` (nu), k < N.
    v: Vec<f64>,
    /// Scratch: `P A` (nx × nx), `P B` (nx × nu), `f` (nx).
    pa: Vec<f64>,
    pb: Vec<f64>,
    f: Vec<f64>,
}

impl LqRiccati {
    /// Sizes the buffers (allocates only on a change of size).
    pub(crate) fn resize(&mut self, horizon: usize, nx: usize, nu: usize) {
        if (horizon, nx, nu) == (self.horizon, self.nx, self.nu) && !self.f.is_empty() {
            return;
        }
        (self.horizon, self.nx, self.nu) = (horizon, nx, nu);
        let width = nu + nx;
        self.p_matrix = vec![0.0; (horizon + 1) * nx * nx];
        self.p_vector = vec![0.0; (horizon + 1) * nx];
        self.factor = vec![0.0; horizon * width * width];
        self.v = vec![0.0; horizon * nu];
        self.pa = vec![0.0; nx * nx];
        self.pb = vec![0.0; nx * nu];
        self.f = vec![0.0; nx];
    }

    /// Factors the blocks under the stages' `A_k`, `B_k`, with `shift` added to the input
    /// diagonal of every `M_k`. The state block may be semidefinite (a state entry without
    /// cost); returns the first stage whose input block is not positive definite: some pivot
    /// `Lⱼⱼ²` below `min_pivot`, also after a retry with `1e-10 max_j M_jj` added to
    /// the input diagonal (the barrier terms of active sides reach 1e14 and more near the
    /// solution, and a pivot beside them keeps their rounding error; an input with no curvature
    /// and no side has none added and is refused).
    pub(crate) fn factor(
        &mut self,
        stages: &[OcpQpStage],
        blocks: &LqBlocks,
        shift: f64,
        min_pivot: f64,
    ) -> Result<(), usize> {
        let (n, nx, nu) = (self.horizon, self.nx, self.nu);
        let (nxx, nux, nuu) = (nx * nx, nu * nx, nu * nu);
        let width = nu + nx;
        self.p_matrix[n * nxx..].copy_from_slice(&blocks.q[n * nxx..(n + 1) * nxx]);
        for k in (0..n).rev() {
            let (a, b) = (&stages[k].a_matrix, &stages[k].b_matrix);
            let (head, tail) = self.p_matrix.split_at_mut((k + 1) * nxx);
            let next = &tail[..nxx];
            self.pa.fill(0.0);
            add_product(&mut self.pa, 1.0, next, a, nx, nx);
            self.pb.fill(0.0);
            add_product(&mut self.pb, 1.0, next, b, nx, nx);
            // Stage 0 needs only the input block: x_0 is fixed.
            let size = if k == 0 { nu } else { width };
            let m = &mut self.factor[k * width * width..][..size * size];
            let (r, s, q) = (
                &blocks.r[k * nuu..(k + 1) * nuu],
                &blocks.s[k * nux..(k + 1) * nux],
                &blocks.q[k * nxx..(k + 1) * nxx],
            );
            let fill = |m: &mut [f64], pa: &[f64], pb: &[f64], extra: f64| {
                m.fill(0.0);
                for c in 0..nu {
                    for i in 0..nu {
                        m[c * size + i] = r[c * nu + i];
                    }
                    m[c * size + c] += extra;
                    for i in 0..nu {
                        m[c * size + i] +=
                            (0..nx).map(|l| b[i * nx + l] * pb[c * nx + l]).sum::<f64>();
                    }
                }
                if size == nu {
                    return;
                }
                // Lower-left (nx × nu): S̄ᵀ = S̃ᵀ + AᵀPB; lower-right: Q̃ + AᵀPA.
                for c in 0..nu {
                    for i in 0..nx {
                        m[c * size + nu + i] = s[i * nu + c]
                            + (0..nx).map(|l| a[i * nx + l] * pb[c * nx + l]).sum::<f64>();
                    }
                }
                for c in 0..nx {
                    for i in 0..nx {
                        m[(nu + c) * size + nu + i] = q[c * nx + i]
                            + (0..nx).map(|l| a[i * nx + l] * pa[c * nx + l]).sum::<f64>();
                    }
                }
            };
            fill(m, &self.pa, &self.pb, shift);
            if !cholesky_in_place(m, size, nu, min_pivot) {
                fill(m, &self.pa, &self.pb, shift);
                let largest = (0..nu).fold(0.0_f64, |most, j| most.max(m[j * size + j].abs()));
                fill(m, &self.pa, &self.pb, shift + 1e-10 * largest);
                if !cholesky_in_place(m, size, nu, min_pivot) {
                    return Err(k);
                }
            }
            if k > 0 {
                let p = &mut head[k * nxx..];
                p.fill(0.0);
                // P = L_xx L_xxᵀ, L_xx the trailing nx × nx block of the width × width factor.
                for c in 0..nx {
                    for i in c..nx {
                        let value: f64 = (0..=c)
                            .map(|l| m[(nu + l) * size + nu + i] * m[(nu + l) * size + nu + c])
                            .sum();
                        p[c * nx + i] = value;
                        p[i * nx + c] = value;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves the factored problem for the linear terms in `blocks` and the gaps `gaps`
    /// (N · nx), writing `x_1 … x_N` into `states[nx..]` (`states[..nx] = 0`), the inputs and
    /// `π_1 … π_N` into `multipliers`.
    pub(crate) fn solve(
        &mut self,
        stages: &[OcpQpStage],
        blocks: &LqBlocks,
        gaps: &[f64],
        states: &mut [f64],
        inputs: &mut [f64],
        multipliers: &mut [f64],
    ) {
        let (n, nx, nu) = (self.horizon, self.nx, self.nu);
        let nxx = nx * nx;
        let width = nu + nx;
        self.p_vector[n * nx..].copy_from_slice(&blocks.q_vector[n * nx..(n + 1) * nx]);
        for k in (0..n).rev() {
            let (a, b) = (&stages[k].a_matrix, &stages[k].b_matrix);
            let size = if k == 0 { nu } else { width };
            let l = &self.factor[k * width * width..][..size * size];
            self.f
                .copy_from_slice(&self.p_vector[(k + 1) * nx..(k + 2) * nx]);
            add_matrix_vector(
                &mut self.f,
                1.0,
                &self.p_matrix[(k + 1) * nxx..(k + 2) * nxx],
                &gaps[k * nx..(k + 1) * nx],
            );
            let v = &mut self.v[k * nu..(k + 1) * nu];
            v.copy_from_slice(&blocks.r_vector[k * nu..(k + 1) * nu]);
            add_transpose_vector(v, 1.0, b, &self.f);
            for i in 0..nu {
                let sum: f64 = (0..i).map(|j| l[j * size + i] * v[j]).sum();
                v[i] = (v[i] - sum) / l[i * size + i];
            }
            if k > 0 {
                let (head, _) = self.p_vector.split_at_mut((k + 1) * nx);
                let p = &mut head[k * nx..];
                p.copy_from_slice(&blocks.q_vector[k * nx..(k + 1) * nx]);
                add_transpose_vector(p, 1.0, a, &self.f);
                for (j, vj) in v.iter().enumerate() {
                    for (i, pi) in p.iter_mut().enumerate() {
                        *pi -= l[j * size + nu + i] * vj;
                    }
                }
            }
        }
        states[..nx].fill(0.0);
        for k in 0..n {
            let size = if k == 0 { nu } else { width };
            let l = &self.factor[k * width * width..][..size * size];
            let (head, tail) = states.split_at_mut((k + 1) * nx);
            let x = &head[k * nx..];
            let u = &mut inputs[k * nu..(k + 1) * nu];
            // w = L_xuᵀ x + v, then u = −L_uu⁻ᵀ w.
            for (j, uj) in u.iter_mut().enumerate() {
                let coupling: f64 = if k == 0 {
                    0.0
                } else {
                    (0..nx).map(|i| l[j * size + nu + i] * x[i]).sum()
                };
                *uj = coupling + self.v[k * nu + j];
            }
            for i in (0..nu).rev() {
                let sum: f64 = (i + 1..nu).map(|j| l[i * size + j] * u[j]).sum();
                u[i] = (u[i] - sum) / l[i * size + i];
            }
            for uj in u.iter_mut() {
                *uj = -*uj;
            }
            let next = &mut tail[..nx];
            next.copy_from_slice(&gaps[k * nx..(k + 1) * nx]);
            add_matrix_vector(next, 1.0, &stages[k].a_matrix, x);
            add_matrix_vector(next, 1.0, &stages[k].b_matrix, u);
            let pi = &mut multipliers[k * nx..(k + 1) * nx];
            pi.copy_from_slice(&self.p_vector[(k + 1) * nx..(k + 2) * nx]);
            add_matrix_vector(pi, 1.0, &self.p_matrix[(k + 1) * nxx..(k + 2) * nxx], next);
        }
    }
}
