//! The raster print path on the skin: axial lines joined by semicircular turnarounds.

use std::f64::consts::PI;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::checks::invalid;
use super::surface::ForearmSurface;
use super::ExperimentError;
use crate::scenario::{above, within};
use ppfc_ocp::DesiredPath;

/// The configuration name used in error messages.
const SECTION: &str = "raster";

/// Most points a raster may have, so that a mistyped spacing cannot exhaust memory.
const MAX_POINTS: f64 = 1.0e6;

/// Sub-steps per output point of the table used to resample each piece by surface arc length.
const SUB_STEPS: usize = 16;

/// Quadrature cells per metre (each way) for the covered area, and their bounds.
const AREA_CELLS_PER_METRE: f64 = 1.0e4;
const AREA_CELLS_MIN: usize = 16;
const AREA_CELLS_MAX: usize = 1000;

/// A raster (boustrophedon) print path in the surface coordinates (a, s) of a
/// [`ForearmSurface`] (m): lines along the axial direction a, stepping in s by `line_spacing`,
/// joined by semicircular turnarounds of radius `line_spacing / 2` outside the lines' ends, as a
/// printer would turn; sampled every `point_spacing` of surface arc length.
///
/// The lines are centred on `centre`: ⌊arc_width / line_spacing⌋ + 1 lines spanning
/// (lines − 1) · line_spacing in s, each `axial_length` long.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RasterConfig {
    /// Length of each line along the axis (m). Default 0.034. Valid: (0, 1] m.
    pub axial_length: f64,
    /// Extent of the raster across the lines, in arc length s (m). Default 0.024. Valid: (0, 1] m
    /// (and within the cylinder, |s| < π R, checked on generation).
    pub arc_width: f64,
    /// Distance between neighbouring lines in s (m), twice the turnaround radius. Default 1.0e-3.
    /// Valid: [1e-5, 0.1] m, with at most 10⁶ lines.
    pub line_spacing: f64,
    /// Largest distance between consecutive path points on the surface (m). Default 0.25e-3.
    /// Valid: [1e-6, 0.1] m, with at most 10⁶ points in the raster.
    pub point_spacing: f64,
    /// Centre (a, s) of the raster in surface coordinates (m). Default (0, 0). Valid: each
    /// coordinate in [−10, 10] m.
    #[serde(deserialize_with = "crate::exact_array::numbers")]
    pub centre: [f64; 2],
}

impl Default for RasterConfig {
    fn default() -> Self {
        Self {
            axial_length: 0.034,
            arc_width: 0.024,
            line_spacing: 1.0e-3,
            point_spacing: 0.25e-3,
            centre: [0.0, 0.0],
        }
    }
}

/// A raster print path generated on a surface.
#[derive(Debug, Clone, PartialEq)]
pub struct PrintPath {
    /// The path (m, base frame) with normals n_d = −outward normal: into the surface, along the
    /// tool axis (the external controller moves the nozzle along +n when it is too far).
    pub path: DesiredPath,
    /// Number of axial lines.
    pub lines: usize,
    /// Area (m²) of the surface between the outermost lines: the rectangle of the lines' extent
    /// in (a, s), integrated with the surface's area element (so the bump adds to it).
    pub covered_area: f64,
    /// The same rectangle's area in (a, s) coordinates, axial_length · (lines − 1) ·
    /// line_spacing (m²); equal to `covered_area` on the bare cylinder.
    pub nominal_area: f64,
}

