//! The controller parameters of Table I.

use serde::{Deserialize, Serialize};

use crate::error::PpfcError;
use crate::validation::{count_within, setting, shown, within};

/// Parameters of the OCP (14), defaults from Table I of the paper (SI units).
///
/// Table I prints ṗ_d as "6.0 × 10⁻³ mm/s"; with the other gains in SI units it is
/// 6.0 × 10⁻³ m/s (6 mm/s), the value used here (at 6 µm/s the velocity term would vanish).
/// ∆t is printed in ms and used in seconds in (1).
///
/// Every field has a valid range ("Valid: …"), checked by [`PpfcParameters::validate`]; in a
/// scenario file they are the `[controller]` section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpfcParameters {
    /// Prediction horizon h_p (steps). Table I: 8. Valid: 1..=200
    /// ([`PpfcParameters::MAX_HORIZON`]).
    pub horizon: usize,
    /// Control period ∆t (s). Table I: 10 ms. Valid: [1e-4, 1] s: 10 kHz is ten times the
    /// Panda's control rate, and beyond 1 s one step predicts nothing useful for printing.
    pub dt: f64,
    /// Input weight k_u of (4) (s⁴/rad² · cost). Table I: 6.0e-2. Valid: [0, 1e12].
    pub k_u: f64,
    /// Input-rate weight k_du of (4). Table I: 1.0. Valid: [0, 1e12].
    pub k_du: f64,
    /// Joint-velocity weight k_q̇ of (4). Table I: 6.0. Valid: [0, 1e12].
    pub k_qdot: f64,
    /// Plane-distance weight k_d of (12) (1/m²). Table I: 8.0e4. Valid: [0, 1e12].
    pub k_d: f64,
    /// Alignment weight k_a of (12). Table I: 6.0e3. Valid: [0, 1e12].
    pub k_a: f64,
    /// Tangential-velocity weight k_v of (13) (s²/m²). Table I: 6.0e4. Valid: [0, 1e12].
    pub k_v: f64,
    /// Desired tangential speed ṗ_d of (13) (m/s). Table I: 6.0e-3 (see the type's docs).
    /// Valid: [0, 1] m/s (the Panda's Cartesian speed limit is 1.7 m/s; printing is far slower).
    pub desired_speed: f64,
    /// Path length over which ṗ_d ramps down before the end of the path (m). Default 3 mm.
    /// Valid: [0, 10] m.
    pub end_ramp_length: f64,
    /// Smallest fraction of ṗ_d kept during the end ramp, so the end is reached. Default 0.1.
    /// Valid: (0, 1].
    pub end_ramp_min_fraction: f64,
    /// Whether to bound u = q̈ by the robot's acceleration limits (an extension of (14) the Panda
    /// needs). Default `true`.
    pub acceleration_limits: bool,
    /// Half-angle α_max of the tool-tilt cone (degrees): when set, the OCP gains the nonlinear
    /// constraint `n_iᵀ n_{d,t,i} ≥ cos α_max` at every predicted step i (the tool axis within
    /// α_max of the desired normal (7) at the predicted position), an extension of (14). Default
    /// none (off: the paper's OCP). Valid: (0, 90] degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tilt_cone_deg: Option<f64>,
    /// Weight w_N on the path terms (12), (13) of the last predicted step h_p: its k_d, k_a and
    /// k_v are multiplied by w_N, a terminal cost standing in for the path beyond the horizon
    /// (an extension of (3); at h_p = 8 the lateral error where the normals twist is a steady
    /// proportional lag, and a heavier last step pulls the prediction's end onto the path).
    /// Default 1 (the paper's cost). Valid: [0, 1e6].
    pub terminal_weight: f64,
}

impl Default for PpfcParameters {
    fn default() -> Self {
        Self {
            horizon: 8,
            dt: 0.010,
            k_u: 6.0e-2,
            k_du: 1.0,
            k_qdot: 6.0,
            k_d: 8.0e4,
            k_a: 6.0e3,
            k_v: 6.0e4,
            desired_speed: 6.0e-3,
            end_ramp_length: 3.0e-3,
            end_ramp_min_fraction: 0.1,
            acceleration_limits: true,
            tilt_cone_deg: None,
            terminal_weight: 1.0,
        }
    }
}

/// The scenario section of these parameters, for error messages.
const SECTION: &str = "controller";

/// Largest cost weight (any of k_u … k_v): 10⁷ times Table I's largest, far beyond any useful
/// tuning and far from overflowing a cost of squared errors.
const MAX_WEIGHT: f64 = 1e12;

