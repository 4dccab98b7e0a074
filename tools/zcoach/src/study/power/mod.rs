//! `zcoach study power`: the paper's study repeated K times with different seeds, for each
//! learning hypothesis and study size, and per Table II metric the share of studies that find a
//! significant Z-COACH vs self-practice difference (Welch, Bonferroni over the metrics, 5 %).
//! Under `none` nobody learns, so that share is the false-positive rate; under `practice` and
//! `proximal` it is the power of the paper's design to see what the hypothesis makes happen.
//!
//! Each participant runs in this process (`core::session::run_session`: the same ticks as the
//! process set, tested in `tests/session.rs`), so that hundreds of studies fit in minutes. The
//! sizes are nested: a study of N participants is the first N of the largest, as if the study
//! had stopped recruiting there. The metrics are `zcoach metrics`'s, from the same samples.

mod choices;
mod merge;
mod print;
pub mod shard_file;
mod simulate;

use crate::study::run::{Assignment, StudyArgs, study_config};
use crate::study::shard::Shard;
use crate::study::{COACH, SELF};
use anyhow::{Context, Result, bail};
use clap::Args;
use std::collections::BTreeMap;
use std::path::PathBuf;
use zcoach_core::analysis::baseline::{BaselineUnit, baseline_table, imbalanced};
use zcoach_core::analysis::report::{ParticipantChange, table};
use zcoach_core::drivers::learning::LearningModel;
use zcoach_core::protocol::Stage2Mode;
use zcoach_core::protocol::{Score, SkillsFile, StudyConfig};
use zcoach_core::session::Estimates;
use zcoach_core::track::Track;

#[derive(Args)]
pub struct PowerArgs {
    /// Studies per learning model (seeds SEED, SEED+1, ...).
    #[arg(long, default_value_t = 20)]
    pub(crate) studies: usize,
    /// Study sizes (participants); each is the first N participants of the largest.
    #[arg(long, value_delimiter = ',', default_value = "10,20,50")]
    pub(crate) sizes: Vec<usize>,
    /// Learning hypotheses, by name, with their default parameters (or the study file's, when
    /// its `[learning]` names the same model).
    #[arg(long, value_delimiter = ',', default_value = "none,practice,proximal")]
    pub(crate) models: Vec<String>,
    #[command(flatten)]
    pub(crate) setup: StudyArgs,
    /// Participants simulated at once.
    #[arg(long, default_value_t = 2)]
    pub(crate) jobs: usize,
    /// CompILE skills file for the paper's score (eq. 3); without it the one shipped for the
    /// circuit (Z-Park, Thunderhill), as the process set's coach.
    #[arg(long, conflicts_with = "no_skills")]
    pub(crate) skills: Option<PathBuf>,
    /// Rank by the coach's fallback (the disagreement tally), not eq. 3: the comparison
    /// (implies the paper's score without its skills file).
    #[arg(long)]
    pub(crate) no_skills: bool,
    /// Run only shard K of N: the K-th of N contiguous blocks of the participants, counted
    /// model by model, study by study (so that a shard sets up few seeds); needs --out
    /// (`--merge` reads the shards' files together).
    #[arg(long, requires = "out")]
    pub(crate) shard: Option<Shard>,
    /// Directory to write this run's participants into, as Parquet
    /// (`power-shard-K-of-N.parquet`, one row per participant), for `--merge`, DuckDB or Spark.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Print the power study whose shards are in these directories, instead of running one
    /// (the study's arguments come from the shards; the others are ignored).
    #[arg(long, num_args = 1.., conflicts_with_all = ["shard", "out"])]
    pub(crate) merge: Vec<PathBuf>,
    #[command(flatten)]
    pub(crate) format: crate::output::Format,
}