impl RasterConfig {
    /// Checks every field against its documented range, and the raster's line and point counts.
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] naming the first bad field, its valid range and the
    /// value.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let error = |field| move |reason| invalid(SECTION, field, reason);
        above(self.axial_length, (0.0, 1.0), "m", error("axial_length"))?;
        above(self.arc_width, (0.0, 1.0), "m", error("arc_width"))?;
        within(self.line_spacing, (1e-5, 0.1), "m", error("line_spacing"))?;
        within(self.point_spacing, (1e-6, 0.1), "m", error("point_spacing"))?;
        for v in self.centre {
            within(v, (-10.0, 10.0), "m", error("centre"))?;
        }
        let lines = self.arc_width / self.line_spacing + 1.0;
        if lines > MAX_POINTS {
            return Err(invalid(
                SECTION,
                "line_spacing",
                format!("gives about {lines:.3e} lines, more than {MAX_POINTS:.0e}"),
            ));
        }
        let estimate =
            lines * (self.axial_length + 0.5 * PI * self.line_spacing) / self.point_spacing;
        if estimate > MAX_POINTS {
            return Err(invalid(
                SECTION,
                "point_spacing",
                format!("gives about {estimate:.3e} points, more than {MAX_POINTS:.0e}"),
            ));
        }
        Ok(())
    }

    /// The number of axial lines, ⌊arc_width / line_spacing⌋ + 1 (a relative margin of 1e-9
    /// absorbs rounding, so 24 mm / 1 mm gives 25 lines).
    pub fn line_count(&self) -> usize {
        (self.arc_width / self.line_spacing * (1.0 + 1e-9)).floor() as usize + 1
    }

    /// Generates the raster on `surface` (see the type's docs).
    ///
    /// # Errors
    /// [`ExperimentError::InvalidParameter`] from [`RasterConfig::validate`], or naming
    /// `arc_width` if the raster would wrap around the cylinder (|s| ≥ π R);
    /// [`ExperimentError::Path`] if the samples do not form a valid [`DesiredPath`].
    pub fn generate(&self, surface: &ForearmSurface) -> Result<PrintPath, ExperimentError> {
        self.validate()?;
        let lines = self.line_count();
        let span = (lines - 1) as f64 * self.line_spacing;
        let [a_centre, s_centre] = self.centre;
        let s_first = s_centre - 0.5 * span;
        let reach = s_centre.abs() + 0.5 * span + 0.5 * self.line_spacing;
        if reach >= PI * surface.radius() {
            return Err(invalid(
                SECTION,
                "arc_width",
                format!(
                    "the raster reaches |s| = {reach} m, around the cylinder (π R = {} m)",
                    PI * surface.radius()
                ),
            ));
        }
        let (a_low, a_high) = (
            a_centre - 0.5 * self.axial_length,
            a_centre + 0.5 * self.axial_length,
        );
        let mut pieces = Vec::with_capacity(2 * lines);
        for line in 0..lines {
            let s = s_first + line as f64 * self.line_spacing;
            let forward = line % 2 == 0;
            let (from, to) = if forward {
                (a_low, a_high)
            } else {
                (a_high, a_low)
            };
            pieces.push(Piece::Line { s, from, to });
            if line + 1 < lines {
                pieces.push(Piece::Turn {
                    a: to,
                    s,
                    radius: 0.5 * self.line_spacing,
                    outward: if forward { 1.0 } else { -1.0 },
                });
            }
        }
        let mut points = vec![surface.point(a_low, s_first)];
        let mut normals = vec![-surface.outward_normal(a_low, s_first).into_inner()];
        for piece in &pieces {
            self.sample(surface, piece, &mut points, &mut normals)?;
        }
        Ok(PrintPath {
            path: DesiredPath::new(points, normals)?,
            lines,
            covered_area: covered_area(surface, (a_low, a_high), (s_first, s_first + span)),
            nominal_area: self.axial_length * span,
        })
    }

    /// Appends the samples of `piece` after its start (already in `points`), equally spaced in
    /// surface arc length by at most `point_spacing`; fails naming `point_spacing` if the path
    /// would exceed the point budget on this surface.
    fn sample(
        &self,
        surface: &ForearmSurface,
        piece: &Piece,
        points: &mut Vec<Vector3<f64>>,
        normals: &mut Vec<Vector3<f64>>,
    ) -> Result<(), ExperimentError> {
        let coarse = (piece.parameter_length() / self.point_spacing)
            .ceil()
            .max(1.0) as usize;
        let fine = coarse * SUB_STEPS;
        let mut table = Vec::with_capacity(fine + 1);
        let point = |(a, s): (f64, f64)| surface.point(a, s);
        let mut previous = point(piece.at(0.0));
        let mut length = 0.0;
        table.push(0.0);
        for i in 1..=fine {
            let p = point(piece.at(i as f64 / fine as f64));
            length += (p - previous).norm();
            table.push(length);
            previous = p;
        }
        let count = (length / self.point_spacing).ceil().max(1.0);
        if points.len() as f64 + count > MAX_POINTS {
            return Err(invalid(
                SECTION,
                "point_spacing",
                format!("the path on this surface needs more than {MAX_POINTS:.0e} points"),
            ));
        }
        let count = count as usize;
        let mut cell = 0;
        for k in 1..=count {
            let u = if k == count {
                1.0
            } else {
                let target = length * k as f64 / count as f64;
                while table[cell + 1] < target {
                    cell += 1;
                }
                let width = table[cell + 1] - table[cell];
                let within = if width > 0.0 {
                    (target - table[cell]) / width
                } else {
                    0.0
                };
                (cell as f64 + within) / fine as f64
            };
            let (a, s) = piece.at(u);
            points.push(surface.point(a, s));
            normals.push(-surface.outward_normal(a, s).into_inner());
        }
        Ok(())
    }
}

