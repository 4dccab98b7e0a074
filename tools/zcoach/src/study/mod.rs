//! `zcoach study ...`: a study of simulated participants run (`run`), its Table II from the
//! recordings (`report`), and the paper's design repeated over seeds and learning hypotheses
//! (`power`); each of them cut into shards for many machines (`shard`); and a study with
//! people: the questionnaire's Fig. 5 (`people`), a human coach's review set and rankings
//! (`review`, `rankings`: Fig. 4).

mod agreement;
pub mod baseline;
mod lock;
mod norms_cmd;
mod people;
mod people_run;
pub mod power;
mod rankings;
pub mod report;
pub mod review;
pub mod run;
pub mod shard;

use anyhow::Result;
use clap::Subcommand;
pub use report::{COACH, ReportArgs, SELF, change};

#[derive(Subcommand)]
pub enum StudyCommand {
    /// Run the whole study with simulated participants (resumable, several at a time).
    Run(run::RunArgs),
    /// Table II from a directory of session recordings (or the files given).
    Report(ReportArgs),
    /// Repeated studies per learning model and size: false positives and power.
    Power(power::PowerArgs),
    /// A blinded review set for a human coach (Fig. 4): stages 1-3 of each participant under
    /// a code, a rankings sheet to fill in, and the key kept apart.
    Review(review::ReviewArgs),
    /// The coach's norms (its channel score's reference cohort) from a lab's own
    /// participants' sessions, for `zcoach up --norms`.
    Norms(norms_cmd::NormsArgs),
}

/// The files in `dir` whose names `keep` takes, in name order (recordings, shard manifests,
/// power shards: every reader of a study directory lists it this way).
pub(crate) fn files_in(
    dir: &std::path::Path,
    keep: impl Fn(&str) -> bool,
) -> Result<Vec<std::path::PathBuf>> {
    use anyhow::Context;
    let mut found: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|f| f.file_name().is_some_and(|n| keep(&n.to_string_lossy())))
        .collect();
    found.sort();
    Ok(found)
}

pub fn run(cmd: StudyCommand) -> Result<()> {
    match cmd {
        StudyCommand::Run(args) => run::run(args),
        StudyCommand::Power(args) => power::run(args),
        StudyCommand::Report(args) => report::run(args),
        StudyCommand::Review(args) => review::run(args),
        StudyCommand::Norms(args) => norms_cmd::run(args),
    }
}
