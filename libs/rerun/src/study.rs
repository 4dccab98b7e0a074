//! A study's report as a rerun recording (`zcoach study report --rrd`): the learning curves
//! (mean progress and mean completed lap time per stage, one series per stage-4 condition,
//! on the `stage` timeline), the Fig. 4 analogue (how often each way of choosing the SkillSA
//! skill matched the simulated students' truth, one bar per chooser) and Table II as text.
//! Its own blueprint: the four views side by side.

use crate::blueprint::{full_window, series};
use crate::style;
use anyhow::Result;
use rerun::RecordingStream;
use rerun::blueprint::{BarChartView, Blueprint, Horizontal, TextDocumentView, Vertical};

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
        BarChartView::new(STUDY_VIEWS[2])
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
    for (k, a) in report.agreement.iter().enumerate() {
        let share = if a.n == 0 {
            0.0
        } else {
            100.0 * a.agreed as f64 / a.n as f64
        };
        rec.log_static(
            format!("agreement/{}", part(a.chooser)),
            &rerun::BarChart::new(vec![share])
                .with_abscissa(vec![k as f64])
                .with_color(style::palette(k)),
        )?;
    }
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
