//! Table II-style results of a closed-loop run.

use std::collections::BTreeMap;

use mpc_kinematics::JointLimits;
use nalgebra::{Isometry3, Vector3};

use ppfc_ocp::PpfcError;
use serde::Serialize;

use crate::closed_loop::ClosedLoopLog;
use crate::experiment::{apply_to_path, icp, percentile, ErrorStatistics, PolylineQuery};
use crate::DesiredPath;
use ppfc_control::StopReason;

/// Solve-time statistics (µs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolveTimeStatistics {
    /// Mean (µs).
    pub mean: f64,
    /// Standard deviation (µs).
    pub std: f64,
    /// Median (µs).
    pub p50: f64,
    /// 99th percentile (µs).
    pub p99: f64,
    /// Maximum (µs).
    pub max: f64,
}

/// Largest excess over each joint limit (0 when every limit held).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LimitViolations {
    /// Joint position beyond [q_min, q_max] (rad).
    pub joint_position: f64,
    /// Commanded joint speed beyond q̇_max (rad/s).
    pub joint_velocity: f64,
    /// Commanded joint acceleration beyond q̈_max (rad/s²).
    pub joint_acceleration: f64,
    /// Commanded joint jerk beyond the jerk limit (rad/s³).
    pub joint_jerk: f64,
    /// Deepest the true nozzle went into the skin (m).
    pub surface_penetration: f64,
}

/// Whether the ICP registration behind the positioning error means anything for this run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegistrationQuality {
    /// Whether the registered error can be read as a tracking error.
    pub meaningful: bool,
    /// Why it cannot (`None` when it can).
    pub reason: Option<&'static str>,
    /// Fraction of the path's arc length the run reached (0–1).
    pub coverage: f64,
    /// Largest displacement of a path point by the registration (m).
    pub displacement: f64,
    /// Rotation angle of the registration (rad).
    pub rotation: f64,
}

impl RegistrationQuality {
    /// Least fraction of the path a run must reach for its registration to count: ICP on a short
    /// piece of a raster slides it along the path.
    pub const MIN_COVERAGE: f64 = 0.5;
    /// Largest displacement of a path point (m) taken as a calibration correction: 5 times the
    /// default scenario's 2 mm camera error.
    pub const MAX_DISPLACEMENT: f64 = 10e-3;
}

