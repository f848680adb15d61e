//! The soak run: the scenario restarted until a number of control cycles has run, watching the
//! process's memory and the time per cycle for growth.

use serde::Serialize;

use crate::error::PpfcError;
use crate::metrics::LimitViolations;
use crate::scenario::{run_scenario, ScenarioConfig};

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
    /// Memory before the first run, after the first run, when half the cycles had run, and at
    /// the end (each taken between runs, after the previous run's log was dropped).
    pub memory: Vec<MemorySample>,
    /// Mean wall time per cycle over the first 10 % of the requested cycles (µs).
    pub first_tenth_cycle_time_us: f64,
    /// Mean wall time per cycle over the last 10 % of the requested cycles (µs).
    pub last_tenth_cycle_time_us: f64,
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
/// [`PpfcError::InvalidParameter`] for `cycles` = 0, then what [`run_scenario`] returns.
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
    let tenth = (cycles / 10).max(1);
    let mut first_time = 0.0;
    let mut last_time = 0.0;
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
        memory: Vec::new(),
        first_tenth_cycle_time_us: 0.0,
        last_tenth_cycle_time_us: 0.0,
        max_violation: LimitViolations {
            joint_position: 0.0,
            joint_velocity: 0.0,
            joint_acceleration: 0.0,
        },
        fallbacks: 0,
        all_commands_finite: true,
        wall_time_s: 0.0,
    };
    let mut sampled_middle = false;
    while report.cycles < cycles {
        let mut run = config.clone();
        let offset = report.runs as u64;
        run.plant.seed = config.plant.seed.wrapping_add(offset);
        run.sensor.seed = config.sensor.seed.wrapping_add(offset);
        run.run.max_duration = (cycles - report.cycles).max(MIN_RUN_CYCLES) as f64 * dt;
        {
            let outcome = run_scenario(&run, &mut |_| {})?;
            for (i, record) in outcome.log.cycles.iter().enumerate() {
                let index = report.cycles + i;
                if index < tenth {
                    first_time += record.cycle_time_us;
                } else if (cycles - tenth..cycles).contains(&index) {
                    last_time += record.cycle_time_us;
                }
            }
            let m = &outcome.metrics;
            report.cycles += outcome.log.cycles.len();
            report.runs += 1;
            report.completed_runs += usize::from(m.path_completed);
            report.stopped_safely_runs += usize::from(m.stopped_safely);
            report.fallbacks += m.fallbacks;
            let v = &mut report.max_violation;
            v.joint_position = v.joint_position.max(m.max_violation.joint_position);
            v.joint_velocity = v.joint_velocity.max(m.max_violation.joint_velocity);
            v.joint_acceleration = v.joint_acceleration.max(m.max_violation.joint_acceleration);
            report.all_commands_finite &= outcome.log.joint_commands.iter().all(|c| c.is_finite());
        }
        let sample = MemorySample {
            cycle: report.cycles,
            vm_rss_kib: resident_memory_kib(),
        };
        if report.runs == 1 {
            memory.push(sample);
        }
        if !sampled_middle && report.cycles >= cycles / 2 && report.cycles < cycles {
            sampled_middle = true;
            memory.push(sample);
        }
    }
    memory.push(MemorySample {
        cycle: report.cycles,
        vm_rss_kib: resident_memory_kib(),
    });
    report.memory = memory;
    report.first_tenth_cycle_time_us = first_time / tenth as f64;
    report.last_tenth_cycle_time_us = last_time / tenth as f64;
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
