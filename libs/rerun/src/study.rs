//! A study's report as a rerun recording (`zcoach study report --rrd`): the learning curves
//! (mean progress and mean completed lap time per stage, one series per stage-4 condition,
//! on the `stage` timeline), the Fig. 4 analogue (how often each way of choosing the SkillSA
//! skill matched the simulated students' truth, one bar per chooser) and Table II as text.
//! Its own blueprint: the four views side by side.

use crate::blueprint::{full_window, series};
use crate::style;
use anyhow::Result;
use rerun::RecordingStream;
use rerun::blueprint::{Blueprint, Horizontal, Spatial2DView, TextDocumentView, Vertical};

/// The timeline of the learning curves: the protocol's stage number (1 to 5).
pub const STAGE: &str = "stage";

/// The study report's views, by name.
pub const STUDY_VIEWS: [&str; 4] = [
    "Progress by stage",
    "Lap time by stage",
    "Skill choice = truth",
    "Table II",
];

/// One point of a learning curve.
pub struct CurvePoint<'a> {
    pub condition: &'a str,
    pub stage: u8,
    pub progress: f64,
    /// Mean completed lap time (s), when someone completed one.
    pub lap_time: Option<f64>,
}

/// One way of choosing the skill and how often it matched the truth.
pub struct ChooserShare<'a> {
    pub chooser: &'a str,
    pub agreed: usize,
    pub n: usize,
}

/// What the report shows.
pub struct StudyReport<'a> {
    pub curves: Vec<CurvePoint<'a>>,
    pub agreement: Vec<ChooserShare<'a>>,
    /// Table II and the paper's beside it, as markdown.
    pub table_markdown: String,
}

fn blueprint() -> Blueprint {
    let curves = Vertical::new([
        series(STUDY_VIEWS[0], "/learning/progress"),
        series(STUDY_VIEWS[1], "/learning/lap_time"),
    ]);
    let right = Vertical::new([
        // Labelled bars on a 2-D canvas: rerun's bar chart put them on an unlabelled index, in
        // colours that repeat (issue 21, item 14).
        Spatial2DView::new(STUDY_VIEWS[2])
            .with_origin("/agreement")
            .into(),
        TextDocumentView::new(STUDY_VIEWS[3])
            .with_origin("/table")
            .into(),
    ]);
    full_window(Horizontal::new([curves.into(), right.into()]))
}

/// An entity-path part from a name (`coach (strong-sa)` is `coach_strong-sa`): the bar
/// chart's legend shows it.
fn part(name: &str) -> String {
    name.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join("_")
}

/// A bar's width, the gap between bars and the height of 100 % (scene units; y points down).
const BAR: f32 = 60.0;
const BAR_GAP: f32 = 40.0;
const FULL: f32 = 200.0;

/// The skill-choice bars: one per chooser, its height the share of participants whose truth
/// it matched, named under it with the share and the count; lines at 0, 50 and 100 %.
fn log_agreement(rec: &RecordingStream, agreement: &[ChooserShare]) -> Result<()> {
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
        // Alternate rows under the bars, so that long names side by side do not overlap.
        at.push([x, 18.0 + 22.0 * (k % 2) as f32]);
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
    rec.log_static(
        "agreement/grid/labels",
        &rerun::Points2D::new([
            [-BAR * 1.4, 0.0],
            [-BAR * 1.4, -FULL * 0.5],
            [-BAR * 1.4, -FULL],
        ])
        .with_labels(["0 %", "50 %", "100 % agree with the truth"])
        .with_radii([style::ui_width(0.1)])
        .with_show_labels(true),
    )?;
    Ok(())
}

/// Logs the report with its blueprint.
pub fn log_study_report(rec: &RecordingStream, report: &StudyReport) -> Result<()> {
    crate::blueprint::send_active(rec, blueprint())?;
    let mut conditions: Vec<&str> = report.curves.iter().map(|c| c.condition).collect();
    conditions.sort_unstable();
    conditions.dedup();
    for (k, c) in conditions.iter().enumerate() {
        for (what, unit) in [("progress", "lap fraction"), ("lap_time", "s")] {
            rec.log_static(
                format!("learning/{what}/{}", part(c)),
                &rerun::SeriesLines::new()
                    .with_colors([style::palette(k)])
                    .with_names([format!("{c} ({unit})")])
                    .with_widths([2.0]),
            )?;
            rec.log_static(
                format!("learning/{what}/{}", part(c)),
                &rerun::SeriesPoints::new()
                    .with_colors([style::palette(k)])
                    .with_names([format!("{c} ({unit})")])
                    .with_marker_sizes([4.0]),
            )?;
        }
    }
    for p in &report.curves {
        rec.set_time_sequence(STAGE, i64::from(p.stage));
        let c = part(p.condition);
        rec.log(
            format!("learning/progress/{c}"),
            &rerun::Scalars::single(p.progress),
        )?;
        if let Some(t) = p.lap_time {
            rec.log(format!("learning/lap_time/{c}"), &rerun::Scalars::single(t))?;
        }
    }
    log_agreement(rec, &report.agreement)?;
    // Drawn by no view: what the file is (and the one entity an empty copy keeps, so that
    // the view check can lay out the blueprint without data).
    rec.log_static(
        "about",
        &rerun::TextDocument::new(
            "zcoach study report: learning curves, the skill choice \
                                   against the truth, Table II",
        ),
    )?;
    rec.log_static(
        "table",
        &rerun::TextDocument::from_markdown(report.table_markdown.clone()),
    )?;
    Ok(())
}
