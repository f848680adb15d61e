//! `ppfc`: the simulated bioprinting experiment of Section V (the default command) and friends.

// The doc comments of the argument structs are the `--help` text, where `[surface] axis_origin`
// names a TOML section and key, not a Rust item.
#![allow(rustdoc::broken_intra_doc_links)]

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use ppfc::cli_values::{integer_in, seed};
use ppfc::{
    events_csv, log_csv, run_scenario, run_soak, table_one, table_two, write_plots, PlotSeries,
    PpfcParameters, RobotChain, ScenarioConfig, Summary,
};

mod slow_run;

use slow_run::SlowRunWatch;

/// Most control cycles of a soak: about 14 h at 50 µs per cycle.
const MAX_SOAK_CYCLES: usize = 1_000_000_000;

/// The decoupled predictive path following controller (PPFC), in simulation.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the simulated bioprinting experiment (the default).
    Simulate(SimulateArgs),
    /// Restart the scenario until N control cycles have run; report memory and time per cycle.
    Soak(SoakArgs),
    /// Compare solvers × horizons × analytic/finite-difference gradients on recorded states.
    Bench(mpc_benches::bench::BenchOptions),
}

#[derive(Debug, clap::Args)]
struct SoakArgs {
    /// Control cycles to run in total (1 to 10⁹).
    #[arg(long, default_value_t = 100_000, allow_negative_numbers = true,
          value_parser = integer_in("cycle count", 1, MAX_SOAK_CYCLES))]
    cycles: usize,
    /// A TOML scenario (default: the default raster).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Where to write soak.json (also printed to stdout).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Default, clap::Args)]
struct SimulateArgs {
    /// A TOML scenario (every scenario, controller and solver parameter).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Print the scenario (defaults, or the loaded config with overrides) as TOML and exit.
    #[arg(long)]
    print_config: bool,
    /// A URDF to use instead of the embedded Panda (any serial arm of 6 to 32 movable joints;
    /// the print head is attached along the tip link's z axis). The chain runs from
    /// --base-link to --tip-link; a link not given is found: the Panda's panda_link0 →
    /// panda_link8 if the URDF has them, otherwise the root of the URDF tree and the one leaf
    /// that ends its chain of movable joints (an error lists the candidate leaves when there
    /// are several). The chosen chain is printed and recorded in summary.json. The default
    /// surface sits where the Panda reaches it (first point near (0.44, −0.02, 0.24) m in the
    /// base frame, tool axis down): for an arm that does not reach it there, move it with
    /// [surface] axis_origin in a --config file.
    #[arg(long, verbatim_doc_comment)]
    robot: Option<PathBuf>,
    /// The base link of --robot's chain (overrides [robot] base_link).
    #[arg(long, requires = "robot")]
    base_link: Option<String>,
    /// The tip link of --robot's chain, where the print head is attached (overrides [robot]
    /// tip_link).
    #[arg(long, requires = "robot")]
    tip_link: Option<String>,
    /// A path CSV (x,y,z,nx,ny,nz per line, m, base frame) instead of the generated raster.
    #[arg(long)]
    path: Option<PathBuf>,
    /// Solver name: pg-sqp, clarabel-sqp or rti (real-time iterations around pg-sqp).
    #[arg(long)]
    solver: Option<String>,
    /// Prediction horizon h_p (1 to 200 steps).
    #[arg(long, allow_negative_numbers = true,
          value_parser = integer_in("horizon", 1, PpfcParameters::MAX_HORIZON))]
    horizon: Option<usize>,
    /// Seed of every random draw (noise, dropouts, calibration error).
    #[arg(long, allow_negative_numbers = true, value_parser = seed)]
    seed: Option<u64>,
    /// Output directory.
    #[arg(long, default_value = "ppfc-out")]
    out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Checks before any work that `out` can take the output files: an existing path must be a
/// directory, a missing one is created.
fn prepare_out(flag: &str, out: &Path) -> Result<(), String> {
    if out.exists() && !out.is_dir() {
        return Err(format!(
            "{flag} {}: exists and is not a directory: give a directory (existing, or one to create)",
            out.display()
        ));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| format!("{flag} {}: cannot create the directory: {e}", out.display()))
}

