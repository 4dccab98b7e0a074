//! `zcoach segments show`: prints a skills file.

use anyhow::{Context, Result};

use super::ShowArgs;
use super::train::print_skills;
use zcoach_core::protocol::SkillsFile;

pub(super) fn show(a: ShowArgs) -> Result<()> {
    let text = std::fs::read_to_string(&a.file)
        .with_context(|| format!("cannot read {}", a.file.display()))?;
    let skills = SkillsFile::parse(&a.file.display().to_string(), &text)?;
    if a.json {
        println!("{}", serde_json::to_string(&skills)?);
        return Ok(());
    }
    if let Some(t) = &skills.track {
        println!("learnt on {t}");
    }
    print_skills(&skills);
    println!("zpd segments (fastest lap):");
    for s in &skills.segments {
        println!(
            "  s {:>7.1} .. {:<7.1}  p steer/throttle/brake {:.2}/{:.2}/{:.2}  {}",
            s.start_s,
            s.end_s,
            s.p_steer,
            s.p_throttle,
            s.p_brake,
            s.skill.as_deref().unwrap_or("")
        );
    }
    Ok(())
}
