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
            self.publisher.send(&CoachFeedback {
                tick: d.tick,
                s: d.s,
                x: d.x,
                y: d.y,
                trial: d.trial,
                category: CORNER_DEBRIEF,
                said: d.said.code(),
                reserved: [0; 2],
                text: pack_lossy(&d.text),
            })?;
        }
        Ok(())
    }

    pub fn update_connections(&self) -> Result<()> {
        self.publisher.update_connections()
    }
}
