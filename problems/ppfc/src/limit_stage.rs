//! The final limit stage before the robot: joint position, velocity, acceleration and jerk.

use mpc_kinematics::JointLimits;

/// What the limit stage had to do to a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LimitAction {
    /// The change of the command was scaled down to respect the limits.
    pub scaled: bool,
    /// The previous command lay outside the admissible set, so each joint was clamped on its own.
    pub clamped: bool,
    /// The requested command was not finite and was replaced by a controlled stop.
    pub non_finite: bool,
}

/// Makes a joint velocity command (rad/s) safe to send: within ±q̇_max (times a margin), with an
/// acceleration within ±q̈_max and a jerk within ±jerk_max with respect to the previous commands,
/// and slow enough near a position limit that the joint can still stop before it within the
/// acceleration limit (so position and acceleration limits never conflict).
///
/// The change from the previous command is scaled uniformly when possible, so the direction of the
/// joint motion is kept; only when the previous command itself lies outside the admissible set
/// (e.g. after a limit change) is each joint clamped on its own. Never outputs a non-finite value.
///
/// # Allocation
/// Buffers of n entries at construction; [`LimitStage::apply`] does not allocate.
#[derive(Debug, Clone)]
pub struct LimitStage {
    limits: JointLimits,
    margin: f64,
    previous: Vec<f64>,
    previous_acceleration: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl LimitStage {
    /// A limit stage for `limits`, using `margin` ∈ (0, 1] of each limit; starts at rest.
    pub fn new(limits: JointLimits, margin: f64) -> Self {
        let n = limits.velocity_max.len();
        Self {
            limits,
            margin: margin.clamp(f64::EPSILON, 1.0),
            previous: vec![0.0; n],
            previous_acceleration: vec![0.0; n],
            lower: vec![0.0; n],
            upper: vec![0.0; n],
        }
    }

    /// Restarts from a known command and acceleration (e.g. at rest: zeros).
    pub fn reset(&mut self, command: &[f64]) {
        self.previous.copy_from_slice(command);
        self.previous_acceleration.fill(0.0);
    }

    /// The last command sent (rad/s).
    pub fn previous(&self) -> &[f64] {
        &self.previous
    }

    /// Limits `command` in place for joint positions `q` (rad) and period `dt` (s).
    // Joint-indexed loops over five parallel tables read clearer than nested zips.
    #[allow(clippy::needless_range_loop)]
    pub fn apply(&mut self, q: &[f64], dt: f64, command: &mut [f64]) -> LimitAction {
        let mut action = LimitAction::default();
        if command.iter().any(|c| !c.is_finite()) {
            action.non_finite = true;
            command.fill(0.0);
        }
        let m = self.margin;
        let l = &self.limits;
        for j in 0..command.len() {
            let a_prev = self.previous_acceleration[j];
            let jerk = m * l.jerk_max[j] * dt;
            let a_lo = (a_prev - jerk).max(-m * l.acceleration_max[j]);
            let a_hi = (a_prev + jerk).min(m * l.acceleration_max[j]);
            let v = m * l.velocity_max[j];
            let braking = m * l.acceleration_max[j];
            let p_lo = -stopping_speed(q[j] - l.position_min[j], braking, dt);
            let p_hi = stopping_speed(l.position_max[j] - q[j], braking, dt);
            let (reach_lo, reach_hi) = (self.previous[j] + a_lo * dt, self.previous[j] + a_hi * dt);
            let (safe_lo, safe_hi) = (p_lo.max(-v), p_hi.min(v));
            // Rounding on the stopping curve can leave the safe speeds just out of reach: then
            // the reachable speed nearest to them (the hardest braking allowed) is taken.
            let (lower, upper) = (reach_lo.max(safe_lo), reach_hi.min(safe_hi));
            (self.lower[j], self.upper[j]) = if lower <= upper {
                (lower, upper)
            } else if safe_hi < reach_lo {
                (reach_lo, reach_lo)
            } else {
                (reach_hi, reach_hi)
            };
        }
        let previous_admissible = self
            .previous
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .all(|(p, (lo, hi))| {
                // Braking along the stopping curve puts the previous command on its bound:
                // allow for rounding there.
                let slack = 1e-12 * (1.0 + p.abs());
                *lo - slack <= *p && *p <= *hi + slack
            });
        if previous_admissible {
            let mut scale: f64 = 1.0;
            for j in 0..command.len() {
                let delta = command[j] - self.previous[j];
                if delta > 0.0 && self.previous[j] + delta > self.upper[j] {
                    scale = scale.min((self.upper[j] - self.previous[j]) / delta);
                } else if delta < 0.0 && self.previous[j] + delta < self.lower[j] {
                    scale = scale.min((self.lower[j] - self.previous[j]) / delta);
                }
            }
            if scale < 1.0 {
                action.scaled = true;
                for (c, p) in command.iter_mut().zip(&self.previous) {
                    *c = p + scale * (*c - p);
                }
            }
        } else {
            for j in 0..command.len() {
                let clamped = command[j].clamp(self.lower[j], self.upper[j]);
                action.clamped |= clamped != command[j];
                command[j] = clamped;
            }
        }
        for j in 0..command.len() {
            self.previous_acceleration[j] = (command[j] - self.previous[j]) / dt;
            self.previous[j] = command[j];
        }
        action
    }
}

/// The largest speed (rad/s) towards a limit `distance` (rad) away from which the joint can still
/// stop before the limit, decelerating by `braking` (rad/s²) per period `dt` (s). A speed v obeying
/// v²/(2a) + v∆t ≤ d keeps obeying it after one period of full braking (v − a∆t at d − v∆t), and
/// v∆t ≤ d holds on the way, so the position limit is never crossed; the half-step form
/// v²/(2a) + v∆t/2 is not conservative once the last step is shorter than a∆t. Beyond the limit
/// (`distance` < 0) the speed is negative: back towards the admissible range within one period.
fn stopping_speed(distance: f64, braking: f64, dt: f64) -> f64 {
    if distance <= 0.0 {
        return distance / dt;
    }
    let step = braking * dt;
    (step * step + 2.0 * braking * distance).sqrt() - step
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> JointLimits {
        JointLimits {
            position_min: vec![-1.0, -1.0],
            position_max: vec![1.0, 1.0],
            velocity_max: vec![2.0, 2.0],
            acceleration_max: vec![10.0, 10.0],
            jerk_max: vec![5000.0, 5000.0],
        }
    }

    #[test]
    fn adversarial_commands_stay_within_every_limit() {
        let mut stage = LimitStage::new(limits(), 1.0);
        let dt = 0.01;
        let mut q = [0.0, 0.5];
        let mut previous = [0.0, 0.0];
        let mut previous_acceleration = [0.0, 0.0];
        let requests = [[100.0, -100.0], [f64::NAN, 1.0], [-50.0, 50.0], [3.0, 3.0]];
        for step in 0..400 {
            let mut command = requests[step % requests.len()];
            stage.apply(&q, dt, &mut command);
            for j in 0..2 {
                let acceleration = (command[j] - previous[j]) / dt;
                assert!(command[j].is_finite());
                assert!(command[j].abs() <= 2.0 + 1e-12);
                assert!(acceleration.abs() <= 10.0 + 1e-9);
                assert!((acceleration - previous_acceleration[j]).abs() <= 5000.0 * dt + 1e-9);
                q[j] += command[j] * dt;
                assert!((-1.0 - 1e-12..=1.0 + 1e-12).contains(&q[j]), "q = {q:?}");
                previous_acceleration[j] = acceleration;
                previous[j] = command[j];
            }
        }
    }

    #[test]
    fn a_joint_pushed_into_its_limit_brakes_in_time() {
        let mut stage = LimitStage::new(limits(), 1.0);
        let dt = 0.01;
        let mut q = [0.6, -0.6];
        let mut previous = [0.0, 0.0];
        for _ in 0..300 {
            let mut command = [100.0, -100.0];
            stage.apply(&q, dt, &mut command);
            for j in 0..2 {
                assert!(((command[j] - previous[j]) / dt).abs() <= 10.0 + 1e-9);
                q[j] += command[j] * dt;
                assert!(q[j].abs() <= 1.0 + 1e-12, "q = {q:?}");
                previous[j] = command[j];
            }
        }
        // It ends at rest next to the limits.
        assert!(previous.iter().all(|v| v.abs() < 1e-6) && q[0] > 0.99 && q[1] < -0.99);
    }

    #[test]
    fn approaching_a_limit_from_any_distance_never_crosses_it() {
        // The Panda's joint 4 (upper limit −0.0698 rad) at the controller's 0.98 margin.
        let limits = JointLimits {
            position_min: vec![-3.0718],
            position_max: vec![-0.0698],
            velocity_max: vec![2.175],
            acceleration_max: vec![12.5],
            jerk_max: vec![6250.0],
        };
        for start in [-0.0711, -0.0705, -0.072, -0.08, -0.1, -0.5] {
            let mut stage = LimitStage::new(limits.clone(), 0.98);
            let (mut q, mut previous) = (start, 0.0);
            for _ in 0..300 {
                let mut command = [2.0];
                stage.apply(&[q], 0.01, &mut command);
                assert!(((command[0] - previous) / 0.01).abs() <= 12.5 * 0.98 + 1e-9);
                q += command[0] * 0.01;
                assert!(q <= -0.0698 + 1e-12, "from {start}: q = {q}");
                previous = command[0];
            }
        }
    }

    #[test]
    fn the_direction_of_a_feasible_change_is_kept() {
        let mut stage = LimitStage::new(limits(), 1.0);
        let mut command = [1.0, 0.5];
        let action = stage.apply(&[0.0, 0.0], 0.01, &mut command);
        assert!(action.scaled);
        assert!((command[0] - 0.1).abs() < 1e-12 && (command[1] - 0.05).abs() < 1e-12);
    }
}
