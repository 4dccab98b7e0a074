//! How far a live view's logging is behind the session, in real time.
//!
//! A real-time session's tick k is due `k * period` after its first tick; the view logs tick k
//! at some moment. The difference (less the first frame's) is how far the view has fallen
//! behind: its logging thread starved on a loaded machine, or a sink that does not take the
//! data fast enough. Past [`BEHIND`] it is said (and again every [`REPEAT`] while it lasts),
//! and said again when the view has caught up. What a viewer application does with the data
//! after it has taken it (its own rendering) is not visible from here.

use std::time::{Duration, Instant};

/// Behind by more than this is said.
pub const BEHIND: Duration = Duration::from_secs(1);
/// Caught up again below this.
const CAUGHT_UP: Duration = Duration::from_millis(500);
/// While behind, said again this often.
const REPEAT: Duration = Duration::from_secs(10);

/// The lag of one view.
pub struct LagMeter {
    period: f64,
    first: Option<(u64, Instant)>,
    said: Option<Instant>,
}

impl LagMeter {
    pub fn new(period: f64) -> Self {
        Self {
            period,
            first: None,
            said: None,
        }
    }

    /// How far behind tick `tick` is when it is logged at `now` (zero or more, in seconds).
    pub fn behind(&mut self, tick: u64, now: Instant) -> f64 {
        let (t0, at0) = *self.first.get_or_insert((tick, now));
        let due = tick.saturating_sub(t0) as f64 * self.period;
        (now.duration_since(at0).as_secs_f64() - due).max(0.0)
    }

    /// What to say about logging `tick` at `now`, if anything.
    pub fn observe(&mut self, tick: u64, now: Instant, view: &str) -> Option<String> {
        let behind = self.behind(tick, now);
        match self.said {
            None if behind > BEHIND.as_secs_f64() => {
                self.said = Some(now);
                Some(format!("the {view} is {behind:.1} s behind the session"))
            }
            Some(_) if behind < CAUGHT_UP.as_secs_f64() => {
                self.said = None;
                Some(format!("the {view} has caught up with the session"))
            }
            Some(at) if now.duration_since(at) >= REPEAT => {
                self.said = Some(now);
                Some(format!(
                    "the {view} is still {behind:.1} s behind the session"
                ))
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_view_that_falls_behind_is_told_once_repeated_and_caught_up() {
        let start = Instant::now();
        let at = |s: f64| start + Duration::from_secs_f64(s);
        let mut m = LagMeter::new(0.05);
        // On time: tick 20 logged one second after tick 0.
        assert_eq!(m.observe(0, at(0.0), "driver's view"), None);
        assert_eq!(m.observe(20, at(1.0), "driver's view"), None);
        assert!(m.behind(20, at(1.0)) < 1e-9);
        // Tick 40 logged at 3.5 s: 1.5 s late.
        let said = m.observe(40, at(3.5), "driver's view").expect("said");
        assert_eq!(said, "the driver's view is 1.5 s behind the session");
        // Still behind, but said again only after ten seconds.
        assert_eq!(m.observe(60, at(5.0), "driver's view"), None);
        let again = m.observe(260, at(14.6), "driver's view").expect("repeated");
        assert!(again.contains("still 1.6 s behind"), "{again}");
        // Caught up: tick 400 is due at 20 s.
        let up = m
            .observe(400, at(20.2), "driver's view")
            .expect("caught up");
        assert!(up.contains("caught up"), "{up}");
        assert_eq!(m.observe(420, at(21.2), "driver's view"), None);
    }

    #[test]
    fn early_frames_are_not_negative_lag() {
        let start = Instant::now();
        let mut m = LagMeter::new(0.05);
        m.behind(10, start);
        assert_eq!(m.behind(30, start + Duration::from_millis(100)), 0.0);
    }
}
