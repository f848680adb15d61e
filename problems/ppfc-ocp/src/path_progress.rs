//! Where the tool is along the path, cycle by cycle: Algorithm 1 with a bound on how far the
//! tracked segment may move in one cycle, and a record of the segments the tool really visited.

use nalgebra::Vector3;

use crate::DesiredPath;

/// The settings of [`PathProgress`] (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathProgressSettings {
    /// Distance (m) before the last path point at which the end counts as reached. Default 20 µm.
    pub completion_tolerance: f64,
    /// Largest lateral distance (m) of the tool to a segment's plane Π_k (d_k of eq. (11)) at
    /// which the segment counts as visited. Default 5 mm: above the 4 mm lateral start offset of
    /// the `start_offset` fault scenario (the tool joins the path within its first segments),
    /// far above the controller's own lateral error (below 1 mm in the default run), and far
    /// below the 290 mm a noisy reading once put the tool off the path while its tracked segment
    /// jumped to the end.
    pub visit_tolerance: f64,
    /// Allowance (m) on the arc length the tracked point may advance in one cycle beyond twice
    /// the distance the tool moved: Algorithm 1 projects on a polyline, and in a turn the
    /// projection can advance faster than the tool. Default 1 mm (four 0.25 mm segments).
    pub jump_allowance: f64,
}

impl Default for PathProgressSettings {
    fn default() -> Self {
        Self {
            completion_tolerance: 20e-6,
            visit_tolerance: 5e-3,
            jump_allowance: 1e-3,
        }
    }
}

/// What [`PathProgress::update`] found for one tool position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressUpdate {
    /// The tracked segment k0 after Algorithm 1.
    pub segment: usize,
    /// λ of the tool position on that segment (m, unclamped).
    pub abscissa: f64,
    /// Arc length of the tracked point along the path (m).
    pub arc_length: f64,
    /// Lateral distance (m) of the tool to the tracked segment's plane Π_k (|d_k| of eq. (11)).
    pub lateral_distance: f64,
    /// Whether Algorithm 1 wanted to move the tracked point further along the path than the tool
    /// could have travelled since the last update, and was held back.
    pub jump_limited: bool,
    /// Whether the end of the path is reached and every segment was visited.
    pub completed: bool,
}

/// Algorithm 1 applied cycle by cycle, made robust to a tool position that jumps (a bad
/// measurement, a noisy encoder): the tracked point may advance along the path by at most twice
/// the distance the tool moved since the last update plus [`PathProgressSettings::jump_allowance`].
/// A segment counts as visited when the tool was tracked on it within
/// [`PathProgressSettings::visit_tolerance`] of its plane and every segment before it was visited
/// too; the path is completed only when the end is reached and every segment was visited, so a
/// tracked segment that runs ahead of a tool far from the path never reports a completed path.
///
/// # Allocation
/// None.
#[derive(Debug, Clone, PartialEq)]
pub struct PathProgress {
    settings: PathProgressSettings,
    segment: usize,
    arc_length: f64,
    last_position: Option<Vector3<f64>>,
    /// Segments 0..visited were visited in order.
    visited: usize,
}

impl PathProgress {
    /// Progress at the start of the path (segment 0, nothing visited).
    pub fn new(settings: PathProgressSettings) -> Self {
        Self {
            settings,
            segment: 0,
            arc_length: 0.0,
            last_position: None,
            visited: 0,
        }
    }

    /// The tracked segment k0.
    pub fn segment(&self) -> usize {
        self.segment
    }

    /// How many segments, from the first, were visited in order.
    pub fn visited_segments(&self) -> usize {
        self.visited
    }

