//! The final limit stage before the robot: joint position, velocity, acceleration and jerk.

use mpc_kinematics::JointLimits;

use ppfc_ocp::PpfcError;

/// What the limit stage had to do to a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LimitAction {
    /// The change of the command was scaled down to respect the limits.
    pub scaled: bool,
    /// The previous command lay outside the admissible set, so each joint was clamped on its own.
    pub clamped: bool,
    /// The requested command was not finite and was replaced by a controlled stop.
    pub non_finite: bool,
    /// A joint position was not finite, so that joint was braked towards rest (its distance to
    /// its position limits is unknown).
    pub unknown_position: bool,
}

/// Makes a joint velocity command (rad/s) safe to send: within ±q̇_max (times a margin), with an
/// acceleration within ±q̈_max and a jerk within ±jerk_max with respect to the previous commands,
/// and slow enough near a position limit that the joint can still stop before it within the
/// acceleration limit (so position and acceleration limits never conflict).
///
/// The change from the previous command is scaled uniformly when possible, so the direction of the
/// joint motion is kept; only when the previous command itself lies outside the admissible set
/// (e.g. after a limit change) is each joint clamped on its own.
///
/// # Guarantees, in every state
/// Whatever the request and the joint positions (finite or not, inside or beyond the position
/// range), every output is finite and within ±margin·q̇_max. The acceleration with respect to the
/// previous output is within ±margin·q̈_max, and the jerk within ±margin·jerk_max whenever
/// margin·jerk_max·∆t ≥ 2·margin·q̈_max (the jerk limit then never binds harder than the
/// acceleration limit: the Panda at ∆t = 10 ms has 61 ≥ 39 rad/s² at the margin); for a robot
/// with a lower jerk limit, the velocity and acceleration limits take precedence where the three
/// cannot all hold. A joint read beyond a position limit is moved back at a speed the
/// acceleration limit allows (the mirrored stopping curve), never pushed further out; a joint
/// whose position is not finite is braked towards rest. An infinite acceleration or jerk limit
/// (unknown) is taken as no limit on that quantity; the velocity limit always applies.
///
/// The stopping curve allows for a `response_delay` (s) between a command and the joint's
/// response (a first-order lag's time constant plus the latency), so that a joint that follows
/// the command late still stops before its limit: it brakes one delay earlier, and the distance
/// to each limit is shortened by the travel the joint still owes the commands already sent,
/// bounded by the delay times the largest command towards that limit over the last six delays
/// (a first-order lag with time constant τ owes at most τ times its input's recent peak, the
/// latency L at most L times it; after six time constants the older input weighs e⁻⁶).
///
/// # Allocation
/// Buffers of n entries at construction; [`LimitStage::apply`] does not allocate.
#[derive(Debug, Clone)]
pub struct LimitStage {
    limits: JointLimits,
    margin: f64,
    response_delay: f64,
    position_margin: f64,
    previous: Vec<f64>,
    /// The last `window` commands, joint-major ring buffer (rad/s): what the joints may still
    /// owe travel to.
    history: Vec<f64>,
    /// Commands kept per joint in `history` (1 without a response delay).
    window: usize,
    /// Next slot of `history` to write.
    head: usize,
    previous_acceleration: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl LimitStage {
    /// A limit stage for `limits`, using `margin` ∈ (0, 1] of each limit; starts at rest, with no
    /// response delay.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] for a margin outside (0, 1], tables of different lengths,
    /// a velocity limit that is not finite and positive, an acceleration or jerk limit that is not
    /// positive (infinity: no limit), or position bounds that are NaN or inverted.
    pub fn new(limits: JointLimits, margin: f64) -> Result<Self, PpfcError> {
        if !(margin > 0.0 && margin <= 1.0) {
            return Err(invalid(
                "limit_margin",
                format!("must be in (0, 1], got {margin}"),
            ));
        }
        let n = limits.velocity_max.len();
        let tables = [
            ("position_min", &limits.position_min),
            ("position_max", &limits.position_max),
            ("acceleration_max", &limits.acceleration_max),
            ("jerk_max", &limits.jerk_max),
        ];
        for (name, table) in tables {
            if table.len() != n {
                return Err(invalid(
                    "limits",
                    format!("{name} has {} entries, velocity_max {n}", table.len()),
                ));
            }
        }
        for j in 0..n {
            let (lo, hi) = (limits.position_min[j], limits.position_max[j]);
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(invalid(
                    "limits",
                    format!("joint {j}: position bounds [{lo}, {hi}] are not an interval"),
                ));
            }
            let v = limits.velocity_max[j];
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(
                    "limits",
                    format!("joint {j}: velocity_max {v} must be finite and > 0"),
                ));
            }
            for (name, value) in [
                ("acceleration_max", limits.acceleration_max[j]),
                ("jerk_max", limits.jerk_max[j]),
            ] {
                if value.is_nan() || value <= 0.0 {
                    return Err(invalid(
                        "limits",
                        format!("joint {j}: {name} {value} must be > 0 (infinity: no limit)"),
                    ));
                }
            }
        }
        Ok(Self {
            limits,
            margin,
            response_delay: 0.0,
            position_margin: 0.0,
            previous: vec![0.0; n],
            history: vec![0.0; n],
            window: 1,
            head: 0,
            previous_acceleration: vec![0.0; n],
            lower: vec![0.0; n],
            upper: vec![0.0; n],
        })
    }

    /// The same stage allowing for a response delay (s) of the joints to a command in its
    /// stopping curve (see the type's docs), for a control period `dt` (s): the stage keeps the
    /// commands of the last six delays (at least one) to bound the travel they still owe.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] for a delay outside [0, 10] s or a period outside
    /// (0, 10] s.
    pub fn with_response_delay(mut self, response_delay: f64, dt: f64) -> Result<Self, PpfcError> {
        if !(response_delay.is_finite() && (0.0..=10.0).contains(&response_delay)) {
            return Err(invalid(
                "response_delay",
                format!("must be in [0, 10] s, got {response_delay}"),
            ));
        }
        if !(dt.is_finite() && dt > 0.0 && dt <= 10.0) {
            return Err(invalid("dt", format!("must be in (0, 10] s, got {dt}")));
        }
        self.response_delay = response_delay;
        self.window = (6.0 * response_delay / dt).ceil() as usize + 1;
        self.history = vec![0.0; self.window * self.previous.len()];
        self.fill_history();
        Ok(self)
    }

    /// The same stage keeping every joint `position_margin` (rad or m) inside its position range,
    /// for the measurement noise of the positions it is given (so that the true joint, not only
    /// the measured one, stays within its limits).
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] for a margin that is not finite or is negative.
    pub fn with_position_margin(mut self, position_margin: f64) -> Result<Self, PpfcError> {
        let narrowest = self
            .limits
            .position_min
            .iter()
            .zip(&self.limits.position_max)
            .map(|(lo, hi)| hi - lo)
            .fold(f64::INFINITY, f64::min);
        if !(position_margin.is_finite() && position_margin >= 0.0)
            || 2.0 * position_margin >= narrowest
        {
            return Err(invalid(
                "position_margin",
                format!(
                    "must be finite, ≥ 0 and less than half the narrowest joint range (twice \
                     the margin, {}, must be below that range, {narrowest}), got \
                     {position_margin}",
                    2.0 * position_margin
                ),
            ));
        }
        self.position_margin = position_margin;
        Ok(self)
    }

    /// The joint limits the stage enforces (before the margin).
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// The fraction of each limit the stage allows.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// Restarts from a known command (rad/s) with zero acceleration (e.g. at rest: zeros). Entries
    /// that are not finite are taken as 0, and each is clamped to ±margin·q̇_max; a command of the
    /// wrong length is ignored.
    pub fn reset(&mut self, command: &[f64]) {
        if command.len() != self.previous.len() {
            return;
        }
        for (j, (p, c)) in self.previous.iter_mut().zip(command).enumerate() {
            let v = self.margin * self.limits.velocity_max[j];
            *p = if c.is_finite() { c.clamp(-v, v) } else { 0.0 };
        }
        self.fill_history();
        self.previous_acceleration.fill(0.0);
    }

    /// Fills the command history with the last command, as if it had been held for the whole
    /// window.
    fn fill_history(&mut self) {
        let w = self.window;
        for (j, p) in self.previous.iter().enumerate() {
            self.history[j * w..(j + 1) * w].fill(*p);
        }
        self.head = 0;
    }

    /// The last command sent (rad/s).
    pub fn previous(&self) -> &[f64] {
        &self.previous
    }

    /// Limits `command` (rad/s) in place for joint positions `q` (rad) and period `dt` (s).
    ///
    /// # Errors
    /// [`PpfcError::InvalidState`] when `q` or `command` does not have one entry per joint, or
    /// `dt` is not in (0, 10] s; nothing is changed then.
    // Joint-indexed loops over five parallel tables read clearer than nested zips.
    #[allow(clippy::needless_range_loop)]
    pub fn apply(
        &mut self,
        q: &[f64],
        dt: f64,
        command: &mut [f64],
    ) -> Result<LimitAction, PpfcError> {
        let n = self.previous.len();
        if q.len() != n || command.len() != n {
            return Err(PpfcError::InvalidState {
                what: "limit stage input",
                reason: format!(
                    "expected {n} joint positions and {n} commands, got {} and {}",
                    q.len(),
                    command.len()
                ),
            });
        }
        if !(dt.is_finite() && dt > 0.0 && dt <= 10.0) {
            return Err(PpfcError::InvalidState {
                what: "limit stage period",
                reason: format!("dt must be in (0, 10] s, got {dt}"),
            });
        }
        let mut action = LimitAction::default();
        if command.iter().any(|c| !c.is_finite()) {
            action.non_finite = true;
            command.fill(0.0);
        }
        let m = self.margin;
        let l = &self.limits;
        let horizon = dt + self.response_delay;
        for j in 0..n {
            let a_prev = self.previous_acceleration[j];
            let jerk = m * l.jerk_max[j] * dt;
            let a_max = m * l.acceleration_max[j];
            let a_lo = (a_prev - jerk).max(-a_max);
            let a_hi = (a_prev + jerk).min(a_max);
            let v = m * l.velocity_max[j];
            let recent = &self.history[j * self.window..(j + 1) * self.window];
            let owed_up = self.position_margin
                + self.response_delay * recent.iter().fold(0.0_f64, |m, c| m.max(*c));
            let owed_down = self.position_margin
                + self.response_delay * recent.iter().fold(0.0_f64, |m, c| m.max(-c));
            let (p_lo, p_hi) = if q[j].is_finite() {
                (
                    -stopping_speed(q[j] - l.position_min[j] - owed_down, a_max, horizon),
                    stopping_speed(l.position_max[j] - q[j] - owed_up, a_max, horizon),
                )
            } else {
                action.unknown_position = true;
                (0.0, 0.0)
            };
            let (reach_lo, reach_hi) = (
                (self.previous[j] + a_lo * dt).clamp(-v, v),
                (self.previous[j] + a_hi * dt).clamp(-v, v),
            );
            let (safe_lo, safe_hi) = (p_lo.clamp(-v, v), p_hi.clamp(-v, v));
            let (lower, upper) = (reach_lo.max(safe_lo), reach_hi.min(safe_hi));
            (self.lower[j], self.upper[j]) = if lower <= upper {
                (lower, upper)
            } else {
                // The safe speeds are out of reach (rounding on the stopping curve, a joint beyond
                // its limit, or a low jerk limit): the reachable speed nearest to them, the
                // hardest change allowed, within the velocity limit.
                let nearest = if reach_hi < safe_lo {
                    reach_hi
                } else {
                    reach_lo
                };
                let nearest = nearest.clamp(-v, v);
                (nearest, nearest)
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
            for j in 0..n {
                let delta = command[j] - self.previous[j];
                if delta > 0.0 && self.previous[j] + delta > self.upper[j] {
                    scale = scale.min((self.upper[j] - self.previous[j]) / delta);
                } else if delta < 0.0 && self.previous[j] + delta < self.lower[j] {
                    scale = scale.min((self.lower[j] - self.previous[j]) / delta);
                }
            }
            let scale = scale.max(0.0);
            if scale < 1.0 {
                action.scaled = true;
                for (c, p) in command.iter_mut().zip(&self.previous) {
                    *c = p + scale * (*c - p);
                }
            }
            // Rounding of the uniform scaling: never beyond a bound.
            for j in 0..n {
                let (lo, hi) = (
                    self.lower[j].min(self.previous[j]),
                    self.upper[j].max(self.previous[j]),
                );
                command[j] = command[j].clamp(lo, hi);
            }
        } else {
            for j in 0..n {
                let clamped = command[j].clamp(self.lower[j], self.upper[j]);
                action.clamped |= clamped != command[j];
                command[j] = clamped;
            }
        }
        for j in 0..n {
            self.history[j * self.window + self.head] = command[j];
        }
        self.head = (self.head + 1) % self.window;
        for j in 0..n {
            self.previous_acceleration[j] = (command[j] - self.previous[j]) / dt;
            self.previous[j] = command[j];
        }
        Ok(action)
    }
}

