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
    let err = std::process::Command::new(&bin).args(args).exec();
    Err(err).with_context(|| format!("cannot run {}", bin.display()))
}
