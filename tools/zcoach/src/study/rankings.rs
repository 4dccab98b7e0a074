//! A human coach's rankings, as the paper's Fig. 4 measured them: a professional coach watched
//! stages 1-3 of each participant and ranked the three skills; the figure is how often each
//! way of choosing agreed with the coach's first skill. The coach fills in the rankings sheet
//! of a blinded review set (`zcoach study review`: codes, not participants); the key the
//! experimenter kept maps each code back to its recording.

use super::report::share;
use crate::metrics_cmd::SkillAgainstTruth;
use anyhow::{Context, Result, bail};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use zcoach_schemas::codes::ChannelCode;

/// The sheet's header, as `zcoach study review` writes it.
pub const SHEET_HEADER: [&str; 4] = ["code", "first", "second", "third"];
/// The key's header.
pub const KEY_HEADER: [&str; 2] = ["code", "recording"];

/// The key: code -> recording file name.
pub fn read_key(path: &Path) -> Result<BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path)
        .with_context(|| format!("cannot read the review key {}", path.display()))?;
    let header = r.headers()?.clone();
    if header.iter().collect::<Vec<_>>() != KEY_HEADER {
        bail!(
            "{}: not a review key (its header is not {})",
            path.display(),
            KEY_HEADER.join(",")
        );
    }
    let mut key = BTreeMap::new();
    for (i, row) in r.records().enumerate() {
        let row = row.with_context(|| format!("{} row {}", path.display(), i + 2))?;
        key.insert(row[0].to_string(), row[1].to_string());
    }
    Ok(key)
}

/// A filled rankings sheet: code -> the coach's three skills, first to third. Refused, naming
/// the row: a code the key does not have, a code twice, a skill that is not steer, throttle or
/// brake, a skill twice; and the codes of the key with no row.
pub fn read_sheet(
    path: &Path,
    key: &BTreeMap<String, String>,
) -> Result<BTreeMap<String, [ChannelCode; 3]>> {
    let mut r = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .with_context(|| format!("cannot read the rankings sheet {}", path.display()))?;
    let header = r.headers()?.clone();
    if header.iter().map(str::trim).collect::<Vec<_>>() != SHEET_HEADER {
        bail!(
            "{}: the header must be {}",
            path.display(),
            SHEET_HEADER.join(",")
        );
    }
    let mut sheet = BTreeMap::new();
    for (i, row) in r.records().enumerate() {
        let at = format!("{} row {}", path.display(), i + 2);
        let row = row.with_context(|| at.clone())?;
        if row.len() != 4 {
            bail!(
                "{at}: {} fields, expected 4 (code, first, second, third)",
                row.len()
            );
        }
        let code = row[0].trim().to_string();
        if !key.contains_key(&code) {
            bail!("{at}: code {code:?} is not in the review key");
        }
        let mut skills = [ChannelCode::Steer; 3];
        for (k, cell) in row.iter().skip(1).enumerate() {
            let name = cell.trim().to_ascii_lowercase();
            skills[k] = ChannelCode::ALL
                .iter()
                .copied()
                .find(|c| c.name() == name)
                .with_context(|| {
                    format!(
                        "{at}: {:?} is not a skill (steer, throttle or brake); the {} skill of {code}",
                        cell.trim(),
                        SHEET_HEADER[k + 1]
                    )
                })?;
        }
        if skills
            .iter()
            .map(|c| c.code())
            .collect::<BTreeSet<_>>()
            .len()
            != 3
        {
            bail!("{at}: {code} ranks a skill twice: each of steer, throttle and brake once");
        }
        if sheet.insert(code.clone(), skills).is_some() {
            bail!("{at}: {code} is ranked a second time");
        }
    }
    let missing: Vec<&str> = key
        .keys()
        .filter(|c| !sheet.contains_key(*c))
        .map(String::as_str)
        .collect();
    if !missing.is_empty() {
        bail!(
            "{}: no rankings for {} (a row each, as the review set's sheet has)",
            path.display(),
            missing.join(", ")
        );
    }
    Ok(sheet)
}

/// One participant's choices beside the human coach's first skill.
#[derive(Debug, Clone)]
pub struct Ranked {
    pub stage2: String,
    pub choices: SkillAgainstTruth,
    pub coach_first: u8,
}

/// How often a way of choosing agreed with the human coach's first skill.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CoachAgreement {
    pub chooser: String,
    pub n: usize,
    pub agreed: usize,
}

