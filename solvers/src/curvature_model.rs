//! The curvature matrix `B` of the SQP subproblems: which capability provides it, and how it is
//! made positive definite (a pivot test relative to the matrix scale, the reduced Hessian on the
//! active constraints, then a shift `δI` only where those do not suffice).

use std::fmt;

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use mpc_core::{positive, Constraints, CoreError, CurvatureKind, DenseMatrix, Problem};
use serde::{Deserialize, Serialize};

use crate::active_set_curvature::ActiveSetCurvature;
use crate::bfgs::DampedBfgs;
use crate::cholesky::DenseCholesky;

/// Where the SQP curvature matrix `B` comes from, in the order the solvers look for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurvatureSource {
    /// [`Problem::curvature`] with [`CurvatureKind::Exact`]: the exact Hessian; when it is not
    /// positive definite, its reduced Hessian on the active constraints (see
    /// [`CurvatureSettings`]), shifted by `δI` only if that is not positive definite either.
    ExactHessian,
    /// [`Problem::curvature`] with [`CurvatureKind::PositiveSemidefinite`], plus a tiny `δI`.
    SemidefiniteCurvature,
    /// [`Problem::gauss_newton`]: `B = JᵀJ` plus a tiny `δI`; the cost and gradient are taken
    /// from the residuals (`f = ½‖r‖² + c`, `∇f = Jᵀr`).
    GaussNewton,
    /// Damped BFGS (Powell damping) from `max(1, ‖∇f(µ₀)‖∞) · I`, rescaled by `yᵀy / sᵀy`
    /// before the first update and restarted at every solve.
    Bfgs,
    /// [`mpc_core::StageStructure::cost_gradient_stage_model`]: the positive semidefinite stage
    /// model (e.g. Gauss-Newton) plus a tiny `δI`, in stage form: the curvature of
    /// [`crate::ClarabelSqp`]'s multiple-shooting subproblems ([`crate::QpForm`]).
    StageModel,
}

impl CurvatureSource {
    /// The source a solver uses for `problem` under `choice`.
    pub fn select<P: Problem>(problem: &P, choice: CurvatureChoice) -> Self {
        if choice == CurvatureChoice::Bfgs {
            return Self::Bfgs;
        }
        if let Some(curvature) = problem.curvature() {
            return match curvature.curvature_kind() {
                CurvatureKind::Exact => Self::ExactHessian,
                CurvatureKind::PositiveSemidefinite => Self::SemidefiniteCurvature,
            };
        }
        if problem.gauss_newton().is_some() {
            return Self::GaussNewton;
        }
        Self::Bfgs
    }
}

impl fmt::Display for CurvatureSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::ExactHessian => "exact Hessian",
            Self::SemidefiniteCurvature => "semidefinite curvature",
            Self::GaussNewton => "Gauss-Newton",
            Self::Bfgs => "damped BFGS",
            Self::StageModel => "stage model",
        })
    }
}

/// Which curvature sources a solver may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurvatureChoice {
    /// The first capability the problem offers: curvature, then Gauss-Newton, then BFGS.
    #[default]
    Automatic,
    /// Damped BFGS even when the problem offers curvature or residuals.
    Bfgs,
}

