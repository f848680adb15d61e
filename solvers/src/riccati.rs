//! The Riccati recursion: factors the curvature of a problem in stage form ([`StageModel`]) and
//! solves `(H + δI) d = −g` in O(N) stages, without forming the condensed `H`.

use mpc_core::{CoreError, DenseMatrix, StageLayout, StageModel};

use crate::lanes::{
    add_outer_column, chunk_axpy, dot, eliminate_column, mul_add, padded, transpose_square,
    with_width, Dynamic, Width, LANES,
};
use crate::sparse_columns::SparseColumns;
use crate::vectors::diagonal_norm_inf;

/// `A` and `B` of a stage as their nonzeros by column and by row (the rows give `A x + B u`
/// chunk by chunk).
#[derive(Debug, Clone, Default)]
struct SparseDynamics {
    a: SparseColumns,
    b: SparseColumns,
    a_rows: SparseColumns,
    b_rows: SparseColumns,
    /// The dense `A` then `B` the patterns were loaded from.
    loaded: Vec<f64>,
}

impl SparseDynamics {
    /// Loads the column-major `a` (nx × nx) and `b` (nx × nu), unless they are the ones loaded
    /// last (allocates only when they grow).
    fn load(&mut self, a: &[f64], b: &[f64], nx: usize, nu: usize) {
        let (a, b) = (&a[..nx * nx], &b[..nx * nu]);
        if self.loaded.len() == a.len() + b.len()
            && self.loaded[..a.len()] == *a
            && self.loaded[a.len()..] == *b
        {
            return;
        }
        self.a.load_columns(a, nx, nx);
        self.b.load_columns(b, nx, nu);
        self.a_rows.load_rows(a, nx, nx);
        self.b_rows.load_rows(b, nx, nu);
        self.loaded.clear();
        self.loaded.extend_from_slice(a);
        self.loaded.extend_from_slice(b);
    }
}

/// Riccati factorisation of the condensed curvature `H` of a [`StageModel`] under the dynamics
/// `δx_{k+1} = A δx_k + B δu_k`, `δx_0 = 0` (or, for a model with dynamics
/// ([`StageModel::with_dynamics`]), its own `A_k`, `B_k` stage by stage), with a shift `δ` added
/// to every `R_k` (so to `H`).
///
/// Backward, from `P_N = Q_N`: `H_uu = R_k + δI + BᵀP_{k+1}B = L_k L_kᵀ`,
/// `H_ux = S_k + BᵀP_{k+1}A`, `M_k = L_k⁻¹ H_ux`, `P_k = Q_k + AᵀP_{k+1}A − M_kᵀM_k`. The products
/// with `A` and `B` skip their zeros, so a stage costs O(nx² nu + nx · nnz(A, B)); the condensed
/// m × m factorisation (m = N nu) would cost O(N³ nu³). State-length columns are padded to a
/// multiple of four entries, so that the O(nx² nu) part runs on whole SIMD registers (AVX2 and
/// FMA where the CPU has them).
///
/// # Allocation
/// [`Riccati::factor`] allocates when the layout changes or `A`, `B` gain nonzeros; then neither
/// it nor [`Riccati::solve`] allocates.
///
/// # Example
/// ```
/// use mpc_core::{CoreError, DenseMatrix, StageLayout, StageModel};
/// use mpc_solvers::Riccati;
/// // Two steps of x_{k+1} = x_k + u_k with cost ½(x₁² + x₂²) + ½(u₀² + u₁²): H = [[3, 1], [1, 2]].
/// let layout = StageLayout { stages: 2, state_dimension: 1, input_dimension: 1 };
/// let mut model = StageModel::new(layout);
/// for k in 0..2 {
///     model.input_hessian_mut(k)[0] = 1.0;
///     model.state_hessian_mut(k + 1)[0] = 1.0;
/// }
/// let a = DenseMatrix::from_rows(&[&[1.0]], 1)?;
/// let mut riccati = Riccati::new();
/// assert!(riccati.factor(&a, &a, &model, 0.0));
/// let mut step = [0.0; 2];
/// riccati.solve(&[-4.0, -3.0], &mut step);
/// assert!((step[0] - 1.0).abs() < 1e-12 && (step[1] - 1.0).abs() < 1e-12);
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Riccati {
    layout: StageLayout,
    /// The stride of a state-length column: nx rounded up to a multiple of four.
    stride: usize,
    /// Smallest pivot of an `H_uu` factor, relative to the block's scale.
    pivot_tolerance: f64,
    /// The constant `A`, `B`.
    dynamics: SparseDynamics,
    /// With a time-varying model: `A_k`, `B_k` of every stage, and whether they are in use.
    stage_dynamics: Vec<SparseDynamics>,
    time_varying: bool,
    /// P_{k+1} during the backward pass (nx columns of `stride` entries, zero padding).
    p: Vec<f64>,
    /// X = P_{k+1} A and Xᵀ (square, `stride` padded columns: the padding is zero).
    pa: Vec<f64>,
    pa_transposed: Vec<f64>,
    /// Y = P_{k+1} B (nu padded columns).
    pb: Vec<f64>,
    /// M_kᵀ per stage (nu padded columns each).
    reduced: Vec<f64>,
    /// S_kᵀ of the stage being factored (nu columns of nx entries) and one row of its L_k.
    cross_transposed: Vec<f64>,
    row_weights: Vec<f64>,
    /// Cholesky factor L_k of H_uu per stage (nu × nu, lower triangle, column-major), its
    /// diagonal stored as the reciprocals 1 / (L_k)_jj.
    factors: Vec<f64>,
    /// z_k = L_k⁻¹ (g_k + Bᵀp_{k+1}) per stage (nu each).
    reduced_gradient: Vec<f64>,
    /// Padded vectors of the solve: p_{k+1}, Aᵀp, the state δx and its successor.
    costate: Vec<f64>,
    state_costate: Vec<f64>,
    state: Vec<f64>,
    next_state: Vec<f64>,
}