/// The metrics of Table II and the run's health, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMetrics {
    /// Whether the end of the path was reached.
    pub path_completed: bool,
    /// Control cycles run.
    pub cycles: usize,
    /// Distance from each executed point to the registered desired polyline (m).
    pub position_error: ErrorStatistics,
    /// Distance from each executed point to the desired polyline as given to the controller,
    /// with no registration (m): what the tool's distance to its path was.
    pub unregistered_position_error: ErrorStatistics,
    /// Whether the registration behind [`RunMetrics::position_error`] is meaningful.
    pub registration_quality: RegistrationQuality,
    /// The floor of [`RunMetrics::position_error`]: the ICP error an ideal tracker of the same
    /// desired path leaves on the same surface with the same calibration error
    /// ([`crate::metric_floor`]; over the whole path, on the surface before any shift) (m).
    pub metric_floor: ErrorStatistics,
    /// The controller's own lateral error: the distance |ν_kᵀ(p − p_d,k)| of the true nozzle to
    /// the plane Π_k of (9)–(11) of the segment it tracked, on the path as given to it (no
    /// registration), after the first second and outside controlled stops (m).
    pub lateral_error: ErrorStatistics,
    /// The controller's own orientation error: the angle between n and n_{d,t} of (7), as
    /// [`RunMetrics::angle_error`] but over the cycles of [`RunMetrics::lateral_error`] (rad).
    pub tracking_angle: ErrorStatistics,
    /// Angle between n and the desired interpolated normal n_{d,t}(p) of (7) at the measured tool
    /// position p, with k̂ and λ from Algorithm 1 (λ within the segment): Table II's {N, N_d},
    /// N_d as given to the controller, not moved by the registration (rad).
    pub angle_error: ErrorStatistics,
    /// True nozzle-to-surface distance minus h_d after the first second (m); all zero with
    /// `count` 0 when no surface was in the sensor's range then.
    pub layer_height_error: ErrorStatistics,
    /// Solve times of the cycles that solved the OCP (braking cycles excluded; all zero when
    /// none did); with real-time iterations, the feedback phase's.
    pub solve_time: SolveTimeStatistics,
    /// With real-time iterations, the preparation phase's times over the cycles that prepared
    /// (µs); `None` when no cycle did.
    pub preparation_time: Option<SolveTimeStatistics>,
    /// Limit violations.
    pub max_violation: LimitViolations,
    /// Fraction of the cycles that solved the OCP whose solve converged.
    pub converged_fraction: f64,
    /// Cycles that used the fallback.
    pub fallbacks: usize,
    /// Why the stop rule stopped the run (`None` when the path was completed).
    pub stop_reason: Option<StopReason>,
    /// Whether a controlled stop after the stop rule brought the robot to rest.
    pub stopped_safely: bool,
    /// Whether the robot was at rest when the run ended.
    pub at_rest: bool,
    /// Event name → count (see [`crate::EventKind`]).
    pub events: BTreeMap<&'static str, usize>,
    /// The ICP transform d_T_r mapping the desired path onto the executed one.
    pub registration: Isometry3<f64>,
    /// The registered desired path P_r.
    pub registered_path: DesiredPath,
    /// Positioning error of every cycle (m).
    pub position_errors: Vec<f64>,
    /// Angular error of every cycle (rad).
    pub angle_errors: Vec<f64>,
    /// The desired normal n_{d,t}(p) of (7) at the measured tool position of every cycle, the
    /// N_d that [`RunMetrics::angle_errors`] compares n with (unit, base frame).
    pub desired_normals: Vec<Vector3<f64>>,
}

