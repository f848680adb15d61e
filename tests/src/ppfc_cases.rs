//! Random PPFC problems for the derivative checks: robot states, inputs, paths and mode
//! assignments covering the cases Section IV-B's derivatives must handle.

use std::f64::consts::PI;
use std::sync::Arc;

use mpc_core::{DiscreteModes, Problem};
use mpc_kinematics::{Chain, PANDA_READY};
use nalgebra::{Rotation3, Unit, Vector3};
use ppfc::{DesiredPath, PathValidation, PpfcParameters, PpfcProblem};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Where the predicted tool positions sit relative to the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// Anywhere near the path.
    Near,
    /// One predicted point exactly on a path point (a segment end).
    AtSegmentEnd,
    /// Before the first segment (λ < 0 on segment 0).
    BehindStart,
    /// Past the end of the path (the last segment, λ > ∆p).
    PastEnd,
}

/// The shape of the generated path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A straight line with normals varying by `normal_spread`.
    Straight,
    /// An arc of 3–15 mm radius with normals varying by `normal_spread`.
    Curved,
}

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseKind {
    /// Prediction horizon.
    pub horizon: usize,
    /// Path shape.
    pub shape: Shape,
    /// Total variation of the normals along the path (rad).
    pub normal_spread: f64,
    /// Placement of the predicted points.
    pub placement: Placement,
}

/// A PPFC problem with a state set and modes frozen, and a point µ to check at.
pub struct PpfcCase {
    /// The problem (state set, modes frozen).
    pub problem: PpfcProblem,
    /// The point.
    pub mu: Vec<f64>,
}

/// Every combination the gradient-check suite cycles through.
pub fn kinds() -> Vec<CaseKind> {
    let mut kinds = Vec::new();
    for horizon in [1, 2, 8, 32] {
        for shape in [Shape::Straight, Shape::Curved] {
            for (normal_spread, placement) in [
                (0.0, Placement::Near),
                (PI / 3.0 + 0.2, Placement::Near),
                (0.8, Placement::AtSegmentEnd),
                (0.5, Placement::BehindStart),
                (1.2, Placement::PastEnd),
            ] {
                kinds.push(CaseKind {
                    horizon,
                    shape,
                    normal_spread,
                    placement,
                });
            }
        }
    }
    kinds
}

/// A random case of the given kind, reproducible from `seed`.
pub fn random_case(seed: u64, kind: CaseKind) -> PpfcCase {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let chain = Chain::panda();
    let n = chain.dof();
    let limits = chain.limits().clone();
    let q0: Vec<f64> = (0..n)
        .map(|l| {
            let q = PANDA_READY[l] + rng.random_range(-0.4..0.4);
            q.clamp(limits.position_min[l] + 0.05, limits.position_max[l] - 0.05)
        })
        .collect();
    let qdot0: Vec<f64> = (0..n).map(|_| rng.random_range(-0.3..0.3)).collect();
    let u0: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
    let mu: Vec<f64> = (0..n * kind.horizon)
        .map(|_| rng.random_range(-3.0..3.0))
        .collect();
    // Every other case has the tool-tilt cone on, so the suite checks its Jacobian too, and
    // every third a terminal weight on the last step's path terms.
    let parameters = PpfcParameters {
        horizon: kind.horizon,
        tilt_cone_deg: (seed % 2 == 0).then_some(5.0),
        terminal_weight: if seed % 3 == 0 { 2.5 } else { 1.0 },
        ..PpfcParameters::default()
    };
    let predicted = predicted_tool_positions(&chain, &q0, &qdot0, &mu, &parameters);
    let path = Arc::new(build_path(&mut rng, &predicted, kind));
    let mut problem = PpfcProblem::new(chain, path.clone(), parameters).expect("valid case");
    let k0 = match kind.placement {
        Placement::BehindStart => 0,
        Placement::PastEnd => path.segment_count() - 1,
        _ => rng.random_range(0..path.segment_count().min(4)),
    };
    problem
        .set_state(&q0, &qdot0, &u0, k0)
        .expect("valid state");
    let mut ws = problem.workspace();
    let mut modes = vec![0; kind.horizon];
    problem.modes_for(&mut ws, &mu, &mut modes);
    if kind.placement == Placement::Near {
        // Also random assignments, not only those Algorithm 1 would pick.
        for m in modes.iter_mut() {
            if rng.random_bool(0.3) {
                *m = (*m + rng.random_range(0..3)).min(path.segment_count() - 1);
            }
        }
    }
    problem.set_modes(&modes).expect("valid modes");
    PpfcCase { problem, mu }
}

