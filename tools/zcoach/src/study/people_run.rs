//! `zcoach study run DIR --people INPUT`: the study's participants one after another with a
//! person at the controls (the keyboard, or `gamepad:MAPPING.toml`), as a lab runs it. Before
//! each participant the experimenter confirms the start on the terminal (Enter; `q` stops
//! here, and the same command goes on with the next participant later); the session then owns
//! the terminal: its gates, its status line and, at its end, the post-study questionnaire.
//! Recordings already complete are kept, as for simulated participants.

use anyhow::{Result, bail};
use std::io::{BufRead, Write};
use std::process::Command;

/// The `--people` values a person drives with.
pub fn check_input(input: &str) -> Result<()> {
    if input == "keyboard" || input.starts_with("gamepad:") {
        return Ok(());
    }
    bail!("--people {input:?}: a person drives with `keyboard` or `gamepad:MAPPING.toml`")
}

/// Asks the experimenter to start participant `id`'s session; false when they stop here.
pub fn confirm(id: &str, left: usize) -> Result<bool> {
    let mut err = std::io::stderr();
    write!(
        err,
        "next: {id} ({left} to go). Press Enter when the participant is seated, or q and \
         Enter to stop here: "
    )?;
    err.flush()?;
    let mut line = String::new();
    if std::io::stdin().lock().read_line(&mut line)? == 0 {
        return Ok(false);
    }
    Ok(line.trim() != "q")
}

/// The person's session arguments: their controls, on this terminal.
pub fn session_args(cmd: &mut Command, input: &str) {
    cmd.args(["--input", input])
        .stdin(std::process::Stdio::inherit())
        .stdout(std::process::Stdio::inherit())
        .stderr(std::process::Stdio::inherit());
}
