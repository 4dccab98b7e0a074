//! Key releases from the terminal: the kitty keyboard protocol
//! (<https://sw.kovidgoyal.net/kitty/keyboard-protocol/>), which kitty, foot, WezTerm, Ghostty
//! and recent Alacritty speak. The terminal is asked whether it does (the protocol's query,
//! then the primary device attributes, which every terminal answers); if it does, it is asked
//! to report event types (press, repeat, release) and to disambiguate escape codes, and the
//! keyboard is held; the request is undone when the input ends. crossterm parses the events;
//! its own support query writes to stdout, which is not the terminal here (the supervisor reads
//! it), so the query goes to `/dev/tty` itself.

use nix::poll::{PollFd, PollFlags, PollTimeout, poll};
use std::io::{Read, Write};
use std::os::fd::AsFd;
use std::time::{Duration, Instant};

/// The protocol's query and the device attributes request.
const QUERY: &[u8] = b"\x1b[?u\x1b[c";
/// Push flags 1 (disambiguate escape codes) and 2 (report event types).
const PUSH: &[u8] = b"\x1b[>3u";
/// Pop the flags pushed.
const POP: &[u8] = b"\x1b[<u";
/// How long a terminal is given to answer.
const ANSWER_WAIT: Duration = Duration::from_millis(700);

/// Key releases switched on; switched off again when dropped.
pub struct Releases {
    tty: std::fs::File,
}

impl Drop for Releases {
    fn drop(&mut self) {
        let _ = self.tty.write_all(POP);
        let _ = self.tty.flush();
    }
}

/// Asks the terminal (in raw mode already) and switches releases on if it has them.
pub fn enable() -> Option<Releases> {
    let mut tty = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open("/dev/tty")
        .ok()?;
    tty.write_all(QUERY).ok()?;
    tty.flush().ok()?;
    let answer = read_answer(&mut tty);
    if !speaks_protocol(&answer) {
        return None;
    }
    tty.write_all(PUSH).ok()?;
    tty.flush().ok()?;
    Some(Releases { tty })
}

/// The terminal's bytes until its device attributes answer (or the wait is over).
fn read_answer(tty: &mut std::fs::File) -> Vec<u8> {
    let deadline = Instant::now() + ANSWER_WAIT;
    let mut got = Vec::new();
    while !answered(&got) {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            break;
        }
        let ms = u16::try_from(left.as_millis()).unwrap_or(u16::MAX);
        let mut fds = [PollFd::new(tty.as_fd(), PollFlags::POLLIN)];
        match poll(&mut fds, PollTimeout::from(ms)) {
            Ok(n) if n > 0 => {
                let mut buf = [0u8; 64];
                match tty.read(&mut buf) {
                    Ok(n @ 1..) => got.extend_from_slice(&buf[..n]),
                    _ => break,
                }
            }
            _ => break,
        }
    }
    got
}

/// `ESC [ ? ... c` is in the bytes: the device attributes answer, which comes last.
fn answered(bytes: &[u8]) -> bool {
    csi_question(bytes).any(|(_, end)| end == b'c')
}

/// The protocol's answer `ESC [ ? flags u` came.
fn speaks_protocol(bytes: &[u8]) -> bool {
    csi_question(bytes).any(|(params, end)| end == b'u' && params.iter().all(u8::is_ascii_digit))
}

/// The `ESC [ ? params final` sequences in `bytes`.
fn csi_question(bytes: &[u8]) -> impl Iterator<Item = (&[u8], u8)> {
    bytes.windows(3).enumerate().filter_map(move |(i, w)| {
        if w != b"\x1b[?" {
            return None;
        }
        let rest = &bytes[i + 3..];
        let end = rest
            .iter()
            .position(|b| !(b.is_ascii_digit() || *b == b';'))?;
        Some((&rest[..end], rest[end]))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_are_read_as_terminals_send_them() {
        // kitty: the flags, then the attributes.
        let kitty = b"\x1b[?0u\x1b[?62;22c";
        assert!(answered(kitty) && speaks_protocol(kitty));
        // xterm, the Linux console: the attributes only.
        let xterm = b"\x1b[?64;1;2;6;9;15;18;21;22c";
        assert!(answered(xterm) && !speaks_protocol(xterm));
        assert!(!answered(b"\x1b[?0u"), "the attributes have not come yet");
        assert!(!answered(b""));
    }
}
