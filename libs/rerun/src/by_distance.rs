//! A trial against the expert's lap by distance, as telemetry tools overlay two laps: four
//! stacked panels sharing one x axis in metres from the start line (speed; throttle and brake;
//! steering; the running time delta), the corners marked across them and named above.
//!
//! Why a 2-D view and not time-series views: rerun 0.36's time-series view plots against the
//! time panel's timeline, one for the whole viewer, so a `station` timeline would empty every
//! time plot while it is selected (and the time plots would empty the distance plots the other
//! way). Drawn as lines on a 2-D canvas, the overlay is there whatever timeline is active. The
//! lap selector is the time cursor: each trial's lines are logged at its first tick's
//! `sim_time`, so the view shows the trial under the cursor (latest-at), and the expert's lap
//! and the corners are static. Screen y points down: a panel's value grows upwards.

use crate::style;
use anyhow::Result;
use rerun::RecordingStream;
use zcoach_core::corners::{CornerMap, LapTrace};
use zcoach_core::track::Track;

/// The chart's width (scene units) for the whole lap: about five times its height, the shape
/// of the view under the map.
pub const WIDTH: f32 = 2400.0;
const GAP: f32 = 30.0;
/// Where the panels' titles are centred, left of the panels.
const TITLE_X: f32 = -150.0;
/// The panels' heights, top to bottom.
const HEIGHTS: [f32; 4] = [150.0, 70.0, 70.0, 90.0];
/// The bottom of the last panel.
const BOTTOM: f32 = HEIGHTS[0] + HEIGHTS[1] + HEIGHTS[2] + HEIGHTS[3] + 3.0 * GAP;

/// What the view shows, `[[x_min, x_max], [y_min, y_max]]`: the panels with their titles on the
/// left, the corners' names above and the metres below (the view's own fit takes the points,
/// not their labels, and cut the titles and the metres off).
pub const SCENE: [[f64; 2]; 2] = [
    [(TITLE_X - 140.0) as f64, (WIDTH + 170.0) as f64],
    [(-2.0 * GAP) as f64, (BOTTOM + 100.0) as f64],
];
/// The expert's lines: grey under the trial's colours (the trial's throttle is the throttle's
/// green, which is also the map's expert green).
const EXPERT_LINE: rerun::Color = style::REFERENCE;

/// One panel: its title, height and value range.
#[derive(Debug, Clone, Copy)]
struct Panel {
    title: &'static str,
    top: f32,
    height: f32,
    lo: f64,
    hi: f64,
}

impl Panel {
    fn y(&self, v: f64) -> f32 {
        let f = ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0);
        self.top + self.height * (1.0 - f as f32)
    }
}

/// The overlays of one circuit: its corners and the expert's reference lap.
pub struct DistanceCharts<'a> {
    pub corners: &'a CornerMap,
    pub expert: &'a LapTrace,
}

/// What a lap's delta panel spans (s either side of 0), rounded up to a whole number of
/// seconds, at least 1.
fn delta_span(deltas: &[f64]) -> f64 {
    deltas
        .iter()
        .fold(0.0_f64, |m, d| m.max(d.abs()))
        .ceil()
        .max(1.0)
}