/// How the curvature matrix is chosen and regularised. Shifts and pivots are relative to the
/// scale `s = maxᵢ |Bᵢᵢ|` (1 for a zero diagonal), so that a matrix and any multiple of it are
/// treated alike.
///
/// # Regularisation
/// 1. `B` (plus `semidefinite_shift · s · I` for semidefinite and Gauss-Newton curvature) is
///    used when its Cholesky factorisation has every pivot at least `pivot_tolerance · s`
///    (semidefinite curvature: [`CurvatureSettings::semidefinite_pivot_tolerance`] `· s`).
/// 2. Otherwise, when constraints are active at the iterate (within `active_set_tolerance`; a
///    bound only when the gradient pushes against it), `B` is replaced by its reduced Hessian on
///    them, `B̃ = P_Z B P_Z + s · P_N` (`P_N` the orthogonal projector onto the span of the active
///    normals, `P_Z = I − P_N`): the same model on the face of the active constraints, with
///    curvature `s` off it. It is used when it passes the same pivot test, so no shift is applied
///    where the reduced Hessian is positive definite, e.g. near a strict minimiser whose full
///    Hessian is singular or indefinite, and SQP keeps its superlinear rate there.
/// 3. Otherwise the matrix `M` of step 2 (or `B`) is shifted by `δI`, `δ` the first of
///    `δ₁ = s · max(initial_shift, initial_shift − minᵢ Mᵢᵢ / s)` (no smaller shift can make `M`
///    positive definite), `δ₁ · shift_growth`, … that passes the pivot test (at most
///    `max_shift_attempts`), where the growth stops once at `δ_G = 2γ + initial_shift · s`, `γ =
///    max(0, maxᵢ (Σ_{j≠i} |Mᵢⱼ| − Mᵢᵢ))` the Gershgorin bound (`M + γI` is positive
///    semidefinite): `M + δ_G I` has every eigenvalue at least `|λ_min(M)|`, so the shift stays
///    within a factor of what is needed and a step along a direction of negative curvature is not
///    shortened much more than that.
///
/// # Example
/// ```
/// use mpc_solvers::{CurvatureChoice, CurvatureSettings};
/// let settings = CurvatureSettings::default().with_choice(CurvatureChoice::Bfgs);
/// assert!(settings.validate().is_ok());
/// assert!(settings.with_shift_growth(1.0).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurvatureSettings {
    /// Which sources may be used. Default [`CurvatureChoice::Automatic`].
    pub choice: CurvatureChoice,
    /// First relative shift `δ` tried when neither `B` nor its reduced Hessian is positive
    /// definite (added to `−minᵢ Bᵢᵢ` when that is positive). It is the curvature given to
    /// directions where the model has none (a singular `B`, a cost linear along the active face),
    /// so it bounds the step there by `‖∇f‖ / (initial_shift · s)`: much smaller values make
    /// steps whose rounding error exceeds the solvers' tolerances. Default `1e-4`.
    pub initial_shift: f64,
    /// Factor by which `δ` grows after a failed factorisation, `> 1`. Default `10`.
    pub shift_growth: f64,
    /// Shifted factorisations tried before the solver falls back to a projected-gradient step.
    /// Default `40`.
    pub max_shift_attempts: usize,
    /// Relative shift always added to semidefinite and Gauss-Newton curvature, `≥ 0`. Such a
    /// matrix is positive semidefinite by construction, so its pivot test accepts pivots down to
    /// half this shift (when that is below `pivot_tolerance`): a rank-deficient Gauss-Newton
    /// matrix is used with this shift alone. Default `1e-10`.
    pub semidefinite_shift: f64,
    /// Powell's damping threshold in `(0, 1)`: the BFGS update is damped when
    /// `sᵀy < bfgs_damping · sᵀBs`. Default `0.2`.
    pub bfgs_damping: f64,
    /// Smallest Cholesky pivot accepted, relative to the scale `s`, in `(0, 1)`: a matrix with a
    /// smaller pivot is treated as not positive definite (also by the Riccati recursion of the
    /// stage-structured step, relative to each stage block's scale). Default `1e-9`, far below
    /// the default `initial_shift`, so that the first shift of a singular matrix passes.
    pub pivot_tolerance: f64,
    /// Relative distance `tolerance · (1 + |bound|)` within which a bound or a linear constraint
    /// counts as active for the reduced Hessian, in `(0, 1)`. Default `1e-8`.
    pub active_set_tolerance: f64,
}

impl Default for CurvatureSettings {
    fn default() -> Self {
        Self {
            choice: CurvatureChoice::Automatic,
            initial_shift: 1e-4,
            shift_growth: 10.0,
            max_shift_attempts: 40,
            semidefinite_shift: 1e-10,
            bfgs_damping: 0.2,
            pivot_tolerance: 1e-9,
            active_set_tolerance: 1e-8,
        }
    }
}

impl CurvatureSettings {
    /// Sets [`CurvatureSettings::choice`].
    pub fn with_choice(mut self, choice: CurvatureChoice) -> Self {
        self.choice = choice;
        self
    }

    /// Sets [`CurvatureSettings::initial_shift`].
    pub fn with_initial_shift(mut self, initial_shift: f64) -> Self {
        self.initial_shift = initial_shift;
        self
    }

    /// Sets [`CurvatureSettings::shift_growth`].
    pub fn with_shift_growth(mut self, shift_growth: f64) -> Self {
        self.shift_growth = shift_growth;
        self
    }

    /// Sets [`CurvatureSettings::max_shift_attempts`].
    pub fn with_max_shift_attempts(mut self, max_shift_attempts: usize) -> Self {
        self.max_shift_attempts = max_shift_attempts;
        self
    }

