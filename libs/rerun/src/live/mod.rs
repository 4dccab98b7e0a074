//! What the live viewer process logs while a session runs (issue 15), on `sim_time`, under
//! `live/`: the driver's 3-D scene (`live/world`, see [`world`]), the track from above with the
//! car, the trial's path so far and the expert's line (every trial, or assisted ones only:
//! the viewer's `--expert-line`) (`live/map`, mirrored to y up like the offline views'); the dashboard (`live/dashboard`: lap timer,
//! speed, time to the expert at the same point of the lap), the coach's words (`live/coach`
//! as a log, and `live/coach_words`, the newest line on top, for the driver: a log view
//! scrolled the newest line off its panel), the trial being driven (`live/trial`), the event log (`live/events`),
//! the zpd scores (`live/zpd`) and the time series (`live/series`). A recording holds all of
//! it; its [`Layout`] picks what is on screen.

pub mod corners;
mod gates;
pub use gates::{gate_state, gate_text, with_result};
pub mod layout;
pub mod world;

use crate::controls::{ControlSeries, car_arrow};
use crate::events::Level;
use crate::scenery::Scenery;
use crate::{SIM_TIME, style};
use anyhow::Result;
pub use corners::LiveCorners;
pub use layout::{DRIVER_VIEWS, EXPERIMENTER_VIEWS, Layout};
use rerun::RecordingStream;
use world::World;
use zcoach_core::corners::CornerWatch;
use zcoach_core::expert::splits::ExpertSplits;
use zcoach_core::geom::Vec2;
use zcoach_schemas::codes::GateKind;
use zcoach_schemas::{
    AgentCommand, AppliedCommand, CoachCommand, GateEvent, SimState, StudentInput,
};

/// One tick as the viewer shows it: the state and the three commands answering it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveFrame {
    pub state: SimState,
    pub student: Option<StudentInput>,
    pub agent: Option<AgentCommand>,
    pub applied: Option<AppliedCommand>,
}

/// The trial's path is drawn again every this many frames (and at the trial's end): a strip
/// re-sent as it grows, so that a long trial costs a few hundred logs, not one per tick.
const PATH_EVERY: u64 = 10;

const PATH: &str = "live/map/path";
const MAP_EXPERT_LINE: &str = "live/map/track/expert_line";

pub use zcoach_core::lap_clock::lap_clock;

/// The dashboard's text: lap timer, speed, time to the expert, gear, lap fraction, last lap,
/// the trial. The recorded gear is an index from 0; a gear lever reads from 1.
/// `corner` is the last corner's line ("T4 +0.3 s": what it cost against the expert).
pub fn dashboard_text(
    s: &SimState,
    run_time: f64,
    behind: Option<f64>,
    last_lap: Option<f64>,
    trial: &str,
    corner: Option<&str>,
) -> String {
    let delta = behind.map_or("–".to_string(), |d| format!("{d:+.2} s"));
    let last = last_lap.map_or(String::new(), |t| format!(" · last lap {}", lap_clock(t)));
    let corner = corner.map_or(String::new(), |c| format!("### {c}\n\n"));
    format!(
        "# {}\n\n## {:.0} km/h · {delta} to the expert\n\n{corner}gear {} · {:.0} % of the lap{last}\n\n{trial}",
        lap_clock(run_time),
        s.speed * 3.6,
        s.gear + 1,
        100.0 * s.progress,
    )
}

/// How many of the coach's lines the driver's panel keeps (the newest first).
pub const COACH_LINES: usize = 3;

/// The driver's coach panel: the newest line as a heading, the ones before it under it, each
/// with the session time it was said at, so that the newest is always the first thing on the
/// panel however many came before.
pub fn coach_words(recent: &[(f64, String)]) -> String {
    let mut out = String::new();
    for (k, (t, text)) in recent.iter().rev().enumerate() {
        if k == 0 {
            out += &format!("## {text}\n\n");
        } else {
            out += &format!("{} · {text}\n\n", lap_clock(*t));
        }
    }
    out.trim_end().to_string()
}

