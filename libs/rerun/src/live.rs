//! What the live viewer process logs while a session runs (issue 15, first slice): the track
//! from above with the car and, in assisted trials, the expert's line; the speed and the time
//! to the expert at the same point of the lap; the student's, the agent's and the applied
//! commands with the three alphas; the coach's words and each trial's start as a text log; all
//! on `sim_time`. Entities under `live/` (the map under
//! `live/map`, mirrored to y up like the offline views'), so that an offline recording and a
//! live one can be shown side by side.

use crate::scenery::{Scenery, xy};
use crate::{SIM_TIME, style};
use anyhow::Result;
use rerun::RecordingStream;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial2DView, TextLogView,
    TimeSeriesView, Vertical,
};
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

fn series(name: &str, origin: &str) -> rerun::blueprint::ContainerLike {
    TimeSeriesView::new(name)
        .with_origin(origin)
        .with_contents(["+ $origin/**"])
        .into()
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
    Blueprint::new(Horizontal::new([left.into(), right.into()]).with_column_shares([0.55, 0.45]))
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
}

/// A live view being fed.
pub struct LiveView<'r> {
    rec: &'r RecordingStream,
    period: f64,
    expert_line: Vec<[f32; 2]>,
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
        crate::scenery::log_y_up(rec, "live/map")?;
        rec.log_static(
            "live/map/track/edges",
            &rerun::LineStrips2D::new([scenery.left_edge.clone(), scenery.right_edge.clone()])
                .with_colors([style::EDGES])
                .with_radii([style::ui_width(0.75)]),
        )?;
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
        for (c, channel) in style::CHANNEL_NAMES.iter().enumerate() {
            let group = if c == 0 { "steer" } else { "pedals" };
            for (r, role) in style::ROLES.iter().enumerate() {
                rec.log_static(
                    format!("live/series/{group}/{channel}/{role}"),
                    &rerun::SeriesLines::new()
                        .with_colors([style::role_colour(c, r)])
                        .with_names([format!("{channel} {role}")]),
                )?;
            }
            rec.log_static(
                format!("live/series/alpha/{channel}"),
                &rerun::SeriesLines::new()
                    .with_colors([style::channel_colour(c)])
                    .with_names([format!("alpha {channel}")]),
            )?;
        }
        Ok(Self {
            rec,
            period,
            expert_line: scenery.expert_line,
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
        let (dx, dy) = (6.0 * s.yaw.cos(), 6.0 * s.yaw.sin());
        self.rec.log(
            "live/map/car",
            &rerun::Arrows2D::from_vectors([[dx as f32, dy as f32]])
                .with_origins([xy(Vec2::new(s.x, s.y))])
                .with_colors([style::CAR])
                .with_radii([style::ui_width(2.0)]),
        )?;
        self.rec
            .log("live/series/speed", &rerun::Scalars::single(s.speed))?;
        let run_time = s.run_tick as f64 * self.period;
        if let Some(behind) = self.splits.delta(s.progress, run_time) {
            self.rec
                .log("live/series/delta", &rerun::Scalars::single(behind))?;
        }
        let roles = [
            f.student.map(|u| [u.steer, u.throttle, u.brake]),
            f.agent.map(|u| [u.steer, u.throttle, u.brake]),
            f.applied.map(|u| [u.steer, u.throttle, u.brake]),
        ];
        for (role, values) in style::ROLES.iter().zip(roles) {
            let Some(v) = values else { continue };
            for (c, (channel, x)) in style::CHANNEL_NAMES.iter().zip(v).enumerate() {
                let group = if c == 0 { "steer" } else { "pedals" };
                self.rec.log(
                    format!("live/series/{group}/{channel}/{role}"),
                    &rerun::Scalars::single(x),
                )?;
            }
        }
        if let Some(a) = f.applied {
            for (channel, alpha) in
                style::CHANNEL_NAMES
                    .iter()
                    .zip([a.alpha_steer, a.alpha_throttle, a.alpha_brake])
            {
                self.rec.log(
                    format!("live/series/alpha/{channel}"),
                    &rerun::Scalars::single(alpha),
                )?;
            }
        }
        Ok(())
    }

    /// A trial starts at `tick`: the expert's line is drawn in assisted trials only (as the
    /// paper's participants saw it), and the trial is named in the coach's log.
    pub fn trial(&self, tick: u64, assisted: bool, text: &str) -> Result<()> {
        self.at(tick);
        let entity = "live/map/track/expert_line";
        if assisted {
            self.rec.log(
                entity,
                &rerun::LineStrips2D::new([self.expert_line.clone()])
                    .with_colors([style::EXPERT])
                    .with_radii([style::ui_width(0.75)]),
            )?;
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