    /// Sets [`CurvatureSettings::semidefinite_shift`].
    pub fn with_semidefinite_shift(mut self, semidefinite_shift: f64) -> Self {
        self.semidefinite_shift = semidefinite_shift;
        self
    }

    /// Sets [`CurvatureSettings::bfgs_damping`].
    pub fn with_bfgs_damping(mut self, bfgs_damping: f64) -> Self {
        self.bfgs_damping = bfgs_damping;
        self
    }

    /// Sets [`CurvatureSettings::pivot_tolerance`].
    pub fn with_pivot_tolerance(mut self, pivot_tolerance: f64) -> Self {
        self.pivot_tolerance = pivot_tolerance;
        self
    }

    /// The relative pivot tolerance for positive semidefinite (and Gauss-Newton) curvature:
    /// `pivot_tolerance`, or half of `semidefinite_shift` when that is smaller (a semidefinite
    /// matrix's pivot that small is the shift's own curvature, not rounding of an indefinite
    /// one).
    pub fn semidefinite_pivot_tolerance(&self) -> f64 {
        if self.semidefinite_shift > 0.0 {
            self.pivot_tolerance.min(0.5 * self.semidefinite_shift)
        } else {
            self.pivot_tolerance
        }
    }

    /// Sets [`CurvatureSettings::active_set_tolerance`].
    pub fn with_active_set_tolerance(mut self, active_set_tolerance: f64) -> Self {
        self.active_set_tolerance = active_set_tolerance;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] naming the first bad field.
    pub fn validate(&self) -> Result<(), CoreError> {
        positive("curvature.initial_shift", self.initial_shift)?;
        positive("curvature.shift_growth", self.shift_growth)?;
        if self.shift_growth <= 1.0 {
            return Err(CoreError::InvalidSetting {
                field: "curvature.shift_growth",
                reason: format!("must be > 1, got {}", self.shift_growth),
            });
        }
        if !(self.semidefinite_shift.is_finite() && self.semidefinite_shift >= 0.0) {
            return Err(CoreError::InvalidSetting {
                field: "curvature.semidefinite_shift",
                reason: format!("must be finite and ≥ 0, got {}", self.semidefinite_shift),
            });
        }
        positive("curvature.bfgs_damping", self.bfgs_damping)?;
        if self.bfgs_damping >= 1.0 {
            return Err(CoreError::InvalidSetting {
                field: "curvature.bfgs_damping",
                reason: format!("must be < 1, got {}", self.bfgs_damping),
            });
        }
        for (field, value) in [
            ("curvature.pivot_tolerance", self.pivot_tolerance),
            ("curvature.active_set_tolerance", self.active_set_tolerance),
        ] {
            positive(field, value)?;
            if value >= 1.0 {
                return Err(CoreError::InvalidSetting {
                    field,
                    reason: format!("must be < 1, got {value}"),
                });
            }
        }
        Ok(())
    }
}

/// The curvature matrix of the current iterate, its regularising shift and Cholesky factor.
///
/// # Allocation
/// [`CurvatureModel::prepare`] allocates when the problem size changes; evaluations, updates and
/// factorisations do not.
pub(crate) struct CurvatureModel {
    source: CurvatureSource,
    n: usize,
    matrix: DenseMatrix,
    residuals: Vec<f64>,
    jacobian: DenseMatrix,
    bfgs: DampedBfgs,
    cholesky: DenseCholesky,
    active_set: ActiveSetCurvature,
    /// Whether the last successful factorisation is of the reduced Hessian `B̃`.
    reduced: bool,
    shift: f64,
}

impl CurvatureModel {
    /// An empty model.
    pub(crate) fn new() -> Self {
        Self {
            source: CurvatureSource::Bfgs,
            n: 0,
            matrix: DenseMatrix::zeros(0, 0),
            residuals: Vec::new(),
            jacobian: DenseMatrix::zeros(0, 0),
            bfgs: DampedBfgs::new(),
            cholesky: DenseCholesky::new(),
            active_set: ActiveSetCurvature::new(),
            reduced: false,
            shift: 0.0,
        }
    }