impl Default for Riccati {
    fn default() -> Self {
        Self::new()
    }
}

impl Riccati {
    /// The default relative pivot tolerance, the default of
    /// [`crate::CurvatureSettings::pivot_tolerance`].
    pub const DEFAULT_PIVOT_TOLERANCE: f64 = 1e-9;

    /// An empty factorisation; buffers are sized by the first [`Riccati::factor`].
    pub fn new() -> Self {
        Self {
            layout: StageLayout {
                stages: 0,
                state_dimension: 0,
                input_dimension: 0,
            },
            stride: 0,
            pivot_tolerance: Self::DEFAULT_PIVOT_TOLERANCE,
            dynamics: SparseDynamics::default(),
            stage_dynamics: Vec::new(),
            time_varying: false,
            p: Vec::new(),
            pa: Vec::new(),
            pa_transposed: Vec::new(),
            pb: Vec::new(),
            reduced: Vec::new(),
            cross_transposed: Vec::new(),
            row_weights: Vec::new(),
            factors: Vec::new(),
            reduced_gradient: Vec::new(),
            costate: Vec::new(),
            state_costate: Vec::new(),
            state: Vec::new(),
            next_state: Vec::new(),
        }
    }

    /// Sets the relative pivot tolerance of the `H_uu` factors.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] unless `0 < tolerance < 1`; the tolerance is then unchanged.
    pub fn set_pivot_tolerance(&mut self, tolerance: f64) -> Result<(), CoreError> {
        if !(tolerance > 0.0 && tolerance < 1.0) {
            return Err(CoreError::InvalidSetting {
                field: "pivot_tolerance",
                reason: format!("must be in (0, 1), got {tolerance}"),
            });
        }
        self.pivot_tolerance = tolerance;
        Ok(())
    }

    /// The relative pivot tolerance of the `H_uu` factors.
    pub fn pivot_tolerance(&self) -> f64 {
        self.pivot_tolerance
    }

