//! The coach's zpd scores as three bars named by their channel, in a 2-D view: a box per
//! channel (in the channel's colour) from a zero line, its height the score over the largest
//! magnitude of the three, and under it a label with the channel and the score. rerun's bar
//! chart named its bars by entity path (`/live/zpd/steer`) in a legend drawn over the bars;
//! here the names are on the bars and there is no legend (issue 21, item 14). Without scores
//! the view says why instead of staying empty.
//!
//! Screen y points down in a 2-D view: a negative score (zpd is a gain under SA minus the
//! unassisted score, often negative) is drawn below the zero line, a positive one above.

use crate::style;
use anyhow::Result;
use rerun::RecordingStream;

/// A bar's width and the gap between bars, and the tallest bar's height (scene units).
const BAR_WIDTH: f32 = 60.0;
const GAP: f32 = 30.0;
const FULL: f32 = 100.0;

/// What the view says when the recording has no scores.
pub const NO_SCORES: &str = "no zpd scores in this session: the coach ranks the skills only \
                             when a SkillSA stage follows, and this participant's protocol has \
                             none (or the session ended before it)";

/// What the live view says until the coach has ranked the skills.
pub const NOT_YET: &str = "zpd scores: the coach ranks the skills before the SkillSA stage";

/// A bar: its centre and half size.
pub type Bar = ([f32; 2], [f32; 2]);
/// A label: where, and the text.
pub type Label = ([f32; 2], String);

/// The bars and the labels of three scores, in channel order.
pub fn bars(scores: [f64; 3]) -> (Vec<Bar>, Vec<Label>) {
    let top = scores.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let scale = if top > 0.0 { FULL as f64 / top } else { 0.0 };
    let mut boxes = Vec::new();
    let mut labels = Vec::new();
    for (c, name) in style::CHANNEL_NAMES.iter().enumerate() {
        let x = c as f32 * (BAR_WIDTH + GAP);
        // Down the screen for a negative score.
        let h = (-scores[c] * scale) as f32;
        boxes.push(([x, h / 2.0], [BAR_WIDTH / 2.0, (h / 2.0).abs().max(0.5)]));
        let below = h.max(0.0) + 12.0;
        labels.push(([x, below], format!("{name} {:.3}", scores[c])));
    }
    (boxes, labels)
}

/// How the bars are logged: for the whole recording (offline) or at the current time (live).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum When {
    Static,
    Now,
}

fn put(
    rec: &RecordingStream,
    when: When,
    entity: String,
    what: &impl rerun::AsComponents,
) -> Result<()> {
    match when {
        When::Static => rec.log_static(entity, what)?,
        When::Now => rec.log(entity, what)?,
    }
    Ok(())
}

/// A line of text where the bars would be (why there are none).
pub fn log_note(rec: &RecordingStream, entity: &str, text: &str, when: When) -> Result<()> {
    put(
        rec,
        when,
        format!("{entity}/labels"),
        &rerun::Points2D::new([[0.0, 0.0]])
            .with_labels([text])
            .with_radii([0.1])
            .with_colors([style::EDGES]),
    )
}

/// Logs the bars under `entity` (`entity/bars`, `entity/labels`, `entity/zero`), or the
/// reason there are none.
pub fn log(
    rec: &RecordingStream,
    entity: &str,
    scores: Option<[f64; 3]>,
    when: When,
) -> Result<()> {
    let Some(scores) = scores else {
        return log_note(rec, entity, NO_SCORES, when);
    };
    let (boxes, labels) = bars(scores);
    put(
        rec,
        when,
        format!("{entity}/bars"),
        &rerun::Boxes2D::from_centers_and_half_sizes(
            boxes.iter().map(|b| b.0),
            boxes.iter().map(|b| b.1),
        )
        .with_colors((0..3).map(style::channel_colour))
        .with_draw_order(10.0),
    )?;
    put(
        rec,
        when,
        format!("{entity}/labels"),
        &rerun::Points2D::new(labels.iter().map(|l| l.0))
            .with_labels(labels.iter().map(|l| l.1.clone()))
            .with_radii([0.1])
            .with_colors((0..3).map(style::channel_colour)),
    )?;
    // The zero line across the three bars.
    put(
        rec,
        when,
        format!("{entity}/zero"),
        &rerun::LineStrips2D::new([[
            [-BAR_WIDTH, 0.0],
            [2.0 * (BAR_WIDTH + GAP) + BAR_WIDTH, 0.0],
        ]])
        .with_colors([style::EDGES]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_bar_is_named_by_its_channel_and_scaled_to_the_largest() {
        let (boxes, labels) = bars([-80.0, -20.0, 40.0]);
        let names: Vec<&str> = labels
            .iter()
            .map(|l| l.1.split(' ').next().unwrap())
            .collect();
        assert_eq!(names, ["steer", "throttle", "brake"]);
        assert!(labels[0].1.contains("-80.000") && labels[2].1.contains("40.000"));
        // Steer (the largest magnitude) is the full height, below the zero line (y down).
        let (centre, half) = boxes[0];
        assert!((centre[1] - FULL / 2.0).abs() < 1e-3 && (half[1] - FULL / 2.0).abs() < 1e-3);
        // Brake is positive: above the line, half as tall.
        let (centre, half) = boxes[2];
        assert!((centre[1] + FULL / 4.0).abs() < 1e-3 && (half[1] - FULL / 4.0).abs() < 1e-3);
        // No two bars overlap.
        assert!(boxes[1].0[0] - boxes[0].0[0] > BAR_WIDTH);
    }

    #[test]
    fn all_zero_scores_still_draw_three_thin_bars() {
        let (boxes, _) = bars([0.0; 3]);
        assert!(boxes.iter().all(|b| b.1[1] > 0.0 && b.0[1] == 0.0));
    }
}
