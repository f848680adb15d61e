//! Error statistics of Table II: RMS, standard deviation, maximum, mean and percentiles.

use super::checks::invalid;
use super::ExperimentError;

/// Summary statistics of a set of errors (in the values' unit, e.g. m or rad).
///
/// `std` is the population standard deviation (divided by N), so that rms² = mean² + std².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorStatistics {
    /// Number of values.
    pub count: usize,
    /// Root mean square √(Σ v² / N).
    pub rms: f64,
    /// Population standard deviation √(Σ (v − mean)² / N).
    pub std: f64,
    /// Largest absolute value.
    pub max: f64,
    /// Arithmetic mean.
    pub mean: f64,
}

impl ErrorStatistics {
    /// The statistics of `values`.
    ///
    /// # Errors
    /// [`ExperimentError::Empty`] or [`ExperimentError::NonFinite`] naming `values`.
    pub fn from_values(values: &[f64]) -> Result<Self, ExperimentError> {
        if values.is_empty() {
            return Err(ExperimentError::Empty { which: "values" });
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(ExperimentError::NonFinite {
                which: "values",
                index,
            });
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        let mean_square = values.iter().map(|v| v * v).sum::<f64>() / n;
        Ok(Self {
            count: values.len(),
            rms: mean_square.sqrt(),
            std: variance.sqrt(),
            max: values.iter().fold(0.0, |m, v| m.max(v.abs())),
            mean,
        })
    }
}

/// The `p`-th percentile (p ∈ [0, 100]) of the ascending `sorted` values, by linear interpolation
/// between the closest ranks: rank p/100 · (N − 1), as NumPy's default.
///
/// # Errors
/// [`ExperimentError::Empty`], [`ExperimentError::NonFinite`] or [`ExperimentError::NotSorted`]
/// naming `sorted`; [`ExperimentError::InvalidParameter`] naming `p` outside [0, 100].
pub fn percentile(sorted: &[f64], p: f64) -> Result<f64, ExperimentError> {
    if !(0.0..=100.0).contains(&p) {
        return Err(invalid(
            "percentile",
            "p",
            format!("must be in [0, 100], got {p}"),
        ));
    }
    if sorted.is_empty() {
        return Err(ExperimentError::Empty { which: "sorted" });
    }
    if let Some(index) = sorted.iter().position(|v| !v.is_finite()) {
        return Err(ExperimentError::NonFinite {
            which: "sorted",
            index,
        });
    }
    if let Some(index) = sorted.windows(2).position(|w| w[1] < w[0]) {
        return Err(ExperimentError::NotSorted {
            which: "sorted",
            index: index + 1,
        });
    }
    let rank = p / 100.0 * (sorted.len() - 1) as f64;
    let low = rank.floor() as usize;
    let high = (low + 1).min(sorted.len() - 1);
    let fraction = rank - low as f64;
    Ok(sorted[low] + (sorted[high] - sorted[low]) * fraction)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_of_hand_checked_data() {
        // mean 2.5, Σv² = 30 → rms √7.5, variance 1.25.
        let s = ErrorStatistics::from_values(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(s.count, 4);
        assert_eq!(s.mean, 2.5);
        assert!((s.rms - 7.5f64.sqrt()).abs() < 1e-15);
        assert!((s.std - 1.25f64.sqrt()).abs() < 1e-15);
        assert_eq!(s.max, 4.0);
        assert!((s.rms.powi(2) - s.mean.powi(2) - s.std.powi(2)).abs() < 1e-14);
        // Signed errors: max is the largest magnitude.
        let s = ErrorStatistics::from_values(&[-3.0, 1.0, 2.0]).unwrap();
        assert_eq!((s.max, s.mean), (3.0, 0.0));
        assert!((s.std - (14.0f64 / 3.0).sqrt()).abs() < 1e-15);
        let s = ErrorStatistics::from_values(&[0.266e-3]).unwrap();
        assert_eq!((s.rms, s.std, s.max), (0.266e-3, 0.0, 0.266e-3));
    }

    #[test]
    fn percentiles_interpolate_between_ranks() {
        let v = [1.0, 2.0, 4.0, 8.0, 16.0];
        assert_eq!(percentile(&v, 0.0).unwrap(), 1.0);
        assert_eq!(percentile(&v, 100.0).unwrap(), 16.0);
        assert_eq!(percentile(&v, 50.0).unwrap(), 4.0);
        // Rank 0.95 · 4 = 3.8: 8 + 0.8 · 8.
        assert!((percentile(&v, 95.0).unwrap() - 14.4).abs() < 1e-12);
        assert_eq!(percentile(&[7.0], 30.0).unwrap(), 7.0);
    }

    #[test]
    fn bad_inputs_are_named() {
        assert_eq!(
            ErrorStatistics::from_values(&[]),
            Err(ExperimentError::Empty { which: "values" })
        );
        assert_eq!(
            ErrorStatistics::from_values(&[1.0, f64::NAN]),
            Err(ExperimentError::NonFinite {
                which: "values",
                index: 1
            })
        );
        assert_eq!(
            percentile(&[1.0, 3.0, 2.0], 50.0),
            Err(ExperimentError::NotSorted {
                which: "sorted",
                index: 2
            })
        );
        assert!(matches!(
            percentile(&[1.0], 101.0),
            Err(ExperimentError::InvalidParameter { field: "p", .. })
        ));
        assert!(matches!(
            percentile(&[1.0], f64::NAN),
            Err(ExperimentError::InvalidParameter { field: "p", .. })
        ));
        assert_eq!(
            percentile(&[], 50.0),
            Err(ExperimentError::Empty { which: "sorted" })
        );
    }
}