/// Fig. 4: per chooser (the live coach by stage-2 condition; eq. 3 by channel and the paper's
/// eq. 3 recomputed, by stage-2 condition, and their ablations; the truth's weakest channel
/// where a participant has one), how often its first skill is the human coach's first.
pub fn figure4(ranked: &[Ranked]) -> Vec<CoachAgreement> {
    let mut rows: Vec<CoachAgreement> = Vec::new();
    let mut add = |chooser: String, chosen: Option<u8>, first: u8| {
        let Some(chosen) = chosen else { return };
        let i = rows
            .iter()
            .position(|r| r.chooser == chooser)
            .unwrap_or_else(|| {
                rows.push(CoachAgreement {
                    chooser,
                    n: 0,
                    agreed: 0,
                });
                rows.len() - 1
            });
        rows[i].n += 1;
        rows[i].agreed += usize::from(chosen == first);
    };
    let mut sorted: Vec<&Ranked> = ranked.iter().collect();
    sorted.sort_by(|a, b| a.stage2.cmp(&b.stage2));
    for r in &sorted {
        let c = &r.choices;
        add(
            format!("{} live ({})", c.chooser, r.stage2),
            c.chosen,
            r.coach_first,
        );
    }
    type Pick = fn(&SkillAgainstTruth) -> Option<u8>;
    let offline: [(&str, Pick, Pick); 2] = [
        ("eq. 3 by channel", |s| s.channel, |s| s.channel_ablation),
        ("eq. 3 paper", |s| s.zpd, |s| s.ablation),
    ];
    for (score, full, ablation) in offline {
        for r in &sorted {
            add(
                format!("{score} offline ({})", r.stage2),
                full(&r.choices),
                r.coach_first,
            );
        }
        for r in &sorted {
            add(
                format!("{score} ablation"),
                ablation(&r.choices),
                r.coach_first,
            );
        }
    }
    for r in sorted.iter().filter(|r| r.choices.truth) {
        add(
            "the truth's weakest channel".into(),
            Some(r.choices.weakest),
            r.coach_first,
        );
    }
    rows
}

/// The figure as text.
pub fn print(rows: &[CoachAgreement], participants: usize) {
    println!(
        "The skill to practise against a human coach's first skill (Fig. 4, 95 % Wilson intervals): {participants} participants ranked"
    );
    let width = rows
        .iter()
        .map(|a| a.chooser.chars().count())
        .fold("chosen by".len(), usize::max);
    println!("{:<width$} {:>4}  = the coach's first", "chosen by", "n");
    for a in rows {
        println!("{:<width$} {:>4}  {}", a.chooser, a.n, share(a.agreed, a.n));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn bad_sheets_are_refused_naming_the_row() {
        let dir = std::env::temp_dir().join(format!("zcoach-rankings-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let key = read_key(&write(
            &dir,
            "key.csv",
            "code,recording\nR01,P-01-s.mcap\nR02,P-02-s.mcap\n",
        ))
        .unwrap();
        let sheet = |text: &str| read_sheet(&write(&dir, "sheet.csv", text), &key);
        let good = sheet(
            "code,first,second,third\nR01,brake,steer,throttle\nR02, Steer ,throttle,brake\n",
        )
        .unwrap();
        assert_eq!(good["R02"][0], ChannelCode::Steer);
        for (text, says) in [
            (
                "code,first,second,third\nR01,brake,steer,throttle\nR09,steer,throttle,brake\n",
                "row 3: code \"R09\" is not in the review key",
            ),
            (
                "code,first,second,third\nR01,brake,brake,throttle\nR02,steer,throttle,brake\n",
                "row 2: R01 ranks a skill twice",
            ),
            (
                "code,first,second,third\nR01,brake,steer,throttle\n",
                "no rankings for R02",
            ),
            (
                "code,first,second,third\nR01,brake,steer,gear\nR02,steer,throttle,brake\n",
                "row 2: \"gear\" is not a skill",
            ),
            (
                "code,first,second,third\nR01,brake,steer,throttle\nR01,steer,throttle,brake\n",
                "row 3: R01 is ranked a second time",
            ),
            (
                "code,first,second,third\nR01,brake,steer\n",
                "row 2: 3 fields",
            ),
            ("participant,first,second,third\n", "the header must be"),
        ] {
            let e = format!("{:#}", sheet(text).unwrap_err());
            assert!(e.contains(says), "{says:?} in {e}");
        }
    }
}