/// One piece of the raster in surface coordinates (m).
enum Piece {
    /// Along the axis at arc coordinate `s`, from a = `from` to a = `to`.
    Line { s: f64, from: f64, to: f64 },
    /// A semicircle from (a, s) to (a, s + 2 radius), bulging towards a + `outward` · radius.
    Turn {
        a: f64,
        s: f64,
        radius: f64,
        outward: f64,
    },
}

impl Piece {
    /// The point (a, s) at parameter u ∈ [0, 1].
    fn at(&self, u: f64) -> (f64, f64) {
        match *self {
            Piece::Line { s, from, to } => (from + (to - from) * u, s),
            Piece::Turn {
                a,
                s,
                radius,
                outward,
            } => {
                let (sin, cos) = (PI * u).sin_cos();
                (a + outward * radius * sin, s + radius * (1.0 - cos))
            }
        }
    }

    /// Length of the piece in (a, s) coordinates (m).
    fn parameter_length(&self) -> f64 {
        match *self {
            Piece::Line { from, to, .. } => (to - from).abs(),
            Piece::Turn { radius, .. } => PI * radius,
        }
    }
}

/// Area (m²) of the surface over the rectangle [a_low, a_high] × [s_low, s_high] (m), by the
/// midpoint rule on the area element.
fn covered_area(
    surface: &ForearmSurface,
    (a_low, a_high): (f64, f64),
    (s_low, s_high): (f64, f64),
) -> f64 {
    let cells = |extent: f64| {
        ((extent * AREA_CELLS_PER_METRE).ceil() as usize).clamp(AREA_CELLS_MIN, AREA_CELLS_MAX)
    };
    let (na, ns) = (cells(a_high - a_low), cells(s_high - s_low));
    let (da, ds) = ((a_high - a_low) / na as f64, (s_high - s_low) / ns as f64);
    let mut sum = 0.0;
    for i in 0..na {
        let a = a_low + (i as f64 + 0.5) * da;
        for j in 0..ns {
            sum += surface.area_element(a, s_low + (j as f64 + 0.5) * ds);
        }
    }
    sum * da * ds
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::surface::SurfaceConfig;

    fn surface() -> ForearmSurface {
        ForearmSurface::new(&SurfaceConfig::default()).unwrap()
    }

    #[test]
    fn default_raster_covers_816_mm2_with_normals_varying_over_30_degrees() {
        let s = surface();
        let raster = RasterConfig::default().generate(&s).unwrap();
        assert_eq!(raster.lines, 25);
        assert!((raster.nominal_area - 816e-6).abs() < 1e-15);
        // The bump adds its own area: the covered area is a triangulated-mesh check away.
        let mesh = mesh_area(&s, (-0.017, 0.017), (-0.012, 0.012), 400);
        assert!(
            (raster.covered_area - mesh).abs() < 1e-4 * mesh,
            "{} vs {mesh}",
            raster.covered_area
        );
        assert!(raster.covered_area > 816e-6 && raster.covered_area < 900e-6);
        let normals = raster.path.normals();
        let mut widest: f64 = 0.0;
        for (i, n) in normals.iter().enumerate() {
            for m in &normals[i + 1..] {
                widest = widest.max(n.dot(m).clamp(-1.0, 1.0).acos());
            }
        }
        assert!(widest.to_degrees() > 30.0, "widest {}", widest.to_degrees());
        assert_eq!(raster.path.merged_points(), 0);
    }

    #[test]
    fn points_lie_on_the_surface_densely_with_inward_normals() {
        let s = surface();
        let config = RasterConfig::default();
        let raster = config.generate(&s).unwrap();
        let points = raster.path.points();
        assert!(points.len() > 3000);
        for (p, n) in points.iter().zip(raster.path.normals()) {
            assert!(s.implicit(p).abs() < 1e-12);
            let (a, arc) = s.coordinates(p);
            assert!((n + s.outward_normal(a, arc).into_inner()).norm() < 1e-12);
            assert!(a.abs() <= 0.0175 + 1e-12 && arc.abs() <= 0.012 + 1e-12);
        }
        for w in points.windows(2) {
            let d = (w[1] - w[0]).norm();
            assert!(
                d <= config.point_spacing * (1.0 + 1e-6) && d > 0.5 * config.point_spacing,
                "{d}"
            );
        }
        assert!((points[0] - s.point(-0.017, -0.012)).norm() < 1e-15);
        // 25 lines end at the top end (odd count: the last line runs forward).
        assert!((points[points.len() - 1] - s.point(0.017, 0.012)).norm() < 1e-15);
    }

    #[test]
    fn turnarounds_are_semicircles_beyond_the_line_ends() {
        let s = ForearmSurface::new(&SurfaceConfig {
            bump_height: 0.0,
            ..Default::default()
        })
        .unwrap();
        let config = RasterConfig {
            arc_width: 2e-3,
            ..Default::default()
        };
        let raster = config.generate(&s).unwrap();
        assert_eq!(raster.lines, 3);
        let beyond: Vec<_> = raster
            .path
            .points()
            .iter()
            .map(|p| s.coordinates(p))
            .filter(|(a, _)| a.abs() > 0.017 + 1e-12)
            .collect();
        assert!(!beyond.is_empty());
        for (a, arc) in beyond {
            let centre = if a > 0.0 {
                (0.017, -0.0005)
            } else {
                (-0.017, 0.0005)
            };
            let radius = (a - centre.0).hypot(arc - centre.1);
            assert!((radius - 0.0005).abs() < 1e-12, "radius {radius}");
        }
        assert!((raster.covered_area - raster.nominal_area).abs() < 1e-15);
    }

    #[test]
    fn bad_configs_are_named() {
        let field = |config: RasterConfig| match config.generate(&surface()) {
            Err(ExperimentError::InvalidParameter { field, .. }) => field,
            other => panic!("expected an invalid parameter, got {other:?}"),
        };
        let d = RasterConfig::default();
        assert_eq!(
            field(RasterConfig {
                line_spacing: 0.0,
                ..d
            }),
            "line_spacing"
        );
        assert_eq!(
            field(RasterConfig {
                axial_length: f64::NAN,
                ..d
            }),
            "axial_length"
        );
        assert_eq!(
            field(RasterConfig {
                point_spacing: 1e-12,
                ..d
            }),
            "point_spacing"
        );
        assert_eq!(
            field(RasterConfig {
                centre: [0.0, f64::INFINITY],
                ..d
            }),
            "centre"
        );
        assert_eq!(
            field(RasterConfig {
                arc_width: 0.3,
                ..d
            }),
            "arc_width"
        );
        let text = toml::to_string(&d).unwrap();
        assert_eq!(toml::from_str::<RasterConfig>(&text).unwrap(), d);
    }

    /// Surface area of the rectangle by two triangles per cell of an n × n grid.
    fn mesh_area(s: &ForearmSurface, (a0, a1): (f64, f64), (s0, s1): (f64, f64), n: usize) -> f64 {
        let p = |i: usize, j: usize| {
            s.point(
                a0 + (a1 - a0) * i as f64 / n as f64,
                s0 + (s1 - s0) * j as f64 / n as f64,
            )
        };
        let mut area = 0.0;
        for i in 0..n {
            for j in 0..n {
                let (p00, p10, p01, p11) = (p(i, j), p(i + 1, j), p(i, j + 1), p(i + 1, j + 1));
                area += 0.5 * (p10 - p00).cross(&(p11 - p00)).norm();
                area += 0.5 * (p11 - p00).cross(&(p01 - p00)).norm();
            }
        }
        area
    }
}