    fn resize(&mut self, layout: StageLayout) {
        let stride = padded(layout.state_dimension);
        if layout == self.layout && self.p.len() == stride * layout.state_dimension {
            return;
        }
        self.layout = layout;
        self.stride = stride;
        let (n, nx, nu) = (
            layout.stages,
            layout.state_dimension,
            layout.input_dimension,
        );
        for (buffer, len) in [
            (&mut self.p, stride * nx),
            (&mut self.pa, stride * stride),
            (&mut self.pa_transposed, stride * stride),
            (&mut self.pb, stride * nu),
            (&mut self.reduced, n * stride * nu),
            (&mut self.cross_transposed, nx * nu),
            (&mut self.row_weights, nu),
            (&mut self.factors, n * nu * nu),
            (&mut self.reduced_gradient, n * nu),
            (&mut self.costate, stride),
            (&mut self.state_costate, stride),
            (&mut self.state, stride),
            (&mut self.next_state, stride),
        ] {
            buffer.clear();
            buffer.resize(len, 0.0);
        }
    }

    /// Factors `H + δI` for the model and the dynamics `a` (nx × nx), `b` (nx × nu) — or the
    /// model's own `A_k`, `B_k` when it has them (`a` and `b` are then not read). Returns
    /// `false` when some `H_uu` is not finite or not numerically positive definite (a pivot below
    /// the pivot tolerance times its scale): `H + δI` is then not (safely) positive definite. Also
    /// `false`, with nothing factored, for a layout without states or without inputs (there is no
    /// recursion to run: a dense factorisation of `H` serves).
    pub fn factor(
        &mut self,
        a: &DenseMatrix,
        b: &DenseMatrix,
        model: &StageModel,
        shift: f64,
    ) -> bool {
        let layout = model.layout();
        if layout.state_dimension == 0 || layout.input_dimension == 0 {
            return false;
        }
        self.resize(layout);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            return unsafe { self.factor_avx2(a, b, model, shift) };
        }
        self.factor_stages::<false, _>(Dynamic(self.stride / LANES), a, b, model, shift)
    }

    /// [`Riccati::factor`] compiled for AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn factor_avx2(
        &mut self,
        a: &DenseMatrix,
        b: &DenseMatrix,
        model: &StageModel,
        shift: f64,
    ) -> bool {
        with_width!(self.stride / LANES, |width| self
            .factor_stages::<true, _>(width, a, b, model, shift))
    }

    #[inline(always)]
    fn factor_stages<const FUSED: bool, W: Width>(
        &mut self,
        width: W,
        a: &DenseMatrix,
        b: &DenseMatrix,
        model: &StageModel,
        shift: f64,
    ) -> bool {
        let layout = model.layout();
        let (nx, nu, stride) = (layout.state_dimension, layout.input_dimension, width.len());
        self.time_varying = model.has_dynamics();
        if self.time_varying {
            self.stage_dynamics
                .resize_with(layout.stages, SparseDynamics::default);
            for k in 0..layout.stages {
                if let (Some(ak), Some(bk)) = (model.state_transition(k), model.input_matrix(k)) {
                    self.stage_dynamics[k].load(ak, bk, nx, nu);
                }
            }
        } else {
            self.dynamics.load(a.as_slice(), b.as_slice(), nx, nu);
        }
        let terminal = model.state_hessian(layout.stages);
        for (target, q) in self
            .p
            .chunks_exact_mut(stride)
            .zip(terminal.chunks_exact(nx))
        {
            target[..nx].copy_from_slice(q);
            target[nx..].fill(0.0);
        }
        for k in (0..layout.stages).rev() {
            let dynamics = if self.time_varying {
                &self.stage_dynamics[k]
            } else {
                &self.dynamics
            };
            let (sa, sb) = (&dynamics.a, &dynamics.b);
            // X = P A, Y = P B; BᵀPB = BᵀY, H_uxᵀ = XᵀB + S_kᵀ, AᵀPA = XᵀA (P symmetric).
            sa.right_multiply::<FUSED, W>(width, &self.p, &mut self.pa);
            sb.right_multiply::<FUSED, W>(width, &self.p, &mut self.pb);
            transpose_square(&self.pa, stride, &mut self.pa_transposed);
            let factor = &mut self.factors[k * nu * nu..(k + 1) * nu * nu];
            let input_hessian = model.input_hessian(k);
            for (j, ((column, y), r)) in factor
                .chunks_exact_mut(nu)
                .zip(self.pb.chunks_exact(stride))
                .zip(input_hessian.chunks_exact(nu))
                .enumerate()
            {
                sb.transpose_apply::<FUSED>(y, column);
                for (f, r) in column.iter_mut().zip(r) {
                    *f += r;
                }
                column[j] += shift;
            }
            let block_scale = crate::curvature_model::relative_scale(diagonal_norm_inf(factor, nu));
            if !cholesky_in_place(factor, nu, self.pivot_tolerance * block_scale) {
                return false;
            }
            // Mᵀ = (XᵀB + Sᵀ) L⁻ᵀ, column by column.
            let reduced = &mut self.reduced[k * stride * nu..(k + 1) * stride * nu];
            let cross = model.cross_hessian(k);
            for (j, column) in self.cross_transposed.chunks_exact_mut(nx).enumerate() {
                for (c, value) in column.iter_mut().enumerate() {
                    *value = cross[c * nu + j];
                }
            }
            sb.right_multiply::<FUSED, W>(width, &self.pa_transposed, reduced);
            for j in 0..nu {
                for (i, weight) in self.row_weights[..j].iter_mut().enumerate() {
                    *weight = factor[i * nu + j];
                }
                let (done, rest) = reduced.split_at_mut(j * stride);
                eliminate_column::<FUSED, W>(
                    width,
                    done,
                    &self.row_weights[..j],
                    &self.cross_transposed[j * nx..(j + 1) * nx],
                    factor[j * nu + j],
                    &mut rest[..stride],
                );
            }
            if k == 0 {
                break;
            }
            // P_k = Q_k + XᵀA − MᵀM, column by column.
            sa.right_multiply::<FUSED, W>(width, &self.pa_transposed, &mut self.p);
            let state_hessian = model.state_hessian(k);
            let mut finite = true;
            for (c, (target, q)) in self
                .p
                .chunks_exact_mut(stride)
                .zip(state_hessian.chunks_exact(nx))
                .enumerate()
            {
                finite &= add_outer_column::<FUSED, W>(width, reduced, c, q, target);
            }
            if !finite {
                return false;
            }
        }
        true
    }

    /// Solves `(H + δI) d = −g` with the last factorisation, which must have succeeded (a failed
    /// [`Riccati::factor`] leaves it partly overwritten): `gradient` and `step` hold `N · nu`
    /// entries, stage by stage.
    ///
    /// # Panics
    /// When `gradient` or `step` is shorter than `N · nu`.
    pub fn solve(&mut self, gradient: &[f64], step: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            return unsafe { self.solve_avx2(gradient, step) };
        }
        self.solve_stages::<false, _>(Dynamic(self.stride / LANES), gradient, step);
    }

    /// [`Riccati::solve`] compiled for AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn solve_avx2(&mut self, gradient: &[f64], step: &mut [f64]) {
        with_width!(self.stride / LANES, |width| self
            .solve_stages::<true, _>(width, gradient, step));
    }

    #[inline(always)]
    fn solve_stages<const FUSED: bool, W: Width>(
        &mut self,
        width: W,
        gradient: &[f64],
        step: &mut [f64],
    ) {
        let StageLayout {
            stages,
            input_dimension: nu,
            ..
        } = self.layout;
        let stride = width.len();
        // Backward: z_k = L⁻¹(g_k + Bᵀp_{k+1}), p_k = Aᵀp_{k+1} − M_kᵀ z_k chunk by chunk in
        // registers (zero in the padding: Aᵀp is zero past nx, M_kᵀ's padding is zero).
        self.costate.fill(0.0);
        for k in (0..stages).rev() {
            let dynamics = if self.time_varying {
                &self.stage_dynamics[k]
            } else {
                &self.dynamics
            };
            let (sa, sb) = (&dynamics.a, &dynamics.b);
            let z = &mut self.reduced_gradient[k * nu..(k + 1) * nu];
            sb.transpose_apply::<FUSED>(&self.costate, z);
            for (z, g) in z.iter_mut().zip(&gradient[k * nu..(k + 1) * nu]) {
                *z += g;
            }
            let factor = &self.factors[k * nu * nu..(k + 1) * nu * nu];
            forward_substitute::<FUSED>(factor, nu, z);
            let reduced = &self.reduced[k * stride * nu..(k + 1) * stride * nu];
            for (t, chunk) in self.state_costate[..stride]
                .chunks_exact_mut(LANES)
                .enumerate()
            {
                let first = t * LANES;
                let mut sums = sa.transpose_apply_chunk::<FUSED>(&self.costate, first);
                for (column, &zi) in reduced.chunks_exact(stride).zip(z.iter()) {
                    chunk_axpy::<FUSED>(-zi, &column[first..first + LANES], &mut sums);
                }
                chunk.copy_from_slice(&sums);
            }
            std::mem::swap(&mut self.costate, &mut self.state_costate);
        }
        // Forward: u_k = −L⁻ᵀ(z_k + M_k δx_k), δx_{k+1} = A δx_k + B u_k.
        self.state.fill(0.0);
        for k in 0..stages {
            let dynamics = if self.time_varying {
                &self.stage_dynamics[k]
            } else {
                &self.dynamics
            };
            let input = &mut step[k * nu..(k + 1) * nu];
            let reduced = &self.reduced[k * stride * nu..(k + 1) * stride * nu];
            for ((u, column), z) in input
                .iter_mut()
                .zip(reduced.chunks_exact(stride))
                .zip(&self.reduced_gradient[k * nu..(k + 1) * nu])
            {
                *u = -(z + dot::<FUSED, W>(width, column, &self.state));
            }
            backward_substitute::<FUSED>(&self.factors[k * nu * nu..(k + 1) * nu * nu], nu, input);
            for (t, chunk) in self.next_state[..stride]
                .chunks_exact_mut(LANES)
                .enumerate()
            {
                let first = t * LANES;
                let ax = dynamics
                    .a_rows
                    .transpose_apply_chunk::<FUSED>(&self.state, first);
                let bu = dynamics.b_rows.transpose_apply_chunk::<FUSED>(input, first);
                for ((c, x), u) in chunk.iter_mut().zip(ax).zip(bu) {
                    *c = x + u;
                }
            }
            std::mem::swap(&mut self.state, &mut self.next_state);
        }
    }
}

