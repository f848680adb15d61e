//! The constraint violation at the last point a solve checked, so that its termination tests and
//! its report do not evaluate the constraints again at the same point.

use mpc_core::Constraints;

/// `set.max_violation(point)` for the last recorded point of a solve (the constraint set does
/// not change within a solve).
///
/// # Allocation
/// [`ViolationCache::record`] allocates when the dimension grows; nothing else does.
#[derive(Debug, Clone)]
pub(crate) struct ViolationCache {
    point: Vec<f64>,
    /// The violation at `point`; NaN when nothing is recorded.
    violation: f64,
}

impl ViolationCache {
    /// Nothing recorded.
    pub(crate) fn new() -> Self {
        Self {
            point: Vec::new(),
            violation: f64::NAN,
        }
    }

    /// Forgets the recorded point: call at the start of every solve (the set may have changed
    /// since the last one).
    pub(crate) fn clear(&mut self) {
        self.violation = f64::NAN;
    }

    /// Records `violation` as the largest violation at `point` of the solve's set.
    pub(crate) fn record(&mut self, point: &[f64], violation: f64) {
        self.point.clear();
        self.point.extend_from_slice(point);
        self.violation = violation;
    }

    /// The largest violation of `set` at `point`: the recorded one when `point` is the
    /// recorded point, else evaluated.
    pub(crate) fn at(&self, set: &Constraints, point: &[f64]) -> f64 {
        if !self.violation.is_nan() && self.point == point {
            self.violation
        } else {
            set.max_violation(point)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_from_the_record_only_at_the_recorded_point() {
        let set = Constraints::with_bounds(vec![0.0; 2], vec![1.0; 2]).unwrap();
        let mut cache = ViolationCache::new();
        assert_eq!(cache.at(&set, &[2.0, 0.5]), 1.0);
        // A recorded value (deliberately not the set's) is returned at its point only.
        cache.record(&[2.0, 0.5], 7.0);
        assert_eq!(cache.at(&set, &[2.0, 0.5]), 7.0);
        assert_eq!(cache.at(&set, &[2.0, 0.25]), 1.0);
        assert_eq!(cache.at(&set, &[-0.0, 0.5]), cache.at(&set, &[0.0, 0.5]));
        cache.clear();
        assert_eq!(cache.at(&set, &[2.0, 0.5]), 1.0);
    }
}
