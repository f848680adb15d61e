//! Block (d) of Fig. 4: the external controller that owns the tool translation along n.

use serde::{Deserialize, Serialize};

use ppfc_ocp::validation::{count_within, setting, within};
use ppfc_ocp::PpfcError;

/// An external controller: from its feedback signal, the tool speed along the tool axis n (m/s,
/// positive along n). The scheme turns it into joint velocities that translate the tool along n
/// only ([`crate::normal_translation`]). Implement it to plug in a force or distance controller
/// without touching the PPFC.
pub trait ExternalController {
    /// A short name for logs.
    fn name(&self) -> &str;

    /// The commanded speed along n (m/s) for this cycle, given the feedback (`None` when the
    /// sensor gave no reading) and the control period `dt` (s).
    fn normal_speed(&mut self, feedback: Option<f64>, dt: f64) -> f64;
}

/// The layer-height law (22): ṗ_ec = n k_lh (h_m − h_d), with n pointing from the nozzle into the
/// surface, so a nozzle too far from the surface (h_m > h_d) moves towards it.
///
/// On a sensor dropout the last measurement is held for at most `hold_cycles` cycles, then the
/// speed is zero. The correction it accumulates along n (the integral of its speed) is bounded
/// by `max_correction`, so that no reading, however wrong, drives the nozzle further than that
/// from the path it was given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LayerHeightController {
    /// Gain k_lh (1/s). Table I: 4.0. Valid: [0, 1000] 1/s.
    pub gain: f64,
    /// Desired layer height h_d (m). Section V: 0.8 mm. Valid: [0, 0.1] m (the sensor's
    /// default range; a printed layer is at most a few millimetres).
    pub desired_height: f64,
    /// Largest speed along n (m/s). Default 20 mm/s. Valid: [0, 1] m/s.
    pub max_speed: f64,
    /// Cycles a reading is held through dropouts. Default 5. Valid: 0..=100,000 cycles.
    pub hold_cycles: usize,
    /// Largest correction along n (m), either way, from the start. Default 5 mm: 2.5 times the
    /// default scenario's 2 mm camera calibration error, twice the largest correction of its
    /// default run (2.3 mm). Valid: [0, 0.1] m.
    pub max_correction: f64,
    #[serde(skip)]
    last: Option<(f64, usize)>,
    #[serde(skip)]
    correction: f64,
}

impl Default for LayerHeightController {
    fn default() -> Self {
        Self {
            gain: 4.0,
            desired_height: 0.8e-3,
            max_speed: 0.02,
            hold_cycles: 5,
            max_correction: 5e-3,
            last: None,
            correction: 0.0,
        }
    }
}

impl LayerHeightController {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[layer_height]`, the bad key and its valid range.
    pub fn validate(&self) -> Result<(), PpfcError> {
        const SECTION: &str = "layer_height";
        within(self.gain, (0.0, 1000.0), "1/s", setting(SECTION, "gain"))?;
        within(
            self.desired_height,
            (0.0, 0.1),
            "m",
            setting(SECTION, "desired_height"),
        )?;
        within(
            self.max_speed,
            (0.0, 1.0),
            "m/s",
            setting(SECTION, "max_speed"),
        )?;
        within(
            self.max_correction,
            (0.0, 0.1),
            "m",
            setting(SECTION, "max_correction"),
        )?;
        count_within(
            self.hold_cycles,
            0..=100_000,
            "cycles",
            setting(SECTION, "hold_cycles"),
        )
    }

    /// Largest loop gain k_lh · (∆t + d) accepted by [`LayerHeightController::validate_loop`],
    /// d being the plant's response delay (latency plus lag time constant, s). The discrete law
    /// with a delayed, lagged plant is an integrator behind a delay: it approaches h_d without
    /// overshoot for k·delay ≤ 1/e ≈ 0.37 in the continuous limit; 0.25 keeps a margin for the
    /// sampling (measured over the valid ranges of ∆t, latency and τ, none overshoots h_d).
    pub const MAX_LOOP_GAIN: f64 = 0.25;

    /// Largest deceleration k_lh · `max_speed` (m/s²) the law may demand of the tool along n:
    /// leaving its speed limit, the law decelerates at k_lh · v. Above what the joints'
    /// acceleration limits give the tool, the limit stage would cut the braking and the nozzle
    /// would overshoot into the skin; 1 m/s² is well inside an arm's reach (the default asks
    /// 0.08 m/s²).
    pub const MAX_DEMANDED_DECELERATION: f64 = 1.0;

    /// Checks the closed loop the law makes with a control period `dt` (s) and a plant that
    /// responds after `response_delay` (s: latency plus the lag's time constant): k_lh · (∆t +
    /// delay) ≤ [`Self::MAX_LOOP_GAIN`] and k_lh · `max_speed` ≤
    /// [`Self::MAX_DEMANDED_DECELERATION`], so that no reading drives the nozzle past h_d into
    /// the skin.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[layer_height] gain` with the settings that make
    /// the product and the largest gain they allow.
    pub fn validate_loop(&self, dt: f64, response_delay: f64) -> Result<(), PpfcError> {
        let delay = dt + response_delay;
        let loop_gain = self.gain * delay;
        if loop_gain.is_nan() || loop_gain > Self::MAX_LOOP_GAIN {
            return Err(setting("layer_height", "gain")(format!(
                "{} 1/s makes an unstable layer-height loop with [controller] dt = {dt} s and \
                 the plant's response delay of {response_delay} s ([plant] latency + \
                 time_constant): gain · (dt + delay) = {loop_gain:.3}, more than {}, so the \
                 nozzle would overshoot h_d into the skin; use a gain of at most {:.4} 1/s, or a \
                 shorter dt",
                self.gain,
                Self::MAX_LOOP_GAIN,
                Self::MAX_LOOP_GAIN / delay
            )));
        }
        let deceleration = self.gain * self.max_speed;
        if deceleration.is_nan() || deceleration > Self::MAX_DEMANDED_DECELERATION {
            return Err(setting("layer_height", "gain")(format!(
                "{} 1/s with [layer_height] max_speed = {} m/s demands a braking of gain · \
                 max_speed = {deceleration:.3} m/s² along the tool axis, more than {} m/s²: the \
                 joints' acceleration limits would cut it and the nozzle overshoot into the \
                 skin; lower the gain or max_speed (max_speed ≤ {:.4} m/s at this gain)",
                self.gain,
                self.max_speed,
                Self::MAX_DEMANDED_DECELERATION,
                Self::MAX_DEMANDED_DECELERATION / self.gain
            )));
        }
        Ok(())
    }
}

