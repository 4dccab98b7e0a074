//! `zcoach feedback ...`: the coaching feedback recorded on `coach/feedback`. `prompt` prints
//! the paper's language-model prompt with the distinct utterances, for a user to run; `cluster`
//! groups the utterances into N clusters (the built-in TF-IDF and position k-means, or the
//! language model's answer with `--mapping`) and writes the feedback file that
//! `zcoach segments train --feedback` reads, with the clustering's agreement with what the
//! virtual coach actually saw.

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use zcoach_core::feedback::Category;
use zcoach_core::feedback::cluster::{
    Clustering, Said, adjusted_rand_index, cluster_texts, purity,
};
use zcoach_core::feedback::corner_coach::CORNER_DEBRIEF;
use zcoach_core::feedback::file::{ClusterInfo, ClusteredUtterance, FEEDBACK_FORMAT, FeedbackFile};
use zcoach_core::track::TrackId;
use zcoach_recording::Recording;
use zcoach_schemas::text::unpack;

#[derive(Subcommand)]
pub enum FeedbackCommand {
    /// Print the paper's clustering prompt for a language model, with the recordings'
    /// distinct utterances and the answer format `feedback cluster --mapping` reads.
    Prompt(PromptArgs),
    /// Cluster the recordings' feedback and write a feedback file (zcoach-feedback/1).
    Cluster(ClusterArgs),
}

#[derive(Args)]
pub struct PromptArgs {
    /// Session recordings (.mcap) whose coach feedback is read.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Number of clusters the prompt asks the language model for.
    #[arg(long, default_value_t = 8)]
    clusters: usize,
}

#[derive(Args)]
pub struct ClusterArgs {
    /// Session recordings (.mcap) whose coach feedback is read.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Number of clusters N.
    #[arg(long, default_value_t = 8)]
    clusters: usize,
    /// A language model's answer to `zcoach feedback prompt` (JSON: "clusters" maps each text
    /// to a cluster id, "descriptions" each id to its description) instead of the built-in
    /// clustering.
    #[arg(long)]
    mapping: Option<PathBuf>,
    /// Weight of where a text was said against its words (built-in clustering).
    #[arg(long, default_value_t = 1.0)]
    position_weight: f64,
    /// Seed of the built-in clustering (k-means starts).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The OpenDRIVE track the recordings were made on, if not the one they name.
    #[arg(long)]
    track: Option<PathBuf>,
    /// Where to write the feedback file.
    #[arg(long)]
    out: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(command: FeedbackCommand) -> Result<()> {
    match command {
        FeedbackCommand::Prompt(a) => prompt(a),
        FeedbackCommand::Cluster(a) => cluster(a),
    }
}

/// The utterances of a set of recordings (cluster 0 until clustered), the category of what
/// was said for each, and the track they were made on.
struct Collected {
    track: TrackId,
    utterances: Vec<ClusteredUtterance>,
    said: Vec<Option<Category>>,
}

fn collect(files: &[PathBuf], track: Option<&Path>) -> Result<Collected> {
    let mut same_track = crate::recording::SameTrack::default();
    let (mut utterances, mut said) = (Vec::new(), Vec::new());
    let processed = crate::each_file::each_file(files, "reading", |f| {
        let rec = Recording::read(f)?;
        let world = crate::recording::world(&rec, f, track)?;
        same_track.check(f, &world.track)?;
        let participant = rec.meta("session", "participant").unwrap_or_default();
        // The corner debriefs are the coach's measurements, not the passenger-seat language
        // the skill discovery learns from.
        for m in rec.feedback.iter().filter(|m| m.category != CORNER_DEBRIEF) {
            utterances.push(ClusteredUtterance {
                participant: participant.to_string(),
                trial: m.trial,
                tick: m.tick,
                s: m.s,
                x: m.x,
                y: m.y,
                text: unpack(&m.text),
                cluster: 0,
                category: Category::from_code(m.category),
            });
            said.push(Category::from_code(m.said));
        }
        Ok(())
    });
    processed.outcome("read")?;
    let c = Collected {
        track: same_track.track().context("no recording could be read")?,
        utterances,
        said,
    };
    if c.utterances.is_empty() {
        bail!("the recordings hold no coach/feedback messages: nothing to cluster");
    }
    Ok(c)
}

/// The paper's prompt (Section V-A), with N.
fn prompt_text(n: usize) -> String {
    format!(
        "You will be given a list of feedback to a driving student. Please cluster them into \
         {n} skills. The driver can control a throttle, steering wheel, and brake. Return a \
         dictionary that maps each string to a cluster ID, and another dictionary that maps the \
         cluster ID to its description."
    )
}

fn prompt(a: PromptArgs) -> Result<()> {
    let c = collect(&a.files, None)?;
    let texts: BTreeSet<&str> = c.utterances.iter().map(|u| u.text.as_str()).collect();
    println!("{}", prompt_text(a.clusters));
    println!(
        "Answer with one JSON object: {{\"clusters\": {{\"<feedback>\": \"<cluster id>\", ...}}, \
         \"descriptions\": {{\"<cluster id>\": \"<description>\", ...}}}}."
    );
    println!();
    println!("{}", serde_json::to_string_pretty(&texts)?);
    Ok(())
}

#[derive(Deserialize)]
struct Mapping {
    clusters: BTreeMap<String, serde_json::Value>,
    #[serde(default)]
    descriptions: BTreeMap<String, String>,
}

/// A language model's answer, ids given as numbers or strings.
fn read_mapping(path: &Path) -> Result<Clustering> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read mapping {}", path.display()))?;
    let m: Mapping = serde_json::from_str(&text)
        .with_context(|| format!("mapping {}: not the expected JSON", path.display()))?;
    let of_text = m
        .clusters
        .into_iter()
        .map(|(t, v)| match v {
            serde_json::Value::String(s) => Ok((t, s)),
            serde_json::Value::Number(n) => Ok((t, n.to_string())),
            other => bail!("mapping {}: cluster of \"{t}\" is {other}", path.display()),
        })
        .collect::<Result<BTreeMap<_, _>>>()?;
    Clustering::from_mapping(&of_text, &m.descriptions)
        .map_err(|e| anyhow::anyhow!("mapping {}: {e}", path.display()))
}

