//! The gates on the terminal of `zcoach up`: what the coach told the driver before and after
//! each trial (`coach/gate`, the words of the instructions file), the countdown, who started
//! the trial, the experimenter's notes; and the time left of the trial under way.

use zcoach_runtime::Subscriber;
use zcoach_schemas::codes::{ByCode, ControlKind, GateKind};
use zcoach_schemas::text::unpack;
use zcoach_schemas::{ControlRequest, GateEvent};

/// The session's gates as the terminal shows them.
pub struct GateWatch {
    events: Subscriber<GateEvent>,
    /// The requests to the session: an `end` is the supervisor's to carry out (an ordered
    /// stop, as `q` at the keyboard).
    requests: Subscriber<ControlRequest>,
    session: String,
    trials: u32,
}

/// What the terminal gets from the gates since the last look.
#[derive(Debug, Default)]
pub struct Shown {
    pub lines: Vec<String>,
    /// The status line's new text, if the gates changed it.
    pub status: Option<String>,
    /// Someone asked to end the session: who.
    pub end: Option<ByCode>,
}

impl GateWatch {
    pub fn new(
        events: Subscriber<GateEvent>,
        requests: Subscriber<ControlRequest>,
        session: &str,
        trials: u32,
    ) -> Self {
        Self {
            events,
            requests,
            session: session.to_string(),
            trials,
        }
    }

    pub fn take(&mut self) -> Shown {
        let mut events = Vec::new();
        let _ = self.events.drain(|e| events.push(e));
        let mut shown = Shown::default();
        for e in events {
            self.show(&e, &mut shown);
        }
        let _ = self.requests.drain(|r| {
            if ControlKind::from_code(r.kind) == Some(ControlKind::End) {
                shown.end = ByCode::from_code(r.by).or(Some(ByCode::Experimenter));
            }
        });
        shown
    }

    fn show(&self, e: &GateEvent, shown: &mut Shown) {
        let text = unpack(&e.text);
        let by = ByCode::from_code(e.by).map_or("?", |b| b.name());
        match GateKind::from_code(e.kind) {
            Some(GateKind::Briefing) => {
                shown
                    .lines
                    .push(format!("── trial {} of {} ──", e.trial + 1, self.trials));
                shown.lines.extend(text.lines().map(|l| format!("   {l}")));
                shown.status = Some(format!(
                    "trial {} of {} · waiting: Enter to start (experimenter: zcoach session {} start)",
                    e.trial + 1,
                    self.trials,
                    self.session
                ));
            }
            Some(GateKind::Started) => {
                shown
                    .lines
                    .push(format!("   started by the {by} after {:.0} s", e.wait_s));
            }
            Some(GateKind::Countdown) => shown.lines.push(format!("   {} ...", e.count)),
            Some(GateKind::Go) => {
                shown.lines.push(format!("   {text}"));
                shown.status = Some(format!("trial {} of {}", e.trial + 1, self.trials));
            }
            Some(GateKind::Result) => {
                shown.lines.extend(text.lines().map(|l| format!("   {l}")));
            }
            Some(GateKind::Note) => shown.lines.push(format!("   note recorded ({by}): {text}")),
            Some(GateKind::Paused) => {
                shown
                    .lines
                    .push(format!("   paused by the {by}: the car is held"));
                shown.status = Some(format!(
                    "trial {} of {} · paused (zcoach session {} resume)",
                    e.trial + 1,
                    self.trials,
                    self.session
                ));
            }
            Some(GateKind::Resumed) => {
                shown
                    .lines
                    .push(format!("   resumed by the {by} after {:.0} s", e.wait_s));
                shown.status = Some(format!("trial {} of {}", e.trial + 1, self.trials));
            }
            Some(GateKind::Redone) => {
                shown.lines.push(format!(
                    "   redone by the {by}: this attempt is kept, marked as redone; the trial \
                     runs again"
                ));
            }
            None => {}
        }
    }
}

/// Seconds left of a trial, as a driver reads a clock: `2:31 left`.
pub fn time_left(limit: f64, elapsed: f64) -> String {
    let left = (limit - elapsed).max(0.0).ceil() as u64;
    format!("{}:{:02} left", left / 60, left % 60)
}

#[cfg(test)]
mod tests {
    #[test]
    fn time_left_reads_as_a_clock() {
        assert_eq!(super::time_left(180.0, 28.6), "2:32 left");
        assert_eq!(super::time_left(180.0, 200.0), "0:00 left");
    }
}
