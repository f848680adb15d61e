//! Printing and writing the results of a run: Table I, a Table II-style table, `summary.json`
//! and the per-cycle and event CSV logs.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use crate::closed_loop::ClosedLoopLog;
use crate::metrics::{LimitViolations, SolveTimeStatistics};
use crate::robot_chain::RobotChain;
use crate::run_outcome::RunOutcome;
use crate::{LayerHeightController, PpfcParameters, ScenarioConfig, ScenarioOutcome};
use ppfc_control::StopReason;

/// The paper's Table II and solve-time figures (real robot, i7-7820HQ).
pub mod paper {
    /// Positioning error RMS (mm).
    pub const POSITION_RMS_MM: f64 = 0.266;
    /// Positioning error standard deviation (mm).
    pub const POSITION_STD_MM: f64 = 0.114;
    /// Angular error RMS (deg).
    pub const ANGLE_RMS_DEG: f64 = 0.595;
    /// Angular error standard deviation (deg).
    pub const ANGLE_STD_DEG: f64 = 0.308;
    /// Mean solve time (µs).
    pub const SOLVE_MEAN_US: f64 = 1050.0;
    /// Solve time standard deviation (µs).
    pub const SOLVE_STD_US: f64 = 1060.0;
}

/// RMS, standard deviation and maximum in display units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RmsStdMax {
    /// Root mean square.
    pub rms: f64,
    /// Standard deviation.
    pub std: f64,
    /// Maximum.
    pub max: f64,
}

/// RMS and maximum in display units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RmsMax {
    /// Root mean square.
    pub rms: f64,
    /// Maximum.
    pub max: f64,
}

/// The registration's quality in `summary.json` (see [`crate::RegistrationQuality`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegistrationSummary {
    /// Whether the registered error can be read as a tracking error.
    pub meaningful: bool,
    /// Why it cannot (`null` when it can).
    pub reason: Option<&'static str>,
    /// Fraction of the path's arc length the run reached (0–1).
    pub coverage: f64,
    /// Largest displacement of a path point by the registration (mm).
    pub displacement_mm: f64,
    /// Rotation of the registration (deg).
    pub rotation_deg: f64,
}

/// The content of `summary.json` (units in the field names).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Whether the end of the path was reached.
    pub path_completed: bool,
    /// Control cycles run.
    pub cycles: usize,
    /// Solver name.
    pub solver: String,
    /// Prediction horizon.
    pub horizon: usize,
    /// Positioning error against the registered desired path (mm).
    pub position_error_mm: RmsStdMax,
    /// Distance to the desired path as given to the controller, without registration (mm).
    pub unregistered_position_error_mm: RmsStdMax,
    /// Whether the registration behind `position_error_mm` can be read as a tracking error.
    pub registration: RegistrationSummary,
    /// Angular error (deg).
    pub angle_error_deg: RmsStdMax,
    /// The floor of `position_error_mm`: the same registered error for an ideal tracker of the
    /// same desired path on the same surface with the same calibration error (mm).
    pub metric_floor_mm: RmsStdMax,
    /// The controller's own lateral error: the true nozzle's distance to the plane Π_k of the
    /// segment it tracked, unregistered, after the first second (mm).
    pub lateral_error_mm: RmsStdMax,
    /// The controller's own orientation error: the angle between n and n_d,t of (7),
    /// unregistered, after the first second (deg).
    pub tracking_angle_deg: RmsStdMax,
    /// Layer-height error after the first second (mm).
    pub layer_height_error_mm: RmsMax,
    /// Solve times (µs); with real-time iterations, the feedback phase's.
    pub solve_time_us: SolveTimeStatistics,
    /// With real-time iterations (`[solver] name = "rti"`), the preparation phase's times, run
    /// after each command was sent (µs); `null` otherwise.
    pub preparation_time_us: Option<SolveTimeStatistics>,
    /// Limit violations (rad, rad/s, rad/s², rad/s³, m of penetration into the skin; 0 within
    /// limits).
    pub max_violation: LimitViolations,
    /// Fraction of cycles whose solve converged.
    pub converged_fraction: f64,
    /// Cycles that fell back to the shifted previous solution.
    pub fallbacks: usize,
    /// How the run ended, in one word.
    pub outcome: RunOutcome,
    /// Why the stop rule stopped the run (`null` when it never fired).
    pub stop_reason: Option<StopReason>,
    /// What `stop_reason` means for this run and what to change (`null` with it).
    pub stop_explanation: Option<String>,
    /// Whether the controlled stop after the stop rule brought the robot to rest (`null` when
    /// the stop rule never fired: no controlled stop was needed).
    pub stopped_safely: Option<bool>,
    /// Whether the robot was at rest when the run ended (also after a completed path).
    pub at_rest: bool,
    /// Event name → count: solver fallbacks and time limits, limit-stage scaling and clamping,
    /// sensor dropouts, rejected outliers, surface shifts, controlled stops.
    pub events: BTreeMap<&'static str, usize>,
    /// The robot's chain (URDF, base and tip link, joints) and how its links were chosen;
    /// `null` unless the caller records it ([`Summary::with_robot`]; `simulate` does).
    pub robot: Option<RobotChain>,
    /// Where the robot's acceleration and jerk limits came from (URDF, a known robot's
    /// published table, the `[robot]` defaults), one line per table.
    pub rate_limit_sources: String,
    /// Iteration caps of each solve: inner iterations per Algorithm 2 pass, and passes.
    pub iteration_budget: IterationBudget,
    /// The wall-clock budget of one solve (ms), the real-time option; `null` (the default) when
    /// the solves were bounded by the iteration budget only, so the run is deterministic.
    pub time_limit_ms: Option<f64>,
    /// Wall time of the whole run (s).
    pub wall_time_s: f64,
    /// The tool-tilt cone of the OCP (`[controller] tilt_cone_deg`) and whether the executed
    /// tool axis stayed within it; `null` when the cone is off.
    pub tilt_cone: Option<TiltCone>,
}