/// In-place Cholesky `M = LLᵀ` of a column-major `n × n` matrix (lower triangle used and
/// overwritten by `L`, its diagonal by the reciprocals `1 / L_jj`, so that the substitutions
/// multiply instead of divide). Returns `false` when `M` is not numerically positive definite:
/// some pivot is below `min_pivot` (or not finite).
#[inline(always)]
fn cholesky_in_place(m: &mut [f64], n: usize, min_pivot: f64) -> bool {
    for j in 0..n {
        let mut diagonal = m[j * n + j];
        for k in 0..j {
            diagonal -= m[k * n + j] * m[k * n + j];
        }
        if !(diagonal > 0.0 && diagonal >= min_pivot && diagonal.is_finite()) {
            return false;
        }
        let inverse_root = 1.0 / diagonal.sqrt();
        m[j * n + j] = inverse_root;
        for i in j + 1..n {
            let mut value = m[j * n + i];
            for k in 0..j {
                value -= m[k * n + i] * m[k * n + j];
            }
            m[j * n + i] = value * inverse_root;
        }
    }
    true
}

/// Solves `L x = v` in place with the factor of [`cholesky_in_place`], column by column (the
/// updates of the entries below the pivot are independent of each other).
#[inline(always)]
fn forward_substitute<const FUSED: bool>(l: &[f64], n: usize, v: &mut [f64]) {
    for (k, column) in l.chunks_exact(n).enumerate() {
        let x = v[k] * column[k];
        v[k] = x;
        for (value, entry) in v[k + 1..n].iter_mut().zip(&column[k + 1..]) {
            *value = mul_add::<FUSED>(-entry, x, *value);
        }
    }
}