#[derive(Serialize)]
struct Agreement {
    /// Adjusted Rand index and purity of the clusters against what the virtual coach saw.
    ari_seen: f64,
    purity_seen: f64,
    /// The same against the category of the phrase it said (misattributions included).
    ari_said: f64,
    purity_said: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    out: String,
    utterances: usize,
    distinct_texts: usize,
    method: &'a str,
    clusters: &'a [ClusterInfo],
    /// Against the virtual coach's truth (absent for feedback without it).
    agreement: Option<Agreement>,
}

fn cluster(a: ClusterArgs) -> Result<()> {
    if a.out.exists() {
        bail!(
            "{} exists already: refusing to overwrite it",
            a.out.display()
        );
    }
    if a.clusters == 0 {
        bail!("--clusters must be at least 1");
    }
    let mut c = collect(&a.files, a.track.as_deref())?;
    let (clustering, method) = match &a.mapping {
        Some(p) => (read_mapping(p)?, format!("mapping:{}", p.display())),
        None => {
            let said: Vec<Said> = c
                .utterances
                .iter()
                .map(|u| Said {
                    text: u.text.clone(),
                    lap_fraction: Some(u.s / c.track.length_m),
                })
                .collect();
            (
                cluster_texts(&said, a.clusters, a.position_weight, a.seed)
                    .map_err(anyhow::Error::msg)?,
                "tfidf-kmeans".to_string(),
            )
        }
    };
    for u in &mut c.utterances {
        let Some(&k) = clustering.of_text.get(&u.text) else {
            bail!("the mapping gives no cluster for \"{}\"", u.text);
        };
        u.cluster = k as u32;
    }
    let utterances = c.utterances;
    let clusters: Vec<ClusterInfo> = clustering
        .descriptions
        .iter()
        .enumerate()
        .map(|(k, d)| ClusterInfo {
            id: k as u32,
            description: d.clone(),
            size: utterances.iter().filter(|u| u.cluster == k as u32).count(),
        })
        .collect();
    let seen: Option<Vec<usize>> = utterances
        .iter()
        .map(|u| u.category.map(|k| k as usize))
        .collect();
    let said: Option<Vec<usize>> = c.said.iter().map(|k| k.map(|k| k as usize)).collect();
    let agreement = seen.zip(said).map(|(seen, said)| {
        let got: Vec<usize> = utterances.iter().map(|u| u.cluster as usize).collect();
        Agreement {
            ari_seen: adjusted_rand_index(&got, &seen),
            purity_seen: purity(&got, &seen),
            ari_said: adjusted_rand_index(&got, &said),
            purity_said: purity(&got, &said),
        }
    });
    let file = FeedbackFile {
        format: FEEDBACK_FORMAT.into(),
        track: c.track.clone(),
        method: method.clone(),
        clusters: clusters.clone(),
        utterances,
    };
    crate::output::write_new_file(&a.out, serde_json::to_string_pretty(&file)?.as_bytes())?;
    let distinct = clustering.of_text.len();
    let report = Report {
        out: a.out.display().to_string(),
        utterances: file.utterances.len(),
        distinct_texts: distinct,
        method: &method,
        clusters: &clusters,
        agreement,
    };
    if a.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "{} utterances ({} distinct texts) into {} clusters ({method}) on {}:",
        report.utterances,
        distinct,
        clusters.len(),
        c.track
    );
    for k in &clusters {
        println!("  {:>2}  {:>5}  {}", k.id, k.size, k.description);
    }
    if let Some(g) = &report.agreement {
        println!(
            "against the virtual coach: what it saw ARI {:.3}, purity {:.3}; what it said ARI \
             {:.3}, purity {:.3}",
            g.ari_seen, g.purity_seen, g.ari_said, g.purity_said
        );
    }
    println!("wrote {}", a.out.display());
    Ok(())
}
