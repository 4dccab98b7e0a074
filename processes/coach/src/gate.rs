//! The gate before each trial of a session with a person at the wheel: the trial is
//! announced (what the driver is told, in the instructions file's words), the car waits until
//! the driver or the experimenter starts it, a countdown of three seconds runs, and then the
//! trial's command goes out. As in PsychoPy or jsPsych: instructions, a ready screen, the
//! trial, feedback, the next. Time here is the wall clock (a person waits in it); the
//! session's ticks do not move while a gate is shut, so the trial's own ticks are as they
//! would be without it.

use std::time::{Duration, Instant};
use zcoach_core::protocol::TrialPlan;
use zcoach_core::protocol::briefing::Instructions;
use zcoach_schemas::codes::{ByCode, ControlKind, GateKind};

/// Seconds of the countdown: 3, 2, 1, go.
pub const COUNTDOWN: u8 = 3;

/// Something to record on `coach/gate`.
#[derive(Debug, Clone, PartialEq)]
pub struct Said {
    pub kind: GateKind,
    pub by: ByCode,
    pub wait_s: f64,
    pub count: u8,
    pub text: String,
}

impl Said {
    fn coach(kind: GateKind, text: String) -> Self {
        Self {
            kind,
            by: ByCode::Coach,
            wait_s: 0.0,
            count: 0,
            text,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    /// No trial waits.
    Open,
    /// Announced; waiting for the start since then.
    Waiting { since: Instant },
    /// Started; `left` seconds to go, the next at `next`.
    Counting { next: Instant, left: u8 },
    /// The trial under way is paused (the sim holds its clock) since then.
    Paused { since: Instant },
}

/// The gate of the trial about to run.
pub struct Gate {
    words: Instructions,
    state: State,
    /// A trial is under way (its gate opened, its end not yet seen).
    running: bool,
}

impl Gate {
    pub fn new(words: Instructions) -> Self {
        Self {
            words,
            state: State::Open,
            running: false,
        }
    }

    /// The trial under way is over (a paused one ends paused only if the sim said so: it
    /// holds the clock, so it cannot).
    pub fn trial_over(&mut self) {
        self.running = false;
        if matches!(self.state, State::Paused { .. }) {
            self.state = State::Open;
        }
    }

    pub fn words(&self) -> &Instructions {
        &self.words
    }

    /// Announces `plan`: the briefing the driver reads while the car waits.
    pub fn announce(&mut self, plan: &TrialPlan, now: Instant) -> Said {
        self.state = State::Waiting { since: now };
        self.running = false;
        Said::coach(GateKind::Briefing, self.words.before(plan).join("\n"))
    }

    /// A request from the driver or the experimenter: a start opens the countdown (a second
    /// start, or one with no trial waiting, is ignored); a note is recorded as it is.
    pub fn request(
        &mut self,
        kind: ControlKind,
        by: ByCode,
        text: &str,
        now: Instant,
    ) -> Vec<Said> {
        match (kind, self.state) {
            (ControlKind::Start, State::Waiting { since }) => {
                self.state = State::Counting {
                    next: now + Duration::from_secs(1),
                    left: COUNTDOWN - 1,
                };
                vec![
                    Said {
                        kind: GateKind::Started,
                        by,
                        wait_s: now.duration_since(since).as_secs_f64(),
                        count: 0,
                        text: String::new(),
                    },
                    Said {
                        count: COUNTDOWN,
                        ..Said::coach(GateKind::Countdown, COUNTDOWN.to_string())
                    },
                ]
            }
            (ControlKind::Note, _) => vec![Said {
                by,
                ..Said::coach(GateKind::Note, text.to_string())
            }],
            // A trial under way (its gate open) can be paused, and a paused one resumed.
            (ControlKind::Pause, State::Open) if self.running => {
                self.state = State::Paused { since: now };
                vec![Said {
                    by,
                    ..Said::coach(GateKind::Paused, String::new())
                }]
            }
            // The trial under way (or paused) is done again: the sim ends it, and the coach
            // announces it anew.
            (ControlKind::Redo, State::Open | State::Paused { .. }) if self.running => {
                self.state = State::Open;
                self.running = false;
                vec![Said {
                    by,
                    ..Said::coach(GateKind::Redone, String::new())
                }]
            }
            (ControlKind::Resume, State::Paused { since }) => {
                self.state = State::Open;
                vec![Said {
                    by,
                    wait_s: now.duration_since(since).as_secs_f64(),
                    ..Said::coach(GateKind::Resumed, String::new())
                }]
            }
            _ => Vec::new(),
        }
    }

    /// What the clock brings: the next number of the countdown, or the go (then `true`: the
    /// trial's command goes out now).
    pub fn poll(&mut self, now: Instant) -> (Option<Said>, bool) {
        let State::Counting { next, left } = self.state else {
            return (None, false);
        };
        if now < next {
            return (None, false);
        }
        if left == 0 {
            self.state = State::Open;
            self.running = true;
            return (Some(Said::coach(GateKind::Go, self.words.go.clone())), true);
        }
        self.state = State::Counting {
            next: next + Duration::from_secs(1),
            left: left - 1,
        };
        let said = Said {
            count: left,
            ..Said::coach(GateKind::Countdown, left.to_string())
        };
        (Some(said), false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zcoach_core::blend::Mode;
    use zcoach_core::protocol::Stage;

    #[test]
    fn announce_wait_start_count_down_go() {
        let plan = TrialPlan {
            trial: 0,
            stage: Stage::Baseline,
            stage_trial: 0,
            mode: Mode::Baseline,
            time_limit: 180.0,
            practice: false,
        };
        let t0 = Instant::now();
        let mut g = Gate::new(Instructions::default());
        let b = g.announce(&plan, t0);
        assert_eq!(b.kind, GateKind::Briefing);
        assert!(b.text.contains("You drive alone.") && b.text.contains("Press Enter"));
        assert_eq!(g.poll(t0 + Duration::from_secs(60)), (None, false), "waits");
        let started = g.request(
            ControlKind::Start,
            ByCode::Experimenter,
            "",
            t0 + Duration::from_secs(12),
        );
        assert_eq!(started[0].kind, GateKind::Started);
        assert_eq!(started[0].by, ByCode::Experimenter);
        assert_eq!(started[0].wait_s, 12.0);
        assert_eq!(started[1].count, 3);
        assert!(
            g.request(ControlKind::Start, ByCode::Driver, "", t0)
                .is_empty(),
            "a second start is ignored"
        );
        let at = |s: u64| t0 + Duration::from_secs(12 + s);
        assert_eq!(g.poll(at(0)), (None, false), "a second per number");
        assert_eq!(g.poll(at(1)).0.map(|s| s.count), Some(2));
        assert_eq!(g.poll(at(2)).0.map(|s| s.count), Some(1));
        let (go, out) = g.poll(at(3));
        assert!(out && go.is_some_and(|s| s.kind == GateKind::Go));
        assert_eq!(g.poll(at(9)), (None, false), "open: nothing more");
        let note = g.request(
            ControlKind::Note,
            ByCode::Experimenter,
            "wheel slipped",
            at(4),
        );
        assert_eq!(note[0].text, "wheel slipped");
        assert!(
            g.request(ControlKind::Start, ByCode::Driver, "", at(5))
                .is_empty(),
            "no trial waits"
        );
        let paused = g.request(ControlKind::Pause, ByCode::Experimenter, "", at(6));
        assert_eq!(paused[0].kind, GateKind::Paused);
        let redone = g.request(ControlKind::Redo, ByCode::Experimenter, "", at(7));
        assert_eq!(
            redone[0].kind,
            GateKind::Redone,
            "a paused trial can be redone"
        );
        assert!(
            g.request(ControlKind::Redo, ByCode::Experimenter, "", at(8))
                .is_empty(),
            "once: no trial is under way until it is announced again"
        );
        assert!(
            g.request(ControlKind::Resume, ByCode::Experimenter, "", at(8))
                .is_empty(),
            "the redo ended the pause"
        );
    }
}
