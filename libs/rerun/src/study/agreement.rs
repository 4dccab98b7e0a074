//! The study report's skill-choice bars: how often each way of choosing the SkillSA skill
//! matched the simulated students' truth, as labelled boxes on a 2-D canvas (rerun's bar
//! chart put them on an unlabelled index, in colours that repeat: issue 21, item 14).

use super::ChooserShare;
use crate::style;
use anyhow::Result;
use rerun::RecordingStream;

/// A bar's width, the gap between bars and the height of 100 % (scene units; y points down).
const BAR: f32 = 60.0;
const BAR_GAP: f32 = 40.0;
const FULL: f32 = 200.0;

/// The skill-choice bars: one per chooser, its height the share of participants whose truth
/// it matched, named under it with the share and the count; lines at 0, 50 and 100 %.
pub(super) fn log(rec: &RecordingStream, agreement: &[ChooserShare]) -> Result<()> {
    let (mut centres, mut halves, mut colours) = (Vec::new(), Vec::new(), Vec::new());
    let (mut at, mut labels) = (Vec::new(), Vec::new());
    for (k, a) in agreement.iter().enumerate() {
        let share = if a.n == 0 {
            0.0
        } else {
            a.agreed as f64 / a.n as f64
        };
        let x = k as f32 * (BAR + BAR_GAP);
        let h = (share as f32 * FULL).max(1.0);
        centres.push([x, -h / 2.0]);
        halves.push([BAR / 2.0, h / 2.0]);
        colours.push(style::palette(k));
        // Three rows in turn under the bars, so that long names side by side do not overlap.
        at.push([x, 18.0 + 22.0 * (k % 3) as f32]);
        labels.push(format!(
            "{} {:.0} % ({}/{})",
            a.chooser,
            100.0 * share,
            a.agreed,
            a.n
        ));
    }
    rec.log_static(
        "agreement/bars",
        &rerun::Boxes2D::from_centers_and_half_sizes(centres, halves).with_colors(colours.clone()),
    )?;
    rec.log_static(
        "agreement/labels",
        &rerun::Points2D::new(at)
            .with_labels(labels)
            .with_colors(colours)
            .with_radii([style::ui_width(0.1)])
            .with_show_labels(true),
    )?;
    let right = agreement.len().max(1) as f32 * (BAR + BAR_GAP) - BAR_GAP;
    let grid: Vec<Vec<[f32; 2]>> = [0.0, 0.5, 1.0]
        .iter()
        .map(|f| vec![[-BAR, -FULL * f], [right, -FULL * f]])
        .collect();
    rec.log_static(
        "agreement/grid",
        &rerun::LineStrips2D::new(grid)
            .with_colors([rerun::Color::from_rgb(90, 90, 90)])
            .with_radii([style::ui_width(0.5)]),
    )?;
    // "100 %" alone at the line (with the title it reached past the view's left edge), the
    // title centred above the bars.
    rec.log_static(
        "agreement/grid/labels",
        &rerun::Points2D::new([
            [-BAR * 1.1, -10.0],
            [-BAR * 1.1, -FULL * 0.5],
            [-BAR * 1.1, -FULL],
            [right / 2.0, -FULL - 30.0],
        ])
        .with_labels([
            "0 %",
            "50 %",
            "100 %",
            "share whose choice matched the truth",
        ])
        .with_colors([style::REFERENCE])
        .with_radii([style::ui_width(0.1)])
        .with_show_labels(true),
    )?;
    Ok(())
}
