//! The controller parameters of Table I.

use serde::{Deserialize, Serialize};

use crate::error::PpfcError;

/// Parameters of the OCP (14), defaults from Table I of the paper (SI units).
///
/// Table I prints ṗ_d as "6.0 × 10⁻³ mm/s"; with the other gains in SI units it is
/// 6.0 × 10⁻³ m/s (6 mm/s), the value used here (at 6 µm/s the velocity term would vanish).
/// ∆t is printed in ms and used in seconds in (1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpfcParameters {
    /// Prediction horizon h_p (steps). Table I: 8.
    pub horizon: usize,
    /// Control period ∆t (s). Table I: 10 ms.
    pub dt: f64,
    /// Input weight k_u of (4) (s⁴/rad² · cost). Table I: 6.0e-2.
    pub k_u: f64,
    /// Input-rate weight k_du of (4). Table I: 1.0.
    pub k_du: f64,
    /// Joint-velocity weight k_q̇ of (4). Table I: 6.0.
    pub k_qdot: f64,
    /// Plane-distance weight k_d of (12) (1/m²). Table I: 8.0e4.
    pub k_d: f64,
    /// Alignment weight k_a of (12). Table I: 6.0e3.
    pub k_a: f64,
    /// Tangential-velocity weight k_v of (13) (s²/m²). Table I: 6.0e4.
    pub k_v: f64,
    /// Desired tangential speed ṗ_d of (13) (m/s). Table I: 6.0e-3 (see the type's docs).
    pub desired_speed: f64,
    /// Path length over which ṗ_d ramps down before the end of the path (m). Default 3 mm.
    pub end_ramp_length: f64,
    /// Smallest fraction of ṗ_d kept during the end ramp, so the end is reached. Default 0.1.
    pub end_ramp_min_fraction: f64,
    /// Whether to bound u = q̈ by the robot's acceleration limits (an extension of (14) the Panda
    /// needs). Default `true`.
    pub acceleration_limits: bool,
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
        }
    }
}

impl PpfcParameters {
    /// Checks every field.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), PpfcError> {
        if self.horizon == 0 {
            return Err(invalid("horizon", "must be at least 1".into()));
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(invalid(
                "dt",
                format!("must be finite and > 0 s, got {}", self.dt),
            ));
        }
        for (field, value) in [
            ("k_u", self.k_u),
            ("k_du", self.k_du),
            ("k_qdot", self.k_qdot),
            ("k_d", self.k_d),
            ("k_a", self.k_a),
            ("k_v", self.k_v),
            ("desired_speed", self.desired_speed),
            ("end_ramp_length", self.end_ramp_length),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(invalid(
                    field,
                    format!("must be finite and ≥ 0, got {value}"),
                ));
            }
        }
        if !(self.end_ramp_min_fraction > 0.0 && self.end_ramp_min_fraction <= 1.0) {
            return Err(invalid(
                "end_ramp_min_fraction",
                format!("must be in (0, 1], got {}", self.end_ramp_min_fraction),
            ));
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

fn invalid(field: &'static str, reason: String) -> PpfcError {
    PpfcError::InvalidParameter { field, reason }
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
    fn bad_values_are_named() {
        let bad = PpfcParameters {
            horizon: 0,
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("`horizon`"));
        let bad = PpfcParameters {
            dt: -0.01,
            ..Default::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("`dt`"));
        let bad = PpfcParameters {
            k_v: f64::NAN,
            ..Default::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("`k_v`"));
        let bad = PpfcParameters {
            k_a: -1.0,
            ..Default::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("`k_a`"));
    }

    #[test]
    fn the_end_ramp_slows_down_but_never_stops() {
        let p = PpfcParameters::default();
        assert_eq!(p.speed_before_end(1.0), 6.0e-3);
        assert!((p.speed_before_end(1.5e-3) - 3.0e-3).abs() < 1e-15);
        assert!((p.speed_before_end(0.0) - 6.0e-4).abs() < 1e-15);
    }
}
