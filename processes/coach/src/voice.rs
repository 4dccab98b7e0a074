//! The virtual coach's voice: every paired tick (the sim's state and the student's own
//! command at it, matched by tick in [`Join`]) goes to core's virtual coach (the passenger
//! seat) and to its corner coach (a debrief at each corner's end where the numbers show a
//! fault that cost time), and what they say is published on `coach/feedback` for the logger.

use crate::pairs::Join;
use anyhow::Result;
use zcoach_core::feedback::corner_coach::{CORNER_DEBRIEF, CornerCoach, CornerTick};
use zcoach_core::feedback::virtual_coach::{Observed, VirtualCoach};
use zcoach_runtime::Publisher;
use zcoach_runtime::convert::student_controls;
use zcoach_schemas::text::pack_lossy;
use zcoach_schemas::{CoachFeedback, SimState, StudentInput};

pub struct Voice {
    coach: VirtualCoach,
    corners: Option<CornerCoach>,
    /// Seconds per tick (a run's time is its ticks times this).
    period: f64,
    ticks: Join<SimState, StudentInput>,
    publisher: Publisher<CoachFeedback>,
}

impl Voice {
    pub fn new(
        coach: VirtualCoach,
        corners: Option<CornerCoach>,
        period: f64,
        publisher: Publisher<CoachFeedback>,
    ) -> Self {
        Self {
            coach,
            corners,
            period,
            ticks: Join::default(),
            publisher,
        }
    }

    pub fn state(&mut self, s: SimState) {
        self.ticks.push_left(s);
    }

    /// The student's command of a tick: the coach watches that tick once its state is in.
    pub fn student(&mut self, u: &StudentInput) {
        self.ticks.push_right(*u);
    }

    /// Watches every tick whose state and command are both in, in tick order.
    pub fn flush(&mut self) -> Result<()> {
        for (s, u) in self.ticks.take() {
            self.watch(&s, &u)?;
        }
        Ok(())
    }

    fn watch(&mut self, s: &SimState, u: &StudentInput) -> Result<()> {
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
            let at = (said.tick, said.trial, said.s, said.x, said.y);
            self.say(at, said.category.code(), said.said.code(), &said.text)?;
        }
        let tick = CornerTick {
            tick: s.tick,
            trial: s.trial,
            run: s.run,
            progress: s.progress,
            run_time: s.run_tick as f64 * self.period,
            s: s.s,
            d: s.d,
            x: s.x,
            y: s.y,
            speed: s.speed,
            controls: student_controls(u),
        };
        if let Some(d) = self.corners.as_mut().and_then(|c| c.observe(&tick)) {
            let at = (d.tick, d.trial, d.s, d.x, d.y);
            self.say(at, CORNER_DEBRIEF, d.said.code(), &d.text)?;
        }
        Ok(())
    }

    /// Publishes one thing said: where (tick, trial, station, position), its category, the
    /// passenger-seat category it is said under, and the words.
    fn say(
        &mut self,
        (tick, trial, s, x, y): (u64, u32, f64, f64, f64),
        category: u8,
        said: u8,
        text: &str,
    ) -> Result<()> {
        self.publisher.send(&CoachFeedback {
            tick,
            s,
            x,
            y,
            trial,
            category,
            said,
            reserved: [0; 2],
            text: pack_lossy(text),
        })
    }

    /// The corner where trial `trial` lost most time, as the corner sentence.
    pub fn most_time_in(&self, trial: u32) -> Option<String> {
        self.corners
            .as_ref()
            .and_then(|c| c.most_time_in(trial))
            .map(str::to_string)
    }

    pub fn update_connections(&self) -> Result<()> {
        self.publisher.update_connections()
    }
}