/// Solves `Lᵀ x = v` in place with the factor of [`cholesky_in_place`], from the last entry up
/// (row `i` of `L` updates the entries above it independently of each other).
#[inline(always)]
fn backward_substitute<const FUSED: bool>(l: &[f64], n: usize, v: &mut [f64]) {
    for i in (0..n).rev() {
        let x = v[i] * l[i * n + i];
        v[i] = x;
        for (k, value) in v[..i].iter_mut().enumerate() {
            *value = mul_add::<FUSED>(-l[k * n + i], x, *value);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded generator of values in [−1, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// A random symmetric positive semidefinite `n × n` matrix `GᵀG` with `rank` rows in G.
    fn semidefinite(rng: &mut Lcg, n: usize, rank: usize) -> Vec<f64> {
        let g: Vec<f64> = (0..rank * n).map(|_| rng.next()).collect();
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                m[j * n + i] = (0..rank).map(|r| g[i * rank + r] * g[j * rank + r]).sum();
            }
        }
        m
    }

    /// The condensed `H` of the model by brute force: stage sensitivities Φ_k = ∂x_k/∂µ.
    fn condensed(a: &DenseMatrix, b: &DenseMatrix, model: &StageModel) -> DenseMatrix {
        let StageLayout {
            stages,
            state_dimension: nx,
            input_dimension: nu,
        } = model.layout();
        let m = stages * nu;
        let mut phi = vec![DenseMatrix::zeros(nx, m); stages + 1];
        for k in 0..stages {
            let mut next = DenseMatrix::zeros(nx, m);
            for col in 0..m {
                for row in 0..nx {
                    let mut value: f64 = (0..nx).map(|i| a.get(row, i) * phi[k].get(i, col)).sum();
                    if col / nu == k {
                        value += b.get(row, col % nu);
                    }
                    next.set(row, col, value);
                }
            }
            phi[k + 1] = next;
        }
        let mut h = DenseMatrix::zeros(m, m);
        for (k, sensitivity) in phi.iter().enumerate() {
            let q = model.state_hessian(k);
            for i in 0..m {
                for j in 0..m {
                    let mut value = 0.0;
                    for r in 0..nx {
                        for c in 0..nx {
                            value += sensitivity.get(r, i) * q[c * nx + r] * sensitivity.get(c, j);
                        }
                    }
                    if k < stages {
                        let s = model.cross_hessian(k);
                        let r = model.input_hessian(k);
                        for c in 0..nx {
                            if i / nu == k {
                                value += s[c * nu + i % nu] * sensitivity.get(c, j);
                            }
                            if j / nu == k {
                                value += s[c * nu + j % nu] * sensitivity.get(c, i);
                            }
                        }
                        if i / nu == k && j / nu == k {
                            value += r[(j % nu) * nu + i % nu];
                        }
                    }
                    h.add(i, j, value);
                }
            }
        }
        h
    }

    #[test]
    fn solves_the_condensed_system_of_random_models() {
        let mut rng = Lcg(7);
        // Widths of 1, 2, 6 (the PPFC's nx = 21) and 10 chunks (run time, in two blocks).
        for (stages, nx, nu) in [
            (1, 1, 1),
            (3, 2, 1),
            (5, 4, 2),
            (8, 6, 3),
            (4, 21, 7),
            (3, 37, 5),
        ] {
            let layout = StageLayout {
                stages,
                state_dimension: nx,
                input_dimension: nu,
            };
            let mut model = StageModel::new(layout);
            for k in 0..=stages {
                model
                    .state_hessian_mut(k)
                    .copy_from_slice(&semidefinite(&mut rng, nx, 2));
            }
            for k in 0..stages {
                model
                    .input_hessian_mut(k)
                    .copy_from_slice(&semidefinite(&mut rng, nu, nu + 1));
                for s in model.cross_hessian_mut(k) {
                    *s = 0.05 * rng.next();
                }
            }
            let mut a = DenseMatrix::zeros(nx, nx);
            let mut b = DenseMatrix::zeros(nx, nu);
            for row in 0..nx {
                a.set(row, row, 1.0);
                if row + 1 < nx {
                    a.set(row, row + 1, 0.3 * rng.next());
                }
                for col in 0..nu {
                    if (row + col) % 2 == 0 {
                        b.set(row, col, rng.next());
                    }
                }
            }
            let shift = 0.1;
            let h = condensed(&a, &b, &model);
            let m = stages * nu;
            let gradient: Vec<f64> = (0..m).map(|_| rng.next()).collect();
            let mut riccati = Riccati::new();
            assert!(riccati.factor(&a, &b, &model, shift), "{layout:?}");
            let mut step = vec![0.0; m];
            riccati.solve(&gradient, &mut step);
            // The portable path (no FMA, width at run time) solves the same system.
            let mut portable = Riccati::new();
            portable.resize(layout);
            let width = Dynamic(portable.stride / LANES);
            assert!(portable.factor_stages::<false, _>(width, &a, &b, &model, shift));
            let mut portable_step = vec![0.0; m];
            portable.solve_stages::<false, _>(width, &gradient, &mut portable_step);
            for (d, p) in step.iter().zip(&portable_step) {
                assert!(
                    (d - p).abs() <= 1e-9 * (1.0 + d.abs()),
                    "{layout:?}: {d} vs {p}"
                );
            }
            for i in 0..m {
                let residual: f64 = (0..m).map(|j| h.get(i, j) * step[j]).sum::<f64>()
                    + shift * step[i]
                    + gradient[i];
                assert!(residual.abs() < 1e-10, "{layout:?} row {i}: {residual}");
            }
        }
    }

    #[test]
    fn a_layout_without_states_or_inputs_is_not_factored() {
        let one = DenseMatrix::from_rows(&[&[1.0]], 1).unwrap();
        let mut riccati = Riccati::new();
        let no_inputs = StageLayout {
            stages: 2,
            state_dimension: 1,
            input_dimension: 0,
        };
        let no_input_matrix = DenseMatrix::zeros(1, 0);
        let model = StageModel::new(no_inputs);
        assert!(!riccati.factor(&one, &no_input_matrix, &model, 0.0));
        let no_states = StageLayout {
            stages: 2,
            state_dimension: 0,
            input_dimension: 1,
        };
        let mut model = StageModel::new(no_states);
        for k in 0..2 {
            model.input_hessian_mut(k)[0] = 2.0;
        }
        let (none, no_rows) = (DenseMatrix::zeros(0, 0), DenseMatrix::zeros(0, 1));
        assert!(!riccati.factor(&none, &no_rows, &model, 0.0));
        // The factorisation of a proper layout afterwards is unaffected.
        let mut model = StageModel::new(StageLayout {
            stages: 1,
            state_dimension: 1,
            input_dimension: 1,
        });
        model.input_hessian_mut(0)[0] = 2.0;
        assert!(riccati.factor(&one, &one, &model, 0.0));
        let mut step = [0.0];
        riccati.solve(&[4.0], &mut step);
        assert!((step[0] + 2.0).abs() < 1e-15, "{step:?}");
    }

    #[test]
    fn indefinite_input_block_is_reported() {
        let layout = StageLayout {
            stages: 2,
            state_dimension: 1,
            input_dimension: 1,
        };
        let mut model = StageModel::new(layout);
        model.input_hessian_mut(0)[0] = -1.0;
        let one = DenseMatrix::from_rows(&[&[1.0]], 1).unwrap();
        assert!(!Riccati::new().factor(&one, &one, &model, 0.0));
        model.input_hessian_mut(0)[0] = f64::NAN;
        assert!(!Riccati::new().factor(&one, &one, &model, 0.0));
    }

    #[test]
    fn a_nearly_singular_input_block_fails_the_pivot_test() {
        // One stage, x₁ = u₀ + u₁ with cost ½x₁² + ½·1e-12·u₁²: H_uu = [[1, 1], [1, 1 + 1e-12]],
        // whose second pivot 1e-12 is positive but below 1e-9 of the block's scale.
        let layout = StageLayout {
            stages: 1,
            state_dimension: 1,
            input_dimension: 2,
        };
        let mut model = StageModel::new(layout);
        model.state_hessian_mut(1)[0] = 1.0;
        model.input_hessian_mut(0)[3] = 1e-12;
        let a = DenseMatrix::from_rows(&[&[1.0]], 1).unwrap();
        let b = DenseMatrix::from_rows(&[&[1.0, 1.0]], 2).unwrap();
        let mut riccati = Riccati::new();
        assert_eq!(riccati.pivot_tolerance(), Riccati::DEFAULT_PIVOT_TOLERANCE);
        assert!(!riccati.factor(&a, &b, &model, 0.0));
        assert!(riccati.factor(&a, &b, &model, 1e-8));
        riccati.set_pivot_tolerance(1e-13).unwrap();
        assert!(riccati.factor(&a, &b, &model, 0.0));
        assert!(riccati.set_pivot_tolerance(0.0).is_err());
        assert!(riccati.set_pivot_tolerance(f64::NAN).is_err());
        assert_eq!(riccati.pivot_tolerance(), 1e-13);
    }
}
