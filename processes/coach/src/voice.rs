//! The virtual coach's voice: every paired tick (the sim's state and the student's own
//! command at it) goes to core's virtual coach, and what it says is published on
//! `coach/feedback` for the logger.

use anyhow::Result;
use std::collections::BTreeMap;
use zcoach_core::feedback::virtual_coach::{Observed, VirtualCoach};
use zcoach_runtime::Publisher;
use zcoach_runtime::convert::student_controls;
use zcoach_schemas::text::pack_lossy;
use zcoach_schemas::{CoachFeedback, SimState, StudentInput};

pub struct Voice {
    coach: VirtualCoach,
    states: BTreeMap<u64, SimState>,
    publisher: Publisher<CoachFeedback>,
}

impl Voice {
    pub fn new(coach: VirtualCoach, publisher: Publisher<CoachFeedback>) -> Self {
        Self {
            coach,
            states: BTreeMap::new(),
            publisher,
        }
    }

    pub fn state(&mut self, s: SimState) {
        self.states.insert(s.tick, s);
    }

    /// The student's command of a tick: the coach watches that tick.
    pub fn student(&mut self, u: &StudentInput) -> Result<()> {
        // Commands come in tick order: a state older than this one never gets its command (a
        // tick a restarted process skipped), so it goes.
        while self
            .states
            .first_key_value()
            .is_some_and(|(&t, _)| t < u.tick)
        {
            self.states.pop_first();
        }
        let Some(s) = self.states.remove(&u.tick) else {
            return Ok(());
        };
        let observed = Observed {
            tick: s.tick,
            trial: s.trial,
            s: s.s,
            d: s.d,
            x: s.x,
            y: s.y,
            speed: s.speed,
            controls: student_controls(u),
        };
        if let Some(said) = self.coach.observe(&observed) {
            self.publisher.send(&CoachFeedback {
                tick: said.tick,
                s: said.s,
                x: said.x,
                y: said.y,
                trial: said.trial,
                category: said.category.code(),
                said: said.said.code(),
                reserved: [0; 2],
                text: pack_lossy(&said.text),
            })?;
        }
        Ok(())
    }

    pub fn update_connections(&self) -> Result<()> {
        self.publisher.update_connections()
    }
}
