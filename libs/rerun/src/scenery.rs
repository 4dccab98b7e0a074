//! What does not change between sessions: the lane's edges and the expert's line, drawn
//! under `map/` with y up (the OpenDRIVE frame; rerun's 2-D views draw y down, so `map` is
//! mirrored once by its transform and every position below it keeps its true coordinates).

use crate::style;
use anyhow::Result;
use rerun::RecordingStream;
use zcoach_core::geom::Vec2;
use zcoach_core::protocol::SkillsFile;
use zcoach_core::track::Track;

/// The mirror that turns rerun's y-down 2-D space into the track's y-up frame.
pub fn log_y_up(rec: &RecordingStream, root: &str) -> Result<()> {
    rec.log_static(root, &rerun::Transform3D::from_scale([1.0, -1.0, 1.0]))?;
    Ok(())
}

/// The track and the expert line.
pub struct Scenery {
    pub left_edge: Vec<[f32; 2]>,
    pub right_edge: Vec<[f32; 2]>,
    pub expert_line: Vec<[f32; 2]>,
}

pub(crate) fn xy(p: Vec2) -> [f32; 2] {
    [p.x as f32, p.y as f32]
}

impl Scenery {
    /// The track's edges every 2 m, and the expert's line.
    pub fn new(track: &Track, expert_line: &[Vec2]) -> Self {
        let steps = (track.length() / 2.0).ceil() as usize;
        let (mut left_edge, mut right_edge) = (Vec::new(), Vec::new());
        for i in 0..=steps {
            let (l, r) = track.edges_at(track.length() * i as f64 / steps as f64);
            left_edge.push(xy(l));
            right_edge.push(xy(r));
        }
        Scenery {
            left_edge,
            right_edge,
            expert_line: expert_line.iter().map(|p| xy(*p)).collect(),
        }
    }

    /// The extent of the lane, `[x_min, y_min, x_max, y_max]` (m).
    pub fn bounds(&self) -> [f64; 4] {
        let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
        for p in self.left_edge.iter().chain(&self.right_edge) {
            let (x, y) = (p[0] as f64, p[1] as f64);
            b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
        }
        if self.left_edge.is_empty() {
            [0.0; 4]
        } else {
            b
        }
    }

    /// The lane's edges under `ROOT/track/edges` (static), `ROOT` mirrored to y up.
    pub fn log_lane(&self, rec: &RecordingStream, root: &str) -> Result<()> {
        log_y_up(rec, root)?;
        rec.log_static(
            format!("{root}/track/edges"),
            &rerun::LineStrips2D::new([self.left_edge.clone(), self.right_edge.clone()])
                .with_colors([style::LANE_EDGES])
                .with_radii([style::ui_width(0.5)])
                .with_draw_order(10.0),
        )?;
        Ok(())
    }

    /// The expert's line as it is drawn.
    pub fn expert_strip(&self) -> rerun::LineStrips2D {
        rerun::LineStrips2D::new([self.expert_line.clone()])
            .with_colors([style::EXPERT])
            .with_radii([style::ui_width(0.75)])
            .with_draw_order(20.0)
    }

    /// The lane and the expert's line under `map/` (static: a recording's whole session).
    pub fn log(&self, rec: &RecordingStream) -> Result<()> {
        self.log_lane(rec, "map")?;
        rec.log_static("map/track/expert_line", &self.expert_strip())?;
        Ok(())
    }
}

/// The skills file's expert lap, each segment a strip coloured by its skill (segments of the
/// same skill share a colour) and labelled with the skill's name.
pub fn log_expert_skills(rec: &RecordingStream, skills: &SkillsFile) -> Result<()> {
    let mut names: Vec<&str> = Vec::new();
    let mut strips = Vec::new();
    let mut colours = Vec::new();
    let mut labels = Vec::new();
    for s in &skills.segments {
        let name = s.skill.as_deref().unwrap_or("segment");
        let k = match names.iter().position(|n| *n == name) {
            Some(k) => k,
            None => {
                names.push(name);
                names.len() - 1
            }
        };
        strips.push(
            s.expert
                .iter()
                .map(|p| [p[0] as f32, p[1] as f32])
                .collect::<Vec<_>>(),
        );
        colours.push(style::palette(k));
        labels.push(name.to_string());
    }
    rec.log_static(
        "map/track/expert_skills",
        &rerun::LineStrips2D::new(strips)
            .with_colors(colours)
            .with_labels(labels)
            .with_radii([style::ui_width(2.0)])
            .with_draw_order(15.0),
    )?;
    Ok(())
}
