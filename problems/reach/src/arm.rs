//! Kinematics of the planar arm: end-effector position and its Jacobian, in O(N).
//!
//! With the absolute link angles `θᵢ = q₁ + … + qᵢ`,
//! `p(q) = Σᵢ lᵢ (cos θᵢ, sin θᵢ)` and column `j` of `J = ∂p/∂q` is
//! `Σ_{i≥j} lᵢ (−sin θᵢ, cos θᵢ)`: joint `j` turns every link from `j` to the tip.

/// End-effector position `p(q)` in the base frame (m).
pub(crate) fn end_effector(link_lengths: &[f64], q: &[f64]) -> [f64; 2] {
    let mut theta = 0.0;
    let mut p = [0.0; 2];
    for (l, qi) in link_lengths.iter().zip(q) {
        theta += qi;
        let (sin, cos) = theta.sin_cos();
        p[0] += l * cos;
        p[1] += l * sin;
    }
    p
}

/// End-effector position `p(q)` with the Jacobian rows `jx = ∂p_x/∂q`, `jy = ∂p_y/∂q`
/// (N entries each, no allocation).
pub(crate) fn end_effector_jacobian(
    link_lengths: &[f64],
    q: &[f64],
    jx: &mut [f64],
    jy: &mut [f64],
) -> [f64; 2] {
    // Forward: store each link's vector lᵢ (cos θᵢ, sin θᵢ) in (jy, jx) for the backward sums.
    let mut theta = 0.0;
    for (j, (l, qi)) in link_lengths.iter().zip(q).enumerate() {
        theta += qi;
        let (sin, cos) = theta.sin_cos();
        jx[j] = -l * sin;
        jy[j] = l * cos;
    }
    // Backward: column j sums the links j … N (a suffix sum); the full sum is p rotated by −90°.
    let mut sum = [0.0; 2];
    for j in (0..q.len()).rev() {
        sum[0] += jx[j];
        sum[1] += jy[j];
        jx[j] = sum[0];
        jy[j] = sum[1];
    }
    [sum[1], -sum[0]]
}

/// Index of the goal nearest to `p` (the lowest index on ties).
pub(crate) fn nearest_goal(goals: &[[f64; 2]], p: [f64; 2]) -> usize {
    let mut best = (0, f64::INFINITY);
    for (index, g) in goals.iter().enumerate() {
        let distance = (p[0] - g[0]).powi(2) + (p[1] - g[1]).powi(2);
        if distance < best.1 {
            best = (index, distance);
        }
    }
    best.0
}
