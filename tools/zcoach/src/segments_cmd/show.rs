//! `zcoach segments show`: prints a skills file, each zpd segment's share of the lap, and, where
//! the circuit is known (the embedded one, or `--track`), how the segment boundaries sit against
//! the circuit's corners (core `corners::alignment`).

use anyhow::{Context, Result};
use serde_json::json;

use super::ShowArgs;
use super::train::print_skills;
use crate::track_cmd::{TrackArg, load};
use zcoach_core::corners::Alignment;
use zcoach_core::protocol::SkillsFile;
use zcoach_core::protocol::StudyConfig;
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

pub(super) fn show(a: ShowArgs) -> Result<()> {
    let name = a.file.display().to_string();
    let text = std::fs::read_to_string(&a.file).with_context(|| format!("cannot read {name}"))?;
    let skills = SkillsFile::parse(&name, &text)?;
    let alignment = corner_alignment(&skills, &a)?;
    let lap = skills.track.as_ref().map(|t| t.length_m);
    if a.json {
        println!(
            "{}",
            serde_json::to_string(&json!({
                "skills": skills,
                "longest_segment_share": lap.map(|l| skills.longest_segment(l) / l),
                "corners": alignment,
            }))?
        );
        return Ok(());
    }
    if let Some(t) = &skills.track {
        println!("learnt on {t}");
    }
    print_skills(&skills);
    println!("zpd segments (fastest lap):");
    for s in &skills.segments {
        let share = lap
            .map(|l| format!("{:>4.1} % of the lap  ", 100.0 * s.length(l) / l))
            .unwrap_or_default();
        println!(
            "  s {:>7.1} .. {:<7.1}  {share}p steer/throttle/brake {:.2}/{:.2}/{:.2}  {}",
            s.start_s,
            s.end_s,
            s.p_steer,
            s.p_throttle,
            s.p_brake,
            s.skill.as_deref().unwrap_or("")
        );
    }
    if let Some(al) = &alignment {
        print_alignment(al);
    }
    Ok(())
}

/// The boundaries against the corners, when the circuit can be built: the embedded one for a
/// file learnt there, else the `--track` file (which must be the circuit the file names).
fn corner_alignment(skills: &SkillsFile, a: &ShowArgs) -> Result<Option<Alignment>> {
    let track = match (&a.track, &skills.track) {
        (Some(path), _) => load(&TrackArg {
            track: Some(path.clone()),
        })?,
        (None, Some(t)) if t.matches(&Track::default_circuit().id()) => Track::default_circuit(),
        _ => return Ok(None),
    };
    skills.check_track(&a.file.display().to_string(), &track.id())?;
    let corners = zcoach_core::session::study_corners(
        &track,
        &VehicleParams::default(),
        &StudyConfig::default(),
    );
    Ok(Some(Alignment::of(&skills.boundaries(), &corners)))
}

fn print_alignment(al: &Alignment) {
    println!(
        "segment boundaries against the corners (entry: the expert's braking point, exit: back at full throttle):"
    );
    for b in &al.boundaries {
        println!(
            "  s {:>7.1}  {:+7.1} m from {} {}",
            b.station,
            b.offset,
            b.corner,
            b.edge.name()
        );
    }
    println!(
        "  median distance {:.1} m (boundaries at random: {:.1} m); corners without a boundary within {} m: {}",
        al.median_distance,
        al.uniform_distance,
        zcoach_core::corners::alignment::NEAR,
        if al.corners_without_boundary.is_empty() {
            "none".to_string()
        } else {
            al.corners_without_boundary.join(", ")
        }
    );
}