/// Everything a power study's results depend on: two shards are of one study when these are
/// equal, and `--merge` prints from it alone.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Identity {
    /// The study file as resolved (seed, chooser and score applied).
    study: StudyConfig,
    models: Vec<(String, LearningModel)>,
    first_seed: u64,
    studies: usize,
    sizes: Vec<usize>,
    assignment: Assignment,
    /// The circuit and the skills file: their file names and CRC-32 of their bytes (or what
    /// stood in for them: the embedded circuit, the shipped skills, none).
    track: String,
    skills: String,
}

/// A file named with its bytes' CRC-32, or `default` without a file.
fn file_identity(path: Option<&std::path::Path>, default: &str) -> Result<String> {
    let Some(p) = path else {
        return Ok(default.to_string());
    };
    let bytes = std::fs::read(p).with_context(|| format!("cannot read {}", p.display()))?;
    let name = p.file_name().unwrap_or_default().to_string_lossy();
    Ok(format!("{name} crc32 {:08x}", crc32fast::hash(&bytes)))
}

/// The most studies and participants a run may ask for.
const MAX_STUDIES: usize = 1000;
const MAX_PARTICIPANTS: usize = 999;
/// Significance level after Bonferroni.
const ALPHA: f64 = 0.05;

/// One learning hypothesis at one study size, over the K studies.
#[derive(Debug, serde::Serialize)]
pub struct PowerRow {
    model: String,
    participants: usize,
    studies: usize,
    /// Per metric: studies where both groups had two or more values (the test was possible).
    tested: BTreeMap<&'static str, usize>,
    /// Per metric: studies with p (Bonferroni) < 0.05.
    significant: BTreeMap<&'static str, usize>,
    /// Per metric: of those, the ones where Z-COACH was the better group (the paper's arrow).
    zcoach_better: BTreeMap<&'static str, usize>,
    /// Studies with at least one significant metric (the family-wise rate).
    any: usize,
    /// The coach's SkillSA choice equal to the model's best skill, over all StrongSA
    /// participants of the studies (none under `none`, which has no best skill).
    skill_agreement: usize,
    skill_n: usize,
    /// The coach's choice equal to the weakest channel, over the same participants.
    skill_weakest: usize,
    /// Studies whose arms differ at baseline beyond chance: some baseline measure (truth or
    /// stage 1) with a Welch p below 0.05 after Bonferroni over the baseline measures.
    baseline_imbalanced: usize,
    /// Per baseline measure: studies where it differs with an uncorrected p below 0.05
    /// (about 5 % by chance under random allocation).
    baseline_p05: BTreeMap<&'static str, usize>,
    /// Per baseline measure: studies where its test was possible (both arms vary).
    baseline_tested: BTreeMap<&'static str, usize>,
    /// Every study's Table II, for a reader who wants more than the shares (JSON only).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    per_study: Vec<Vec<StudyMetric>>,
    /// Every study's baseline table, in the same order (JSON only).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    per_study_baseline: Vec<Vec<zcoach_core::analysis::baseline::BaselineRow>>,
}

/// One metric of one study: the two groups' mean changes and the corrected p.
#[derive(Debug, serde::Serialize)]
pub struct StudyMetric {
    metric: &'static str,
    self_practice: Option<f64>,
    zcoach: Option<f64>,
    p_bonferroni: Option<f64>,
}

/// One simulated participant's contribution.
#[derive(Debug, Clone)]
pub struct Outcome {
    change: ParticipantChange,
    /// Every chooser's choice beside the truth (participants with a stage 4).
    estimates: Option<(Stage2Mode, Estimates)>,
    /// Whether the coach chose the model's best skill and the weakest channel (StrongSA
    /// participants with a SkillSA choice).
    agreed: Option<(bool, bool)>,
    /// Before practice: the truth at the first trial and the stage-1 measures, by baseline
    /// measure (`analysis::baseline`); the arm is `change.condition`.
    baseline: BTreeMap<&'static str, f64>,
}

