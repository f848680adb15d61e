//! The predicted tool positions of the last evaluation, kept in the workspace so that the mode
//! search of Algorithm 2 (the closest segment of each predicted position) does not run the
//! forward kinematics again at a µ the solver has just evaluated.

use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::Vector3;

/// The source of problem generations: every problem and every change of a problem's data takes
/// a new one, so a generation names one set of data for the life of the process.
static GENERATIONS: AtomicU64 = AtomicU64::new(1);

/// A generation no problem has had before (never 0, which marks an empty cache).
pub(crate) fn next_generation() -> u64 {
    GENERATIONS.fetch_add(1, Ordering::Relaxed)
}

/// Tool positions p_i (m, base frame) of every predicted stage for one µ of one problem
/// generation.
///
/// # Allocation
/// Sized once by [`PositionCache::new`]; nothing allocates after.
#[derive(Debug, Clone)]
pub(crate) struct PositionCache {
    /// The generation of the problem the positions are for; 0 while they are not complete.
    generation: u64,
    /// The µ they are for.
    mu: Vec<f64>,
    positions: Vec<Vector3<f64>>,
}

impl PositionCache {
    /// An empty cache for `horizon` stages and µ of `dimension` entries.
    pub(crate) fn new(horizon: usize, dimension: usize) -> Self {
        Self {
            generation: 0,
            mu: vec![0.0; dimension],
            positions: vec![Vector3::zeros(); horizon],
        }
    }

    /// Forgets the positions (an evaluation is about to overwrite them).
    pub(crate) fn invalidate(&mut self) {
        self.generation = 0;
    }

    /// Stores the position of stage `stage` of the evaluation in progress.
    pub(crate) fn set(&mut self, stage: usize, position: Vector3<f64>) {
        self.positions[stage] = position;
    }

    /// Marks the stored positions as those of every stage at `mu` for problem `generation`.
    pub(crate) fn complete(&mut self, generation: u64, mu: &[f64]) {
        self.mu.copy_from_slice(mu);
        self.generation = generation;
    }

    /// The positions at `mu` for problem `generation`, when they are the stored ones.
    pub(crate) fn positions(&self, generation: u64, mu: &[f64]) -> Option<&[Vector3<f64>]> {
        let stored = self.generation != 0 && self.generation == generation && self.mu == mu;
        stored.then_some(&self.positions[..])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_returned_only_for_their_generation_and_mu() {
        let mut cache = PositionCache::new(2, 3);
        let (first, second) = (next_generation(), next_generation());
        assert_ne!(first, second);
        assert!(cache.positions(first, &[0.0; 3]).is_none());
        cache.set(0, Vector3::x());
        cache.set(1, Vector3::y());
        cache.complete(first, &[1.0, 2.0, 3.0]);
        assert_eq!(
            cache.positions(first, &[1.0, 2.0, 3.0]),
            Some(&[Vector3::x(), Vector3::y()][..])
        );
        assert!(cache.positions(second, &[1.0, 2.0, 3.0]).is_none());
        assert!(cache.positions(first, &[1.0, 2.0, 3.5]).is_none());
        cache.invalidate();
        assert!(cache.positions(first, &[1.0, 2.0, 3.0]).is_none());
    }
}
