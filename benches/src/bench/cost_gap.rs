//! The relative gap of each solver's cost to the best cost found on the same state.

/// The mean relative cost gap of each configuration to the best cost any configuration found on
/// the same state.
///
/// `costs[r][s]` is the cost configuration `r` reached on state `s` (every configuration solved
/// the same states). Costs are shifted by `shift` first so they are non-negative: the PPFC cost
/// is a sum of squares minus k_a·h_p (−(nᵀn_d)² = ‖n × n_d‖² − 1), so `shift = k_a·h_p` (with a
/// terminal weight w_N, k_a·(h_p − 1 + w_N): the negated Gauss-Newton cost offset). The gap of
/// `r` on `s` is `(c_rs − b_s) / b_s` with `b_s` the smallest finite shifted cost on `s` (an
/// absolute gap if `b_s` is 0); a non-finite cost has an infinite gap. Returns one mean per
/// configuration (0 for a configuration without states).
///
/// # Example
/// ```
/// use mpc_benches::bench::mean_cost_gaps;
/// // Two solvers, two states; the shift of 10 makes the costs 2, 4 and 2, 2.
/// let gaps = mean_cost_gaps(&[vec![-8.0, -6.0], vec![-8.0, -8.0]], 10.0);
/// assert_eq!(gaps, [0.5, 0.0]);
/// ```
pub fn mean_cost_gaps(costs: &[Vec<f64>], shift: f64) -> Vec<f64> {
    let states = costs.iter().map(Vec::len).min().unwrap_or(0);
    let best: Vec<f64> = (0..states)
        .map(|s| {
            costs
                .iter()
                .map(|c| c[s] + shift)
                .filter(|c| c.is_finite())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    costs
        .iter()
        .map(|c| {
            if states == 0 {
                return 0.0;
            }
            let total: f64 = best
                .iter()
                .zip(c)
                .map(|(b, c)| {
                    let shifted = c + shift;
                    if !shifted.is_finite() || !b.is_finite() {
                        f64::INFINITY
                    } else if *b > 0.0 {
                        (shifted - b) / b
                    } else {
                        shifted - b
                    }
                })
                .sum();
            total / states as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_are_relative_to_the_best_shifted_cost_per_state() {
        // Shift 100: state 0 costs 1, 1.5, 1.01; state 1 costs 3, 2, 2.
        let costs = vec![vec![-99.0, -97.0], vec![-98.5, -98.0], vec![-98.99, -98.0]];
        let gaps = mean_cost_gaps(&costs, 100.0);
        assert!((gaps[0] - 0.25).abs() < 1e-12, "{gaps:?}");
        assert!((gaps[1] - 0.25).abs() < 1e-12, "{gaps:?}");
        assert!((gaps[2] - 0.005).abs() < 1e-12, "{gaps:?}");
    }

    #[test]
    fn the_best_configuration_has_no_gap_and_failures_an_infinite_one() {
        let costs = vec![vec![-5.0, -4.0], vec![f64::NAN, -4.0], vec![-5.0, -4.0]];
        let gaps = mean_cost_gaps(&costs, 5.0);
        assert_eq!(gaps[0], 0.0);
        assert!(gaps[1].is_infinite());
        // The best shifted cost on state 0 is 0: the gap there is absolute.
        let gaps = mean_cost_gaps(&[vec![-5.0], vec![-4.5]], 5.0);
        assert_eq!(gaps, [0.0, 0.5]);
        assert!(mean_cost_gaps(&[], 1.0).is_empty());
    }
}