/// The tool-tilt cone of a run: its half-angle and the largest angle between the executed tool
/// axis and the desired normal (Table II's angular error), in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TiltCone {
    /// α_max (degrees).
    pub limit_deg: f64,
    /// The largest angle between the measured tool axis and the desired normal n_{d,t} at the
    /// measured position over the run (degrees).
    pub max_tilt_deg: f64,
    /// Whether `max_tilt_deg ≤ limit_deg`.
    pub within: bool,
}

/// The iteration caps that bound every solve of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct IterationBudget {
    /// Inner solver iterations per Algorithm 2 pass (`[solver] max_iterations`).
    pub max_iterations: usize,
    /// Algorithm 2 passes per solve (`[solver] max_outer_iterations`).
    pub max_outer_iterations: usize,
}

impl Summary {
    /// Builds the summary of `outcome`, a run of `config`.
    pub fn new(outcome: &ScenarioOutcome, config: &ScenarioConfig) -> Self {
        let metrics = &outcome.metrics;
        let to = |s: &crate::experiment::ErrorStatistics, k: f64| RmsStdMax {
            rms: s.rms * k,
            std: s.std * k,
            max: s.max * k,
        };
        Self {
            path_completed: metrics.path_completed,
            cycles: metrics.cycles,
            solver: outcome.solver.clone(),
            horizon: config.controller.horizon,
            position_error_mm: to(&metrics.position_error, 1e3),
            unregistered_position_error_mm: to(&metrics.unregistered_position_error, 1e3),
            registration: RegistrationSummary {
                meaningful: metrics.registration_quality.meaningful,
                reason: metrics.registration_quality.reason,
                coverage: metrics.registration_quality.coverage,
                displacement_mm: metrics.registration_quality.displacement * 1e3,
                rotation_deg: metrics.registration_quality.rotation.to_degrees(),
            },
            angle_error_deg: to(&metrics.angle_error, 180.0 / std::f64::consts::PI),
            metric_floor_mm: to(&metrics.metric_floor, 1e3),
            lateral_error_mm: to(&metrics.lateral_error, 1e3),
            tracking_angle_deg: to(&metrics.tracking_angle, 180.0 / std::f64::consts::PI),
            layer_height_error_mm: RmsMax {
                rms: metrics.layer_height_error.rms * 1e3,
                max: metrics.layer_height_error.max * 1e3,
            },
            solve_time_us: metrics.solve_time,
            preparation_time_us: metrics.preparation_time,
            max_violation: LimitViolations {
                joint_position: excess(metrics.max_violation.joint_position),
                joint_velocity: excess(metrics.max_violation.joint_velocity),
                joint_acceleration: excess(metrics.max_violation.joint_acceleration),
                joint_jerk: excess(metrics.max_violation.joint_jerk),
                surface_penetration: excess(metrics.max_violation.surface_penetration),
            },
            converged_fraction: metrics.converged_fraction,
            fallbacks: metrics.fallbacks,
            outcome: RunOutcome::of(metrics),
            stop_reason: metrics.stop_reason,
            stop_explanation: metrics
                .stop_reason
                .map(|r| r.explanation(&config.controller)),
            stopped_safely: metrics.stop_reason.map(|_| metrics.stopped_safely),
            at_rest: metrics.at_rest,
            events: metrics.events.clone(),
            robot: None,
            rate_limit_sources: outcome.rate_limit_sources.clone(),
            iteration_budget: IterationBudget {
                max_iterations: config.solver.max_iterations,
                max_outer_iterations: config.solver.max_outer_iterations,
            },
            time_limit_ms: config.solver.time_limit_ms,
            wall_time_s: outcome.wall_time,
            tilt_cone: config.controller.tilt_cone_deg.map(|limit_deg| {
                let max_tilt_deg = metrics.angle_error.max.to_degrees();
                TiltCone {
                    limit_deg,
                    max_tilt_deg,
                    within: max_tilt_deg <= limit_deg,
                }
            }),
        }
    }