impl DistanceCharts<'_> {
    fn x(&self, dist: f64) -> f32 {
        (dist / self.corners.lap_length) as f32 * WIDTH
    }

    fn top_speed_kmh(&self) -> f64 {
        let top = self
            .expert
            .samples()
            .iter()
            .fold(0.0_f64, |m, s| m.max(s.speed * 3.6));
        ((top * 1.15 / 50.0).ceil() * 50.0).max(50.0)
    }

    /// The four panels, top to bottom: speed, pedals, steering, delta (spanning `delta` s).
    fn panels(&self, delta: f64) -> [Panel; 4] {
        let mut top = 0.0;
        let mut next = |title, height: f32, lo, hi| {
            let p = Panel {
                title,
                top,
                height,
                lo,
                hi,
            };
            top += height + GAP;
            p
        };
        [
            next("speed (km/h)", HEIGHTS[0], 0.0, self.top_speed_kmh()),
            next("throttle, brake", HEIGHTS[1], 0.0, 1.0),
            next("steering (up: left)", HEIGHTS[2], -1.0, 1.0),
            next("delta (up: behind)", HEIGHTS[3], -delta, delta),
        ]
    }

    /// A lap's line in a panel.
    fn strip(
        &self,
        lap: &LapTrace,
        panel: &Panel,
        value: impl Fn(&zcoach_core::corners::LapSample) -> f64,
    ) -> Vec<[f32; 2]> {
        lap.samples()
            .iter()
            .map(|s| [self.x(s.dist), panel.y(value(s))])
            .collect()
    }

    /// The frames, titles, distance ticks, corners and the expert's lap (static).
    pub fn log_static(&self, rec: &RecordingStream) -> Result<()> {
        let panels = self.panels(1.0);
        let bottom = BOTTOM;
        let mut frames = Vec::new();
        let mut titles = (Vec::new(), Vec::new());
        for p in &panels {
            frames.push(vec![[0.0, p.top], [WIDTH, p.top]]);
            frames.push(vec![[0.0, p.top + p.height], [WIDTH, p.top + p.height]]);
            titles.0.push([TITLE_X, p.top + 0.5 * p.height]);
            titles.1.push(p.title.to_string());
        }
        // The zero lines of steering and of the delta.
        for p in &panels[2..] {
            frames.push(vec![[0.0, p.y(0.0)], [WIDTH, p.y(0.0)]]);
        }
        rec.log_static(
            "distance/frame",
            &rerun::LineStrips2D::new(frames)
                .with_colors([rerun::Color::from_rgb(90, 90, 90)])
                .with_radii([style::ui_width(0.5)]),
        )?;
        titles.0.push([TITLE_X, -GAP * 0.5]);
        titles.1.push("grey: the expert".to_string());
        rec.log_static(
            "distance/frame/titles",
            &rerun::Points2D::new(titles.0)
                .with_labels(titles.1)
                .with_radii([style::ui_width(0.1)])
                .with_show_labels(true),
        )?;
        let step = if self.corners.lap_length > 2500.0 {
            500.0
        } else {
            250.0
        };
        let ticks: Vec<f64> = (0..)
            .map(|k| k as f64 * step)
            .take_while(|&d| d <= self.corners.lap_length)
            .collect();
        rec.log_static(
            "distance/ticks",
            &rerun::Points2D::new(ticks.iter().map(|&d| [self.x(d), bottom + 8.0]))
                .with_labels(ticks.iter().map(|d| format!("{d:.0} m")))
                .with_radii([style::ui_width(1.5)])
                .with_colors([style::EDGES])
                .with_show_labels(true),
        )?;
        let mut marks = Vec::new();
        for c in &self.corners.corners {
            for d in [c.start, c.end] {
                marks.push(vec![[self.x(d), -GAP * 0.5], [self.x(d), bottom]]);
            }
        }
        rec.log_static(
            "distance/corners",
            &rerun::LineStrips2D::new(marks)
                .with_colors([rerun::Color::from_unmultiplied_rgba(200, 200, 200, 70)])
                .with_radii([style::ui_width(0.5)]),
        )?;
        rec.log_static(
            "distance/corners/names",
            &rerun::Points2D::new(
                self.corners
                    .corners
                    .iter()
                    .map(|c| [self.x(0.5 * (c.start + c.end)), -GAP * 0.5]),
            )
            .with_labels(self.corners.corners.iter().map(|c| c.name()))
            .with_radii([style::ui_width(0.1)])
            .with_show_labels(true),
        )?;
        let [speed, pedals, steer, _] = panels;
        let expert = [
            ("speed", self.strip(self.expert, &speed, |s| s.speed * 3.6)),
            ("throttle", self.strip(self.expert, &pedals, |s| s.throttle)),
            ("brake", self.strip(self.expert, &pedals, |s| s.brake)),
            ("steer", self.strip(self.expert, &steer, |s| s.steer)),
        ];
        for (name, line) in expert {
            rec.log_static(
                format!("distance/expert/{name}"),
                &rerun::LineStrips2D::new([line])
                    .with_colors([EXPERT_LINE])
                    .with_radii([style::ui_width(0.8)])
                    .with_labels(["expert"])
                    .with_show_labels(false),
            )?;
        }
        Ok(())
    }

    /// A trial's lap at the current time (the caller sets it to the trial's first tick): its
    /// speed, pedals, steering and running delta, and the delta panel's span.
    pub fn log_lap(
        &self,
        rec: &RecordingStream,
        key: &str,
        lap: &LapTrace,
        colour: rerun::Color,
    ) -> Result<()> {
        let deltas: Vec<(f64, f64)> = lap
            .samples()
            .iter()
            .filter_map(|s| Some((s.dist, s.time - self.expert.time_at(s.dist)?)))
            .collect();
        let span = delta_span(&deltas.iter().map(|d| d.1).collect::<Vec<_>>());
        let [speed, pedals, steer, delta] = self.panels(span);
        let lines = [
            ("speed", self.strip(lap, &speed, |s| s.speed * 3.6), colour),
            (
                "throttle",
                self.strip(lap, &pedals, |s| s.throttle),
                style::channel_colour(1),
            ),
            (
                "brake",
                self.strip(lap, &pedals, |s| s.brake),
                style::channel_colour(2),
            ),
            ("steer", self.strip(lap, &steer, |s| s.steer), colour),
            (
                "delta",
                deltas
                    .iter()
                    .map(|&(d, t)| [self.x(d), delta.y(t)])
                    .collect(),
                colour,
            ),
        ];
        let base = format!("distance/sessions/{key}/lap");
        for (name, line, c) in lines {
            rec.log(
                format!("{base}/{name}"),
                &rerun::LineStrips2D::new([line])
                    .with_colors([c])
                    .with_radii([style::ui_width(1.2)]),
            )?;
        }
        rec.log(
            format!("{base}/delta_span"),
            &rerun::Points2D::new([
                // Labels hang under their points: these sit at the panel's top and bottom.
                [WIDTH + 60.0, delta.top - 14.0],
                [WIDTH + 60.0, delta.top + delta.height - 14.0],
            ])
            .with_labels([format!("+{span:.0} s"), format!("-{span:.0} s")])
            .with_radii([style::ui_width(0.1)])
            .with_show_labels(true),
        )?;
        Ok(())
    }
}

/// The corners named on the track map at their apexes (static).
pub fn log_corners_on_map(
    rec: &RecordingStream,
    entity: &str,
    track: &Track,
    corners: &CornerMap,
) -> Result<()> {
    let at: Vec<[f32; 2]> = corners
        .corners
        .iter()
        .map(|c| {
            let p = track.point_at(c.apex, 0.0);
            [p.x as f32, p.y as f32]
        })
        .collect();
    rec.log_static(
        entity,
        &rerun::Points2D::new(at)
            .with_labels(corners.corners.iter().map(|c| c.name()))
            .with_colors([style::EDGES])
            .with_radii([style::ui_width(3.0)])
            .with_show_labels(true)
            .with_draw_order(60.0),
    )?;
    Ok(())
}
