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

/// The prefix of the logger's word that it has written a finished recording and is writing
/// it again in canonical order: `FINISHING logger <bytes>`. The supervisor gives the rewrite
/// [`finish_budget`] from then on instead of its usual stop time.
pub const FINISHING_PREFIX: &str = "FINISHING";

/// Prints `FINISHING <process> <bytes>` on stdout (one line).
pub fn announce_finishing(process: &str, bytes: u64) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{FINISHING_PREFIX} {process} {bytes}");
    let _ = out.flush();
}

/// The size in a `FINISHING` line.
pub fn finishing_bytes(line: &str) -> Option<u64> {
    let mut words = line.strip_prefix(FINISHING_PREFIX)?.split_whitespace();
    words.next()?;
    words.next()?.parse().ok()
}

/// How long a rewrite of `bytes` may take: 10 s, plus a second for every 2 MB (the rewrite
/// reads, re-sorts and compresses the file: about 20 MB/s on a loaded 2-core machine, so this
/// is ten times that, and a 100 MB recording gets 60 s).
pub fn finish_budget(bytes: u64) -> std::time::Duration {
    std::time::Duration::from_secs(10 + bytes / 2_000_000)
}

/// The input process's word that the driver ended the session (the keyboard's `q`): the
/// supervisor stops the set as a normal end. A line on stdout, not a signal: iceoryx2's own
/// signal handling takes every catchable signal, SIGUSR1 included.
pub const DRIVER_END: &str = "DRIVER-END";

/// Prints [`DRIVER_END`] on stdout.
pub fn announce_driver_end() {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{DRIVER_END}");
    let _ = out.flush();
}

/// The prefix of words a process has for the person at the terminal (the keyboard's mode,
/// say): its stderr is its log, so the supervisor shows them.
pub const WORDS_PREFIX: &str = "SAY";

/// Prints `SAY <words>` on stdout (one line).
pub fn announce_words(words: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{WORDS_PREFIX} {}", words.replace('\n', " "));
    let _ = out.flush();
}

/// The words of a `SAY` line.
pub fn words_of(line: &str) -> Option<&str> {
    line.strip_prefix(WORDS_PREFIX)?.strip_prefix(' ')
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_finishing_line_is_read_back_and_its_budget_grows_with_the_size() {
        assert_eq!(
            finishing_bytes("FINISHING logger 99000000"),
            Some(99_000_000)
        );
        assert_eq!(finishing_bytes("FINISHING logger"), None);
        assert_eq!(finishing_bytes("READY logger"), None);
        assert_eq!(finish_budget(0).as_secs(), 10);
        assert_eq!(finish_budget(99_000_000).as_secs(), 59);
        assert!(finish_budget(59_000_000) < finish_budget(99_000_000));
    }
}