pub fn run(args: PowerArgs) -> Result<()> {
    if !args.merge.is_empty() {
        let (identity, by_study) = merge::read(&args.merge)?;
        return summarize(&identity, &by_study, &args.format);
    }
    if !(1..=MAX_STUDIES).contains(&args.studies) {
        bail!("--studies must be 1 to {MAX_STUDIES}, got {}", args.studies);
    }
    if args.sizes.is_empty()
        || args
            .sizes
            .iter()
            .any(|n| !(2..=MAX_PARTICIPANTS).contains(n))
    {
        bail!(
            "--sizes must be numbers of participants from 2 to {MAX_PARTICIPANTS}, got {:?}",
            args.sizes
        );
    }
    let base = study_config(args.jobs, &args.setup)?;
    let models = args
        .models
        .iter()
        .map(|name| model_named(name, &base.learning))
        .collect::<Result<Vec<_>>>()?;
    let track = match &args.setup.track {
        Some(p) => zcoach_runtime::args::load_track(p)?,
        None => Track::default_circuit(),
    };
    let skills: Option<SkillsFile> = if args.no_skills {
        None
    } else {
        zcoach_runtime::args::skills_for(args.skills.as_deref(), &track)?
    };
    let identity = Identity {
        study: base.clone(),
        models: models.clone(),
        first_seed: base.seed,
        studies: args.studies,
        sizes: args.sizes.clone(),
        assignment: args.setup.assignment,
        track: file_identity(args.setup.track.as_deref(), "embedded Z-Park")?,
        skills: if args.no_skills {
            "none".into()
        } else {
            file_identity(args.skills.as_deref(), "shipped for the circuit")?
        },
    };
    let shard = args.shard.unwrap_or(Shard::ALL);
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    }
    let seeds: Vec<u64> = (0..args.studies as u64)
        .map(|k| base.seed.wrapping_add(k))
        .collect();
    let largest = *args.sizes.iter().max().expect("sizes checked non-empty");
    let (items, total) = simulate::shard_items(shard, models.len(), seeds.len(), largest);
    let simulation = simulate::Simulation {
        track: &track,
        base: &base,
        models: &models,
        seeds: &seeds,
        assignment: args.setup.assignment,
        skills,
        // `--no-skills`: the paper's score without its file, which is the fallback.
        score: if args.no_skills {
            Score::Paper
        } else {
            base.score
        },
        jobs: args.jobs,
    };
    let outcomes = simulation.run(&items)?;
    if let Some(out) = &args.out {
        let rows: Vec<shard_file::Row> = items
            .iter()
            .zip(&outcomes)
            .map(|(&(m, k, i), o)| shard_file::Row {
                model: models[m].0.clone(),
                seed: seeds[k],
                participant: i as u32,
                outcome: o.clone(),
            })
            .collect();
        let header = shard_file::ShardHeader::new(shard, total, serde_json::to_value(&identity)?);
        let path = out.join(merge::file_name(shard));
        shard_file::write(&path, &header, &rows)?;
        eprintln!(
            "shard {shard}: {} participants in {}",
            rows.len(),
            path.display()
        );
    }
    if args.shard.is_some() {
        return Ok(());
    }
    let mut by_study: BTreeMap<(usize, usize), Vec<Outcome>> = BTreeMap::new();
    for ((m, k, _), o) in items.iter().zip(outcomes) {
        by_study.entry((*m, *k)).or_default().push(o);
    }
    summarize(&identity, &by_study, &args.format)
}

/// Participants' outcomes by (model, study), each study's in participant order.
pub type ByStudy = BTreeMap<(usize, usize), Vec<Outcome>>;

/// The power table and the estimator benchmark of a whole power study, printed.
fn summarize(
    identity: &Identity,
    by_study: &ByStudy,
    format: &crate::output::Format,
) -> Result<()> {
    let rows = power_rows(
        &identity.models,
        &identity.sizes,
        identity.studies,
        by_study,
    );
    let pooled: Vec<(String, Vec<(Stage2Mode, Estimates)>)> = identity
        .models
        .iter()
        .enumerate()
        .map(|(m, (name, _))| {
            let all = (0..identity.studies)
                .flat_map(|k| by_study[&(m, k)].iter().filter_map(|o| o.estimates.clone()))
                .collect();
            (name.clone(), all)
        })
        .collect();
    let choices = choices::rows(&pooled);
    print::print(&rows, &choices, identity, format)
}

