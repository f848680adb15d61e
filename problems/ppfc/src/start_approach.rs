//! The approach from above: a start lifted clear of the skin along its outward normal.

use nalgebra::Vector3;

use crate::experiment::ForearmSurface;
use ppfc_ocp::PpfcError;

/// Largest lift (m) of the start off the first path point: a path whose start lies deeper in
/// the skin than this is refused, not approached.
pub const MAX_START_LIFT: f64 = 0.05;

/// The approach from above: `point` (m, base frame) moved along the skin's outward normal
/// until it is at least `clearance` (m) outside `surface` (by its implicit function), with the
/// lift (m, ≥ 0); `point` itself when it already is.
///
/// # Errors
/// [`PpfcError::InvalidState`] naming the depth when the lift would exceed [`MAX_START_LIFT`]
/// or the point is not finite.
pub fn approach_from_above(
    surface: &ForearmSurface,
    point: &Vector3<f64>,
    clearance: f64,
) -> Result<(Vector3<f64>, f64), PpfcError> {
    let refuse = |reason: String| PpfcError::InvalidState {
        what: "start pose",
        reason,
    };
    let mut nozzle = *point;
    // The implicit function is ≈ the radial distance: a few steps along the normal converge.
    for _ in 0..20 {
        let height = surface.implicit(&nozzle);
        let Some(away) = surface
            .outward_normal_near(&nozzle)
            .filter(|_| height.is_finite())
        else {
            return Err(refuse(format!(
                "the first path point {point:?} is not finite"
            )));
        };
        if height >= clearance {
            break;
        }
        nozzle += away.into_inner() * (clearance - height + 1e-9);
    }
    let lift = (nozzle - point).norm();
    if lift > MAX_START_LIFT {
        return Err(refuse(format!(
            "the first path point is {:.1} mm inside the skin; an approach from above would \
             lift it by {:.1} mm, more than {:.0} mm: check the path and the calibration",
            -surface.implicit(point) * 1e3,
            lift * 1e3,
            MAX_START_LIFT * 1e3
        )));
    }
    Ok((nozzle, lift))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::SurfaceConfig;

    #[test]
    fn a_start_inside_or_too_close_is_lifted_along_the_outward_normal_and_a_deep_one_refused() {
        let surface = ForearmSurface::new(&SurfaceConfig::default()).unwrap();
        let (a, s) = (0.003, -0.004);
        let on_skin = surface.point(a, s);
        let outward = surface.outward_normal(a, s).into_inner();
        for depth in [2e-3, 0.0, -0.3e-3] {
            let point = on_skin - outward * depth;
            let (nozzle, lift) = approach_from_above(&surface, &point, 0.8e-3).unwrap();
            // Lifted to the clearance, not much further (the implicit function is the radial
            // distance to the bumped skin, so a step along the normal moves it a little more or
            // less than the step).
            let clearance = surface.implicit(&nozzle);
            assert!((0.8e-3..1e-3).contains(&clearance), "{depth}: {clearance}");
            assert!(lift > 0.0, "{depth}: {lift}");
            assert!((nozzle - point).normalize().dot(&outward) > 0.999);
        }
        let above = on_skin + outward * 2e-3;
        assert_eq!(
            approach_from_above(&surface, &above, 0.8e-3).unwrap(),
            (above, 0.0)
        );
        // 60 mm deep in a torso-sized cylinder: no approach lifts a start that far.
        let torso = ForearmSurface::new(&SurfaceConfig {
            radius: 0.2,
            ..SurfaceConfig::default()
        })
        .unwrap();
        let deep = torso.point(0.0, 0.0) - torso.outward_normal(0.0, 0.0).into_inner() * 0.06;
        let error = approach_from_above(&torso, &deep, 0.8e-3).unwrap_err();
        assert!(error.to_string().contains("inside the skin"), "{error}");
        let nan = Vector3::new(f64::NAN, 0.0, 0.0);
        assert!(approach_from_above(&surface, &nan, 0.8e-3).is_err());
    }
}
