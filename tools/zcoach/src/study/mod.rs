//! `zcoach study ...`: a study of simulated participants run (`run`), its Table II from the
//! recordings (`report`), and the paper's design repeated over seeds and learning hypotheses
//! (`power`); each of them cut into shards for many machines (`shard`, issue 24).

mod agreement;
mod lock;
pub mod power;
pub mod report;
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
}

pub fn run(cmd: StudyCommand) -> Result<()> {
    match cmd {
        StudyCommand::Run(args) => run::run(args),
        StudyCommand::Power(args) => power::run(args),
        StudyCommand::Report(args) => report::run(args),
    }
}
