//! The commands of a session as time series, and the car as an arrow: the same entities and
//! styles for a recording logged afterwards (`zcoach rerun`) and a session shown live
//! (`zcoach-viewer`), so the two look alike.
//!
//! Paths: `{root}/steer{key}/steer/{role}`, `{root}/pedals{key}/{throttle,brake}/{role}` and
//! `{root}/alpha{key}/{channel}`, roles student, agent, applied; `key` is `/PARTICIPANT/SESSION`
//! for a recording (several in one view) and empty for the live session.

use crate::style;
use anyhow::Result;
use rerun::{EntityPath, RecordingStream};

/// The commands' units, by channel: steering is a share of full lock, left positive.
const UNITS: [&str; 3] = ["(-1..1, left +)", "(0-1)", "(0-1)"];

/// Where one session's control series go; the entity paths are made once, not per tick.
pub struct ControlSeries {
    /// Per channel, per role (student, agent, applied).
    commands: [[EntityPath; 3]; 3],
    alphas: [EntityPath; 3],
}

fn group(channel: usize) -> &'static str {
    if channel == 0 { "steer" } else { "pedals" }
}

/// Line widths of the steer, throttle and brake alphas (px).
pub const ALPHA_WIDTHS: [f32; 3] = [6.0, 3.5, 1.5];

impl ControlSeries {
    /// Series under `root` (`series`, `live/series`), for session `key` (`""` for one session).
    pub fn new(root: &str, key: &str) -> Self {
        let key = if key.is_empty() {
            String::new()
        } else {
            format!("/{key}")
        };
        let name = |c: usize| style::CHANNEL_NAMES[c];
        Self {
            commands: std::array::from_fn(|c| {
                std::array::from_fn(|r| {
                    format!("{root}/{}{key}/{}/{}", group(c), name(c), style::ROLES[r]).into()
                })
            }),
            alphas: std::array::from_fn(|c| format!("{root}/alpha{key}/{}", name(c)).into()),
        }
    }

    fn role(role: &str) -> usize {
        style::ROLES
            .iter()
            .position(|r| *r == role)
            .expect("student, agent or applied")
    }

    /// Each series' name (with its unit: a time-series view has no axis title), colour and
    /// width (static).
    pub fn log_styles(&self, rec: &RecordingStream) -> Result<()> {
        for (c, channel) in style::CHANNEL_NAMES.iter().enumerate() {
            for (r, role) in style::ROLES.iter().enumerate() {
                rec.log_static(
                    self.commands[c][r].clone(),
                    &rerun::SeriesLines::new()
                        .with_colors([style::role_colour(c, r)])
                        .with_names([format!("{channel} {role} {}", UNITS[c])])
                        .with_widths([if r == 2 { 2.0 } else { 1.0 }]),
                )?;
            }
            // Widest first: alphas are often equal (all 0 in baseline, 0.8 twice in SkillSA),
            // and equal lines of one width read as one; stacked widths show all three.
            rec.log_static(
                self.alphas[c].clone(),
                &rerun::SeriesLines::new()
                    .with_colors([style::channel_colour(c)])
                    .with_names([format!("alpha {channel} (0-1)")])
                    .with_widths([ALPHA_WIDTHS[c]]),
            )?;
        }
        Ok(())
    }

    /// One command (steer, throttle, brake) of `role` at the stream's current time.
    pub fn log_command(&self, rec: &RecordingStream, role: &str, v: [f64; 3]) -> Result<()> {
        let r = Self::role(role);
        for (c, x) in v.into_iter().enumerate() {
            rec.log(self.commands[c][r].clone(), &rerun::Scalars::single(x))?;
        }
        Ok(())
    }

    /// The three alphas at the stream's current time.
    pub fn log_alphas(&self, rec: &RecordingStream, alphas: [f64; 3]) -> Result<()> {
        for (c, x) in alphas.into_iter().enumerate() {
            rec.log(self.alphas[c].clone(), &rerun::Scalars::single(x))?;
        }
        Ok(())
    }
}

/// The car at (x, y) as an arrow 6 m long along its heading `yaw`.
pub fn car_arrow(x: f64, y: f64, yaw: f64) -> rerun::Arrows2D {
    let (dx, dy) = (6.0 * yaw.cos(), 6.0 * yaw.sin());
    rerun::Arrows2D::from_vectors([[dx as f32, dy as f32]])
        .with_origins([[x as f32, y as f32]])
        .with_colors([style::CAR])
        .with_radii([style::ui_width(2.0)])
        .with_draw_order(60.0)
}
