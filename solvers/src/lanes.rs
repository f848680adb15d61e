//! Vector kernels on columns padded to a whole number of [`LANES`]-wide chunks (the padding
//! holds zeros), so that their loops have no scalar remainder and compile to one SIMD
//! instruction per chunk. `FUSED` selects fused multiply-adds, to be set only where the CPU has
//! them (a fused multiply-add without hardware support is a library call). A [`Width`] gives
//! the number of chunks of a column: [`Fixed`] as a constant, so that the loops unroll and the
//! accumulators stay in registers, or [`Dynamic`] at run time.

/// Entries per chunk: four `f64`, one AVX2 register.
pub(crate) const LANES: usize = 4;

/// Chunks a kernel keeps in registers at once.
pub(crate) const BLOCK: usize = 8;

/// `n` rounded up to a multiple of [`LANES`]: the stride of a padded column of `n` entries.
pub(crate) fn padded(n: usize) -> usize {
    n.div_ceil(LANES) * LANES
}

/// The number of [`LANES`]-wide chunks of a padded column.
pub(crate) trait Width: Copy {
    /// The chunks per column.
    fn chunks(self) -> usize;

    /// The entries per column (the stride).
    #[inline(always)]
    fn len(self) -> usize {
        self.chunks() * LANES
    }
}

/// A width known at compile time: `C` chunks.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fixed<const C: usize>;

impl<const C: usize> Width for Fixed<C> {
    #[inline(always)]
    fn chunks(self) -> usize {
        C
    }
}

/// A width known at run time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Dynamic(pub(crate) usize);

impl Width for Dynamic {
    #[inline(always)]
    fn chunks(self) -> usize {
        self.0
    }
}

/// Runs `$body` with `$width` bound to the [`Width`] of `$chunks` chunks: a [`Fixed`] width up
/// to 8 chunks (32 entries), else a [`Dynamic`] one.
macro_rules! with_width {
    ($chunks:expr, |$width:ident| $body:expr) => {
        match $chunks {
            1 => {
                let $width = $crate::lanes::Fixed::<1>;
                $body
            }
            2 => {
                let $width = $crate::lanes::Fixed::<2>;
                $body
            }
            3 => {
                let $width = $crate::lanes::Fixed::<3>;
                $body
            }
            4 => {
                let $width = $crate::lanes::Fixed::<4>;
                $body
            }
            5 => {
                let $width = $crate::lanes::Fixed::<5>;
                $body
            }
            6 => {
                let $width = $crate::lanes::Fixed::<6>;
                $body
            }
            7 => {
                let $width = $crate::lanes::Fixed::<7>;
                $body
            }
            8 => {
                let $width = $crate::lanes::Fixed::<8>;
                $body
            }
            chunks => {
                let $width = $crate::lanes::Dynamic(chunks);
                $body
            }
        }
    };
}
pub(crate) use with_width;

/// `a · b + c`, rounded once when `FUSED`.
#[inline(always)]
pub(crate) fn mul_add<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// `y += a · x` for one chunk.
#[inline(always)]
pub(crate) fn chunk_axpy<const FUSED: bool>(a: f64, x: &[f64], y: &mut [f64]) {
    let x: &[f64; LANES] = x.try_into().expect("a chunk of LANES entries");
    let y: &mut [f64; LANES] = y.try_into().expect("a chunk of LANES entries");
    *y = [
        mul_add::<FUSED>(a, x[0], y[0]),
        mul_add::<FUSED>(a, x[1], y[1]),
        mul_add::<FUSED>(a, x[2], y[2]),
        mul_add::<FUSED>(a, x[3], y[3]),
    ];
}