    /// The same summary recording the robot chain the run drove.
    pub fn with_robot(mut self, robot: RobotChain) -> Self {
        self.robot = Some(robot);
        self
    }
}

/// A violation for the summary: 0 within the limit, NaN kept (it would be `null` in JSON, never
/// shown as 0).
fn excess(value: f64) -> f64 {
    if value.is_nan() {
        value
    } else {
        value.max(0.0)
    }
}

/// Table I: the controller parameters used, in the paper's notation.
pub fn table_one(parameters: &PpfcParameters, layer_height: &LayerHeightController) -> String {
    let mut out = String::from("Table I — control parameters\n");
    let rows = [
        (
            "h_p",
            format!("{}", parameters.horizon),
            "ṗ_d",
            format!("{:.1e} m/s", parameters.desired_speed),
        ),
        (
            "∆t",
            format!("{:.1} ms", parameters.dt * 1e3),
            "k_lh",
            format!("{:.1} 1/s", layer_height.gain),
        ),
        (
            "k_u",
            format!("{:.1e}", parameters.k_u),
            "k_d",
            format!("{:.1e}", parameters.k_d),
        ),
        (
            "k_a",
            format!("{:.1e}", parameters.k_a),
            "k_v",
            format!("{:.1e}", parameters.k_v),
        ),
        (
            "k_q̇",
            format!("{:.1}", parameters.k_qdot),
            "k_du",
            format!("{:.1}", parameters.k_du),
        ),
    ];
    for (a, va, b, vb) in rows {
        let _ = writeln!(out, "  {a:<5} {va:>12}    {b:<5} {vb:>12}");
    }
    if parameters.terminal_weight != 1.0 {
        let _ = writeln!(
            out,
            "  w_N   {:>12}    (terminal weight on the last step's path terms, not in the paper)",
            format!("{:.1}", parameters.terminal_weight)
        );
    }
    out
}