    /// Chooses the source for `problem` and sizes the buffers.
    pub(crate) fn prepare<P: Problem>(&mut self, problem: &P, choice: CurvatureChoice) {
        let n = problem.dimension();
        self.source = CurvatureSource::select(problem, choice);
        if self.matrix.rows() != n || self.matrix.cols() != n {
            self.matrix.resize_zeroed(n, n);
        }
        self.n = n;
        self.cholesky.resize(n);
        self.active_set
            .resize(n, problem.constraints().linear_rows());
        self.reduced = false;
        let residual_count = match (self.source, problem.gauss_newton()) {
            (CurvatureSource::GaussNewton, Some(gauss_newton)) => gauss_newton.residual_count(),
            _ => 0,
        };
        if self.residuals.len() != residual_count {
            self.residuals.clear();
            self.residuals.resize(residual_count, 0.0);
        }
        if self.jacobian.rows() != residual_count || self.jacobian.cols() != n {
            self.jacobian.resize_zeroed(residual_count, n);
        }
    }

    /// Sizes the reduced-Hessian buffers for `rows` linear rows instead of the problem's own
    /// (the linearised set of a problem with nonlinear constraints has more).
    pub(crate) fn set_linear_rows(&mut self, rows: usize) {
        self.active_set.resize(self.n, rows);
    }

    /// Whether the last successful factorisation is of the reduced Hessian (not of `B`).
    pub(crate) fn is_reduced(&self) -> bool {
        self.reduced
    }

    /// The source chosen by the last [`CurvatureModel::prepare`].
    pub(crate) fn source(&self) -> CurvatureSource {
        self.source
    }

