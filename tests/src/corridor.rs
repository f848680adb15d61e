//! A corridor MPC: a double integrator (position, velocity) driven by its acceleration, tracking
//! position 0 while its predicted positions stay in the corridor `p ≤ 1` m — linear rows that a
//! start outside the corridor cannot satisfy (the soft-constraint tests' problem).

use mpc_core::{
    Constraints, DenseMatrix, GaussNewton, LinearConstraints, Problem, Shift, SoftRow, Softened,
};

/// A double integrator (position, velocity) driven by its acceleration over `N` steps of `DT`
/// seconds from `(p₀, v₀)`, tracking position 0 with a small input weight; the corridor
/// `p_k ≤ 1` (m) at every predicted step k = 1 … N as linear rows in the accelerations, and
/// `|a| ≤ 1` m/s² as bounds. Gauss-Newton residuals (the tracking errors and `√r a`).
#[derive(Debug, Clone)]
pub struct Corridor {
    constraints: Constraints,
    state: [f64; 2],
}

/// Prediction steps.
pub const N: usize = 10;
/// Step length (s).
pub const DT: f64 = 0.1;
/// Weight of the squared accelerations against the squared positions (s⁴).
pub const INPUT_WEIGHT: f64 = 1e-2;
/// The corridor's upper side (m).
pub const CORRIDOR: f64 = 1.0;

impl Corridor {
    /// The corridor MPC from `state` with every corridor row soft: ℓ1 weight 100 per metre
    /// beyond the corridor, quadratic weight 10.
    pub fn softened(state: [f64; 2]) -> Softened<Self> {
        let rows = (0..N)
            .map(|k| SoftRow::linear(k, 100.0).with_quadratic(10.0))
            .collect();
        Softened::new(Self::new(state), rows).expect("valid soft rows")
    }

    /// The corridor MPC from the state `(p₀, v₀)` (m, m/s).
    pub fn new(state: [f64; 2]) -> Self {
        let mut matrix = DenseMatrix::zeros(N, N);
        for k in 1..=N {
            for j in 0..k {
                matrix.set(k - 1, j, Self::influence(k, j));
            }
        }
        let rows = LinearConstraints::new(
            matrix,
            vec![0.0; N],
            vec![f64::NEG_INFINITY; N],
            vec![CORRIDOR; N],
        )
        .expect("valid rows");
        let constraints = Constraints::with_bounds(vec![-1.0; N], vec![1.0; N])
            .and_then(|c| c.with_linear(rows))
            .expect("valid constraints");
        let mut corridor = Self { constraints, state };
        corridor.set_state(state);
        corridor
    }

    /// `∂p_k/∂a_j`: an acceleration held over step j moves the position at step k > j.
    fn influence(k: usize, j: usize) -> f64 {
        DT * DT * ((k - j) as f64 - 0.5)
    }

    /// The position at step k with zero accelerations.
    fn free_position(&self, k: usize) -> f64 {
        self.state[0] + k as f64 * DT * self.state[1]
    }

    /// Sets the measured state `(p₀, v₀)` (m, m/s): the corridor rows' offsets (no allocation).
    pub fn set_state(&mut self, state: [f64; 2]) {
        self.state = state;
        let mut offsets = [0.0; N];
        for (k, offset) in (1..).zip(&mut offsets) {
            *offset = self.free_position(k);
        }
        self.constraints
            .linear_mut()
            .expect("has rows")
            .set_offset(&offsets)
            .expect("finite offsets");
    }

    /// The predicted position at step k (m) under the accelerations `mu`.
    pub fn position(&self, k: usize, mu: &[f64]) -> f64 {
        self.free_position(k) + (0..k).map(|j| Self::influence(k, j) * mu[j]).sum::<f64>()
    }
}

impl Problem for Corridor {
    type Workspace = ();
    fn dimension(&self) -> usize {
        N
    }
    fn workspace(&self) {}
    fn constraints(&self) -> &Constraints {
        &self.constraints
    }
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        let tracking: f64 = (1..=N).map(|k| self.position(k, mu).powi(2)).sum();
        0.5 * tracking + 0.5 * INPUT_WEIGHT * mu.iter().map(|a| a * a).sum::<f64>()
    }
    fn cost_gradient(&self, _: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        for (j, g) in gradient.iter_mut().enumerate() {
            *g = INPUT_WEIGHT * mu[j]
                + (j + 1..=N)
                    .map(|k| Self::influence(k, j) * self.position(k, mu))
                    .sum::<f64>();
        }
        self.cost(&mut (), mu)
    }
    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
        Some(self)
    }
}

impl GaussNewton for Corridor {
    type Workspace = ();
    fn residual_count(&self) -> usize {
        2 * N
    }
    fn cost_offset(&self) -> f64 {
        0.0
    }
    fn residuals(&self, _: &mut (), mu: &[f64], residuals: &mut [f64], jacobian: &mut DenseMatrix) {
        jacobian.fill_zero();
        for k in 1..=N {
            residuals[k - 1] = self.position(k, mu);
            for j in 0..k {
                jacobian.set(k - 1, j, Self::influence(k, j));
            }
        }
        for j in 0..N {
            residuals[N + j] = INPUT_WEIGHT.sqrt() * mu[j];
            jacobian.set(N + j, j, INPUT_WEIGHT.sqrt());
        }
    }
}

/// µ is the acceleration sequence: the runner applies a_0.
impl Shift for Corridor {
    fn input_dimension(&self) -> usize {
        1
    }
}