/// A Table II-style comparison of this run with the paper.
pub fn table_two(summary: &Summary) -> String {
    let mut out =
        String::from("Table II — errors and solve times (simulation vs. the paper's robot)\n");
    let _ = writeln!(out, "  {:<36} {:>14} {:>14}", "", "this run", "paper");
    let rows = [
        (
            "positioning error RMS (mm)",
            summary.position_error_mm.rms,
            Some(paper::POSITION_RMS_MM),
        ),
        (
            "positioning error std (mm)",
            summary.position_error_mm.std,
            Some(paper::POSITION_STD_MM),
        ),
        (
            "positioning error max (mm)",
            summary.position_error_mm.max,
            None,
        ),
        (
            "ICP floor, ideal tracker RMS (mm)",
            summary.metric_floor_mm.rms,
            None,
        ),
        (
            "ICP floor, ideal tracker max (mm)",
            summary.metric_floor_mm.max,
            None,
        ),
        (
            "lateral error RMS (mm, t>1 s)",
            summary.lateral_error_mm.rms,
            None,
        ),
        (
            "lateral error max (mm, t>1 s)",
            summary.lateral_error_mm.max,
            None,
        ),
        (
            "distance to the given path RMS (mm)",
            summary.unregistered_position_error_mm.rms,
            None,
        ),
        (
            "distance to the given path max (mm)",
            summary.unregistered_position_error_mm.max,
            None,
        ),
        (
            "angular error RMS (deg)",
            summary.angle_error_deg.rms,
            Some(paper::ANGLE_RMS_DEG),
        ),
        (
            "angular error std (deg)",
            summary.angle_error_deg.std,
            Some(paper::ANGLE_STD_DEG),
        ),
        ("angular error max (deg)", summary.angle_error_deg.max, None),
        (
            "angle to n_d,t RMS (deg, t>1 s)",
            summary.tracking_angle_deg.rms,
            None,
        ),
        (
            "layer height error RMS (mm, t>1 s)",
            summary.layer_height_error_mm.rms,
            None,
        ),
        (
            "layer height error max (mm, t>1 s)",
            summary.layer_height_error_mm.max,
            None,
        ),
        (
            "solve time mean (µs)",
            summary.solve_time_us.mean,
            Some(paper::SOLVE_MEAN_US),
        ),
        (
            "solve time std (µs)",
            summary.solve_time_us.std,
            Some(paper::SOLVE_STD_US),
        ),
        ("solve time p50 (µs)", summary.solve_time_us.p50, None),
        ("solve time p99 (µs)", summary.solve_time_us.p99, None),
        ("solve time max (µs)", summary.solve_time_us.max, None),
    ];
    let preparation = summary.preparation_time_us.map(|p| {
        [
            ("  preparation mean (µs, RTI)", p.mean, None),
            ("  preparation p99 (µs, RTI)", p.p99, None),
            ("  preparation max (µs, RTI)", p.max, None),
        ]
    });
    let rows = rows.into_iter().chain(preparation.into_iter().flatten());
    for (name, ours, theirs) in rows {
        let theirs = theirs.map_or_else(|| "—".to_owned(), |v| format!("{v:.3}"));
        let _ = writeln!(out, "  {name:<36} {ours:>14.3} {theirs:>14}");
    }
    let _ = writeln!(
        out,
        "  outcome: {}, path completed: {}, at rest at the end: {}, cycles: {}, fallbacks: {}",
        summary.outcome.name(),
        summary.path_completed,
        summary.at_rest,
        summary.cycles,
        summary.fallbacks
    );
    if summary.preparation_time_us.is_some() {
        let _ = writeln!(
            out,
            "  real-time iterations: one Gauss-Newton iteration per cycle (\"converged\" when its step is within the tolerance); solve time is the feedback phase"
        );
    }
    let _ = writeln!(
        out,
        "  solves converged: {} %, cut short by the time limit: {} ({})",
        percent_floor(summary.converged_fraction),
        summary
            .events
            .get("solver_time_limit")
            .copied()
            .unwrap_or(0),
        summary.time_limit_ms.map_or_else(
            || "none: the run is deterministic".to_owned(),
            |ms| format!("{ms} ms per solve")
        )
    );
    if let Some(cone) = summary.tilt_cone {
        let _ = writeln!(
            out,
            "  tool-tilt cone {:.3}°: largest tilt {:.3}°, {}",
            cone.limit_deg,
            cone.max_tilt_deg,
            if cone.within { "within" } else { "EXCEEDED" }
        );
    }
    if let Some(reason) = summary.stop_reason {
        let _ = writeln!(
            out,
            "  controlled stop: {}, at rest: {}",
            reason.name(),
            summary.stopped_safely == Some(true)
        );
    }
    if let Some(explanation) = &summary.stop_explanation {
        let _ = writeln!(out, "  why: {explanation}");
    }
    if let Some(reason) = summary.registration.reason {
        let _ = writeln!(
            out,
            "  the registered positioning error is not a tracking error: {reason} (the distance to the given path is)"
        );
    }
    let v = &summary.max_violation;
    let _ = writeln!(
        out,
        "  max limit violation: position {:.2e} rad, velocity {:.2e} rad/s, acceleration {:.2e} rad/s², jerk {:.2e} rad/s³, penetration {:.2e} m",
        v.joint_position, v.joint_velocity, v.joint_acceleration, v.joint_jerk, v.surface_penetration
    );
    out
}