    /// Evaluates `f(µ)` (returned), `∇f(µ)` into `gradient` and, unless the source is BFGS, `B`.
    pub(crate) fn evaluate<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        match self.source {
            CurvatureSource::ExactHessian | CurvatureSource::SemidefiniteCurvature => {
                if let Some(curvature) = problem.curvature() {
                    return curvature.cost_gradient_curvature(
                        workspace,
                        mu,
                        gradient,
                        &mut self.matrix,
                    );
                }
            }
            CurvatureSource::GaussNewton => {
                if let Some(gauss_newton) = problem.gauss_newton() {
                    gauss_newton.residuals(workspace, mu, &mut self.residuals, &mut self.jacobian);
                    return self.gauss_newton_products(gradient) + gauss_newton.cost_offset();
                }
            }
            CurvatureSource::Bfgs | CurvatureSource::StageModel => {}
        }
        problem.cost_gradient(workspace, mu, gradient)
    }

    /// `∇f = Jᵀr` into `gradient` and `B = JᵀJ`; returns `½‖r‖²`.
    fn gauss_newton_products(&mut self, gradient: &mut [f64]) -> f64 {
        let (r, n) = (self.residuals.len(), self.n);
        let jacobian = MatRef::from_column_major_slice(self.jacobian.as_slice(), r, n);
        matmul(
            MatMut::from_column_major_slice_mut(self.matrix.as_mut_slice(), n, n),
            Accum::Replace,
            jacobian.transpose(),
            jacobian,
            1.0,
            Par::Seq,
        );
        matmul(
            MatMut::from_column_major_slice_mut(gradient, n, 1),
            Accum::Replace,
            jacobian.transpose(),
            MatRef::from_column_major_slice(&self.residuals, r, 1),
            1.0,
            Par::Seq,
        );
        0.5 * self.residuals.iter().map(|v| v * v).sum::<f64>()
    }

    /// Restarts BFGS from `max(1, ‖g₀‖∞) · I` (no-op for other sources).
    pub(crate) fn start(&mut self, gradient: &[f64]) {
        if self.source == CurvatureSource::Bfgs {
            let scale = gradient.iter().fold(1.0_f64, |m, g| m.max(g.abs()));
            self.bfgs.reset(self.n, scale);
        }
    }

    /// Updates BFGS with the step `s` and the gradient change `y` (no-op for other sources).
    pub(crate) fn update(&mut self, s: &[f64], y: &[f64], settings: &CurvatureSettings) {
        if self.source == CurvatureSource::Bfgs {
            self.bfgs.update(s, y, settings.bfgs_damping);
        }
    }

    /// The unshifted curvature matrix `B`, column-major `n × n`.
    pub(crate) fn matrix(&self) -> &[f64] {
        if self.source == CurvatureSource::Bfgs {
            self.bfgs.matrix()
        } else {
            self.matrix.as_slice()
        }
    }

    /// The curvature matrix `B` to add to (the constraints' curvature, for the Hessian of the
    /// Lagrangian), for the sources that evaluate it (not BFGS).
    pub(crate) fn matrix_mut(&mut self) -> &mut DenseMatrix {
        &mut self.matrix
    }

    /// The matrix factored by the last successful [`CurvatureModel::factor`], before its shift:
    /// `B`, or its reduced Hessian `B̃` on the active constraints (column-major `n × n`).
    pub(crate) fn factored_matrix(&self) -> &[f64] {
        if self.reduced {
            self.active_set.matrix()
        } else {
            self.matrix()
        }
    }

    /// The shift `δ` of the last successful [`CurvatureModel::factor`].
    pub(crate) fn shift(&self) -> f64 {
        self.shift
    }

    /// The Cholesky factor of the factored matrix plus `δI` from the last successful
    /// [`CurvatureModel::factor`].
    pub(crate) fn cholesky(&self) -> &DenseCholesky {
        &self.cholesky
    }

    /// Factors a positive definite model of `B` at `mu` (gradient `gradient`, constraints `set`),
    /// as [`CurvatureSettings`] describes: `B + δ₀I` (`δ₀` zero, or the semidefinite shift), else
    /// the reduced Hessian `B̃ + δ₀I` on the constraints active at `mu`, else the first of them
    /// shifted by `δ₁`, `δ₁·growth`, … that passes the pivot test. Returns `false` when every
    /// attempt fails or `B` is not finite.
    pub(crate) fn factor(
        &mut self,
        settings: &CurvatureSettings,
        set: &Constraints,
        mu: &[f64],
        gradient: &[f64],
    ) -> bool {
        let source = self.source;
        let raw = if source == CurvatureSource::Bfgs {
            self.bfgs.matrix()
        } else {
            self.matrix.as_slice()
        };
        let scale = relative_scale(diagonal_range(raw, self.n).0);
        let (base, min_pivot) = match source {
            CurvatureSource::SemidefiniteCurvature
            | CurvatureSource::GaussNewton
            | CurvatureSource::StageModel => (
                settings.semidefinite_shift * scale,
                settings.semidefinite_pivot_tolerance() * scale,
            ),
            CurvatureSource::ExactHessian | CurvatureSource::Bfgs => {
                (0.0, settings.pivot_tolerance * scale)
            }
        };
        self.reduced = false;
        if self.cholesky.factor(raw, base, min_pivot) {
            self.shift = base;
            return true;
        }
        if self
            .active_set
            .load(set, mu, gradient, settings.active_set_tolerance)
            > 0
        {
            self.active_set.reduce(raw, scale);
            self.reduced = true;
        }
        let matrix = if self.reduced {
            self.active_set.matrix()
        } else {
            raw
        };
        if self.reduced && self.cholesky.factor(matrix, base, min_pivot) {
            self.shift = base;
            return true;
        }
        let initial = settings.initial_shift * scale;
        let mut shift = base
            .max(initial)
            .max(initial - diagonal_range(matrix, self.n).1);
        let sufficient = 2.0 * gershgorin_shift(matrix, self.n).max(0.0) + initial;
        for _ in 0..settings.max_shift_attempts {
            if self.cholesky.factor(matrix, shift, min_pivot) {
                self.shift = shift;
                return true;
            }
            shift = if shift < sufficient {
                (shift * settings.shift_growth).min(sufficient)
            } else {
                shift * settings.shift_growth
            };
        }
        false
    }
}

/// `maxᵢ (Σ_{j≠i} |Mᵢⱼ| − Mᵢᵢ)`: the shift that makes a symmetric `M` diagonally dominant
/// (Gershgorin), so positive semidefinite; `−∞` for `n = 0`.
fn gershgorin_shift(matrix: &[f64], n: usize) -> f64 {
    matrix.chunks_exact(n.max(1)).take(n).enumerate().fold(
        f64::NEG_INFINITY,
        |worst, (i, column)| {
            let off_diagonal: f64 = column.iter().map(|v| v.abs()).sum::<f64>() - column[i].abs();
            worst.max(off_diagonal - column[i])
        },
    )
}

/// `(maxᵢ |Mᵢᵢ|, minᵢ Mᵢᵢ)` of a column-major `n × n` matrix (`(0, ∞)` for `n = 0`).
/// The scale shifts and pivots are relative to: the largest diagonal magnitude, or 1 when it is
/// zero or not finite (a zero matrix, whose every direction gets the shift's curvature).
pub(crate) fn relative_scale(largest_diagonal: f64) -> f64 {
    if largest_diagonal > 0.0 && largest_diagonal.is_finite() {
        largest_diagonal
    } else {
        1.0
    }
}

