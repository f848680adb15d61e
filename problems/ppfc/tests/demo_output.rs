//! What a new user reads after a run: the plots' legends, captions and reference lines, and the
//! summary's account of how the run ended.

use ppfc::experiment::RasterConfig;
use ppfc::{run_scenario, table_two, write_plots, PlotSeries, RunOutcome, ScenarioConfig, Summary};

fn small_scenario() -> ScenarioConfig {
    let defaults = ScenarioConfig::default();
    ScenarioConfig {
        raster: RasterConfig {
            axial_length: 0.004,
            arc_width: 0.001,
            ..defaults.raster
        },
        ..defaults
    }
}

/// Polylines drawn in `color` (an SVG `#RRGGBB`): a series and its legend swatch each add one.
fn polylines(svg: &str, color: &str) -> usize {
    svg.split("<polyline")
        .skip(1)
        .filter(|element| element.contains(&format!("stroke=\"{color}\"")))
        .count()
}

#[test]
fn the_plots_have_legend_swatches_reference_lines_and_a_true_maximum() {
    let dir = std::env::temp_dir().join(format!("ppfc-demo-output-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = small_scenario();
    let outcome = run_scenario(&config, &mut |_| {}).unwrap();
    let series = PlotSeries::from_outcome(&outcome, config.layer_height.desired_height);
    write_plots(&dir, &outcome.log, &series).unwrap();
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();

    let path = read("path.svg");
    for (label, color) in [("desired P_r", "#0000FF"), ("executed P", "#FF0000")] {
        assert!(path.contains(label), "{label}");
        assert_eq!(polylines(&path, color), 2, "series and swatch of {label}");
    }

    let errors = read("errors.svg");
    assert!(errors.contains("RMS of the paper (real robot), 0.266 mm"));
    assert!(errors.contains("RMS of the paper (real robot), 0.595°"));
    assert_eq!(errors.matches("RMS of this run").count(), 2);

    let layer = read("layer_height.svg");
    assert!(layer.contains("h_d = 0.800 mm"), "the set-point's label");

    let times = outcome.log.solve_times_us();
    let max = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let solve = read("solve_time.svg");
    assert!(
        solve.contains(&format!("(max {max:.0} µs)")),
        "the caption states the largest solve time, {max:.0} µs"
    );
}

#[test]
fn the_summary_says_how_the_run_ended_and_counts_what_was_cut_short() {
    let config = small_scenario();
    let outcome = run_scenario(&config, &mut |_| {}).unwrap();
    let summary = Summary::new(&outcome, &config);
    assert_eq!(summary.outcome, RunOutcome::Completed);
    assert_eq!(summary.stop_reason, None);
    assert_eq!(
        summary.stopped_safely, None,
        "no controlled stop was needed"
    );
    assert_eq!(summary.time_limit_ms, None);
    let json: serde_json::Value = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["outcome"], "completed");
    assert!(json["stopped_safely"].is_null());
    let table = table_two(&summary);
    assert!(table.contains("outcome: completed"), "{table}");
    assert!(
        table.contains("cut short by the time limit: 0 (none: the run is deterministic)"),
        "{table}"
    );
}