/// `fraction` as a percentage with two decimals, rounded down, so that anything short of all
/// reads below 100 (0.99954 → "99.95", never "100.00").
fn percent_floor(fraction: f64) -> String {
    format!("{:.2}", (fraction * 1e4).floor() / 1e2)
}

/// The per-cycle log as CSV (SI units; a header names every column).
pub fn log_csv(log: &ClosedLoopLog) -> String {
    let mut out = String::from(
        "time_s,x_m,y_m,z_m,nx,ny,nz,true_x_m,true_y_m,true_z_m,true_layer_height_m,measured_layer_height_m,segment,arc_length_m,solve_time_us,outer_iterations,iterations,converged,fallback,normal_speed_m_s,limited,braking,cycle_time_us,lateral_distance_m,penetration_m,implausible,preparation_time_us",
    );
    for j in 0..log.dof {
        let _ = write!(out, ",q{j}_rad");
    }
    for j in 0..log.dof {
        let _ = write!(out, ",qdot_cmd{j}_rad_s");
    }
    out.push('\n');
    let optional = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.9e}"));
    for (c, r) in log.cycles.iter().enumerate() {
        let _ = write!(
            out,
            "{:.4},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{},{},{},{:.9e},{:.2},{},{},{},{},{:.6e},{},{},{:.2},{:.9e},{:.9e},{},{:.2}",
            r.time,
            r.tool_position.x,
            r.tool_position.y,
            r.tool_position.z,
            r.tool_axis.x,
            r.tool_axis.y,
            r.tool_axis.z,
            r.true_position.x,
            r.true_position.y,
            r.true_position.z,
            optional(r.true_layer_height),
            optional(r.measured_layer_height),
            r.tracked_segment,
            r.arc_length,
            r.solve_time_us,
            r.outer_iterations,
            r.iterations,
            r.converged,
            r.fallback,
            r.normal_speed,
            r.limited,
            r.braking,
            r.cycle_time_us,
            r.lateral_distance,
            r.penetration,
            r.implausible,
            r.preparation_time_us
        );
        for v in &log.joint_positions[c * log.dof..(c + 1) * log.dof] {
            let _ = write!(out, ",{v:.9e}");
        }
        for v in &log.joint_commands[c * log.dof..(c + 1) * log.dof] {
            let _ = write!(out, ",{v:.9e}");
        }
        out.push('\n');
    }
    out
}

/// The first events of each kind (see [`crate::EventLog`]) as CSV: cycle, time, event, detail.
pub fn events_csv(log: &ClosedLoopLog) -> String {
    let mut out = String::from("cycle,time_s,event,detail\n");
    for e in log.events.first() {
        let _ = writeln!(
            out,
            "{},{:.4},{},{}",
            e.cycle,
            e.time,
            e.kind.name(),
            e.detail
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::percent_floor;

    #[test]
    fn a_fraction_short_of_one_never_prints_as_a_hundred_percent() {
        assert_eq!(percent_floor(0.99954), "99.95");
        assert_eq!(percent_floor(0.999_999), "99.99");
        assert_eq!(percent_floor(1.0), "100.00");
        assert_eq!(percent_floor(0.0), "0.00");
    }
}