fn diagonal_range(matrix: &[f64], n: usize) -> (f64, f64) {
    (0..n).fold((0.0_f64, f64::INFINITY), |(max, min), i| {
        let d = matrix[i * n + i];
        (max.max(d.abs()), min.min(d))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_core::{Constraints, Curvature, GaussNewton};

    /// f = ½(µ₀² − µ₁²) with its exact (indefinite) Hessian, or as residuals r = (µ₀, 2µ₁) + 1.
    struct Saddle {
        constraints: Constraints,
        exact: bool,
    }

    impl Problem for Saddle {
        type Workspace = ();
        fn dimension(&self) -> usize {
            2
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.constraints
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            0.5 * (mu[0] * mu[0] - mu[1] * mu[1])
        }
        fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
            gradient.copy_from_slice(&[mu[0], -mu[1]]);
            self.cost(ws, mu)
        }
        fn curvature(&self) -> Option<&dyn Curvature<Workspace = ()>> {
            self.exact.then_some(self as _)
        }
        fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> {
            Some(self)
        }
    }

    impl Curvature for Saddle {
        type Workspace = ();
        fn curvature_kind(&self) -> CurvatureKind {
            CurvatureKind::Exact
        }
        fn cost_gradient_curvature(
            &self,
            ws: &mut (),
            mu: &[f64],
            gradient: &mut [f64],
            hessian: &mut DenseMatrix,
        ) -> f64 {
            hessian
                .as_mut_slice()
                .copy_from_slice(&[1.0, 0.0, 0.0, -1.0]);
            self.cost_gradient(ws, mu, gradient)
        }
    }

    impl GaussNewton for Saddle {
        type Workspace = ();
        fn residual_count(&self) -> usize {
            2
        }
        fn cost_offset(&self) -> f64 {
            1.0
        }
        fn residuals(&self, _: &mut (), mu: &[f64], r: &mut [f64], j: &mut DenseMatrix) {
            r.copy_from_slice(&[mu[0], 2.0 * mu[1]]);
            j.as_mut_slice().copy_from_slice(&[1.0, 0.0, 0.0, 2.0]);
        }
    }

    #[test]
    fn exact_indefinite_hessian_is_shifted() {
        let problem = Saddle {
            constraints: Constraints::unconstrained(2),
            exact: true,
        };
        let mut model = CurvatureModel::new();
        model.prepare(&problem, CurvatureChoice::Automatic);
        assert_eq!(model.source(), CurvatureSource::ExactHessian);
        let mut gradient = [0.0; 2];
        model.evaluate(&problem, &mut (), &[1.0, 1.0], &mut gradient);
        let settings = CurvatureSettings::default();
        assert!(model.factor(&settings, &problem.constraints, &[1.0, 1.0], &gradient));
        assert!(
            model.shift() > 1.0 && model.shift() <= 1.0 + 1e-4,
            "{}",
            model.shift()
        );
    }

    #[test]
    fn gauss_newton_builds_cost_gradient_and_matrix() {
        let problem = Saddle {
            constraints: Constraints::unconstrained(2),
            exact: false,
        };
        let mut model = CurvatureModel::new();
        model.prepare(&problem, CurvatureChoice::Automatic);
        assert_eq!(model.source(), CurvatureSource::GaussNewton);
        let mut gradient = [0.0; 2];
        let f = model.evaluate(&problem, &mut (), &[1.0, 1.0], &mut gradient);
        assert_eq!((f, gradient), (3.5, [1.0, 4.0]));
        assert_eq!(model.matrix(), &[1.0, 0.0, 0.0, 4.0]);
        let settings = CurvatureSettings::default();
        assert!(model.factor(&settings, &problem.constraints, &[1.0, 1.0], &gradient));
        // The semidefinite shift, relative to the largest diagonal entry (4).
        assert_eq!(model.shift(), settings.semidefinite_shift * 4.0);
        assert!(settings.semidefinite_pivot_tolerance() < settings.pivot_tolerance);
        model.prepare(&problem, CurvatureChoice::Bfgs);
        assert_eq!(model.source(), CurvatureSource::Bfgs);
        model.start(&[3.0, -5.0]);
        assert_eq!(model.matrix(), &[5.0, 0.0, 0.0, 5.0]);
        assert_eq!(CurvatureSource::Bfgs.to_string(), "damped BFGS");
    }
}