fn predicted_tool_positions(
    chain: &Chain,
    q0: &[f64],
    qdot0: &[f64],
    mu: &[f64],
    parameters: &PpfcParameters,
) -> Vec<Vector3<f64>> {
    let n = chain.dof();
    let prediction = ppfc::Prediction {
        horizon: parameters.horizon,
        dof: n,
        dt: parameters.dt,
    };
    let mut q = vec![0.0; mu.len()];
    let mut qdot = vec![0.0; mu.len()];
    prediction.states(q0, qdot0, mu, &mut q, &mut qdot);
    let mut ws = chain.workspace();
    q.chunks(n)
        .map(|qi| {
            chain.update(qi, &mut ws).expect("7 joints");
            *ws.position()
        })
        .collect()
}

fn build_path(rng: &mut ChaCha8Rng, predicted: &[Vector3<f64>], kind: CaseKind) -> DesiredPath {
    let first = predicted[0];
    let last = predicted[predicted.len() - 1];
    let travel = last - first;
    let direction = if travel.norm() > 1e-6 {
        travel.normalize()
    } else {
        random_unit(rng)
    };
    let side = direction.cross(&random_unit(rng)).normalize();
    let spacing = rng.random_range(2e-4..1e-3);
    let covered = travel.norm().max(2e-3);
    let count = ((covered / spacing) as usize + 6).clamp(6, 400);
    let offset = side * rng.random_range(-2e-3..2e-3);
    let start_shift = match kind.placement {
        Placement::BehindStart => spacing * 3.0,
        Placement::PastEnd => -(covered + spacing * 8.0) - count as f64 * spacing,
        _ => -spacing * 2.5,
    };
    let radius = rng.random_range(3e-3..15e-3);
    let points: Vec<Vector3<f64>> = (0..count)
        .map(|k| {
            let s = start_shift + k as f64 * spacing;
            let along = match kind.shape {
                Shape::Straight => direction * s,
                Shape::Curved => {
                    let angle = s / radius;
                    direction * (radius * angle.sin()) + side * (radius * (1.0 - angle.cos()))
                }
            };
            first + offset + along
        })
        .collect();
    let mut points = points;
    if kind.placement == Placement::AtSegmentEnd {
        let target = predicted[rng.random_range(0..predicted.len())];
        let nearest = (1..points.len() - 1)
            .min_by(|a, b| {
                (points[*a] - target)
                    .norm()
                    .total_cmp(&(points[*b] - target).norm())
            })
            .unwrap_or(1);
        points[nearest] = target;
    }
    let base_normal = direction.cross(&side).normalize();
    let twist_axis = Unit::new_normalize(direction + side * rng.random_range(-1.0..1.0));
    let normals: Vec<Vector3<f64>> = (0..count)
        .map(|k| {
            let angle = kind.normal_spread * k as f64 / (count - 1) as f64;
            Rotation3::from_axis_angle(&twist_axis, angle) * base_normal
        })
        .collect();
    // Derivative checks hold for any path the OCP accepts, not only for the surface-like ones the
    // default validation admits: normals may come as close as 1° to the path here.
    let validation = PathValidation {
        min_normal_to_segment_angle_deg: 1.0,
        ..PathValidation::default()
    };
    DesiredPath::with_options(points, normals, &validation).expect("generated path is valid")
}

fn random_unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if v.norm() > 0.1 && v.norm() < 1.0 {
            return v.normalize();
        }
    }
}
