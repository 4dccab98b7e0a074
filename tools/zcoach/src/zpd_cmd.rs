//! `zcoach zpd --skills F FILE...`: zpd(z) of eq. 3 for each recorded participant, from their
//! stage-1 to 3 trials (core `protocol::zpd`), the ranking of steer, throttle and brake, the
//! skill SkillSA would practise, and the paper's ablation (the tau_SA term replaced by a
//! constant). For a session coached with the same skills file, the ranking equals the one the
//! coach published live (`zpd-scores` event). Also the ranking over all the segmentation's own
//! skills (the segments' `skill` labels; an unlabelled segment counts as its own skill).

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use zcoach_core::control::Channel;
use zcoach_core::geom::Vec2;
use zcoach_core::protocol::{
    SegmentReach, SkillChoice, SkillsFile, Trace, rank_channels, rank_skills, segment_gains,
};
use zcoach_recording::Recording;

#[derive(Args)]
pub struct ZpdArgs {
    /// CompILE skills file (JSON, format zcoach-skills/1).
    #[arg(long)]
    skills: PathBuf,
    /// Session recordings (.mcap) to rank.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// The constant that replaces the assisted score in the ablation.
    #[arg(long, default_value_t = 0.0)]
    ablation_constant: f64,
    #[command(flatten)]
    format: crate::output::Format,
}

#[derive(Serialize)]
struct Ranking {
    scores: BTreeMap<&'static str, f64>,
    /// Channels from the largest zpd down.
    ranking: Vec<&'static str>,
    chosen: &'static str,
}

impl From<SkillChoice> for Ranking {
    fn from(c: SkillChoice) -> Self {
        let mut order: Vec<(Channel, f64)> = Channel::ALL.into_iter().zip(c.scores).collect();
        order.sort_by(|a, b| b.1.total_cmp(&a.1));
        Self {
            scores: Channel::ALL
                .into_iter()
                .zip(c.scores)
                .map(|(ch, v)| (ch.name(), v))
                .collect(),
            ranking: order.iter().map(|(ch, _)| ch.name()).collect(),
            chosen: c.skill.name(),
        }
    }
}

#[derive(Serialize)]
struct Row {
    file: String,
    participant: String,
    assisted_trials: usize,
    unassisted_trials: usize,
    /// Segments reached alone and with assistance (eq. 3's rule for the others: the
    /// student's worst reached score where only the assisted trials got there, left out where
    /// they did not).
    reach: SegmentReach,
    zpd: Ranking,
    ablation: Ranking,
    /// zpd over the segmentation's own skills (its segment labels), largest first.
    skills: Vec<SkillScore>,
    /// The same with the SA term replaced by the ablation constant.
    skills_ablation: Vec<SkillScore>,
}

#[derive(Serialize)]
struct SkillScore {
    skill: String,
    zpd: f64,
}

fn skill_scores(ranked: Vec<(String, f64)>) -> Vec<SkillScore> {
    ranked
        .into_iter()
        .map(|(skill, zpd)| SkillScore { skill, zpd })
        .collect()
}

/// The paths eq. 3 compares: the stage-2 (assisted) trials and the stage-1 and 3 trials.
pub fn stage_traces(rec: &Recording) -> (Vec<Trace>, Vec<Trace>) {
    let mut by_trial: BTreeMap<u32, (u8, Trace)> = BTreeMap::new();
    for s in &rec.states {
        if (1..=3).contains(&s.stage) {
            by_trial
                .entry(s.trial)
                .or_insert_with(|| (s.stage, Trace::default()))
                .1
                .push(s.s, Vec2::new(s.x, s.y));
        }
    }
    let of = |assisted: bool| -> Vec<Trace> {
        by_trial
            .values()
            .filter(|(st, _)| (*st == 2) == assisted)
            .map(|(_, t)| t.clone())
            .collect()
    };
    (of(true), of(false))
}

pub fn run(args: ZpdArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.skills)
        .with_context(|| format!("cannot read skills file {}", args.skills.display()))?;
    let skills = SkillsFile::parse(&args.skills.display().to_string(), &text)?;
    let processed = crate::each_file::each_file(&args.files, "scoring", |file| {
        let rec = Recording::read(file)?;
        let world = crate::recording::world(&rec, file, None)?;
        skills.check_track(&args.skills.display().to_string(), &world.track.id())?;
        let (assisted, unassisted) = stage_traces(&rec);
        if assisted.is_empty() || unassisted.is_empty() {
            bail!(
                "{}: zpd needs stage-2 (assisted) and stage-1 or 3 (unassisted) trials; found {} and {}",
                file.display(),
                assisted.len(),
                unassisted.len()
            );
        }
        // Each segment's gain once, ranked over the channels and over the skills.
        let gains = segment_gains(&skills, Some(&assisted), &unassisted, 0.0);
        let ablation = segment_gains(&skills, None, &unassisted, args.ablation_constant);
        Ok(Row {
            file: file.display().to_string(),
            participant: rec.meta("session", "participant").unwrap_or("").to_string(),
            assisted_trials: assisted.len(),
            reach: SegmentReach::of(&skills, &assisted, &unassisted),
            unassisted_trials: unassisted.len(),
            zpd: rank_channels(&skills, &gains).into(),
            ablation: rank_channels(&skills, &ablation).into(),
            skills: skill_scores(rank_skills(&skills, &gains)),
            skills_ablation: skill_scores(rank_skills(&skills, &ablation)),
        })
    });
    let rows = &processed.done;
    if args.format.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else if args.format.csv {
        // One row per (participant, skill): its score and rank, with and without the SA term.
        #[derive(Serialize)]
        struct CsvRow<'a> {
            file: &'a str,
            participant: &'a str,
            skill: &'a str,
            zpd: f64,
            rank: usize,
            chosen: bool,
            ablation_zpd: f64,
            ablation_rank: usize,
        }
        let rank =
            |r: &Ranking, s: &str| r.ranking.iter().position(|x| *x == s).map_or(0, |i| i + 1);
        crate::output::write_csv(rows.iter().flat_map(|r| {
            r.zpd.ranking.iter().map(move |s| CsvRow {
                file: &r.file,
                participant: &r.participant,
                skill: s,
                zpd: r.zpd.scores[s],
                rank: rank(&r.zpd, s),
                chosen: r.zpd.chosen == *s,
                ablation_zpd: r.ablation.scores[s],
                ablation_rank: rank(&r.ablation, s),
            })
        }))?;
    } else {
        println!(
            "participant  zpd steer  throttle  brake    ranking                 ablation ranking"
        );
        for r in rows {
            println!(
                "{:<12} {:>9.4}  {:>8.4}  {:>7.4}  {:<22}  {}",
                r.participant,
                r.zpd.scores["steer"],
                r.zpd.scores["throttle"],
                r.zpd.scores["brake"],
                r.zpd.ranking.join(" > "),
                r.ablation.ranking.join(" > ")
            );
            let top: Vec<String> = r
                .skills
                .iter()
                .take(5)
                .map(|s| format!("{} {:.3}", s.skill, s.zpd))
                .collect();
            println!("             skills: {}", top.join(" > "));
            println!(
                "             segments reached: {} of {} alone, {} with assistance",
                r.reach.alone, r.reach.segments, r.reach.assisted
            );
        }
    }
    processed.outcome("scored")
}
