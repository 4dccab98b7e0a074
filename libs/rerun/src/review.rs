//! A blinded view of one participant's stages 1-3, for a human coach to rank the skills from
//! (the paper's Fig. 4: a professional coach watched screen recordings of 20 participants).
//! It shows what a coach sees on a screen: the car on the track, the path it drove, its speed
//! and the driver's own steering, throttle and brake. Nothing names the participant, the
//! condition or a chooser: no mode, no alphas, no agent, no zpd, no coach event; the trials are
//! numbered, the recording is named by its code.

use crate::SIM_TIME;
use crate::controls::car_arrow;
use crate::scenery::Scenery;
use anyhow::Result;
use rerun::RecordingStream;
use zcoach_recording::Recording;

/// The stages a coach ranks from.
pub const REVIEWED_STAGES: std::ops::RangeInclusive<u8> = 1..=3;

/// Logs `recording`'s stages 1-3 blinded, under `code` (`R07`).
pub fn log_review(
    rec: &RecordingStream,
    recording: &Recording,
    scenery: &Scenery,
    period: f64,
    code: &str,
) -> Result<()> {
    scenery.log_lane(rec, "map")?;
    rec.log_static(
        "about",
        &rerun::TextDocument::from_markdown(format!(
            "# {code}\n\nStages 1 to 3 of one participant: the car, its path, its speed and \
             the driver's steering, throttle and brake. Rank the three skills on the sheet: \
             which should this driver practise first, second, third?"
        )),
    )?;
    for (name, colour) in [
        ("speed", [230, 230, 230]),
        ("steer", [255, 160, 60]),
        ("throttle", [80, 200, 120]),
        ("brake", [230, 80, 80]),
    ] {
        rec.log_static(
            format!("driver/{name}"),
            &rerun::SeriesLines::new()
                .with_colors([colour])
                .with_names([name]),
        )?;
    }
    let reviewed = |stage: u8| REVIEWED_STAGES.contains(&stage);
    // The trials in order, numbered from 1 as the driver met them.
    let mut trials: Vec<u32> = recording
        .states
        .iter()
        .filter(|s| reviewed(s.stage))
        .map(|s| s.trial)
        .collect();
    trials.dedup();
    let mut path: Vec<[f32; 2]> = Vec::new();
    let mut current = None;
    for s in recording.states.iter().filter(|s| reviewed(s.stage)) {
        rec.set_duration_secs(SIM_TIME, s.tick as f64 * period);
        if current != Some((s.trial, s.run)) {
            current = Some((s.trial, s.run));
            path.clear();
            let n = trials.iter().position(|t| *t == s.trial).unwrap_or(0) + 1;
            rec.log(
                "trial",
                &rerun::TextDocument::from_markdown(format!("# {code} · trial {n}")),
            )?;
        }
        // The path so far, a point every quarter second, drawn every half second: a run of
        // three minutes costs about a megabyte, not the square of its ticks.
        if s.run_tick % 5 == 0 {
            path.push([s.x as f32, s.y as f32]);
        }
        if s.run_tick % 10 == 0 {
            rec.log(
                "map/path",
                &rerun::LineStrips2D::new([path.clone()]).with_colors([[255, 210, 0]]),
            )?;
        }
        rec.log("map/car", &car_arrow(s.x, s.y, s.yaw))?;
        rec.log(
            "driver/speed",
            &rerun::Scalars::single(s.vx.hypot(s.vy) * 3.6),
        )?;
    }
    for i in recording.students.iter().filter(|i| {
        recording
            .state_at(i.tick)
            .is_some_and(|s| reviewed(s.stage))
    }) {
        rec.set_duration_secs(SIM_TIME, i.tick as f64 * period);
        rec.log("driver/steer", &rerun::Scalars::single(i.steer))?;
        rec.log("driver/throttle", &rerun::Scalars::single(i.throttle))?;
        rec.log("driver/brake", &rerun::Scalars::single(i.brake))?;
    }
    Ok(())
}