/// `column = (column + base − Σ_{i<j} l_i c_i) · scale` over the first `width.len()` entries,
/// chunk by chunk in registers, for the columns `c_i` of `done` (stride `width.len()`) and their
/// weights `l_i`; `base` is unpadded and may be shorter than a column.
#[inline(always)]
pub(crate) fn eliminate_column<const FUSED: bool, W: Width>(
    width: W,
    done: &[f64],
    weights: &[f64],
    base: &[f64],
    scale: f64,
    column: &mut [f64],
) {
    let (stride, chunks) = (width.len(), width.chunks());
    for first in (0..chunks).step_by(BLOCK) {
        let count = BLOCK.min(chunks - first);
        let block = &mut column[first * LANES..(first + count) * LANES];
        let mut sums = [[0.0; LANES]; BLOCK];
        for (t, (sum, chunk)) in sums.iter_mut().zip(block.chunks_exact(LANES)).enumerate() {
            let added = chunk_or_zero(base, (first + t) * LANES);
            for ((s, c), b) in sum.iter_mut().zip(chunk).zip(added) {
                *s = c + b;
            }
        }
        for (previous, weight) in done.chunks_exact(stride).zip(weights) {
            let entries = &previous[first * LANES..(first + count) * LANES];
            for (sum, x) in sums.iter_mut().zip(entries.chunks_exact(LANES)) {
                chunk_axpy::<FUSED>(-weight, x, sum);
            }
        }
        for (sum, chunk) in sums.iter().zip(block.chunks_exact_mut(LANES)) {
            for (c, s) in chunk.iter_mut().zip(sum) {
                *c = s * scale;
            }
        }
    }
}

/// `xᵀy` over the first `width.len()` entries, summed in [`LANES`] partial sums.
#[inline(always)]
pub(crate) fn dot<const FUSED: bool, W: Width>(width: W, x: &[f64], y: &[f64]) -> f64 {
    let len = width.len();
    let mut sums = [0.0; LANES];
    for (x, y) in x[..len]
        .chunks_exact(LANES)
        .zip(y[..len].chunks_exact(LANES))
    {
        let x: &[f64; LANES] = x.try_into().expect("a chunk of LANES entries");
        let y: &[f64; LANES] = y.try_into().expect("a chunk of LANES entries");
        sums = [
            mul_add::<FUSED>(x[0], y[0], sums[0]),
            mul_add::<FUSED>(x[1], y[1], sums[1]),
            mul_add::<FUSED>(x[2], y[2], sums[2]),
            mul_add::<FUSED>(x[3], y[3], sums[3]),
        ];
    }
    (sums[0] + sums[1]) + (sums[2] + sums[3])
}

/// The chunk of `values` that starts at entry `start`, zero past its end.
#[inline(always)]
fn chunk_or_zero(values: &[f64], start: usize) -> [f64; LANES] {
    match values.get(start..start + LANES) {
        Some(chunk) => chunk.try_into().expect("a chunk of LANES entries"),
        // Entry by entry (a copy of the partial slice would be a call to `memcpy` whose
        // byte-wise stores stall the vector load of the chunk that follows).
        None => std::array::from_fn(|c| values.get(start + c).copied().unwrap_or(0.0)),
    }
}

/// `target += base − Σ_i c_i c_i[row]` over the columns `c_i` of `columns` (column-major,
/// stride `width.len()`; `base` is unpadded and may be shorter than a column): column `row` of
/// `−CCᵀ` and `base` added to the first `width.len()` entries of `target`, chunk by chunk in
/// registers. Returns whether every entry of the result is finite.
#[inline(always)]
pub(crate) fn add_outer_column<const FUSED: bool, W: Width>(
    width: W,
    columns: &[f64],
    row: usize,
    base: &[f64],
    target: &mut [f64],
) -> bool {
    let (stride, chunks) = (width.len(), width.chunks());
    let mut probe = [0.0; LANES];
    for first in (0..chunks).step_by(BLOCK) {
        let count = BLOCK.min(chunks - first);
        let block = &mut target[first * LANES..(first + count) * LANES];
        let mut sums = [[0.0; LANES]; BLOCK];
        for (t, (sum, chunk)) in sums.iter_mut().zip(block.chunks_exact(LANES)).enumerate() {
            let added = chunk_or_zero(base, (first + t) * LANES);
            for ((s, c), b) in sum.iter_mut().zip(chunk).zip(added) {
                *s = c + b;
            }
        }
        for column in columns.chunks_exact(stride) {
            let scale = -column[row];
            let entries = &column[first * LANES..(first + count) * LANES];
            for (sum, x) in sums.iter_mut().zip(entries.chunks_exact(LANES)) {
                chunk_axpy::<FUSED>(scale, x, sum);
            }
        }
        for (sum, chunk) in sums.iter().zip(block.chunks_exact_mut(LANES)) {
            chunk.copy_from_slice(sum);
            // 0 · v is 0 for a finite v and NaN otherwise.
            chunk_axpy::<FUSED>(0.0, sum, &mut probe);
        }
    }
    probe.iter().all(|p| *p == 0.0)
}

