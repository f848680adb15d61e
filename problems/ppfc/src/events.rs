//! The events of a closed-loop run (fallbacks, limit actions, sensor faults, stops): counted by
//! kind, the first few of each kind kept with their cycle and time.

use std::collections::BTreeMap;

/// The kind of an [`Event`]; [`EventKind::name`] is its key in `summary.json` and `events.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum EventKind {
    /// The solve was unusable; the shifted previous solution was applied.
    SolverFallback,
    /// The solve (Algorithm 2 included) ran out of its wall-time budget.
    SolverTimeLimit,
    /// The limit stage scaled the change of the command down.
    LimitScaled,
    /// The limit stage clamped joints one by one.
    LimitClamped,
    /// The limit stage replaced a non-finite command.
    LimitNonFinite,
    /// The skin guard cut the command's approach to the skin ([`crate::SkinGuard`]).
    SkinGuard,
    /// The distance sensor returned no reading although a surface was within range.
    SensorDropout,
    /// No surface lay within the distance sensor's range.
    SensorOutOfRange,
    /// The reading gate rejected a reading as an outlier.
    OutlierRejected,
    /// The reading gate took a consistent run of rejected readings as the new reference.
    ReadingReacquired,
    /// The true surface moved (`[surface_shift]`).
    SurfaceShift,
    /// The measured joint positions were refused as implausible (the detail names the joint);
    /// the cycle braked instead of solving.
    ImplausibleMeasurement,
    /// The nozzle was inside the true surface (the skin).
    SurfacePenetration,
    /// The nozzle came closer to the true surface than the minimum layer height.
    SurfaceContact,
    /// The stop rule fired; the controller brakes to rest (the detail names the reason).
    ControlledStop,
    /// The robot came to rest, after a controlled stop or after the last segment.
    StoppedAtRest,
}

impl EventKind {
    /// Every kind, in the order of `summary.json`.
    pub const ALL: [EventKind; 16] = [
        EventKind::SolverFallback,
        EventKind::SolverTimeLimit,
        EventKind::LimitScaled,
        EventKind::LimitClamped,
        EventKind::LimitNonFinite,
        EventKind::SkinGuard,
        EventKind::SensorDropout,
        EventKind::SensorOutOfRange,
        EventKind::OutlierRejected,
        EventKind::ReadingReacquired,
        EventKind::SurfaceShift,
        EventKind::ImplausibleMeasurement,
        EventKind::SurfacePenetration,
        EventKind::SurfaceContact,
        EventKind::ControlledStop,
        EventKind::StoppedAtRest,
    ];

    /// The kind's name (snake case).
    pub fn name(self) -> &'static str {
        match self {
            EventKind::SolverFallback => "solver_fallback",
            EventKind::SolverTimeLimit => "solver_time_limit",
            EventKind::LimitScaled => "limit_scaled",
            EventKind::LimitClamped => "limit_clamped",
            EventKind::LimitNonFinite => "limit_non_finite",
            EventKind::SkinGuard => "skin_guard",
            EventKind::SensorDropout => "sensor_dropout",
            EventKind::SensorOutOfRange => "sensor_out_of_range",
            EventKind::OutlierRejected => "outlier_rejected",
            EventKind::ReadingReacquired => "reading_reacquired",
            EventKind::SurfaceShift => "surface_shift",
            EventKind::ImplausibleMeasurement => "implausible_measurement",
            EventKind::SurfacePenetration => "surface_penetration",
            EventKind::SurfaceContact => "surface_contact",
            EventKind::ControlledStop => "controlled_stop",
            EventKind::StoppedAtRest => "stopped_at_rest",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// One event of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Control cycle (0-based).
    pub cycle: usize,
    /// Time at the start of the cycle (s).
    pub time: f64,
    /// What happened.
    pub kind: EventKind,
    /// A short detail (e.g. the stop reason), empty when none.
    pub detail: &'static str,
}

/// Event counts per kind plus the first [`EventLog::FIRST_PER_KIND`] events of each kind.
///
/// # Allocation
/// Bounded: at most `FIRST_PER_KIND` events are kept per kind, whatever the run's length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EventLog {
    counts: [usize; EventKind::ALL.len()],
    first: Vec<Event>,
}

impl EventLog {
    /// Events kept per kind.
    pub const FIRST_PER_KIND: usize = 5;

    /// Forgets every event, keeping the allocation.
    pub fn clear(&mut self) {
        self.counts = [0; EventKind::ALL.len()];
        self.first.clear();
    }

    /// Records an event.
    pub fn record(&mut self, cycle: usize, time: f64, kind: EventKind, detail: &'static str) {
        let count = &mut self.counts[kind.index()];
        *count += 1;
        if *count <= Self::FIRST_PER_KIND {
            self.first.push(Event {
                cycle,
                time,
                kind,
                detail,
            });
        }
    }

    /// How many events of `kind` occurred.
    pub fn count(&self, kind: EventKind) -> usize {
        self.counts[kind.index()]
    }

    /// Event name → count, every kind included (zero when it never occurred).
    pub fn counts(&self) -> BTreeMap<&'static str, usize> {
        EventKind::ALL
            .iter()
            .map(|k| (k.name(), self.count(*k)))
            .collect()
    }

    /// The first events of each kind, in the order they occurred.
    pub fn first(&self) -> &[Event] {
        &self.first
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_every_event_and_keeps_the_first_few() {
        let mut log = EventLog::default();
        for cycle in 0..20 {
            log.record(cycle, cycle as f64 * 0.01, EventKind::LimitScaled, "");
        }
        log.record(20, 0.2, EventKind::ControlledStop, "no_progress");
        assert_eq!(log.count(EventKind::LimitScaled), 20);
        assert_eq!(log.counts()["controlled_stop"], 1);
        assert_eq!(log.counts()["solver_fallback"], 0);
        assert_eq!(log.counts().len(), EventKind::ALL.len());
        assert_eq!(log.first().len(), EventLog::FIRST_PER_KIND + 1);
        assert_eq!(log.first()[5].detail, "no_progress");
        for (i, kind) in EventKind::ALL.iter().enumerate() {
            assert_eq!(kind.index(), i);
        }
    }
}
