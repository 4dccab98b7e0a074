//! `zcoach demo`: the paper's question asked of the product in under a minute on a fresh
//! checkout: a small study of simulated participants through the whole protocol (the process
//! set, one session each, two at a time), then its report (Table II beside the paper's, the
//! coach's skill against the students' truth) and the first participant's hidden profile.

use crate::output::Format;
use crate::study::run::RunArgs;
use crate::study::{ReportArgs, StudyCommand};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct DemoArgs {
    /// Where the recordings go (resumed if it holds an earlier demo).
    #[arg(long, default_value = "sessions/demo")]
    dir: PathBuf,
    /// Participants (the paper had 50; `zcoach study run` runs any number).
    #[arg(long, default_value_t = 8)]
    participants: usize,
    /// Sessions at once.
    #[arg(long, default_value_t = 2)]
    jobs: usize,
}

pub fn run(args: DemoArgs) -> Result<()> {
    eprintln!(
        "zcoach demo: {} simulated participants through the paper's five stages on the \
         embedded Z-Park circuit, {} at a time, into {}",
        args.participants,
        args.jobs,
        args.dir.display()
    );
    crate::study::run::run(RunArgs {
        dir: args.dir.clone(),
        participants: args.participants,
        jobs: args.jobs,
        setup: Default::default(),
        skills: None,
        shard: None,
        people: None,
    })?;
    println!();
    crate::study::run(StudyCommand::Report(ReportArgs {
        paths: vec![args.dir.clone()],
        resample: 1.0,
        format: Format {
            json: false,
            csv: false,
        },
        skills: None,
        rrd: None,
        rankings: None,
        key: None,
    }))?;
    println!();
    let first = crate::study::run::recording_of(&args.dir, 1);
    println!(
        "The first participant's hidden profile: zcoach student show {first}\n\
         Their session in rerun: zcoach rerun {first} --spawn\n\
         The whole study (50 participants): zcoach study run DIR --participants 50",
        first = first.display()
    );
    Ok(())
}
