//! A study's report as a rerun recording (`zcoach study report --rrd`): the learning curves
//! (mean progress and mean completed lap time per stage, one line per stage-4 condition,
//! `learning`), the Fig. 4 analogue (how often each way of choosing the SkillSA
//! skill matched the simulated students' truth, one bar per chooser) and Table II as text.
//! Its own blueprint: the four views side by side.

mod agreement;
pub mod learning;

use crate::blueprint::{ViewProperty, full_window, view_path};
use anyhow::Result;
use rerun::RecordingStream;
use rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial2DView, TextDocumentView, Vertical,
};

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

/// The layout, with the learning plots' bounds (their labels and legends in view).
fn blueprint() -> (Blueprint, Vec<ViewProperty>) {
    let plots: Vec<ContainerLike> = [STUDY_VIEWS[0], STUDY_VIEWS[1]]
        .iter()
        .zip(learning::MEASURES)
        .map(|(name, m)| {
            Spatial2DView::new(*name)
                .with_origin("/")
                .with_contents([format!("+ /learning/{}/**", m.entity)])
                .into()
        })
        .collect();
    let properties = plots
        .iter()
        .filter_map(view_path)
        .map(|p| ViewProperty::new(p, "VisualBounds2D", &learning::bounds()))
        .collect();
    let curves = Vertical::new(plots);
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
    (
        full_window(Horizontal::new([curves.into(), right.into()])),
        properties,
    )
}

/// An entity-path part from a name (`coach (strong-sa)` is `coach_strong-sa`).
fn part(name: &str) -> String {
    name.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join("_")
}

/// Logs the report with its blueprint.
pub fn log_study_report(rec: &RecordingStream, report: &StudyReport) -> Result<()> {
    let (layout, properties) = blueprint();
    crate::blueprint::send_active_with(rec, layout, &properties)?;
    let mut conditions: Vec<&str> = report.curves.iter().map(|c| c.condition).collect();
    conditions.sort_unstable();
    conditions.dedup();
    for measure in &learning::MEASURES {
        learning::log(rec, measure, &conditions, &report.curves)?;
    }
    agreement::log(rec, &report.agreement)?;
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