/// The scenario of `--config` (validated, its errors naming the file) or the default one.
fn load_scenario(config: Option<&Path>) -> Result<ScenarioConfig, String> {
    match config {
        Some(file) => {
            let config = ScenarioConfig::from_toml_file(file).map_err(|e| e.to_string())?;
            config
                .validate_named(&file.display().to_string())
                .map_err(|e| e.to_string())?;
            Ok(config)
        }
        None => Ok(ScenarioConfig::default()),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Simulate(args)) => simulate(&args),
        Some(Command::Soak(args)) => soak(&args),
        Some(Command::Bench(options)) => bench(&options),
        None => simulate(&SimulateArgs {
            out: PathBuf::from("ppfc-out"),
            ..SimulateArgs::default()
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// Prints `text` and a newline on stdout. A reader that has gone (`ppfc simulate | head`) is not
/// an error: the run goes on, writes its files and exits normally; any other write error is.
fn say(text: impl std::fmt::Display) -> Result<(), String> {
    use std::io::Write as _;
    match writeln!(std::io::stdout().lock(), "{text}") {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(format!("cannot write to stdout: {e}"))
        }
        _ => Ok(()),
    }
}

fn bench(options: &mpc_benches::bench::BenchOptions) -> Result<(), String> {
    let report = mpc_benches::bench::run_bench(options, &mut |line| eprintln!("{line}"))
        .map_err(|e| e.to_string())?;
    say(&report)?;
    if let Some(file) = &options.json {
        report.write_json(file).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn simulate(args: &SimulateArgs) -> Result<(), String> {
    let mut config = load_scenario(args.config.as_deref())?;
    if let Some(robot) = &args.robot {
        config.robot.urdf = Some(robot.clone());
    }
    if let Some(link) = &args.base_link {
        config.robot.base_link = Some(link.clone());
    }
    if let Some(link) = &args.tip_link {
        config.robot.tip_link = Some(link.clone());
    }
    if let Some(path) = &args.path {
        config.run.path_csv = Some(path.clone());
    }
    if let Some(solver) = &args.solver {
        config.solver.name = solver.clone();
    }
    if let Some(horizon) = args.horizon {
        config.controller.horizon = horizon;
    }
    if let Some(seed) = args.seed {
        config.plant.seed = seed;
        config.sensor.seed = seed;
        config.calibration.seed = seed;
    }
    if args.print_config {
        say(config.to_toml_string().trim_end())?;
        return Ok(());
    }
    config.validate().map_err(|e| e.to_string())?;
    prepare_out("--out", &args.out)?;
    let (_, robot) = RobotChain::load(&config.robot).map_err(|e| e.to_string())?;
    if config.robot.urdf.is_some() {
        // config.toml repeats the run with the chain found.
        config.robot.base_link = Some(robot.base_link.clone());
        config.robot.tip_link = Some(robot.tip_link.clone());
    }
    say(format!("robot: {robot}\n"))?;
    say(table_one(&config.controller, &config.layer_height))?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} printing [{bar:40}] {percent:>3}% {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut watch = SlowRunWatch::start(&bar, &config);
    let outcome = run_scenario(&config, &mut |fraction| {
        bar.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
        watch.cycle_done(fraction);
    });
    drop(watch);
    bar.finish_and_clear();
    let outcome = outcome.map_err(|e| e.to_string())?;
    let summary = Summary::new(&outcome, &config).with_robot(robot);
    say(table_two(&summary))?;

    let write = |name: &str, text: String| {
        let file = args.out.join(name);
        std::fs::write(&file, text).map_err(|e| format!("cannot write {}: {e}", file.display()))
    };
    write(
        "summary.json",
        serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?,
    )?;
    write("log.csv", log_csv(&outcome.log))?;
    write("events.csv", events_csv(&outcome.log))?;
    write("config.toml", config.to_toml_string())?;
    write("path.csv", outcome.path.to_csv_string())?;
    let series = PlotSeries::from_outcome(&outcome, config.layer_height.desired_height);
    write_plots(&args.out, &outcome.log, &series).map_err(|e| e.to_string())?;
    say(format!(
        "wrote summary.json, log.csv, events.csv, config.toml, path.csv and path.svg, errors.svg, layer_height.svg, solve_time.svg to {}/ ({:.1} s wall time)",
        args.out.display(),
        outcome.wall_time
    ))?;
    Ok(())
}

fn soak(args: &SoakArgs) -> Result<(), String> {
    let config = load_scenario(args.config.as_deref())?;
    if let Some(out) = &args.out {
        prepare_out("--out", out)?;
    }
    let report = run_soak(&config, args.cycles).map_err(|e| e.to_string())?;
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    say(&json)?;
    if let Some(out) = &args.out {
        let file = out.join("soak.json");
        std::fs::write(&file, json).map_err(|e| format!("cannot write {}: {e}", file.display()))?;
    }
    Ok(())
}
