//! The readiness handshake: a process prints one line `READY <name>` on stdout once its topics
//! are open and its setup (racing line, demonstrations) is done. The supervisor reads it from
//! the child's stdout pipe and starts the coach only when every other process is ready, so no
//! sample is sent before its subscribers exist.

use std::io::Write;

pub const READY_PREFIX: &str = "READY";

pub fn announce(process: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{READY_PREFIX} {process}");
    let _ = out.flush();
}
