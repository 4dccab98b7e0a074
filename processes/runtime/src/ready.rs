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

/// The prefix of a process's last words on stdout: the supervisor keeps them, so the cause of
/// a death reaches the user even when the log (on a full disk, say) could not be written.
pub const FATAL_PREFIX: &str = "FATAL";

/// Exit status of a process that cannot write what it must (the logger's recording): a
/// restart would fail the same way, so the supervisor stops the session instead.
pub const EXIT_STORAGE: u8 = 3;

/// Prints `FATAL <process>: <error>` on stdout (one line).
pub fn report_fatal(process: &str, error: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "{FATAL_PREFIX} {process}: {}",
        error.replace('\n', " / ")
    );
    let _ = out.flush();
}

/// `eprintln!` that cannot panic: a process's stderr is its log file, which may be on a disk
/// that is full, and a failed log line must not turn an error being reported into a panic.
#[macro_export]
macro_rules! elog {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
