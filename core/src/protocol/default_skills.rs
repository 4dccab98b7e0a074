//! The skills files shipped with the circuits, so that the paper's score (`score = "paper"`)
//! ranks the SkillSA skill by eq. 3 on them without a `--skills` file, and the study report
//! recomputes it. Each was learnt by CompILE from five expert laps of its circuit (seed 1) and
//! the language feedback of simulated participants, by the commands in `core/tracks/README.md`;
//! a track none was learnt on gets none.

use super::{SkillsError, SkillsFile};
use crate::track::TrackId;

/// The skills file of the embedded circuit, Z-Park (JSON, `zcoach-skills/1`).
pub const DEFAULT_SKILLS_JSON: &str = include_str!("../../tracks/zpark.skills.json");

/// The skills file of Thunderhill, the paper's circuit (whose OpenDRIVE file is not shipped:
/// the file names the circuit by name and length).
pub const THUNDERHILL_SKILLS_JSON: &str = include_str!("../../tracks/thunderhill.skills.json");

/// Every shipped skills file, by the name it is parsed under.
const SHIPPED: [(&str, &str); 2] = [
    ("zpark.skills.json (shipped)", DEFAULT_SKILLS_JSON),
    ("thunderhill.skills.json (shipped)", THUNDERHILL_SKILLS_JSON),
];

/// The embedded circuit's shipped skills file.
pub fn default_skills() -> Result<SkillsFile, SkillsError> {
    SkillsFile::parse(SHIPPED[0].0, SHIPPED[0].1)
}

/// The shipped skills file learnt on `track`, if there is one.
pub fn default_skills_for(track: &TrackId) -> Option<SkillsFile> {
    shipped()
        .iter()
        .find(|s| s.track.as_ref().is_some_and(|t| t.matches(track)))
        .cloned()
}

/// The shipped files, parsed once per process (a study report asks once per recording, and
/// the files are 450 KB of JSON together).
fn shipped() -> &'static [SkillsFile] {
    static PARSED: std::sync::OnceLock<Vec<SkillsFile>> = std::sync::OnceLock::new();
    PARSED.get_or_init(|| {
        SHIPPED
            .iter()
            .filter_map(|(name, json)| SkillsFile::parse(name, json).ok())
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::Track;

    #[test]
    fn each_shipped_skills_file_parses_and_belongs_to_its_circuit_only() {
        let zpark = Track::default_circuit().id();
        let thunderhill = TrackId {
            name: "ThunderHill".into(),
            length_m: 4584.8,
        };
        let other = TrackId {
            name: "ThunderHill".into(),
            length_m: 4000.0,
        };
        for (name, json) in SHIPPED {
            let skills = SkillsFile::parse(name, json).expect("a shipped skills file parses");
            assert!(skills.segments.len() >= 4, "{name}");
            // Every segment says which channels it expresses (the p_z of eq. 3 sum to 1).
            for seg in &skills.segments {
                let sum: f64 = crate::control::Channel::ALL.iter().map(|c| seg.p(*c)).sum();
                assert!((sum - 1.0).abs() < 1e-6, "{name}: {sum}");
            }
        }
        let on = |t: &TrackId| default_skills_for(t).and_then(|s| s.track).map(|t| t.name);
        assert_eq!(on(&zpark), Some("Z-Park".into()));
        assert_eq!(on(&thunderhill), Some("ThunderHill".into()));
        assert_eq!(on(&other), None, "a circuit of another length gets none");
    }
}