/// Computes [`RunMetrics`] as in Section V: the executed tool path P (forward kinematics of the
/// measured joints, every cycle) is registered to the desired path P_d by ICP (the desired path
/// is moved onto P), then the positioning errors are measured against the registered polyline
/// P_r ({P, P_r} of Table II; the closest point is sought near the segment the controller
/// tracked, see `ASSOCIATION_WINDOW`) and the angular errors against the desired normals
/// ({N, N_d}) as the paper defines the desired orientation for a tool position: n_{d,t}(p) of
/// (7), k̂ and λ from Algorithm 1. (Taking N_d at the registered closest point instead mixes the
/// registered frame with unregistered normals: on the default scenario with k_a × 10, a run at
/// 0.035° RMS by (7) scored 0.44° that way.)
///
/// # Errors
/// [`PpfcError::Experiment`] for an empty log, a non-finite logged value or a failed
/// registration.
pub fn evaluate_run(
    log: &ClosedLoopLog,
    path: &DesiredPath,
    limits: &JointLimits,
    desired_height: f64,
    metric_floor: ErrorStatistics,
) -> Result<RunMetrics, PpfcError> {
    let executed: Vec<Vector3<f64>> = log.cycles.iter().map(|c| c.tool_position).collect();
    // Register P onto P_d (robust when only part of the path was printed), then move P_d by the
    // inverse so that the errors are measured in the executed path's frame.
    let registration = icp(&executed, path.points(), 100, 1e-12)?
        .transform
        .inverse();
    let registered = apply_to_path(path, &registration)?;
    let mut position_errors = Vec::with_capacity(executed.len());
    let mut unregistered_errors = Vec::with_capacity(executed.len());
    let mut angle_errors = Vec::with_capacity(executed.len());
    let mut desired_normals = Vec::with_capacity(executed.len());
    for record in &log.cycles {
        let nearest = nearest_on_window(&registered, &record.tool_position, record.tracked_segment);
        position_errors.push(nearest.distance);
        unregistered_errors
            .push(nearest_on_window(path, &record.tool_position, record.tracked_segment).distance);
        let (k, lambda) = path.closest_segment(&record.tool_position, record.tracked_segment);
        let segment = path.segment(k);
        let normal = segment.interpolated_normal(lambda.clamp(0.0, segment.length));
        angle_errors.push(record.tool_axis.angle(&normal));
        desired_normals.push(normal);
    }
    let settle = (1.0 / log.dt).round() as usize;
    let tracking: Vec<(f64, f64)> = log
        .cycles
        .iter()
        .zip(&angle_errors)
        .skip(settle)
        .filter(|(c, _)| !c.braking)
        .map(|(c, angle)| {
            let lateral = path
                .segment(c.tracked_segment)
                .plane_distance(&c.true_position)
                .abs();
            (lateral, *angle)
        })
        .collect();
    let (lateral_errors, tracking_angles): (Vec<f64>, Vec<f64>) = tracking.into_iter().unzip();
    let height_errors: Vec<f64> = log
        .cycles
        .iter()
        .skip(settle)
        .filter_map(|c| c.true_layer_height.map(|h| h - desired_height))
        .collect();
    let times = log.solve_times_us();
    let solve_time = time_statistics(times.clone())?;
    let preparations: Vec<f64> = log
        .cycles
        .iter()
        .map(|c| c.preparation_time_us)
        .filter(|t| *t > 0.0)
        .collect();
    let preparation_time = if preparations.is_empty() {
        None
    } else {
        Some(time_statistics(preparations)?)
    };
    let position_error = ErrorStatistics::from_values(&position_errors)?;
    let unregistered_position_error = ErrorStatistics::from_values(&unregistered_errors)?;
    let reached = log.cycles.iter().map(|c| c.arc_length).fold(0.0, f64::max);
    let registration_quality = registration_quality(
        &registration,
        path,
        reached / path.length(),
        position_error.rms,
        unregistered_position_error.rms,
    );
    Ok(RunMetrics {
        path_completed: log.completed,
        cycles: log.cycles.len(),
        position_error,
        unregistered_position_error,
        registration_quality,
        metric_floor,
        lateral_error: statistics_or_zero(&lateral_errors)?,
        tracking_angle: statistics_or_zero(&tracking_angles)?,
        angle_error: ErrorStatistics::from_values(&angle_errors)?,
        layer_height_error: statistics_or_zero(&height_errors)?,
        solve_time,
        preparation_time,
        max_violation: limit_violations(log, limits),
        converged_fraction: log.cycles.iter().filter(|c| c.converged).count() as f64
            / times.len().max(1) as f64,
        fallbacks: log.cycles.iter().filter(|c| c.fallback).count(),
        stop_reason: log.stop_reason,
        stopped_safely: log.stopped_safely,
        at_rest: log.at_rest,
        events: log.events.counts(),
        registration,
        registered_path: registered,
        position_errors,
        angle_errors,
        desired_normals,
    })
}

/// Mean, standard deviation, percentiles and maximum of `times` (µs), all zero when empty.
fn time_statistics(mut times: Vec<f64>) -> Result<SolveTimeStatistics, PpfcError> {
    if times.is_empty() {
        return Ok(SolveTimeStatistics {
            mean: 0.0,
            std: 0.0,
            p50: 0.0,
            p99: 0.0,
            max: 0.0,
        });
    }
    let stats = ErrorStatistics::from_values(&times)?;
    times.sort_by(f64::total_cmp);
    Ok(SolveTimeStatistics {
        mean: stats.mean,
        std: stats.std,
        p50: percentile(&times, 50.0)?,
        p99: percentile(&times, 99.0)?,
        max: stats.max,
    })
}

/// The statistics of `values`, all zero with `count` 0 when there are none (a run shorter
/// than its first second).
fn statistics_or_zero(values: &[f64]) -> Result<ErrorStatistics, PpfcError> {
    if values.is_empty() {
        return Ok(ErrorStatistics {
            count: 0,
            rms: 0.0,
            std: 0.0,
            max: 0.0,
            mean: 0.0,
        });
    }
    Ok(ErrorStatistics::from_values(values)?)
}

