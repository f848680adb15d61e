//! The run's plots (SVG, with `plotters`): desired vs executed path, errors along the path with
//! their RMS beside the paper's, layer height over time with h_d, and the solve-time histogram.

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::closed_loop::ClosedLoopLog;
use crate::experiment::percentile;
use crate::report::paper;
use ppfc_ocp::PpfcError;

/// Percentile of the solve times at which the histogram's range ends.
const HISTOGRAM_PERCENTILE: f64 = 99.5;

/// Per-cycle errors the plots show, in display units.
#[derive(Debug, Clone, Default)]
pub struct PlotSeries {
    /// Arc length along the path (mm).
    pub arc_length_mm: Vec<f64>,
    /// Positioning error (mm).
    pub position_error_mm: Vec<f64>,
    /// The controller's own lateral error to the plane Π_k it tracked, every cycle (the
    /// summary's statistic leaves out the first second and controlled stops) (mm).
    pub lateral_error_mm: Vec<f64>,
    /// RMS of the positioning metric's floor, the ideal tracker's error (mm).
    pub metric_floor_rms_mm: f64,
    /// Angular error (deg).
    pub angle_error_deg: Vec<f64>,
    /// The registered desired path, projected on the base x–y plane (mm).
    pub desired_xy_mm: Vec<(f64, f64)>,
    /// The desired layer height h_d (mm), drawn on the layer-height plot.
    pub desired_layer_height_mm: f64,
}

impl PlotSeries {
    /// The series of a finished run whose layer-height set-point was `desired_layer_height` (m).
    pub fn from_outcome(outcome: &crate::ScenarioOutcome, desired_layer_height: f64) -> Self {
        Self {
            desired_layer_height_mm: desired_layer_height * 1e3,
            arc_length_mm: outcome
                .log
                .cycles
                .iter()
                .map(|c| c.arc_length * 1e3)
                .collect(),
            position_error_mm: outcome
                .metrics
                .position_errors
                .iter()
                .map(|e| e * 1e3)
                .collect(),
            lateral_error_mm: outcome
                .log
                .cycles
                .iter()
                .map(|c| {
                    let segment = outcome.path.segment(c.tracked_segment);
                    segment.plane_distance(&c.true_position).abs() * 1e3
                })
                .collect(),
            metric_floor_rms_mm: outcome.metrics.metric_floor.rms * 1e3,
            angle_error_deg: outcome
                .metrics
                .angle_errors
                .iter()
                .map(|e| e.to_degrees())
                .collect(),
            desired_xy_mm: outcome
                .metrics
                .registered_path
                .points()
                .iter()
                .map(|p| (p.x * 1e3, p.y * 1e3))
                .collect(),
        }
    }
}

fn plot_error(e: impl std::fmt::Display) -> PpfcError {
    PpfcError::InvalidParameter {
        field: "out",
        reason: format!("cannot draw a plot: {e}"),
    }
}

