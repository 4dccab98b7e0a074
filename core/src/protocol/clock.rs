//! When a trial or a practice run ends. The sim process asks this after every tick, once the
//! command for the tick has arrived, exactly as the headless runner does.

use crate::events::TickEvents;
use crate::vehicle::CONTROL_PERIOD;

/// Why a trial or a run ended (codes shared with the wire format's `EndReason`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndReason {
    LapComplete,
    TimeLimit,
    PracticeOver,
    Stuck,
    ResetRequested,
    OffTrack,
}

/// What the sim does after a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TickOutcome {
    /// Apply the command and go on.
    Continue,
    /// Practice: put the car back at the start and go on with the same trial.
    Reset(EndReason),
    /// The trial is over; wait for the coach's next command.
    Over(EndReason),
}

/// Slower than this counts as standing (m/s).
const STUCK_SPEED: f64 = 0.5;

/// Counts one trial's time and decides its end.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialClock {
    limit: f64,
    practice: bool,
    stuck_time: f64,
    reset_off_track: f64,
    /// Ticks since the trial started (all runs).
    ticks: u64,
    /// Ticks since the last reset.
    run_ticks: u64,
    slow_ticks: u64,
    /// Seconds per tick.
    period: f64,
}

impl TrialClock {
    /// `limit` is the lap time limit, or the practice duration when `practice`.
    pub fn new(limit: f64, practice: bool, stuck_time: f64, reset_off_track: f64) -> Self {
        Self {
            limit,
            practice,
            stuck_time,
            reset_off_track,
            ticks: 0,
            run_ticks: 0,
            slow_ticks: 0,
            period: CONTROL_PERIOD,
        }
    }

    /// Ticks of `period` seconds instead of the study's 0.05 s.
    pub fn with_period(mut self, period: f64) -> Self {
        self.period = period;
        self
    }

    /// Seconds of the current run at the tick just decided.
    fn run_time(&self) -> f64 {
        self.run_ticks as f64 * self.period
    }

    /// Decides after the tick whose state showed `events`, at `speed`, with the student's
    /// reset request. The first call is for the trial's first state (time 0).
    pub fn after_tick(
        &mut self,
        events: &TickEvents,
        speed: f64,
        reset_request: bool,
    ) -> TickOutcome {
        let trial_time = self.ticks as f64 * self.period;
        let run_time = self.run_time();
        self.ticks += 1;
        self.run_ticks += 1;
        self.slow_ticks = if speed < STUCK_SPEED {
            self.slow_ticks + 1
        } else {
            0
        };
        if !self.practice {
            if events.lap_completed.is_some() {
                return TickOutcome::Over(EndReason::LapComplete);
            }
            if run_time >= self.limit - 1e-9 {
                return TickOutcome::Over(EndReason::TimeLimit);
            }
            return TickOutcome::Continue;
        }
        if trial_time >= self.limit - 1e-9 {
            return TickOutcome::Over(EndReason::PracticeOver);
        }
        let reason = if events.lap_completed.is_some() {
            Some(EndReason::LapComplete)
        } else if reset_request {
            Some(EndReason::ResetRequested)
        } else if events.off_track > self.reset_off_track {
            Some(EndReason::OffTrack)
        } else if self.slow_ticks as f64 * self.period > self.stuck_time {
            Some(EndReason::Stuck)
        } else {
            None
        };
        match reason {
            Some(r) => {
                self.run_ticks = 0;
                self.slow_ticks = 0;
                TickOutcome::Reset(r)
            }
            None => TickOutcome::Continue,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quiet() -> TickEvents {
        TickEvents::default()
    }

    #[test]
    fn a_trial_ends_at_the_lap_or_exactly_at_the_limit() {
        let mut c = TrialClock::new(1.0, false, 10.0, 15.0);
        let ticks = (0..100)
            .take_while(|_| c.after_tick(&quiet(), 10.0, false) == TickOutcome::Continue)
            .count();
        // Ticks at t = 0, 0.05, ..., 0.95 continue; the state at t = 1.0 ends it.
        assert_eq!(ticks, 20);
        let mut c = TrialClock::new(180.0, false, 10.0, 15.0);
        let lap = TickEvents {
            lap_completed: Some(90.0),
            ..quiet()
        };
        assert_eq!(
            c.after_tick(&lap, 30.0, false),
            TickOutcome::Over(EndReason::LapComplete)
        );
        // Outside practice a reset request is ignored.
        assert_eq!(c.after_tick(&quiet(), 30.0, true), TickOutcome::Continue);
    }

    #[test]
    fn practice_resets_runs_and_ends_on_its_clock() {
        let mut c = TrialClock::new(2.0, true, 0.5, 15.0);
        let off = TickEvents {
            off_track: 16.0,
            ..quiet()
        };
        assert_eq!(
            c.after_tick(&off, 20.0, false),
            TickOutcome::Reset(EndReason::OffTrack)
        );
        assert_eq!(
            c.after_tick(&quiet(), 20.0, true),
            TickOutcome::Reset(EndReason::ResetRequested)
        );
        // Standing still for more than 0.5 s resets the run.
        let outcomes: Vec<TickOutcome> = (0..12)
            .map(|_| c.after_tick(&quiet(), 0.0, false))
            .collect();
        assert_eq!(outcomes[10], TickOutcome::Reset(EndReason::Stuck));
        assert!(outcomes[..10].iter().all(|o| *o == TickOutcome::Continue));
        // 2 s of practice = 40 ticks in all, across runs.
        let rest = (0..100)
            .map(|_| c.after_tick(&quiet(), 20.0, false))
            .position(|o| o == TickOutcome::Over(EndReason::PracticeOver))
            .unwrap();
        assert_eq!(2 + 12 + rest, 40);
    }
}