impl ExternalController for LayerHeightController {
    fn name(&self) -> &str {
        "layer height (22)"
    }

    fn normal_speed(&mut self, feedback: Option<f64>, dt: f64) -> f64 {
        let height = match (feedback.filter(|h| h.is_finite()), self.last) {
            (Some(h), _) => {
                self.last = Some((h, 0));
                h
            }
            (None, Some((h, held))) if held < self.hold_cycles => {
                self.last = Some((h, held + 1));
                h
            }
            (None, _) => return 0.0,
        };
        // A negative or NaN limit (possible through the public fields) allows no speed.
        let max_speed = if self.max_speed >= 0.0 {
            self.max_speed
        } else {
            0.0
        };
        let error = height - self.desired_height;
        // Never further in one cycle than the error itself (a gain beyond 1/∆t would step past
        // h_d): the guard for a loop that skipped `validate_loop`.
        let step_bound = error.abs() / dt;
        if !(dt.is_finite() && dt > 0.0 && step_bound.is_finite()) {
            return 0.0;
        }
        let speed = (self.gain * error)
            .clamp(-max_speed, max_speed)
            .clamp(-step_bound, step_bound);
        if !speed.is_finite() {
            return 0.0;
        }
        let bound = if self.max_correction >= 0.0 {
            self.max_correction
        } else {
            0.0
        };
        let next = self.correction + speed * dt;
        if next.abs() <= bound {
            self.correction = next;
            return speed;
        }
        let next = next.clamp(-bound, bound);
        let speed = (next - self.correction) / dt;
        self.correction = next;
        speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_22_with_dropout_hold() {
        let mut c = LayerHeightController {
            hold_cycles: 2,
            ..Default::default()
        };
        assert!((c.normal_speed(Some(1.8e-3), 0.01) - 4.0e-3).abs() < 1e-15);
        assert!((c.normal_speed(None, 0.01) - 4.0e-3).abs() < 1e-15);
        assert!((c.normal_speed(None, 0.01) - 4.0e-3).abs() < 1e-15);
        assert_eq!(c.normal_speed(None, 0.01), 0.0);
        assert!(c.normal_speed(Some(0.3e-3), 0.01) < 0.0);
        assert_eq!(c.normal_speed(Some(1.0), 0.01), 0.02);
        assert_eq!(c.normal_speed(Some(f64::NAN), 0.01), 0.02);
    }

    #[test]
    fn the_correction_along_n_is_bounded() {
        let mut c = LayerHeightController::default();
        // A sensor that always reads 50 mm: the law keeps pushing towards the surface.
        let mut travelled = 0.0;
        for _ in 0..10_000 {
            travelled += c.normal_speed(Some(0.05), 0.01) * 0.01;
        }
        assert!((travelled - 5e-3_f64).abs() < 1e-12, "{travelled}");
        // It can still move back at once.
        assert!(c.normal_speed(Some(0.0), 0.01) < 0.0);
        assert_eq!(c.normal_speed(Some(0.05), f64::NAN), 0.0);
    }
}