impl PpfcParameters {
    /// Longest prediction horizon h_p (steps). The solve time grows about linearly with h_p on
    /// the Riccati path (≈ 375 µs at h_p = 32, so ≈ 2.5 ms at 200, inside a 10 ms cycle) and the
    /// dense QP's matrices quadratically ((7 · 200)² · 8 B ≈ 16 MB each for the Panda, where
    /// h_p = 10,000 would need tens of GB).
    pub const MAX_HORIZON: usize = 200;

    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[controller]`, the first bad key, its valid range
    /// and the value.
    pub fn validate(&self) -> Result<(), PpfcError> {
        count_within(
            self.horizon,
            1..=Self::MAX_HORIZON,
            "steps",
            setting(SECTION, "horizon"),
        )?;
        within(self.dt, (1e-4, 1.0), "s", setting(SECTION, "dt"))?;
        for (key, value) in [
            ("k_u", self.k_u),
            ("k_du", self.k_du),
            ("k_qdot", self.k_qdot),
            ("k_d", self.k_d),
            ("k_a", self.k_a),
            ("k_v", self.k_v),
        ] {
            within(value, (0.0, MAX_WEIGHT), "", setting(SECTION, key))?;
        }
        within(
            self.terminal_weight,
            (0.0, 1e6),
            "",
            setting(SECTION, "terminal_weight"),
        )?;
        within(
            self.desired_speed,
            (0.0, 1.0),
            "m/s",
            setting(SECTION, "desired_speed"),
        )?;
        within(
            self.end_ramp_length,
            (0.0, 10.0),
            "m",
            setting(SECTION, "end_ramp_length"),
        )?;
        if let Some(angle) = self.tilt_cone_deg {
            if !(angle > 0.0 && angle <= 90.0) {
                return Err(setting(SECTION, "tilt_cone_deg")(format!(
                    "must be in (0, 90] degrees, got {}",
                    shown(angle)
                )));
            }
        }
        if !(self.end_ramp_min_fraction > 0.0 && self.end_ramp_min_fraction <= 1.0) {
            return Err(setting(SECTION, "end_ramp_min_fraction")(format!(
                "must be in (0, 1], got {}",
                shown(self.end_ramp_min_fraction)
            )));
        }
        Ok(())
    }

    /// ṗ_d at a point `remaining` metres before the end of the path: full speed, then a linear
    /// ramp over [`PpfcParameters::end_ramp_length`] down to the minimum fraction.
    pub fn speed_before_end(&self, remaining: f64) -> f64 {
        if self.end_ramp_length <= 0.0 {
            return self.desired_speed;
        }
        let fraction = (remaining / self.end_ramp_length).clamp(self.end_ramp_min_fraction, 1.0);
        self.desired_speed * fraction
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_table_1_and_valid() {
        let p = PpfcParameters::default();
        assert_eq!((p.horizon, p.dt, p.k_d, p.k_v), (8, 0.01, 8.0e4, 6.0e4));
        assert!(p.validate().is_ok());
    }

    #[test]
    fn bad_values_are_named_with_their_section_and_range() {
        let message = |p: PpfcParameters| p.validate().unwrap_err().to_string();
        let horizon = message(PpfcParameters {
            horizon: 0,
            ..Default::default()
        });
        assert_eq!(
            horizon,
            "[controller] horizon: must be in 1..=200 steps, got 0"
        );
        let horizon = message(PpfcParameters {
            horizon: 10_000,
            ..Default::default()
        });
        assert!(
            horizon.contains("1..=200") && horizon.contains("10000"),
            "{horizon}"
        );
        let dt = message(PpfcParameters {
            dt: -0.01,
            ..Default::default()
        });
        assert_eq!(dt, "[controller] dt: must be in [0.0001, 1] s, got -0.01");
        let k_v = message(PpfcParameters {
            k_v: f64::NAN,
            ..Default::default()
        });
        assert!(
            k_v.contains("[controller] k_v") && k_v.contains("NaN"),
            "{k_v}"
        );
        let k_a = message(PpfcParameters {
            k_a: 1e300,
            ..Default::default()
        });
        assert!(k_a.contains("[0, 1e12], got 1e300"), "{k_a}");
    }

    #[test]
    fn the_end_ramp_slows_down_but_never_stops() {
        let p = PpfcParameters::default();
        assert_eq!(p.speed_before_end(1.0), 6.0e-3);
        assert!((p.speed_before_end(1.5e-3) - 3.0e-3).abs() < 1e-15);
        assert!((p.speed_before_end(0.0) - 6.0e-4).abs() < 1e-15);
    }
}