fn invalid(field: &'static str, reason: String) -> PpfcError {
    PpfcError::InvalidParameter { field, reason }
}

/// The largest speed (rad/s) towards a limit `distance` (rad) away from which the joint can still
/// stop before the limit, decelerating by `braking` (rad/s², infinite: at once) after responding
/// within `horizon` (s: the period plus the response delay). A speed v obeying
/// v²/(2a) + v∆t ≤ d keeps obeying it after one period of full braking (v − a∆t at d − v∆t), and
/// v∆t ≤ d holds on the way, so the position limit is never crossed; the half-step form
/// v²/(2a) + v∆t/2 is not conservative once the last step is shorter than a∆t. Beyond the limit
/// (`distance` < 0) the speed is negative: back towards the admissible range, at the speed from
/// which the joint could stop on the limit (the mirrored curve).
fn stopping_speed(distance: f64, braking: f64, horizon: f64) -> f64 {
    if distance < 0.0 {
        return -stopping_speed(-distance, braking, horizon);
    }
    if distance == f64::INFINITY {
        return f64::INFINITY;
    }
    if braking == f64::INFINITY {
        return distance / horizon;
    }
    let step = braking * horizon;
    let speed = (step * step + 2.0 * braking * distance).sqrt() - step;
    // An overflow (inf − inf) allows no speed towards the limit rather than any.
    if speed.is_nan() {
        0.0
    } else {
        speed
    }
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
        let mut stage = LimitStage::new(limits(), 1.0).unwrap();
        let dt = 0.01;
        let mut q = [0.0, 0.5];
        let mut previous = [0.0, 0.0];
        let mut previous_acceleration = [0.0, 0.0];
        let requests = [[100.0, -100.0], [f64::NAN, 1.0], [-50.0, 50.0], [3.0, 3.0]];
        for step in 0..400 {
            let mut command = requests[step % requests.len()];
            stage.apply(&q, dt, &mut command).unwrap();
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
        let mut stage = LimitStage::new(limits(), 1.0).unwrap();
        let dt = 0.01;
        let mut q = [0.6, -0.6];
        let mut previous = [0.0, 0.0];
        for _ in 0..300 {
            let mut command = [100.0, -100.0];
            stage.apply(&q, dt, &mut command).unwrap();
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
            let mut stage = LimitStage::new(limits.clone(), 0.98).unwrap();
            let (mut q, mut previous) = (start, 0.0);
            for _ in 0..300 {
                let mut command = [2.0];
                stage.apply(&[q], 0.01, &mut command).unwrap();
                assert!(((command[0] - previous) / 0.01).abs() <= 12.5 * 0.98 + 1e-9);
                q += command[0] * 0.01;
                assert!(q <= -0.0698 + 1e-12, "from {start}: q = {q}");
                previous = command[0];
            }
        }
    }

    #[test]
    fn the_direction_of_a_feasible_change_is_kept() {
        let mut stage = LimitStage::new(limits(), 1.0).unwrap();
        let mut command = [1.0, 0.5];
        let action = stage.apply(&[0.0, 0.0], 0.01, &mut command).unwrap();
        assert!(action.scaled);
        assert!((command[0] - 0.1).abs() < 1e-12 && (command[1] - 0.05).abs() < 1e-12);
    }

    /// Checks one output of a stage against the full limits (the margin leaves room for rounding)
    /// and returns its acceleration.
    fn check_output(
        limits: &JointLimits,
        command: &[f64],
        previous: &[f64],
        previous_acceleration: &[f64],
        dt: f64,
    ) -> Vec<f64> {
        let mut accelerations = Vec::with_capacity(command.len());
        for j in 0..command.len() {
            assert!(command[j].is_finite(), "joint {j}: {command:?}");
            assert!(
                command[j].abs() <= limits.velocity_max[j] * (1.0 + 1e-12),
                "joint {j}: speed {} beyond {}",
                command[j],
                limits.velocity_max[j]
            );
            let acceleration = (command[j] - previous[j]) / dt;
            assert!(
                acceleration.abs() <= limits.acceleration_max[j] * (1.0 + 1e-9),
                "joint {j}: acceleration {acceleration} beyond {}",
                limits.acceleration_max[j]
            );
            let jerk = (acceleration - previous_acceleration[j]) / dt;
            assert!(
                jerk.abs() <= limits.jerk_max[j] * (1.0 + 1e-9),
                "joint {j}: jerk {jerk} beyond {}",
                limits.jerk_max[j]
            );
            accelerations.push(acceleration);
        }
        accelerations
    }

    #[test]
    fn joints_read_beyond_their_limits_move_back_within_every_rate_limit() {
        // The Panda: joint 4 read 0.05 rad beyond its upper limit and joint 1 0.5 rad beyond its
        // lower one, with a request far beyond the limits (the issue's −4.96 rad/s case).
        let chain = mpc_kinematics::Chain::panda();
        let limits = chain.limits().clone();
        let mut stage = LimitStage::new(limits.clone(), 0.98).unwrap();
        let dt = 0.01;
        let mut q = mpc_kinematics::PANDA_READY.to_vec();
        q[3] = limits.position_max[3] + 0.05;
        q[0] = limits.position_min[0] - 0.5;
        let (mut previous, mut previous_acceleration) = (vec![0.0; 7], vec![0.0; 7]);
        for cycle in 0..400 {
            let mut command = [5.0, -5.0, 3.0, 10.0, -2.0, 1.0, -4.0];
            if cycle % 3 == 0 {
                command.iter_mut().for_each(|c| *c = -*c);
            }
            stage.apply(&q, dt, &mut command).unwrap();
            previous_acceleration =
                check_output(&limits, &command, &previous, &previous_acceleration, dt);
            previous = command.to_vec();
            let before = q.clone();
            for j in 0..7 {
                q[j] += command[j] * dt;
            }
            // Never further out than it was.
            assert!(q[3] <= before[3].max(limits.position_max[3]) + 1e-12);
            assert!(q[0] >= before[0].min(limits.position_min[0]) - 1e-12);
        }
        // Both joints are back within their range.
        assert!(q[3] <= limits.position_max[3] + 1e-9 && q[0] >= limits.position_min[0] - 1e-9);
    }

    #[test]
    fn unknown_rate_limits_and_unknown_positions_still_give_bounded_commands() {
        let limits = JointLimits {
            acceleration_max: vec![f64::INFINITY, f64::INFINITY],
            jerk_max: vec![f64::INFINITY, f64::INFINITY],
            ..limits()
        };
        let mut stage = LimitStage::new(limits, 1.0).unwrap();
        let mut command = [1e300, -1e300];
        let action = stage.apply(&[1e10, f64::NAN], 0.01, &mut command).unwrap();
        assert!(action.unknown_position);
        assert!(command.iter().all(|c| c.is_finite() && c.abs() <= 2.0));
        // Joint 1, position unknown, is at rest; joint 0, far beyond its upper limit, moves back.
        assert_eq!(command[1], 0.0);
        assert_eq!(command[0], -2.0);
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        let mut stage = LimitStage::new(limits(), 1.0).unwrap();
        assert!(stage.apply(&[0.0], 0.01, &mut [0.0, 0.0]).is_err());
        assert!(stage.apply(&[0.0, 0.0], 0.01, &mut [0.0]).is_err());
        assert!(stage.apply(&[0.0, 0.0], f64::NAN, &mut [0.0, 0.0]).is_err());
        assert!(stage.apply(&[0.0, 0.0], 0.0, &mut [0.0, 0.0]).is_err());
        let mut bad = limits();
        bad.velocity_max[1] = f64::INFINITY;
        assert!(LimitStage::new(bad, 1.0).is_err());
        assert!(LimitStage::new(limits(), 0.0).is_err());
        assert!(LimitStage::new(limits(), 1.0)
            .unwrap()
            .with_response_delay(-1.0, 0.01)
            .is_err());
    }

    #[test]
    fn a_late_joint_still_stops_before_its_limit() {
        // A joint that follows the command through a first-order lag τ after a latency L (the
        // simulated plant's model, 10 substeps), pushed into its limit at full speed: with the
        // response delay τ + L allowed for, it stays within the range, for short and long delays.
        let limits = JointLimits {
            position_min: vec![-1.0],
            position_max: vec![1.0],
            velocity_max: vec![2.175],
            acceleration_max: vec![12.5],
            jerk_max: vec![6250.0],
        };
        let (dt, substeps) = (0.01, 10);
        let h = dt / substeps as f64;
        for (tau, latency) in [
            (0.005, 0.001),
            (0.05, 0.0),
            (0.5, 0.0),
            (1.0, 0.0),
            (0.0, 0.5),
        ] {
            let mut stage = LimitStage::new(limits.clone(), 0.98)
                .unwrap()
                .with_response_delay(tau + latency, dt)
                .unwrap();
            let delay_steps = (latency / h).round() as usize;
            let mut line = std::collections::VecDeque::from(vec![0.0; delay_steps]);
            let (mut q, mut speed) = (0.0_f64, 0.0_f64);
            let mut max_q: f64 = 0.0;
            for _ in 0..2000 {
                let mut command = [2.2];
                stage.apply(&[q], dt, &mut command).unwrap();
                for _ in 0..substeps {
                    line.push_back(command[0]);
                    let applied = line.pop_front().unwrap();
                    let blend = if tau > 0.0 {
                        1.0 - (-h / tau).exp()
                    } else {
                        1.0
                    };
                    let before = speed;
                    speed += blend * (applied - speed);
                    q += 0.5 * (before + speed) * h;
                }
                max_q = max_q.max(q);
            }
            assert!(
                max_q <= 1.0 + 1e-12,
                "τ {tau}, L {latency}: crossed the limit: {max_q}"
            );
            assert!(
                max_q > 0.9,
                "τ {tau}, L {latency}: stopped short at {max_q}"
            );
        }
    }
}