/// A live view being fed.
pub struct LiveView<'r> {
    rec: &'r RecordingStream,
    period: f64,
    scenery: Scenery,
    world: World,
    controls: ControlSeries,
    splits: ExpertSplits,
    /// The trial in words, for the dashboard.
    trial: String,
    /// The trial's path so far, and the frames since it was last drawn.
    path: Vec<[f32; 2]>,
    since_drawn: u64,
    last_lap: Option<f64>,
    /// The coach's last lines (session time, text), oldest first.
    said: Vec<(f64, String)>,
    /// The corners as they are driven (with an expert reference lap).
    corners: Option<LiveCorners>,
    /// The trial's time limit (s) and first tick: the dashboard's time left.
    limit: Option<(f64, u64)>,
    /// The last trial's result as the dashboard showed it: it stays under the next trial's
    /// briefing (announced at once after it) until the next trial goes.
    last_result: Option<String>,
    /// Who started the trial about to run, after how long: the experimenter's trial panel
    /// says it under the trial.
    started: Option<String>,
}

impl<'r> LiveView<'r> {
    /// Sends the layout, the track in 2-D and 3-D, and the series' styles.
    pub fn start(
        rec: &'r RecordingStream,
        layout: Layout,
        track: &zcoach_core::track::Track,
        expert_line: &[Vec2],
        splits: ExpertSplits,
        period: f64,
        corners: Option<CornerWatch>,
    ) -> Result<Self> {
        layout.send(rec)?;
        let scenery = Scenery::new(track, expert_line);
        scenery.log_lane(rec, "live/map")?;
        let world = World::new(track, &scenery);
        world.log_static(rec, &scenery)?;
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
        rec.set_duration_secs(SIM_TIME, 0.0);
        crate::zpd::log_note(rec, "live/zpd", crate::zpd::NOT_YET, crate::zpd::When::Now)?;
        let corners = corners
            .map(|w| LiveCorners::start(rec, track, w))
            .transpose()?;
        let controls = ControlSeries::new("live/series", "");
        controls.log_styles(rec)?;
        Ok(Self {
            rec,
            period,
            scenery,
            world,
            controls,
            splits,
            trial: String::new(),
            path: Vec::new(),
            since_drawn: 0,
            last_lap: None,
            said: Vec::new(),
            corners,
            limit: None,
            last_result: None,
            started: None,
        })
    }

    fn at(&self, tick: u64) {
        self.rec
            .set_duration_secs(SIM_TIME, tick as f64 * self.period);
    }

    fn draw_path(&mut self) -> Result<()> {
        self.since_drawn = 0;
        if self.path.len() > 1 {
            self.rec.log(
                PATH,
                &rerun::LineStrips2D::new([self.path.clone()])
                    .with_colors([style::CAR])
                    .with_radii([style::ui_width(1.5)])
                    .with_draw_order(25.0),
            )?;
        }
        Ok(())
    }

