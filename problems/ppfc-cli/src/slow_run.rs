//! Telling a user early that a run will be slow: the time per control cycle measured over the
//! first cycles, the whole run estimated from it, and the settings that set its cost.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use indicatif::ProgressBar;
use ppfc::ScenarioConfig;

/// A run estimated to take longer than this is warned about.
const SLOW_RUN: Duration = Duration::from_secs(120);

/// The first cycle taking longer than this is warned about while it runs.
const SLOW_FIRST_CYCLE: Duration = Duration::from_secs(5);

/// Cycles measured before the run's time is estimated (or 2 s, whichever comes first).
const MEASURED_CYCLES: usize = 20;

/// Watches the cycles of one run: [`SlowRunWatch::cycle_done`] after each cycle updates the
/// progress bar's message with the time per cycle and, once, warns when the run will take long;
/// a watcher thread warns when the first cycle alone takes more than 5 s.
pub struct SlowRunWatch {
    bar: ProgressBar,
    started: Instant,
    cycles: Arc<AtomicUsize>,
    finished: Arc<AtomicBool>,
    watcher: Option<JoinHandle<()>>,
    max_cycles: usize,
    settings: String,
    warned: bool,
}

impl SlowRunWatch {
    /// Starts watching a run of `config` shown on `bar`.
    pub fn start(bar: &ProgressBar, config: &ScenarioConfig) -> Self {
        let settings = cost_settings(config);
        let cycles = Arc::new(AtomicUsize::new(0));
        let finished = Arc::new(AtomicBool::new(false));
        let watcher = {
            let (bar, cycles, finished) = (bar.clone(), cycles.clone(), finished.clone());
            let settings = settings.clone();
            std::thread::spawn(move || {
                let started = Instant::now();
                while started.elapsed() < SLOW_FIRST_CYCLE {
                    if finished.load(Ordering::Relaxed) || cycles.load(Ordering::Relaxed) > 0 {
                        return;
                    }
                    std::thread::sleep(Duration::from_millis(50));
                }
                warn(
                    &bar,
                    format!(
                        "warning: the first control cycle has taken more than {} s and is still \
                     running; each cycle solves the OCP, whose cost grows with {settings}",
                        SLOW_FIRST_CYCLE.as_secs()
                    ),
                );
            })
        };
        bar.enable_steady_tick(Duration::from_millis(200));
        bar.set_message("cycle 1");
        Self {
            bar: bar.clone(),
            started: Instant::now(),
            cycles,
            finished,
            watcher: Some(watcher),
            max_cycles: config.max_cycles(),
            settings,
            warned: false,
        }
    }

    /// One more cycle is done, `fraction` of the path printed.
    pub fn cycle_done(&mut self, fraction: f64) {
        let cycles = self.cycles.fetch_add(1, Ordering::Relaxed) + 1;
        let elapsed = self.started.elapsed();
        let per_cycle = elapsed.as_secs_f64() / cycles as f64;
        if cycles % 16 == 1 || per_cycle > 0.05 {
            self.bar.set_message(format!(
                "cycle {cycles}, {:.1} ms per cycle",
                per_cycle * 1e3
            ));
        }
        if self.warned {
            return;
        }
        if let Some(estimate) = slow_estimate(elapsed, cycles, fraction, self.max_cycles) {
            self.warned = true;
            warn(
                &self.bar,
                format!(
                "warning: {:.1} ms per control cycle over the first {cycles} cycles: the run may \
                 take {} (at most {} cycles); each cycle's cost grows with {}",
                per_cycle * 1e3,
                duration_text(estimate),
                self.max_cycles,
                self.settings
            ),
            );
        }
    }
}

impl Drop for SlowRunWatch {
    fn drop(&mut self) {
        self.finished.store(true, Ordering::Relaxed);
        if let Some(watcher) = self.watcher.take() {
            watcher.join().ok();
        }
    }
}

/// The run's estimated wall time (s) when it exceeds [`SLOW_RUN`], once [`MEASURED_CYCLES`]
/// cycles (or 2 s) are measured: `cycles` cycles took `elapsed` and printed `fraction` of the
/// path. The path's share gives the run's length once some of it is printed; before that (or
/// when the tool does not move), the cycle cap `max_cycles` bounds it.
fn slow_estimate(
    elapsed: Duration,
    cycles: usize,
    fraction: f64,
    max_cycles: usize,
) -> Option<f64> {
    let measured = cycles >= MEASURED_CYCLES || elapsed >= Duration::from_secs(2);
    if !measured || cycles == 0 {
        return None;
    }
    let seconds = elapsed.as_secs_f64();
    let by_path = (fraction > 0.01).then(|| seconds / fraction);
    let by_cap = seconds / cycles as f64 * max_cycles as f64;
    let estimate = by_path.map_or(by_cap, |t| t.min(by_cap));
    (estimate > SLOW_RUN.as_secs_f64()).then_some(estimate)
}

/// Prints `text` above the progress bar, or on stderr when the bar is not drawn (no terminal,
/// `--quiet`): a warning is not progress.
fn warn(bar: &ProgressBar, text: String) {
    if bar.is_hidden() {
        eprintln!("{text}");
    } else {
        bar.println(text);
    }
}

/// The settings that set a cycle's cost, with their values.
fn cost_settings(config: &ScenarioConfig) -> String {
    let tilt = config
        .controller
        .tilt_cone_deg
        .map_or_else(String::new, |deg| {
            format!(", [controller] tilt_cone_deg = {deg}")
        });
    format!(
        "[controller] horizon = {}{tilt}, [solver] name = \"{}\", max_iterations = {} and \
         max_outer_iterations = {} (lower them for a faster run), and the run's length with \
         [controller] dt = {} s",
        config.controller.horizon,
        config.solver.name,
        config.solver.max_iterations,
        config.solver.max_outer_iterations,
        config.controller.dt
    )
}

/// `seconds` as minutes or hours.
fn duration_text(seconds: f64) -> String {
    if seconds >= 3600.0 {
        format!("about {:.1} h", seconds / 3600.0)
    } else {
        format!("about {:.0} min", (seconds / 60.0).ceil())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slow_run_is_estimated_after_the_first_cycles_and_a_fast_one_is_not() {
        let ms = Duration::from_millis;
        // The default run: 80 µs per cycle, 21,582 cycles.
        assert_eq!(slow_estimate(ms(2), 25, 0.001, 40_000), None);
        // Too few cycles measured yet.
        assert_eq!(slow_estimate(ms(500), 3, 0.0, 400), None);
        // `horizon = 200, dt = 1`: 29 s per cycle, 400 cycles at most: hours.
        let estimate = slow_estimate(Duration::from_secs(29), 1, 0.0, 400).unwrap();
        assert!((estimate - 29.0 * 400.0).abs() < 1e-6);
        assert_eq!(duration_text(estimate), "about 3.2 h");
        // 10 % of the path in 30 s: 5 min, below the cycle cap's bound.
        let estimate = slow_estimate(Duration::from_secs(30), 2_000, 0.1, 40_000).unwrap();
        assert!((estimate - 300.0).abs() < 1e-6);
        assert_eq!(duration_text(estimate), "about 5 min");
    }
}
