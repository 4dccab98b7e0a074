//! `zcoach study report DIR|FILE...`: Table II of the paper from a study's recordings. Per
//! participant the change of each metric from Baseline (stage 1) to Evaluation (stage 5);
//! per stage-4 condition (self-practice, Z-COACH = SkillSA) the mean change with its 95 %
//! interval; Welch's t-test between them, Bonferroni-corrected over the metrics tested.
//! Before it, the arms at baseline (`super::baseline`), so that a difference can be told apart
//! from arms that differed before practice.

use super::agreement::{Agreement, ChoiceRow, truth_agreement};
use crate::metrics_cmd::{FileReport, PaperSkills, SkillAgainstTruth, TrialRow, report};
use anyhow::{Result, bail};
use clap::Args;
use std::collections::BTreeMap;
use std::path::PathBuf;
use zcoach_core::analysis::baseline::baseline_table;
use zcoach_core::analysis::report::{ParticipantChange, Side, table};

#[derive(Args)]
pub struct ReportArgs {
    /// A study directory (of `zcoach study run`), or session recordings (.mcap).
    #[arg(required = true)]
    pub(crate) paths: Vec<PathBuf>,
    /// Resampling period before DTW (s).
    #[arg(long, default_value_t = 1.0)]
    pub(crate) resample: f64,
    #[command(flatten)]
    pub(crate) format: crate::output::Format,
    /// CompILE skills file to recompute eq. 3 and its ablation with, for every participant
    /// (default: the one shipped for the recording's circuit, Z-Park or Thunderhill).
    #[arg(long)]
    pub(crate) skills: Option<PathBuf>,
    /// Also write the report as a rerun recording (learning curves, the skill choice against
    /// the truth, Table II); an existing file is never overwritten.
    #[arg(long)]
    pub(crate) rrd: Option<PathBuf>,
    /// A human coach's filled rankings sheet (of `zcoach study review`), for Fig. 4: each
    /// chooser's first skill against the coach's.
    #[arg(long, requires = "key")]
    pub(crate) rankings: Option<PathBuf>,
    /// The review set's key (code -> recording), kept by the experimenter.
    #[arg(long, requires = "rankings")]
    pub(crate) key: Option<PathBuf>,
}

pub const SELF: &str = "self-practice";
pub const COACH: &str = "skill-sa";