/// Segments on either side of the tracked one searched for the closest point (±10 mm of path at
/// the default 0.25 mm spacing).
const ASSOCIATION_WINDOW: usize = 40;

/// The closest point of the registered path to `p` among the segments within
/// [`ASSOCIATION_WINDOW`] of the segment the controller tracked. On a raster whose lines are
/// 1 mm apart, the unrestricted closest point can lie on the neighbouring line; the window keeps
/// each executed point associated with the part of the path it was printing.
pub(crate) fn nearest_on_window(
    path: &DesiredPath,
    p: &Vector3<f64>,
    tracked: usize,
) -> PolylineQuery {
    let last = path.segment_count() - 1;
    let first = tracked.saturating_sub(ASSOCIATION_WINDOW);
    let end = (tracked + ASSOCIATION_WINDOW).min(last);
    let mut best = PolylineQuery {
        distance: f64::INFINITY,
        segment: first,
        lambda: 0.0,
        closest: path.segment(first).start,
    };
    for k in first..=end {
        let segment = path.segment(k);
        let lambda = segment.abscissa(p).clamp(0.0, segment.length);
        let closest = segment.start + segment.direction * lambda;
        let distance = (p - closest).norm();
        if distance < best.distance {
            best = PolylineQuery {
                distance,
                segment: k,
                lambda,
                closest,
            };
        }
    }
    best
}

/// Judges a registration: the run must cover [`RegistrationQuality::MIN_COVERAGE`] of the path,
/// the transform must move no path point further than a calibration correction would
/// ([`RegistrationQuality::MAX_DISPLACEMENT`]; its rotation alone is reported, not judged: on a
/// small, nearly flat patch it is poorly determined and mostly cancelled by the translation),
/// and it must not increase the error it corrects.
fn registration_quality(
    registration: &Isometry3<f64>,
    path: &DesiredPath,
    coverage: f64,
    registered_rms: f64,
    unregistered_rms: f64,
) -> RegistrationQuality {
    let displacement = path
        .points()
        .iter()
        .map(|p| (registration.transform_point(&(*p).into()).coords - p).norm())
        .fold(0.0, f64::max);
    let rotation = registration.rotation.angle();
    let reason = if coverage < RegistrationQuality::MIN_COVERAGE {
        Some("the run covered less than half of the path")
    } else if displacement > RegistrationQuality::MAX_DISPLACEMENT {
        Some("the registration moved the path more than 10 mm")
    } else if registered_rms > unregistered_rms {
        Some("the registration increased the error")
    } else {
        None
    };
    RegistrationQuality {
        meaningful: reason.is_none(),
        reason,
        coverage,
        displacement,
        rotation,
    }
}

/// The larger of `a` and `b`, NaN if either is (`f64::max` would hide a NaN violation).
fn max_or_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

