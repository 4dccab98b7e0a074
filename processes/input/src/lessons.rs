//! Pairs each `sim/state` the input answered with the `sa/applied` of the same tick, so that
//! the simulated student learns from every tick exactly once, in tick order: the state says
//! where the car was, the applied command which share of each channel was the student's.

use crate::sources::Source;
use std::collections::BTreeMap;
use zcoach_core::blend::Alphas;
use zcoach_schemas::{AppliedCommand, SimState};

/// States answered whose applied command has not arrived yet: tick to metres off the track.
#[derive(Debug, Default)]
pub struct Lessons {
    waiting: BTreeMap<u64, f64>,
}

impl Lessons {
    /// A state the input answers.
    pub fn state(&mut self, s: &SimState) {
        self.waiting.insert(s.tick, s.off_track);
    }

    /// The applied command of a tick: the student observes it if the input answered that
    /// tick's state (a restarted input also receives older history; that is skipped).
    pub fn applied(&mut self, a: &AppliedCommand, source: &mut dyn Source) {
        if let Some(off_track) = self.waiting.remove(&a.tick) {
            let alphas = Alphas {
                steer: a.alpha_steer,
                throttle: a.alpha_throttle,
                brake: a.alpha_brake,
            };
            source.observe(alphas, off_track);
        }
        // Older ticks will get no applied command any more (held in real time): forget them.
        self.waiting.retain(|tick, _| *tick > a.tick);
    }
}
