//! What the live viewer process logs while a session runs (issue 15, first slice): the track
//! from above with the car and, in assisted trials, the expert's line; the speed and the time
//! to the expert at the same point of the lap; the student's, the agent's and the applied
//! commands with the three alphas; the coach's words and each trial's start as a text log; all
//! on `sim_time`. Entities under `live/` (the map under
//! `live/map`, mirrored to y up like the offline views'), so that an offline recording and a
//! live one can be shown side by side.

use crate::blueprint::{full_window, series};
use crate::controls::{ControlSeries, car_arrow};
use crate::scenery::Scenery;
use crate::{SIM_TIME, style};
use anyhow::Result;
use rerun::RecordingStream;
use rerun::blueprint::{Blueprint, Horizontal, Spatial2DView, TextLogView, Vertical};
use zcoach_core::expert::splits::ExpertSplits;
use zcoach_core::geom::Vec2;
use zcoach_schemas::{AgentCommand, AppliedCommand, SimState, StudentInput};

/// The live views, by name.
pub const LIVE_VIEWS: [&str; 7] = [
    "Car",
    "Steering",
    "Throttle and brake",
    "Alpha",
    "Coach",
    "Speed",
    "Time to the expert",
];

/// One tick as the viewer shows it: the state and the three commands answering it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveFrame {
    pub state: SimState,
    pub student: Option<StudentInput>,
    pub agent: Option<AgentCommand>,
    pub applied: Option<AppliedCommand>,
}

fn blueprint() -> Blueprint {
    let left = Vertical::new([
        Spatial2DView::new(LIVE_VIEWS[0])
            .with_origin("/live/map")
            .into(),
        TextLogView::new(LIVE_VIEWS[4])
            .with_origin("/live/coach")
            .into(),
    ])
    .with_row_shares([0.7, 0.3]);
    let right = Vertical::new([
        series(LIVE_VIEWS[5], "/live/series/speed"),
        series(LIVE_VIEWS[6], "/live/series/delta"),
        series(LIVE_VIEWS[1], "/live/series/steer"),
        series(LIVE_VIEWS[2], "/live/series/pedals"),
        series(LIVE_VIEWS[3], "/live/series/alpha"),
    ]);
    full_window(Horizontal::new([left.into(), right.into()]).with_column_shares([0.55, 0.45]))
}

/// A live view being fed.
pub struct LiveView<'r> {
    rec: &'r RecordingStream,
    period: f64,
    scenery: Scenery,
    controls: ControlSeries,
    splits: ExpertSplits,
}

impl<'r> LiveView<'r> {
    /// Sends the blueprint, the track and the expert's line, and the series' styles.
    pub fn start(
        rec: &'r RecordingStream,
        track: &zcoach_core::track::Track,
        expert_line: &[Vec2],
        splits: ExpertSplits,
        period: f64,
    ) -> Result<Self> {
        crate::blueprint::send_active(rec, blueprint())?;
        let scenery = Scenery::new(track, expert_line);
        scenery.log_lane(rec, "live/map")?;
        rec.log_static(
            "live/series/speed",
            &rerun::SeriesLines::new()
                .with_colors([style::CAR])
                .with_names(["speed (m/s)"]),
        )?;
        rec.log_static(
            "live/series/delta",
            &rerun::SeriesLines::new()
                .with_colors([style::EXPERT])
                .with_names(["behind the expert at this point of the lap (s)"]),
        )?;
        let controls = ControlSeries::new("live/series", "");
        controls.log_styles(rec)?;
        Ok(Self {
            rec,
            period,
            scenery,
            controls,
            splits,
        })
    }

    fn at(&self, tick: u64) {
        self.rec
            .set_duration_secs(SIM_TIME, tick as f64 * self.period);
    }

    /// The car (an arrow along its heading) and the commands of one tick.
    pub fn frame(&self, f: &LiveFrame) -> Result<()> {
        let s = &f.state;
        self.at(s.tick);
        self.rec.log("live/map/car", &car_arrow(s.x, s.y, s.yaw))?;
        self.rec
            .log("live/series/speed", &rerun::Scalars::single(s.speed))?;
        let run_time = s.run_tick as f64 * self.period;
        if let Some(behind) = self.splits.delta(s.progress, run_time) {
            self.rec
                .log("live/series/delta", &rerun::Scalars::single(behind))?;
        }
        let c = &self.controls;
        if let Some(u) = f.student {
            c.log_command(self.rec, "student", [u.steer, u.throttle, u.brake])?;
        }
        if let Some(u) = f.agent {
            c.log_command(self.rec, "agent", [u.steer, u.throttle, u.brake])?;
        }
        if let Some(u) = f.applied {
            c.log_command(self.rec, "applied", [u.steer, u.throttle, u.brake])?;
            c.log_alphas(self.rec, [u.alpha_steer, u.alpha_throttle, u.alpha_brake])?;
        }
        Ok(())
    }

    /// A trial starts at `tick`: the expert's line is drawn in assisted trials only (as the
    /// paper's participants saw it), and the trial is named in the coach's log.
    pub fn trial(&self, tick: u64, assisted: bool, text: &str) -> Result<()> {
        self.at(tick);
        let entity = "live/map/track/expert_line";
        if assisted {
            self.rec.log(entity, &self.scenery.expert_strip())?;
        } else {
            self.rec.log(entity, &rerun::Clear::flat())?;
        }
        self.text(tick, text)
    }

    /// A line of the coach's log (what it said, a trial's start) at `tick`.
    pub fn text(&self, tick: u64, text: &str) -> Result<()> {
        self.at(tick);
        self.rec.log("live/coach", &rerun::TextLog::new(text))?;
        Ok(())
    }
}