/// `out = mᵀ` for the square matrix `m` of `stride` columns of `stride` entries (a multiple of
/// [`LANES`]), both column-major, in blocks of [`LANES`] × [`LANES`].
#[inline(always)]
pub(crate) fn transpose_square(m: &[f64], stride: usize, out: &mut [f64]) {
    for block_col in (0..stride).step_by(LANES) {
        for block_row in (0..stride).step_by(LANES) {
            let mut block = [[0.0; LANES]; LANES];
            for (c, column) in block.iter_mut().enumerate() {
                let start = (block_col + c) * stride + block_row;
                column.copy_from_slice(&m[start..start + LANES]);
            }
            let rows: [[f64; LANES]; LANES] =
                std::array::from_fn(|r| std::array::from_fn(|c| block[c][r]));
            for (r, row) in rows.iter().enumerate() {
                let start = (block_row + r) * stride + block_col;
                out[start..start + LANES].copy_from_slice(row);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernels_match_their_definitions() {
        assert_eq!(padded(0), 0);
        assert_eq!(padded(21), 24);
        assert_eq!(padded(8), 8);
        let x: Vec<f64> = (0..8).map(|i| i as f64).collect();
        let mut y = vec![1.0; 8];
        for (y, x) in y.chunks_exact_mut(LANES).zip(x.chunks_exact(LANES)) {
            chunk_axpy::<false>(2.0, x, y);
        }
        assert_eq!(y, [1.0, 3.0, 5.0, 7.0, 9.0, 11.0, 13.0, 15.0]);
        let expected: f64 = (0..8).map(|i| x[i] * y[i]).sum();
        assert_eq!(dot::<true, _>(Dynamic(2), &x, &y), expected);
        assert_eq!(dot::<true, _>(Dynamic(1), &x, &y), 0.0 + 3.0 + 10.0 + 21.0);
        // Two columns of stride 4: c₀ = (1, 2, 0, 0), c₁ = (3, 4, 0, 0); column 1 of CCᵀ is
        // 2c₀ + 4c₁ = (14, 20, 0, 0).
        let columns = [1.0, 2.0, 0.0, 0.0, 3.0, 4.0, 0.0, 0.0];
        let mut target = [1.0; 4];
        assert!(add_outer_column::<true, _>(
            Fixed::<1>,
            &columns,
            1,
            &[0.5, 0.25, 2.0],
            &mut target
        ));
        assert_eq!(target, [-12.5, -18.75, 3.0, 1.0]);
        let mut overflow = [1.0, f64::INFINITY, 1.0, 1.0];
        assert!(!add_outer_column::<false, _>(
            Dynamic(1),
            &columns,
            1,
            &[],
            &mut overflow
        ));
        let square: Vec<f64> = (0..16).map(|i| i as f64).collect();
        let mut transposed = [0.0; 16];
        transpose_square(&square, 4, &mut transposed);
        for r in 0..4 {
            for c in 0..4 {
                assert_eq!(transposed[c * 4 + r], square[r * 4 + c]);
            }
        }
    }

    #[test]
    fn wide_columns_run_in_blocks() {
        // 10 chunks (more than one block): the outer column of c = (1, 2, …, 40) at row 0.
        let column: Vec<f64> = (1..=40).map(f64::from).collect();
        let mut target = vec![0.0; 40];
        assert!(add_outer_column::<true, _>(
            Dynamic(10),
            &column,
            0,
            &[],
            &mut target
        ));
        assert!(target.iter().zip(&column).all(|(t, c)| *t == -c));
    }
}