    /// The car (in 2-D and 3-D), the dashboard, the path and the commands of one tick.
    pub fn frame(&mut self, f: &LiveFrame) -> Result<()> {
        let s = &f.state;
        self.at(s.tick);
        self.rec.log("live/map/car", &car_arrow(s.x, s.y, s.yaw))?;
        // The arrow is a car's length: a dot under it finds the car on the whole track.
        self.rec.log(
            "live/map/car_dot",
            &rerun::Points2D::new([[s.x as f32, s.y as f32]])
                .with_colors([style::CAR])
                .with_radii([style::ui_width(5.0)])
                .with_draw_order(30.0),
        )?;
        self.world.car(self.rec, s.x, s.y, s.yaw, s.s)?;
        if let Some(c) = &mut self.corners {
            c.frame(self.rec, s, f.applied.as_ref(), self.period)?;
        }
        self.rec
            .log("live/series/speed", &rerun::Scalars::single(s.speed))?;
        let run_time = s.run_tick as f64 * self.period;
        let behind = self.splits.delta(s.progress, run_time);
        if let Some(behind) = behind {
            self.rec
                .log("live/series/delta", &rerun::Scalars::single(behind))?;
        }
        if s.lap_completed == 1 {
            self.last_lap = Some(s.lap_time);
        }
        self.rec
            .log("live/dashboard", &self.dashboard(s, run_time, behind))?;
        self.path.push([s.x as f32, s.y as f32]);
        self.since_drawn += 1;
        if self.since_drawn >= PATH_EVERY {
            self.draw_path()?;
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

    fn dashboard(&self, s: &SimState, run_time: f64, behind: Option<f64>) -> rerun::TextDocument {
        // The trial's time (a practice trial is many runs), as a clock a driver reads.
        let trial = match self.limit {
            Some((limit, first)) => {
                let elapsed = s.tick.saturating_sub(first) as f64 * self.period;
                let left = (limit - elapsed).max(0.0).ceil() as u64;
                format!("{} · {}:{:02} left", self.trial, left / 60, left % 60)
            }
            None => self.trial.clone(),
        };
        rerun::TextDocument::from_markdown(dashboard_text(
            s,
            run_time,
            behind,
            self.last_lap,
            &trial,
            self.corners.as_ref().and_then(|c| c.dashboard_line()),
        ))
    }

    /// A trial starts (its command, its label as the session's `TrialLog` tells it, and
    /// whether the expert's line is shown in it: the viewer's `--expert-line`, every trial
    /// by default as in the paper): the line is drawn or cleared, the path starts again, the
    /// trial is named in the coach's log and the experimenter's trial panel.
    pub fn trial(&mut self, c: &CoachCommand, label: &str, expert_line: bool) -> Result<()> {
        if !self.path.is_empty() {
            self.draw_path()?;
        }
        self.at(c.tick);
        if expert_line {
            self.rec
                .log(MAP_EXPERT_LINE, &self.scenery.expert_strip())?;
            self.rec
                .log(world::EXPERT_LINE, &self.world.expert_strip())?;
        } else {
            self.rec.log(MAP_EXPERT_LINE, &rerun::Clear::flat())?;
            self.rec.log(world::EXPERT_LINE, &rerun::Clear::flat())?;
        }
        self.rec.log(PATH, &rerun::Clear::flat())?;
        self.path.clear();
        self.trial = label.to_string();
        self.limit = Some((c.time_limit, c.tick));
        let participant = zcoach_schemas::text::unpack(&c.participant);
        self.rec.log(
            "live/trial",
            &rerun::TextDocument::from_markdown(format!(
                "## {}\n\nparticipant {participant} · trial {} of the stage\n\n\
                 alpha steer {:.2} · throttle {:.2} · brake {:.2}\n\ntime limit {:.0} s{}",
                self.trial,
                c.stage_trial + 1,
                c.alpha_steer,
                c.alpha_throttle,
                c.alpha_brake,
                c.time_limit,
                self.started
                    .take()
                    .map_or(String::new(), |s| format!("\n\n{s}"))
            )),
        )?;
        self.coach(c.tick, label)
    }

    /// A line of the coach's log (what it said, a trial's start) at `tick`, and the driver's
    /// panel with it on top.
    pub fn coach(&mut self, tick: u64, text: &str) -> Result<()> {
        self.at(tick);
        self.rec.log("live/coach", &rerun::TextLog::new(text))?;
        if self.said.len() == COACH_LINES {
            self.said.remove(0);
        }
        self.said
            .push((tick as f64 * self.period, text.to_string()));
        self.rec.log(
            "live/coach_words",
            &rerun::TextDocument::from_markdown(coach_words(&self.said)),
        )?;
        Ok(())
    }

    /// A line of the experimenter's event log at `tick`.
    /// A gate event: the driver's dashboard shows it (the briefing, the countdown, the go,
    /// the result); the event log says what happened, with what the driver was told.
    pub fn gate(&mut self, e: &GateEvent, trials: Option<u32>) -> Result<()> {
        let shown = gate_text(e, trials).map(|text| match GateKind::from_code(e.kind) {
            Some(GateKind::Result) => {
                let said = zcoach_schemas::text::unpack(&e.text);
                self.last_result = Some(format!(
                    "Trial {}: {}",
                    e.trial + 1,
                    said.lines().collect::<Vec<_>>().join(" ")
                ));
                text
            }
            Some(GateKind::Briefing) => with_result(self.last_result.as_deref(), &text),
            _ => {
                if e.kind == GateKind::Go.code() {
                    self.last_result = None;
                }
                text
            }
        });
        if let Some(text) = shown {
            self.at(e.tick);
            self.rec
                .log("live/dashboard", &rerun::TextDocument::from_markdown(text))?;
        }
        if let Some(state) = gate_state(e, trials) {
            if e.kind == GateKind::Started.code() {
                self.started = Some(state.clone());
            }
            self.at(e.tick);
            self.rec
                .log("live/trial", &rerun::TextDocument::from_markdown(state))?;
        }
        let said = zcoach_schemas::text::unpack(&e.text).replace('\n', " ");
        let kind = GateKind::from_code(e.kind).map_or("gate", |k| k.name());
        let by = zcoach_schemas::codes::ByCode::from_code(e.by).map_or("?", |b| b.name());
        let line = match GateKind::from_code(e.kind) {
            Some(GateKind::Started) => {
                format!(
                    "trial {}: started by the {by} after {:.0} s at its gate",
                    e.trial + 1,
                    e.wait_s
                )
            }
            Some(GateKind::Countdown | GateKind::Go) => return Ok(()),
            Some(GateKind::Note) => format!("note ({by}): {said}"),
            Some(GateKind::Redone) => format!(
                "trial {}: redone by the {by} (this attempt is kept, marked; the analyses read \
                 the next)",
                e.trial + 1
            ),
            _ => format!("trial {} {kind}: {said}", e.trial + 1),
        };
        self.event(e.tick, Level::Info, &line)
    }

    pub fn event(&self, tick: u64, level: Level, text: &str) -> Result<()> {
        self.at(tick);
        self.rec.log(
            "live/events",
            &rerun::TextLog::new(text).with_level(level.name()),
        )?;
        Ok(())
    }

    /// The coach's zpd scores (steer, throttle, brake), as bars named by channel.
    pub fn zpd(&self, tick: u64, scores: [f64; 3]) -> Result<()> {
        self.at(tick);
        crate::zpd::log(self.rec, "live/zpd", Some(scores), crate::zpd::When::Now)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 21, item 13: the driver's coach panel scrolled the newest line off; the panel now
    /// starts with it.
    #[test]
    fn the_coach_panel_starts_with_the_newest_line() {
        let said = vec![
            (12.0, "trial 2".to_string()),
            (30.5, "brake later".to_string()),
            (61.0, "smoother hands".to_string()),
        ];
        let text = coach_words(&said);
        assert!(text.starts_with("## smoother hands\n"), "{text}");
        let (a, b) = (
            text.find("0:30.5 · brake later"),
            text.find("0:12.0 · trial 2"),
        );
        assert!(a.is_some() && b.is_some() && a < b, "{text}");
        assert_eq!(coach_words(&[]), "");
    }

    /// Issue 21, item 13: "gear 0" showed at 46-123 km/h (the recorded index, from 0).
    #[test]
    fn the_dashboard_counts_gears_from_one() {
        let s = SimState {
            gear: 0,
            speed: 20.0,
            progress: 0.25,
            ..bytemuck::Zeroable::zeroed()
        };
        let text = dashboard_text(&s, 83.44, Some(1.5), None, "trial 2", Some("T4 +0.3 s"));
        assert!(text.contains("gear 1 ·"), "{text}");
        assert!(
            text.contains("# 1:23.4")
                && text.contains("72 km/h · +1.50 s")
                && text.contains("### T4 +0.3 s"),
            "{text}"
        );
        let top = SimState { gear: 5, ..s };
        assert!(dashboard_text(&top, 0.0, None, Some(90.0), "", None).contains("gear 6"));
    }
}