    /// Tracks the tool position `p` (m, base frame) on `path`.
    pub fn update(&mut self, path: &DesiredPath, p: &Vector3<f64>) -> ProgressUpdate {
        let (mut k, mut lambda) = path.closest_segment(p, self.segment);
        let mut jump_limited = false;
        if let Some(last) = self.last_position {
            let allowed = self.arc_length + 2.0 * (p - last).norm() + self.settings.jump_allowance;
            if path.arc_length(k, lambda) > allowed {
                jump_limited = true;
                // Walk Algorithm 1 no further than the segment holding the allowed arc length.
                k = self.segment;
                while k + 1 < path.segment_count() && path.segment(k + 1).arc_start <= allowed {
                    k += 1;
                }
                let segment = path.segment(k);
                lambda = segment.abscissa(p).min(allowed - segment.arc_start);
            }
        }
        let segment = path.segment(k);
        let lateral_distance = segment.plane_distance(p).abs();
        if lateral_distance <= self.settings.visit_tolerance && self.segment <= self.visited {
            self.visited = self.visited.max(k);
        }
        self.segment = k;
        self.arc_length = path.arc_length(k, lambda);
        self.last_position = Some(*p);
        let last = path.segment_count() - 1;
        let at_end = k == last && lambda >= segment.length - self.settings.completion_tolerance;
        if at_end && self.visited == last && lateral_distance <= self.settings.visit_tolerance {
            self.visited = path.segment_count();
        }
        ProgressUpdate {
            segment: k,
            abscissa: lambda,
            arc_length: self.arc_length,
            lateral_distance,
            jump_limited,
            completed: at_end && self.visited == path.segment_count(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(points: usize, spacing: f64) -> DesiredPath {
        DesiredPath::new(
            (0..points)
                .map(|i| Vector3::new(i as f64 * spacing, 0.0, 0.0))
                .collect(),
            vec![Vector3::z(); points],
        )
        .unwrap()
    }

    #[test]
    fn a_tool_that_follows_the_path_completes_it() {
        let path = straight(41, 0.25e-3);
        let mut progress = PathProgress::new(PathProgressSettings::default());
        let mut update = None;
        for i in 0..=200 {
            let p = Vector3::new(i as f64 * 0.05e-3, 0.2e-3, 0.0);
            update = Some(progress.update(&path, &p));
        }
        let update = update.unwrap();
        assert!(update.completed && !update.jump_limited);
        assert_eq!(update.segment, 39);
    }

    #[test]
    fn a_jumping_position_neither_skips_the_path_nor_completes_it() {
        let path = straight(401, 0.25e-3);
        let mut progress = PathProgress::new(PathProgressSettings::default());
        progress.update(&path, &Vector3::new(0.0, 0.0, 0.0));
        // A reading that puts the tool 300 mm off the path, beyond its end.
        let far = progress.update(&path, &Vector3::new(0.2, 0.29, 0.0));
        assert!(!far.completed);
        // It cannot advance further than twice the distance moved, but it was off the path:
        // nothing it passed counts as visited.
        for _ in 0..10 {
            let again = progress.update(&path, &Vector3::new(0.2, 0.29, 0.0));
            assert!(!again.completed);
        }
        let back = progress.update(&path, &Vector3::new(0.1, 0.0, 0.0));
        assert!(!back.completed);
        assert!(progress.visited_segments() < 2);
        // Tracked by Algorithm 1 alone, the jump would have reached the last segment.
        assert_eq!(
            path.closest_segment(&Vector3::new(0.2, 0.29, 0.0), 0).0,
            399
        );
    }

    #[test]
    fn a_jump_along_a_zigzag_is_held_back() {
        // A steep zigzag: 1 mm strokes in y, 0.1 mm apart in x. A point 10 mm along x lies
        // beyond the end of the first ~49 strokes, so Algorithm 1 alone walks 49 mm of path for
        // a 10 mm move.
        let points: Vec<Vector3<f64>> = (0..=200)
            .map(|i| Vector3::new(i as f64 * 0.1e-3, (i % 2) as f64 * 1e-3, 0.0))
            .collect();
        let normals = vec![Vector3::z(); points.len()];
        let path = DesiredPath::new(points, normals).unwrap();
        let target = Vector3::new(10e-3, 0.5e-3, 0.0);
        let (k, lambda) = path.closest_segment(&target, 0);
        assert!(path.arc_length(k, lambda) > 0.04);
        let mut progress = PathProgress::new(PathProgressSettings::default());
        progress.update(&path, &Vector3::zeros());
        let update = progress.update(&path, &target);
        assert!(update.jump_limited);
        let allowed = 2.0 * target.norm() + 1e-3;
        assert!(
            update.arc_length <= allowed + 1e-12,
            "{}",
            update.arc_length
        );
    }
}
