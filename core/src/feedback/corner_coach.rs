//! The coach's debrief after each corner: where the corner's numbers against the expert show a
//! fault that cost time, the coach names the corner, the fault as measured and the time
//! ("T5: brakes 18 m early: +0.8 s"), as a coach on the radio does after the corner. It watches
//! what a coach can see: the car's progress, speed and line, and the student's own commands
//! (not the blend's, not the student's hidden profile).
//!
//! Its lines go on `coach/feedback` beside the passenger-seat coach's ([`super::virtual_coach`],
//! unchanged), marked with their own category code ([`CORNER_DEBRIEF`]) so that the skill
//! discovery's language data (the clustering and psi(s)) stay the passenger-seat coach's.

use super::Category;
use crate::control::Controls;
use crate::corners::advice::{FaultKind, sentence, spoken};
use crate::corners::{CornerMap, CornerWatch, FinderParams, LapSample, LapTrace};

/// The category code of a corner debrief on `coach/feedback` (one past the passenger-seat
/// coach's categories); its `said` is the [`Category`] of the corner's biggest fault.
pub const CORNER_DEBRIEF: u8 = Category::ALL.len() as u8;

/// One tick as the corner coach sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerTick {
    pub tick: u64,
    pub trial: u32,
    /// Practice resets so far in the trial: a new run starts from the line.
    pub run: u32,
    /// The lap fraction covered, and the run's time (s).
    pub progress: f64,
    pub run_time: f64,
    pub s: f64,
    pub d: f64,
    pub x: f64,
    pub y: f64,
    pub speed: f64,
    /// The student's own commands at this tick.
    pub controls: Controls,
}

/// A debrief: where it was said and what.
#[derive(Debug, Clone, PartialEq)]
pub struct Debrief {
    pub tick: u64,
    pub trial: u32,
    pub s: f64,
    pub x: f64,
    pub y: f64,
    /// The passenger-seat category the fault belongs to.
    pub said: Category,
    pub text: String,
}

/// The category a corner fault is said under.
pub fn category_of(kind: FaultKind) -> Category {
    match kind {
        FaultKind::Overbraking => Category::BrakingEarly,
        FaultKind::Underbraking => Category::BrakingLate,
        FaultKind::Line => Category::OffTheLine,
        FaultKind::Throttle => Category::HesitantThrottle,
    }
}

/// The corner coach of one session.
#[derive(Debug, Clone)]
pub struct CornerCoach {
    watch: CornerWatch,
    run: Option<(u32, u32)>,
    max_len: usize,
    /// The corner where the trial lost most time so far: (trial, seconds, its sentence).
    worst: Option<(u32, f64, String)>,
}

impl CornerCoach {
    /// Against the expert's reference lap on `centre`'s corners; `None` when the lap did not
    /// finish (no reference to measure against). Lines are at most `max_len` bytes.
    pub fn new(centre: &crate::track::Path, expert: LapTrace, max_len: usize) -> Option<Self> {
        if !expert.completed() {
            return None;
        }
        let params = FinderParams::default();
        let corners = CornerMap::find(centre, Some(&expert), &params);
        Some(Self {
            watch: CornerWatch::new(corners, expert, params),
            run: None,
            max_len,
            worst: None,
        })
    }

    /// The corner where trial `trial` lost most time against the expert, as a sentence
    /// (`T4: brakes 12 m early: +0.8 s`); `None` where no corner lost time worth saying.
    pub fn most_time_in(&self, trial: u32) -> Option<&str> {
        self.worst
            .as_ref()
            .filter(|(t, lost, _)| *t == trial && *lost > crate::corners::compare::WORTH_SAYING)
            .map(|(_, _, said)| said.as_str())
    }

    /// Watches one tick; at a corner's end where a fault cost time, the debrief.
    pub fn observe(&mut self, t: &CornerTick) -> Option<Debrief> {
        if self.run != Some((t.trial, t.run)) {
            self.run = Some((t.trial, t.run));
            self.watch.restart();
        }
        let finished = self.watch.push(LapSample {
            dist: t.progress * self.watch.corners().lap_length,
            time: t.run_time,
            speed: t.speed,
            throttle: t.controls.throttle,
            brake: t.controls.brake,
            steer: t.controls.steer,
            offset: t.d,
        });
        for c in &finished {
            let lost = c.time_lost();
            let worse = match &self.worst {
                Some((trial, most, _)) => *trial != t.trial || lost > *most,
                None => true,
            };
            if worse {
                self.worst = Some((t.trial, lost, sentence(c)));
            }
        }
        let (kind, text) = finished
            .iter()
            .rev()
            .find_map(|c| spoken(c, self.max_len))?;
        Some(Debrief {
            tick: t.tick,
            trial: t.trial,
            s: t.s,
            x: t.x,
            y: t.y,
            said: category_of(kind),
            text,
        })
    }
}
