//! The learning curves of a study report: one plot per measure (progress, lap time) with the
//! protocol's stage on x, one line per stage-4 condition, drawn on a 2-D canvas with its axes
//! (`plot::Frame`). A time-series view on a `stage` timeline cut the first and last points in
//! half, titled no axis and drew lines across a stage without data (issue 21, item 14): here
//! each stage has a cell of its own, the x axis is titled "stage", and a line breaks where a
//! condition has no value.

use super::CurvePoint;
use crate::plot::{Frame, nice_step};
use crate::style;
use anyhow::Result;
use rerun::RecordingStream;
use rerun::external::re_sdk_types::blueprint::archetypes::VisualBounds2D;

/// The protocol's stages (1 to 5), one cell each along x.
pub const STAGES: u8 = 5;
const WIDTH: f32 = 4.0;
const HEIGHT: f32 = 2.0;

/// One plot: which value of a curve point it shows and how it is named.
#[derive(Debug, Clone, Copy)]
pub struct Measure {
    /// The entity under `learning/` (`progress`, `lap_time`).
    pub entity: &'static str,
    pub title: &'static str,
    pub value: fn(&CurvePoint) -> Option<f64>,
}

pub const MEASURES: [Measure; 2] = [
    Measure {
        entity: "progress",
        title: "progress (lap fraction)",
        value: |p| Some(p.progress),
    },
    Measure {
        entity: "lap_time",
        title: "lap time (s)",
        value: |p| p.lap_time,
    },
];

/// The centre of stage `s`'s cell.
fn stage_x(stage: u8) -> f32 {
    (f32::from(stage) - 0.5) / f32::from(STAGES) * WIDTH
}

/// The value axis: from `lo` to `hi` at a nice step, about five ticks.
#[derive(Debug, Clone, Copy)]
struct Scale {
    lo: f64,
    hi: f64,
    step: f64,
}

impl Scale {
    /// A range holding `values` with a little room; a progress axis starts at zero.
    fn of(values: &[f64], from_zero: bool) -> Self {
        let (min, max) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        if !(min.is_finite() && max.is_finite()) {
            return Scale {
                lo: 0.0,
                hi: 1.0,
                step: 0.2,
            };
        }
        let min = if from_zero { min.min(0.0) } else { min };
        let step = nice_step(min, max.max(min + 1e-9), 5);
        let lo = (min / step).floor() * step;
        let hi = ((max / step).floor() + 1.0) * step;
        Scale { lo, hi, step }
    }

    fn y(&self, v: f64) -> f32 {
        ((v - self.lo) / (self.hi - self.lo)) as f32 * HEIGHT
    }
}

/// The plot's frame for `measure` on `scale`.
fn frame(measure: &Measure, scale: &Scale) -> Frame {
    let ticks = ((scale.hi - scale.lo) / scale.step).round() as usize;
    let decimals = if scale.step < 1.0 { 2 } else { 0 };
    Frame {
        width: WIDTH,
        height: HEIGHT,
        x_ticks: (1..=STAGES).map(|s| (stage_x(s), s.to_string())).collect(),
        y_ticks: (0..=ticks)
            .map(|i| {
                let v = scale.lo + scale.step * i as f64;
                (scale.y(v), format!("{v:.decimals$}"))
            })
            .collect(),
        x_title: "stage".into(),
        y_title: measure.title.into(),
        legend_room: 0.9 * WIDTH,
    }
}

/// What a learning plot's view shows (the same for every study: the plot's size is fixed).
pub fn bounds() -> VisualBounds2D {
    frame(&MEASURES[0], &Scale::of(&[], true)).bounds()
}

/// A condition's line: runs of consecutive stages with a value (a stage without one breaks it).
fn strips(points: &[(u8, [f32; 2])]) -> Vec<Vec<[f32; 2]>> {
    let mut out: Vec<Vec<[f32; 2]>> = Vec::new();
    let mut last = None;
    for (stage, at) in points {
        match (out.last_mut(), last) {
            (Some(run), Some(prev)) if *stage == prev + 1 => run.push(*at),
            _ => out.push(vec![*at]),
        }
        last = Some(*stage);
    }
    out.retain(|run| run.len() > 1);
    out
}

/// Logs one measure's plot under `learning/<entity>`: its frame, and per condition (in the
/// order given, coloured by it) the points, the lines between consecutive stages and a
/// legend entry.
pub fn log(
    rec: &RecordingStream,
    measure: &Measure,
    conditions: &[&str],
    curves: &[CurvePoint],
) -> Result<()> {
    let root = format!("learning/{}", measure.entity);
    let values: Vec<f64> = curves.iter().filter_map(measure.value).collect();
    let scale = Scale::of(&values, measure.entity == "progress");
    let frame = frame(measure, &scale);
    frame.log(rec, &root)?;
    for (k, c) in conditions.iter().enumerate() {
        let mut points: Vec<(u8, [f32; 2])> = curves
            .iter()
            .filter(|p| p.condition == *c)
            .filter_map(|p| Some((p.stage, [stage_x(p.stage), scale.y((measure.value)(p)?)])))
            .collect();
        points.sort_by_key(|(s, _)| *s);
        let entity = format!("{root}/{}", super::part(c));
        let colour = style::palette(k);
        rec.log_static(
            format!("{entity}/points"),
            &rerun::Points2D::new(points.iter().map(|(_, at)| *at))
                .with_colors([colour])
                .with_radii([style::ui_width(4.0)]),
        )?;
        rec.log_static(
            format!("{entity}/line"),
            &rerun::LineStrips2D::new(strips(&points))
                .with_colors([colour])
                .with_radii([style::ui_width(1.0)]),
        )?;
        frame.log_legend_entry(rec, &format!("{entity}/legend"), k, colour, c)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stage_without_a_value_breaks_the_line() {
        let p = |s: u8| (s, [stage_x(s), 1.0]);
        let runs = strips(&[p(1), p(2), p(3), p(5)]);
        assert_eq!(runs.len(), 1, "{runs:?}");
        assert_eq!(runs[0].len(), 3);
        assert_eq!(strips(&[p(1), p(3), p(5)]).len(), 0);
    }

    #[test]
    fn every_stage_has_a_whole_cell_and_the_axis_is_titled() {
        let f = frame(&MEASURES[0], &Scale::of(&[0.3, 0.9], true));
        assert_eq!(f.x_title, "stage");
        let xs: Vec<f32> = f.x_ticks.iter().map(|(x, _)| *x).collect();
        assert_eq!(xs.len(), 5);
        // The first and last points sit half a cell inside the axes, not on their ends.
        assert!(xs[0] >= 0.39 && xs[4] <= WIDTH - 0.39, "{xs:?}");
        let labels: Vec<&str> = f.x_ticks.iter().map(|(_, l)| l.as_str()).collect();
        assert_eq!(labels, ["1", "2", "3", "4", "5"]);
    }

    #[test]
    fn the_value_axis_holds_every_value() {
        let s = Scale::of(&[171.3, 202.8], false);
        assert!(s.lo <= 171.3 && s.hi > 202.8 && s.step > 0.0, "{s:?}");
        assert!(s.y(171.3) >= 0.0 && s.y(202.8) <= HEIGHT);
        let p = Scale::of(&[0.2, 0.95], true);
        assert_eq!(p.lo, 0.0);
    }
}
