//! `zcoach up`: becomes the supervisor (exec), so signals sent to `zcoach up` reach it
//! directly and its exit status is the session's. The process binaries are not linked into
//! this CLI: they stay small and free of the analysis dependencies.

use anyhow::{Context, Result, bail};
use std::os::unix::process::CommandExt;

pub fn run(args: &[String]) -> Result<()> {
    let dir = std::env::current_exe()?
        .parent()
        .context("directory of the zcoach binary")?
        .to_path_buf();
    let bin = dir.join("zcoach-supervisor");
    if !bin.exists() {
        bail!(
            "{} not found: build the process binaries too (cargo build --release --workspace --bins)",
            bin.display()
        );
    }
    // argv[0] "zcoach up": the supervisor's help and errors then name the command the user
    // typed (clap takes the program's name from it), not "zcoach-supervisor".
    let err = std::process::Command::new(&bin)
        .arg0("zcoach up")
        .args(args)
        .exec();
    Err(err).with_context(|| format!("cannot run {}", bin.display()))
}