fn limit_violations(log: &ClosedLoopLog, limits: &JointLimits) -> LimitViolations {
    let n = log.dof;
    let mut worst = LimitViolations {
        joint_position: 0.0,
        joint_velocity: 0.0,
        joint_acceleration: 0.0,
        joint_jerk: 0.0,
        surface_penetration: log
            .cycles
            .iter()
            .map(|c| c.penetration)
            .fold(0.0, max_or_nan),
    };
    if n == 0 {
        return worst;
    }
    let command = |c: usize, j: usize| {
        if c == 0 {
            0.0
        } else {
            log.joint_commands[(c - 1) * n + j]
        }
    };
    for (c, (q, v)) in log
        .joint_positions
        .chunks(n)
        .zip(log.joint_commands.chunks(n))
        .enumerate()
    {
        for j in 0..n {
            let position = (limits.position_min[j] - q[j]).max(q[j] - limits.position_max[j]);
            worst.joint_position = max_or_nan(worst.joint_position, position);
            worst.joint_velocity =
                max_or_nan(worst.joint_velocity, v[j].abs() - limits.velocity_max[j]);
            let acceleration = (v[j] - command(c, j)) / log.dt;
            worst.joint_acceleration = max_or_nan(
                worst.joint_acceleration,
                acceleration.abs() - limits.acceleration_max[j],
            );
            let previous_acceleration = if c == 0 {
                0.0
            } else {
                (command(c, j) - command(c - 1, j)) / log.dt
            };
            let jerk = (acceleration - previous_acceleration) / log.dt;
            worst.joint_jerk = max_or_nan(worst.joint_jerk, jerk.abs() - limits.jerk_max[j]);
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use nalgebra::{Rotation3, Unit};

    use super::*;
    use crate::closed_loop::CycleRecord;

    /// An L-shaped path (two 10 mm legs, 0.25 mm spacing) whose normals twist 0.4 rad about the
    /// first leg and stay constant along the second.
    fn twisted_path() -> DesiredPath {
        let mut points = Vec::new();
        let mut normals = Vec::new();
        for k in 0..=40 {
            points.push(Vector3::new(0.25e-3 * k as f64, 0.0, 0.0));
            let twist = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.01 * k as f64);
            normals.push(twist * Vector3::z());
        }
        let last = *normals.last().unwrap();
        for k in 1..=40 {
            points.push(Vector3::new(10e-3, 0.25e-3 * k as f64, 0.0));
            normals.push(last);
        }
        DesiredPath::new(points, normals).unwrap()
    }

    #[test]
    fn angle_error_is_measured_against_the_interpolated_normal_at_the_tool() {
        let path = twisted_path();
        let tilt = 0.02;
        let mut log = ClosedLoopLog {
            dt: 0.01,
            dof: 1,
            completed: true,
            at_rest: true,
            ..ClosedLoopLog::default()
        };
        let mut tracked = 0;
        for c in 0..230 {
            // Along the path at 1/3 of a spacing per cycle, off the points.
            let s = (c as f64 + 0.5) * 0.25e-3 / 3.0;
            let p = if s < 10e-3 {
                Vector3::new(s, 0.0, 0.0)
            } else {
                Vector3::new(10e-3, s - 10e-3, 0.0)
            };
            let (k, lambda) = path.closest_segment(&p, tracked);
            tracked = k;
            let desired = path.segment(k).interpolated_normal(lambda);
            let side = Unit::new_normalize(path.segment(k).direction.cross(&desired));
            let axis = Rotation3::from_axis_angle(&side, tilt) * desired;
            log.cycles.push(CycleRecord {
                time: c as f64 * log.dt,
                tool_position: p,
                tool_axis: axis,
                true_position: p,
                true_layer_height: Some(0.8e-3),
                measured_layer_height: Some(0.8e-3),
                penetration: 0.0,
                lateral_distance: 0.0,
                implausible: false,
                tracked_segment: k,
                arc_length: s,
                solve_time_us: 10.0,
                outer_iterations: 1,
                iterations: 1,
                converged: true,
                fallback: false,
                normal_speed: 0.0,
                limited: false,
                braking: false,
                cycle_time_us: 20.0,
                preparation_time_us: 0.0,
            });
            log.joint_positions.push(0.0);
            log.joint_commands.push(0.0);
        }
        let limits = JointLimits {
            position_min: vec![-1.0],
            position_max: vec![1.0],
            velocity_max: vec![1.0],
            acceleration_max: vec![1.0],
            jerk_max: vec![1.0],
        };
        let floor = ErrorStatistics::from_values(&[0.0]).unwrap();
        let metrics = evaluate_run(&log, &path, &limits, 0.8e-3, floor).unwrap();
        assert!(
            (metrics.angle_error.rms - tilt).abs() < 1e-9,
            "{:?}",
            metrics.angle_error
        );
        assert!((metrics.angle_error.max - tilt).abs() < 1e-9);
        // Point-to-point ICP on points between the path's points: a fraction of the 0.25 mm spacing.
        assert!(
            metrics.position_error.rms < 5e-5,
            "{:?}",
            metrics.position_error
        );
        assert_eq!(metrics.layer_height_error.max, 0.0);
        assert!(metrics.path_completed && metrics.at_rest && !metrics.stopped_safely);
    }
}
