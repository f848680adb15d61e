//! Summary statistics of solve times.

use serde::{Deserialize, Serialize};

/// Mean, median, 99th percentile and maximum of a sample (µs in the report).
///
/// Percentiles are nearest-rank: p50 of 1, 2, 3, 4 is 2, p99 of 100 values is the 99th smallest.
/// An empty sample gives NaN everywhere.
///
/// # Example
/// ```
/// use mpc_benches::bench::TimeSummary;
/// let summary = TimeSummary::of(&[4.0, 1.0, 3.0, 2.0]);
/// assert_eq!((summary.mean, summary.p50, summary.p99, summary.max), (2.5, 2.0, 4.0, 4.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeSummary {
    /// Arithmetic mean.
    pub mean: f64,
    /// Median (nearest rank).
    pub p50: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

impl TimeSummary {
    /// The summary of `values`.
    pub fn of(values: &[f64]) -> Self {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let mean = sorted.iter().sum::<f64>() / sorted.len() as f64;
        Self {
            mean,
            p50: nearest_rank(&sorted, 0.50),
            p99: nearest_rank(&sorted, 0.99),
            max: sorted.last().copied().unwrap_or(f64::NAN),
        }
    }
}

/// The nearest-rank `fraction` quantile of an ascending sample (NaN when empty).
fn nearest_rank(sorted: &[f64], fraction: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = (fraction * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let values: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        let summary = TimeSummary::of(&values);
        assert_eq!((summary.p50, summary.p99, summary.max), (50.0, 99.0, 100.0));
        assert_eq!(summary.mean, 50.5);
        assert_eq!(TimeSummary::of(&[7.0]).p99, 7.0);
        assert!(TimeSummary::of(&[]).mean.is_nan());
    }
}
