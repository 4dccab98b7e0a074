//! Pairs each `sim/state` the input answered with the `sa/applied` of the same tick, so that
//! the simulated student learns from every tick exactly once, in tick order: the state says
//! where the car was, the applied command which share of each channel was the student's.

use crate::sources::Source;
use std::collections::VecDeque;
use zcoach_core::blend::Alphas;
use zcoach_schemas::{AppliedCommand, SimState};

/// Ticks answered and waiting for their applied command, in tick order: a fixed ring after
/// the first ticks (no allocation per tick).
#[derive(Debug)]
pub struct Lessons {
    waiting: VecDeque<(u64, f64)>,
}

impl Default for Lessons {
    fn default() -> Self {
        Self {
            waiting: VecDeque::with_capacity(64),
        }
    }
}

impl Lessons {
    /// A state the input answers: its tick and metres beyond the lane's edge.
    pub fn state(&mut self, s: &SimState) {
        self.waiting.push_back((s.tick, s.off_track));
    }

    /// The applied command of a tick: the student observes it if the input answered that
    /// tick's state (a restarted input also receives older history; that is skipped). Older
    /// ticks will get no applied command any more (held in real time): they are forgotten.
    pub fn applied(&mut self, a: &AppliedCommand, source: &mut dyn Source) {
        while let Some(&(tick, off_track)) = self.waiting.front() {
            if tick > a.tick {
                return;
            }
            self.waiting.pop_front();
            if tick == a.tick {
                let alphas = Alphas {
                    steer: a.alpha_steer,
                    throttle: a.alpha_throttle,
                    brake: a.alpha_brake,
                };
                source.observe(alphas, off_track);
                return;
            }
        }
    }
}
