//! The soak run: the scenario restarted until a number of control cycles has run, watching the
//! process's memory and the time per cycle for growth. Every run reuses one log's allocation, so
//! memory that grows from run to run is a leak, not the log.

use serde::Serialize;

use crate::closed_loop::ClosedLoopLog;
use crate::metrics::LimitViolations;
use crate::scenario::{run_scenario_reusing, ScenarioConfig};
use ppfc_ocp::PpfcError;

/// Shortest run of a soak (cycles): a last run cut shorter would leave too few points for the
/// metrics' registration.
const MIN_RUN_CYCLES: usize = 200;

/// Resident memory (kB) at one point of a soak run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MemorySample {
    /// Control cycles run when the sample was taken.
    pub cycle: usize,
    /// VmRSS from `/proc/self/status` (kB); `None` where it is not available.
    pub vm_rss_kib: Option<u64>,
}

/// Wall time per cycle of one run of a soak.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunTiming {
    /// Cycles of the run.
    pub cycles: usize,
    /// Mean wall time per cycle over the run's first `compared_cycles` cycles (µs).
    pub mean_cycle_time_us: f64,
    /// Mean wall time per cycle of the first run over its first `compared_cycles` cycles (the
    /// same stretch of the path; µs), to compare with `mean_cycle_time_us`.
    pub first_run_same_cycles_us: f64,
    /// Cycles compared: the shorter of this run and the first.
    pub compared_cycles: usize,
}

/// What a soak run measured (`soak.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SoakReport {
    /// Control cycles requested.
    pub requested_cycles: usize,
    /// Control cycles run (a run cut by the budget ends with a controlled stop, whose braking
    /// cycles are counted too).
    pub cycles: usize,
    /// Scenario runs (restarts of the path).
    pub runs: usize,
    /// Runs that completed the path.
    pub completed_runs: usize,
    /// Runs that ended with a controlled stop at rest.
    pub stopped_safely_runs: usize,
    /// Runs that ended with the robot at rest (completed or stopped).
    pub at_rest_runs: usize,
    /// Memory before the first run and after every run (the reused log still held).
    pub memory: Vec<MemorySample>,
    /// Growth of resident memory from the end of the first run to the end of the soak (kB);
    /// `None` where memory cannot be read or only one run was made.
    pub memory_growth_after_first_run_kib: Option<i64>,
    /// Time per cycle of every run, each beside the first run's over the same cycles.
    pub run_timings: Vec<RunTiming>,
    /// Worst limit violation over every run (0 within limits).
    pub max_violation: LimitViolations,
    /// Fallbacks over every run.
    pub fallbacks: usize,
    /// Whether every command of every run was finite.
    pub all_commands_finite: bool,
    /// Wall time of the soak (s).
    pub wall_time_s: f64,
}

/// VmRSS of this process (kB) from `/proc/self/status`; `None` where it cannot be read.
pub fn resident_memory_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|line| line.strip_prefix("VmRSS:"))
        .and_then(|rest| rest.trim().trim_end_matches("kB").trim().parse().ok())
}

/// Runs `config` again and again (run i with every seed offset by i) until `cycles` control
/// cycles have run, the last run cut short by `[run] max_duration` (to no fewer than 200 cycles,
/// so slightly more cycles than requested may run).
///
/// # Errors
/// [`PpfcError::InvalidParameter`] for `cycles` = 0, then what [`run_scenario_reusing`]
/// returns.
pub fn run_soak(config: &ScenarioConfig, cycles: usize) -> Result<SoakReport, PpfcError> {
    if cycles == 0 {
        return Err(PpfcError::InvalidParameter {
            field: "cycles",
            reason: "must be at least 1".into(),
        });
    }
    config.validate()?;
    let started = std::time::Instant::now();
    let dt = config.controller.dt;
    let mut first_run_prefix_us: Vec<f64> = Vec::new();
    let mut memory = vec![MemorySample {
        cycle: 0,
        vm_rss_kib: resident_memory_kib(),
    }];
    let mut report = SoakReport {
        requested_cycles: cycles,
        cycles: 0,
        runs: 0,
        completed_runs: 0,
        stopped_safely_runs: 0,
        at_rest_runs: 0,
        memory: Vec::new(),
        memory_growth_after_first_run_kib: None,
        run_timings: Vec::new(),
        max_violation: LimitViolations {
            joint_position: 0.0,
            joint_velocity: 0.0,
            joint_acceleration: 0.0,
            joint_jerk: 0.0,
            surface_penetration: 0.0,
        },
        fallbacks: 0,
        all_commands_finite: true,
        wall_time_s: 0.0,
    };
    let mut log = ClosedLoopLog::default();
    while report.cycles < cycles {
        let mut run = config.clone();
        let offset = report.runs as u64;
        run.plant.seed = config.plant.seed.wrapping_add(offset);
        run.sensor.seed = config.sensor.seed.wrapping_add(offset);
        run.run.max_duration = (cycles - report.cycles).max(MIN_RUN_CYCLES) as f64 * dt;
        {
            let outcome = run_scenario_reusing(&run, &mut |_| {}, log)?;
            let times = outcome.log.cycles.iter().map(|record| record.cycle_time_us);
            if report.runs == 0 {
                first_run_prefix_us = times
                    .clone()
                    .scan(0.0, |sum, t| {
                        *sum += t;
                        Some(*sum)
                    })
                    .collect();
            }
            let run_cycles = outcome.log.cycles.len();
            let common = run_cycles.min(first_run_prefix_us.len());
            let mean_over_common = |sum: f64| sum / common.max(1) as f64;
            report.run_timings.push(RunTiming {
                cycles: run_cycles,
                mean_cycle_time_us: mean_over_common(times.take(common).sum()),
                first_run_same_cycles_us: common
                    .checked_sub(1)
                    .map_or(0.0, |last| mean_over_common(first_run_prefix_us[last])),
                compared_cycles: common,
            });
            let m = &outcome.metrics;
            report.cycles += outcome.log.cycles.len();
            report.runs += 1;
            report.completed_runs += usize::from(m.path_completed);
            report.stopped_safely_runs += usize::from(m.stopped_safely);
            report.at_rest_runs += usize::from(m.at_rest);
            report.fallbacks += m.fallbacks;
            let v = &mut report.max_violation;
            v.joint_position = v.joint_position.max(m.max_violation.joint_position);
            v.joint_velocity = v.joint_velocity.max(m.max_violation.joint_velocity);
            v.joint_acceleration = v.joint_acceleration.max(m.max_violation.joint_acceleration);
            v.joint_jerk = v.joint_jerk.max(m.max_violation.joint_jerk);
            v.surface_penetration = v
                .surface_penetration
                .max(m.max_violation.surface_penetration);
            report.all_commands_finite &= outcome.log.joint_commands.iter().all(|c| c.is_finite());
            log = outcome.log;
        }
        memory.push(MemorySample {
            cycle: report.cycles,
            vm_rss_kib: resident_memory_kib(),
        });
    }
    if let ([_, first, .., last], true) = (&memory[..], report.runs > 1) {
        report.memory_growth_after_first_run_kib = first
            .vm_rss_kib
            .zip(last.vm_rss_kib)
            .map(|(first, last)| last as i64 - first as i64);
    }
    report.memory = memory;
    report.wall_time_s = started.elapsed().as_secs_f64();
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resident_memory_is_read_on_linux() {
        if cfg!(target_os = "linux") {
            assert!(resident_memory_kib().is_some_and(|kib| kib > 0));
        }
    }
}