/// The resampling period of the metrics (s), as `zcoach study report`'s default.
const RESAMPLE: f64 = 1.0;

/// A learning model by name: the study file's when it is that model, else the defaults.
fn model_named(name: &str, study: &LearningModel) -> Result<(String, LearningModel)> {
    let model: LearningModel = toml::from_str(&format!("model = {name:?}")).map_err(|_| {
        anyhow::anyhow!("--models: unknown learning model {name:?} (none, practice, proximal)")
    })?;
    let same = std::mem::discriminant(&model) == std::mem::discriminant(study);
    Ok((name.to_string(), if same { *study } else { model }))
}

fn power_rows(
    models: &[(String, LearningModel)],
    sizes: &[usize],
    studies: usize,
    by_study: &BTreeMap<(usize, usize), Vec<Outcome>>,
) -> Vec<PowerRow> {
    let better: BTreeMap<String, String> = crate::paper::table2()
        .into_iter()
        .map(|r| (r.metric, r.better))
        .collect();
    let mut rows = Vec::new();
    for (m, (name, _)) in models.iter().enumerate() {
        for &n in sizes {
            let mut row = PowerRow {
                model: name.clone(),
                participants: n,
                studies,
                tested: BTreeMap::new(),
                significant: BTreeMap::new(),
                zcoach_better: BTreeMap::new(),
                any: 0,
                skill_agreement: 0,
                skill_n: 0,
                skill_weakest: 0,
                baseline_imbalanced: 0,
                baseline_p05: BTreeMap::new(),
                baseline_tested: BTreeMap::new(),
                per_study: Vec::new(),
                per_study_baseline: Vec::new(),
            };
            for k in 0..studies {
                let outcomes = &by_study[&(m, k)][..n];
                let changes: Vec<ParticipantChange> =
                    outcomes.iter().map(|o| o.change.clone()).collect();
                let mut any = false;
                let rows = table(&changes, SELF, COACH);
                row.per_study.push(
                    rows.iter()
                        .map(|r| StudyMetric {
                            metric: r.metric,
                            self_practice: r.a.mean,
                            zcoach: r.b.mean,
                            p_bonferroni: r.p_bonferroni,
                        })
                        .collect(),
                );
                for r in rows {
                    *row.tested.entry(r.metric).or_default() += usize::from(r.p.is_some());
                    let significant = r.p_bonferroni.is_some_and(|p| p < ALPHA);
                    *row.significant.entry(r.metric).or_default() += usize::from(significant);
                    let zcoach_better = match (r.a.mean, r.b.mean, better.get(r.metric)) {
                        (Some(a), Some(b), Some(dir)) => (dir == "higher") == (b > a),
                        _ => false,
                    };
                    *row.zcoach_better.entry(r.metric).or_default() +=
                        usize::from(significant && zcoach_better);
                    any |= significant;
                }
                row.any += usize::from(any);
                let units: Vec<BaselineUnit> = outcomes
                    .iter()
                    .map(|o| BaselineUnit {
                        arm: o.change.condition.clone(),
                        values: o.baseline.clone(),
                    })
                    .collect();
                let baseline = baseline_table(&units, SELF, COACH);
                row.baseline_imbalanced += usize::from(imbalanced(&baseline, ALPHA));
                for b in &baseline {
                    *row.baseline_p05.entry(b.measure).or_default() +=
                        usize::from(b.p.is_some_and(|p| p < ALPHA));
                    *row.baseline_tested.entry(b.measure).or_default() +=
                        usize::from(b.p.is_some());
                }
                row.per_study_baseline.push(baseline);
                for o in outcomes {
                    if let Some((best, weakest)) = o.agreed {
                        row.skill_n += 1;
                        row.skill_agreement += usize::from(best);
                        row.skill_weakest += usize::from(weakest);
                    }
                }
            }
            rows.push(row);
        }
    }
    rows
}