fn range(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let lo = values.clone().fold(f64::INFINITY, f64::min);
    let hi = values.fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// A legend swatch: a short line in `color` at the legend entry's position.
fn swatch(color: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
}

/// Root mean square of `values` (0 for none).
fn rms(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
}

/// Writes `path.svg`, `errors.svg`, `layer_height.svg` and `solve_time.svg` into `dir`.
///
/// # Errors
/// [`PpfcError::InvalidParameter`] (field `out`) when a file cannot be drawn.
pub fn write_plots(dir: &Path, log: &ClosedLoopLog, series: &PlotSeries) -> Result<(), PpfcError> {
    plot_path(&dir.join("path.svg"), log, series)?;
    plot_errors(&dir.join("errors.svg"), series)?;
    plot_layer_height(&dir.join("layer_height.svg"), log, series)?;
    plot_solve_times(&dir.join("solve_time.svg"), log)
}

/// The registered desired path and the executed one, on the base x–y plane.
fn plot_path(file: &Path, log: &ClosedLoopLog, series: &PlotSeries) -> Result<(), PpfcError> {
    let executed: Vec<(f64, f64)> = log
        .cycles
        .iter()
        .map(|c| (c.tool_position.x * 1e3, c.tool_position.y * 1e3))
        .collect();
    let root = SVGBackend::new(file, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let all = executed.iter().chain(&series.desired_xy_mm);
    let (x0, x1) = range(all.clone().map(|p| p.0));
    let (y0, y1) = range(all.map(|p| p.1));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "desired (registered) vs executed path, base x-y (mm)",
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("x (mm)")
        .y_desc("y (mm)")
        .draw()
        .map_err(plot_error)?;
    chart
        .draw_series(LineSeries::new(series.desired_xy_mm.iter().copied(), &BLUE))
        .map_err(plot_error)?
        .label("desired P_r")
        .legend(swatch(BLUE));
    chart
        .draw_series(LineSeries::new(executed.iter().copied(), &RED))
        .map_err(plot_error)?
        .label("executed P")
        .legend(swatch(RED));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(plot_error)?;
    root.present().map_err(plot_error)
}

/// The positioning and angular errors along the path, with their RMS and the paper's.
fn plot_errors(file: &Path, series: &PlotSeries) -> Result<(), PpfcError> {
    let root = SVGBackend::new(file, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let (top, bottom) = root.split_vertically(350);
    let (s0, s1) = range(series.arc_length_mm.iter().copied());
    for (area, values, label, unit, paper_rms, own) in [
        (
            &top,
            &series.position_error_mm,
            "positioning error (mm)",
            " mm",
            paper::POSITION_RMS_MM,
            Some((&series.lateral_error_mm, series.metric_floor_rms_mm)),
        ),
        (
            &bottom,
            &series.angle_error_deg,
            "angular error (deg)",
            "°",
            paper::ANGLE_RMS_DEG,
            None,
        ),
    ] {
        let (_, v1) = range(
            values
                .iter()
                .chain(own.map_or(&[][..], |(lateral, _)| lateral.as_slice()))
                .copied(),
        );
        let run_rms = rms(values);
        let mut chart = ChartBuilder::on(area)
            .caption(label, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(s0..s1, 0.0..v1.max(paper_rms * 1.1).max(1e-6))
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("arc length (mm)")
            .draw()
            .map_err(plot_error)?;
        let along = |v: &[f64]| {
            let points: Vec<(f64, f64)> = series
                .arc_length_mm
                .iter()
                .copied()
                .zip(v.iter().copied())
                .collect();
            points
        };
        labelled_line(
            &mut chart,
            along(values),
            RED.into(),
            RED,
            "this run".to_owned(),
        )?;
        labelled_line(
            &mut chart,
            vec![(s0, run_rms), (s1, run_rms)],
            BLACK.stroke_width(2),
            BLACK,
            format!("RMS of this run, {run_rms:.3}{unit}"),
        )?;
        labelled_line(
            &mut chart,
            vec![(s0, paper_rms), (s1, paper_rms)],
            GREEN.stroke_width(2),
            GREEN,
            format!("RMS of the paper (real robot), {paper_rms:.3}{unit}"),
        )?;
        if let Some((lateral, floor)) = own {
            labelled_line(
                &mut chart,
                along(lateral),
                BLUE.mix(0.6).into(),
                BLUE,
                "controller's own lateral error to Π_k (unregistered)".to_owned(),
            )?;
            labelled_line(
                &mut chart,
                vec![(s0, floor), (s1, floor)],
                MAGENTA.stroke_width(2),
                MAGENTA,
                format!("metric floor (ideal tracker after ICP), RMS {floor:.3}{unit}"),
            )?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(plot_error)?;
    }
    root.present().map_err(plot_error)
}

/// Draws `points` as a line in `style` with a legend entry `label` in `color`.
fn labelled_line(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: Vec<(f64, f64)>,
    style: ShapeStyle,
    color: RGBColor,
    label: String,
) -> Result<(), PpfcError> {
    chart
        .draw_series(LineSeries::new(points, style))
        .map_err(plot_error)?
        .label(label)
        .legend(swatch(color));
    Ok(())
}

/// The true layer height over time, with the set-point h_d.
fn plot_layer_height(
    file: &Path,
    log: &ClosedLoopLog,
    series: &PlotSeries,
) -> Result<(), PpfcError> {
    let root = SVGBackend::new(file, (900, 450)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let points: Vec<(f64, f64)> = log
        .cycles
        .iter()
        .filter_map(|c| c.true_layer_height.map(|h| (c.time, h * 1e3)))
        .collect();
    let desired = series.desired_layer_height_mm;
    let (t0, t1) = range(points.iter().map(|p| p.0));
    let (h0, h1) = range(points.iter().map(|p| p.1).chain([desired]));
    let mut chart = ChartBuilder::on(&root)
        .caption("true layer height (mm)", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(t0..t1, h0..h1)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .draw()
        .map_err(plot_error)?;
    chart
        .draw_series(LineSeries::new(points, &BLUE))
        .map_err(plot_error)?
        .label("true nozzle-to-skin distance")
        .legend(swatch(BLUE));
    chart
        .draw_series(LineSeries::new(
            [(t0, desired), (t1, desired)],
            BLACK.stroke_width(2),
        ))
        .map_err(plot_error)?
        .label(format!("h_d = {desired:.3} mm"))
        .legend(swatch(BLACK));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(plot_error)?;
    root.present().map_err(plot_error)
}

/// The histogram of the solve times, its range ending at [`HISTOGRAM_PERCENTILE`].
fn plot_solve_times(file: &Path, log: &ClosedLoopLog) -> Result<(), PpfcError> {
    let root = SVGBackend::new(file, (900, 450)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let mut times = log.solve_times_us();
    times.sort_by(f64::total_cmp);
    let max = times.last().copied().unwrap_or(0.0);
    // The range ends at the 99.5th percentile: one descheduled cycle would otherwise squeeze
    // every other one into the first bin. The last bin also counts the cycles beyond.
    let upper = percentile(&times, HISTOGRAM_PERCENTILE)
        .unwrap_or(max)
        .max(1.0);
    let beyond = times.iter().filter(|t| **t > upper).count();
    let bins = 60usize;
    let width = upper / bins as f64;
    let mut counts = vec![0u32; bins];
    for t in &times {
        counts[((t / width) as usize).min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1);
    let caption = format!(
        "solve time histogram (µs); last bin includes {beyond} cycles above {upper:.0} µs (max {max:.0} µs)"
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..upper, 0u32..top + 1)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("µs")
        .y_desc("cycles")
        .draw()
        .map_err(plot_error)?;
    chart
        .draw_series(counts.iter().enumerate().map(|(b, c)| {
            let x = b as f64 * width;
            Rectangle::new([(x, 0), (x + width, *c)], BLUE.filled())
        }))
        .map_err(plot_error)?;
    root.present().map_err(plot_error)
}