pub(crate) fn files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            out.extend(super::files_in(p, |n| n.ends_with(".mcap"))?);
        } else {
            out.push(p.clone());
        }
    }
    if out.is_empty() {
        bail!(
            "no .mcap recordings in {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(out)
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// One metric's value in a trial.
type Pick = &'static dyn Fn(&TrialRow) -> Option<f64>;

/// Evaluation minus Baseline per metric for one recording.
pub fn change(r: &FileReport) -> ParticipantChange {
    let stage = |s: u8| r.trials.iter().filter(move |t| t.stage == s);
    let per = |s: u8, f: Pick| -> Option<f64> { mean(&stage(s).filter_map(f).collect::<Vec<_>>()) };
    let mut change = BTreeMap::new();
    let metrics: [(&'static str, Pick); 6] = [
        ("success rate", &|t| Some(t.metrics.success as u8 as f64)),
        ("lap progress", &|t| Some(t.metrics.progress)),
        ("lap time", &|t| t.metrics.lap_time),
        ("expert distance", &|t| t.metrics.expert_distance),
        ("jerk", &|t| Some(t.metrics.jerk)),
        ("lane invasions", &|t| Some(t.metrics.lane_invasions as f64)),
    ];
    for (name, f) in metrics {
        if let (Some(b), Some(e)) = (per(1, f), per(5, f)) {
            change.insert(name, e - b);
        }
    }
    if let (Some(b), Some(e)) = (r.consistency.get(&1), r.consistency.get(&5)) {
        change.insert("consistency", e - b);
    }
    let condition = crate::metrics_cmd::condition_parts(&r.condition)
        .1
        .to_string();
    ParticipantChange { condition, change }
}

/// A participant's mean progress and mean completed lap time per stage (practice excluded).
type StageMeans = BTreeMap<u8, (f64, Option<f64>)>;

fn stage_means(r: &FileReport) -> StageMeans {
    let mut by: BTreeMap<u8, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for t in &r.trials {
        let e = by.entry(t.stage).or_default();
        e.0.push(t.metrics.progress);
        e.1.extend(t.metrics.lap_time);
    }
    by.into_iter()
        .map(|(stage, (p, l))| (stage, (mean(&p).unwrap_or(0.0), mean(&l))))
        .collect()
}

/// One point of a learning curve: a stage of one stage-4 condition.
#[derive(Debug, serde::Serialize)]
pub struct CurvePoint {
    condition: String,
    stage: u8,
    participants: usize,
    progress: f64,
    /// Mean over the participants with a completed lap in the stage.
    lap_time: Option<f64>,
    lap_n: usize,
}

fn learning_curves(rows: &[(String, StageMeans)]) -> Vec<CurvePoint> {
    let mut by: BTreeMap<(String, u8), (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for (condition, stages) in rows {
        for (stage, (progress, lap)) in stages {
            let e = by.entry((condition.clone(), *stage)).or_default();
            e.0.push(*progress);
            e.1.extend(*lap);
        }
    }
    by.into_iter()
        .map(|((condition, stage), (p, l))| CurvePoint {
            condition,
            stage,
            participants: p.len(),
            progress: mean(&p).unwrap_or(0.0),
            lap_time: mean(&l),
            lap_n: l.len(),
        })
        .collect()
}

/// One metric of the paper's Table II beside this study's.
#[derive(Debug, serde::Serialize)]
pub struct PaperComparison {
    metric: String,
    better: String,
    paper_self_practice: f64,
    paper_zcoach: f64,
    paper_significant: bool,
    /// Z-COACH minus self-practice, the paper's and ours.
    paper_difference: f64,
    ours_difference: Option<f64>,
    /// Whether ours has the paper's sign (None when a side has no value).
    same_direction: Option<bool>,
}

impl PaperComparison {
    /// Our difference, `-` when a side has no value.
    fn ours_text(&self) -> String {
        self.ours_difference
            .map_or_else(|| "-".to_string(), |d| format!("{d:+.2}"))
    }

    fn direction_text(&self) -> &'static str {
        match self.same_direction {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        }
    }
}

fn compare_with_paper(rows: &[zcoach_core::analysis::report::TableRow]) -> Vec<PaperComparison> {
    crate::paper::table2()
        .into_iter()
        .map(|p| {
            let ours = rows
                .iter()
                .find(|r| r.metric == p.metric)
                .and_then(|r| Some(r.b.mean? - r.a.mean?));
            let paper_difference = p.zcoach_mean - p.self_practice_mean;
            PaperComparison {
                same_direction: ours.map(|d| (d > 0.0) == (paper_difference > 0.0)),
                metric: p.metric,
                better: p.better,
                paper_self_practice: p.self_practice_mean,
                paper_zcoach: p.zcoach_mean,
                paper_significant: p.significant,
                paper_difference,
                ours_difference: ours,
            }
        })
        .collect()
}

/// `k/n = p % [low, high]` with the Wilson score interval at 95 %.
pub(crate) fn share(k: usize, n: usize) -> String {
    let Some((low, high)) = zcoach_core::analysis::stats::wilson(k, n) else {
        return "-".into();
    };
    format!(
        "{k}/{n} = {:.0} % [{:.0}, {:.0}]",
        100.0 * k as f64 / n as f64,
        low * 100.0,
        high * 100.0
    )
}

/// Table II and the paper's direction beside it, as markdown (the `--rrd` text view).
fn table_markdown(
    rows: &[zcoach_core::analysis::report::TableRow],
    paper: &[PaperComparison],
    agreement: &[Agreement],
) -> String {
    let mut md = String::from(
        "# Table II: change from Baseline (stage 1) to Evaluation (stage 5)\n\n\
         | metric | self-practice | Z-COACH (SkillSA) | p (Bonferroni) |\n|---|---|---|---|\n",
    );
    for r in rows {
        let p = match (r.p, r.p_bonferroni) {
            (Some(p), Some(pb)) => format!("{p:.4} ({pb:.4})"),
            _ => "-".into(),
        };
        md += &format!("| {} | {} | {} | {p} |\n", r.metric, cell(&r.a), cell(&r.b));
    }
    md += "\n## Beside the paper (Z-COACH minus self-practice)\n\n\
           | metric | better | paper | ours | same direction |\n|---|---|---|---|---|\n";
    for c in paper {
        md += &format!(
            "| {} | {} | {:+.2}{} | {} | {} |\n",
            c.metric,
            c.better,
            c.paper_difference,
            if c.paper_significant { " *" } else { "" },
            c.ours_text(),
            c.direction_text()
        );
    }
    md += "\n## The skill to practise against the truth (95 % Wilson intervals)\n\n\
           | chosen by | = the model's best skill | = the weakest channel |\n|---|---|---|\n";
    for a in agreement {
        md += &format!(
            "| {} | {} | {} |\n",
            a.chooser,
            share(a.best, a.n),
            share(a.weakest, a.n)
        );
    }
    md
}

fn cell(s: &Side) -> String {
    match (s.mean, s.low, s.high) {
        (Some(m), Some(l), Some(h)) => format!("{m:+.2} [{l:+.2}, {h:+.2}] n={}", s.n),
        (Some(m), _, _) => format!("{m:+.2} n={}", s.n),
        _ => "-".into(),
    }
}

pub fn run(args: ReportArgs) -> Result<()> {
    let list = files(&args.paths)?;
    crate::study::shard::check_whole(&args.paths, &list)?;
    let skills = match &args.skills {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| anyhow::anyhow!("cannot read skills file {}: {e}", p.display()))?;
            Some(zcoach_core::protocol::SkillsFile::parse(
                &p.display().to_string(),
                &text,
            )?)
        }
        None => None,
    };
    let paper_skills = skills
        .as_ref()
        .map_or(PaperSkills::Shipped, PaperSkills::Given);
    let processed = crate::each_file::each_file(&list, "measuring", |f| {
        let r = report(f, args.resample, None, paper_skills, true)?;
        let answers = super::people::answered(f, &r.condition)?;
        Ok(answers).map(|answers| {
            let stage2 = crate::metrics_cmd::condition_parts(&r.condition)
                .0
                .to_string();
            let choice = r.skill.map(|skill| ChoiceRow {
                file: r.file.clone(),
                stage2,
                skill,
            });
            (
                change(&r),
                choice,
                stage_means(&r),
                super::baseline::unit(&r),
                answers,
                r.coach_norms.clone(),
            )
        })
    });
    let answered: Vec<super::people::Answered> = processed
        .done
        .iter()
        .filter_map(|(.., a, _)| a.clone())
        .collect();
    // Which norms the coach read its channel score against, and in how many sessions.
    let mut norms_used: BTreeMap<String, usize> = BTreeMap::new();
    for (.., n) in &processed.done {
        *norms_used.entry(n.clone()).or_default() += 1;
    }
    let ratings: Vec<_> = answered.iter().filter_map(|a| a.ratings.clone()).collect();
    let figure5 = zcoach_core::analysis::ratings::figure5(&ratings);
    let participants: Vec<ParticipantChange> =
        processed.done.iter().map(|(c, ..)| c.clone()).collect();
    let units: Vec<_> = processed
        .done
        .iter()
        .map(|(.., u, _, _)| u.clone())
        .collect();
    let baseline = baseline_table(&units, SELF, COACH);
    let choices: Vec<ChoiceRow> = processed
        .done
        .iter()
        .filter_map(|(_, s, ..)| s.clone())
        .collect();
    let skills: Vec<(String, SkillAgainstTruth)> = choices
        .iter()
        .map(|c| (c.stage2.clone(), c.skill))
        .collect();
    let curves = learning_curves(
        &processed
            .done
            .iter()
            .map(|(c, _, m, ..)| (c.condition.clone(), m.clone()))
            .collect::<Vec<_>>(),
    );
    let agreement = truth_agreement(&skills);
    let ranked = match (&args.rankings, &args.key) {
        (Some(sheet), Some(key)) => Some(super::review::ranked(sheet, key, &choices)?),
        _ => None,
    };
    let figure4 = ranked
        .as_ref()
        .map(|r| super::rankings::figure4(r))
        .unwrap_or_default();
    let rows = table(&participants, SELF, COACH);
    let paper = compare_with_paper(&rows);
    if let Some(path) = &args.rrd {
        let report = zcoach_rerun::StudyReport {
            curves: curves
                .iter()
                .map(|c| zcoach_rerun::study::CurvePoint {
                    condition: &c.condition,
                    stage: c.stage,
                    progress: c.progress,
                    lap_time: c.lap_time,
                })
                .collect(),
            agreement: agreement
                .iter()
                .map(|a| zcoach_rerun::study::ChooserShare {
                    chooser: &a.chooser,
                    agreed: a.best,
                    n: a.n,
                })
                .collect(),
            table_markdown: super::baseline::markdown(&baseline)
                + "\n"
                + &table_markdown(&rows, &paper, &agreement)
                + &super::people::markdown(&figure5, answered.len(), processed.done.len()),
        };
        crate::rrd_file::save(path, "zcoach:study-report", |rec| {
            zcoach_rerun::log_study_report(rec, &report)
        })?;
        eprintln!("wrote {}", path.display());
    }
    if args.format.json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            baseline: &'a [zcoach_core::analysis::baseline::BaselineRow],
            table: &'a [zcoach_core::analysis::report::TableRow],
            paper: &'a [PaperComparison],
            skill_agreement: &'a [Agreement],
            skill_choices: &'a [ChoiceRow],
            learning_curves: &'a [CurvePoint],
            /// Fig. 5 right, from the post-study questionnaire (empty when nobody answered).
            questionnaire: &'a [zcoach_core::analysis::ratings::RatingRow],
            /// Fig. 4, with a human coach's rankings (empty without them).
            coach_agreement: &'a [super::rankings::CoachAgreement],
            answers: &'a [super::people::Answered],
        }
        let out = Out {
            baseline: &baseline,
            table: &rows,
            paper: &paper,
            skill_agreement: &agreement,
            skill_choices: &choices,
            learning_curves: &curves,
            questionnaire: &figure5,
            coach_agreement: &figure4,
            answers: &answered,
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else if args.format.csv {
        #[derive(serde::Serialize)]
        struct CsvRow {
            metric: &'static str,
            self_practice_n: usize,
            self_practice_mean: Option<f64>,
            self_practice_low: Option<f64>,
            self_practice_high: Option<f64>,
            zcoach_n: usize,
            zcoach_mean: Option<f64>,
            zcoach_low: Option<f64>,
            zcoach_high: Option<f64>,
            t: Option<f64>,
            df: Option<f64>,
            p: Option<f64>,
            p_bonferroni: Option<f64>,
        }
        crate::output::write_csv(rows.iter().map(|r| CsvRow {
            metric: r.metric,
            self_practice_n: r.a.n,
            self_practice_mean: r.a.mean,
            self_practice_low: r.a.low,
            self_practice_high: r.a.high,
            zcoach_n: r.b.n,
            zcoach_mean: r.b.mean,
            zcoach_low: r.b.low,
            zcoach_high: r.b.high,
            t: r.t,
            df: r.df,
            p: r.p,
            p_bonferroni: r.p_bonferroni,
        }))?;
    } else {
        let truth = units.iter().any(|u| {
            u.values
                .contains_key(zcoach_core::analysis::baseline::TRUTH_MEASURES[0])
        });
        super::baseline::print(&baseline, truth);
        println!();
        let count = |c: &str| participants.iter().filter(|p| p.condition == c).count();
        println!(
            "Table II: change from Baseline (stage 1) to Evaluation (stage 5); self-practice n = {}, Z-COACH n = {}",
            count(SELF),
            count(COACH)
        );
        println!(
            "{:<16} {:<34} {:<34} p (Bonferroni)",
            "metric", "self-practice", "Z-COACH (SkillSA)"
        );
        for r in &rows {
            let p = match (r.p, r.p_bonferroni) {
                (Some(p), Some(pb)) => {
                    format!("{p:.4} ({pb:.4}){}", if pb < 0.05 { " *" } else { "" })
                }
                _ => "-".into(),
            };
            println!(
                "{:<16} {:<34} {:<34} {}",
                r.metric,
                cell(&r.a),
                cell(&r.b),
                p
            );
        }
        println!();
        println!(
            "The paper's Table II beside this study (data/paper/table2.csv; Z-COACH minus \
             self-practice, and whether it points the paper's way)"
        );
        println!(
            "{:<16} {:>7} {:<8} {:>14} {:>14} {:>10} {:>10}  same direction",
            "metric", "better", "paper", "self-practice", "Z-COACH", "paper Z-S", "ours Z-S"
        );
        for c in &paper {
            println!(
                "{:<16} {:>7} {:<8} {:>14.2} {:>14.2} {:>+10.2} {:>10}  {}",
                c.metric,
                c.better,
                if c.paper_significant { "p<.05" } else { "" },
                c.paper_self_practice,
                c.paper_zcoach,
                c.paper_difference,
                c.ours_text(),
                c.direction_text()
            );
        }
        println!(
            "  signs: every metric is stage 5 minus stage 1. Our consistency is the mean DTW \
             distance between a stage's trials (m, lower is more consistent); the paper defines \
             it the same way but marks it 'higher is better'."
        );
        println!();
        println!(
            "Learning curves: per stage and stage-4 condition, the mean over participants of \
             their trials' progress and of their completed laps"
        );
        println!(
            "{:<14} {:>5} {:>5} {:>9} {:>13}",
            "condition", "stage", "n", "progress", "lap time (s)"
        );
        for c in &curves {
            println!(
                "{:<14} {:>5} {:>5} {:>9.3} {:>13}",
                c.condition,
                c.stage,
                c.participants,
                c.progress,
                c.lap_time
                    .map_or_else(|| "-".to_string(), |t| format!("{t:.1} (n={})", c.lap_n))
            );
        }
        if !agreement.is_empty() {
            println!();
            println!(
                "The skill to practise with SkillSA against the simulated students' truth at \
                 stage 4 (the Fig. 4 analogue, 95 % Wilson intervals): the coach's live choice \
                 by stage-2 condition; recomputed for every participant from the recording, \
                 eq. 3 by channel (the coach's default score) and the paper's eq. 3 with the \
                 skills file, each beside its ablation (tau_SA a constant); a constant choice; \
                 and a coach who knew the proficiencies (the weakest channel)"
            );
            // The first column as wide as its longest chooser ("eq. 3 by channel offline
            // (strong-sa)" overran a fixed width and shifted its row).
            let width = agreement
                .iter()
                .map(|a| a.chooser.chars().count())
                .fold("chosen by".len(), usize::max);
            println!(
                "{:<width$} {:>4}  {:<32} = the weakest channel",
                "chosen by", "n", "= the model's best skill"
            );
            for a in &agreement {
                println!(
                    "{:<width$} {:>4}  {:<32} {}",
                    a.chooser,
                    a.n,
                    share(a.best, a.n),
                    share(a.weakest, a.n)
                );
            }
        }
        println!();
        for (norms, n) in &norms_used {
            println!("the coach's norms in {n} sessions: {norms}");
        }
        if let Some(ranked) = &ranked {
            println!();
            super::rankings::print(&figure4, ranked.len());
        }
        println!();
        super::people::print(&figure5, &answered, processed.done.len());
    }
    processed.outcome("read")
}
