//! `zcoach session NAME ...`: the experimenter's controls of a running session, from a
//! second terminal, over the session's own iceoryx2 services (`session/control`): start the
//! trial waiting at its gate, pause, resume or redo the trial under way, or type a note into the
//! recording. What the coach made of it
//! shows on the session's terminal and in the recording (`coach/gate`).

use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use std::time::Duration;
use zcoach_runtime::Bus;
use zcoach_schemas::ControlRequest;
use zcoach_schemas::codes::{ByCode, ControlKind};
use zcoach_schemas::session::NOTE_LEN;

#[derive(Args)]
pub struct SessionArgs {
    /// The running session's name (its `--session`).
    name: String,
    #[command(subcommand)]
    action: Action,
}

#[derive(Subcommand)]
enum Action {
    /// Start the trial waiting at its gate (the countdown follows).
    Start,
    /// Pause the trial under way: the car is held and the trial's clock stops.
    Pause,
    /// Resume the paused trial.
    Resume,
    /// Do the trial under way again: this attempt is kept in the recording, marked as
    /// redone, and the analyses read the new one. The trial waits at its gate again.
    Redo,
    /// End the session safely, as `q` at the keyboard: the processes stop in order and the
    /// recording is finalised (the trial under way is left unfinished).
    End,
    /// Write a note into the recording (up to 127 bytes of UTF-8).
    Note {
        /// The note's text.
        text: String,
    },
}

/// How long the request's publisher stays after sending, so that the coach (which looks at
/// least every 50 ms) takes it before the sample's memory goes with this process.
const LINGER: Duration = Duration::from_millis(500);

pub fn run(args: SessionArgs) -> Result<()> {
    zcoach_runtime::session::check_name(&args.name)?;
    if zcoach_runtime::session::running(&args.name)?.is_none() {
        bail!(
            "no session {:?} is running on this machine (zcoach up --session {} ...)",
            args.name,
            args.name
        );
    }
    let (kind, text) = match &args.action {
        Action::Start => (ControlKind::Start, ""),
        Action::Pause => (ControlKind::Pause, ""),
        Action::Resume => (ControlKind::Resume, ""),
        Action::Redo => (ControlKind::Redo, ""),
        Action::End => (ControlKind::End, ""),
        Action::Note { text } => (ControlKind::Note, text.as_str()),
    };
    if text.len() >= NOTE_LEN {
        bail!(
            "the note is {} bytes: at most {} fit in the recording",
            text.len(),
            NOTE_LEN - 1
        );
    }
    let bus = Bus::new(&args.name, "experimenter")?;
    let mut publisher = bus.publisher::<ControlRequest>()?;
    publisher.send(&ControlRequest {
        tick: 1,
        kind: kind.code(),
        by: ByCode::Experimenter.code(),
        reserved: [0; 6],
        text: zcoach_schemas::text::pack_lossy(text),
    })?;
    std::thread::sleep(LINGER);
    println!("{} sent to session {}", kind.name(), args.name);
    Ok(())
}
