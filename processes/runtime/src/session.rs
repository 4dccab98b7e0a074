//! A session's name, checked, and the lock that lets one session of a name run at a time.
//!
//! The name is a file name (the recording, the log directory) and the key of the session's
//! iceoryx2 domain ([`crate::bus::domain_prefix`]), so two sessions of one name would share
//! their topics and write each other's messages: the supervisor takes this lock before it
//! starts anything and holds it until it exits. It is an advisory file lock (`flock`), which
//! the kernel releases when the holder dies, however it dies, so a killed supervisor never
//! leaves a stale lock behind.

use anyhow::{Context, Result, bail};
use std::path::PathBuf;

/// The longest session name.
pub const SESSION_MAX: usize = 64;

/// Refuses a session name that is empty, longer than [`SESSION_MAX`], or has anything but
/// ASCII letters, digits, '-' and '_' (so it cannot leave `--out` or name another file).
pub fn check_name(name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name.len() <= SESSION_MAX
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_');
    if !ok {
        bail!(
            "--session {name:?}: a session name is 1 to {SESSION_MAX} ASCII letters, digits, \
             '-' or '_'"
        );
    }
    Ok(())
}

/// Held while a session runs; dropping it (or dying) releases it.
pub type SessionLock = crate::lock::FileLock;

/// Where the locks live: one directory for the machine, beside iceoryx2's own files.
fn lock_dir() -> PathBuf {
    std::env::temp_dir().join("zcoach-sessions")
}

fn lock_path(name: &str) -> Result<PathBuf> {
    check_name(name)?;
    let dir = lock_dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    Ok(dir.join(format!("{name}.lock")))
}

impl SessionLock {
    /// Takes the lock of session `name`, or says who holds it.
    pub fn acquire(name: &str) -> Result<Self> {
        let path = lock_path(name)?;
        Self::acquire_at(path.clone(), |holder| {
            format!(
                "session {name:?} is running already (supervisor pid {holder}, lock {}): \
                 choose another --session, or stop that one first",
                path.display()
            )
        })
    }
}

/// The pid of the supervisor running session `name`, if one runs (the lock is only looked at).
pub fn running(name: &str) -> Result<Option<String>> {
    crate::lock::holder(&lock_path(name)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_could_escape_or_half_start_are_refused() {
        for bad in [
            "",
            "../evil",
            "/abs/path",
            "a b",
            "x/y",
            "é",
            &"s".repeat(65),
        ] {
            assert!(check_name(bad).is_err(), "{bad:?} accepted");
        }
        for good in ["default", "P-05_run2", &"s".repeat(64)] {
            check_name(good).unwrap();
        }
    }

    #[test]
    fn a_second_holder_is_refused_and_the_lock_is_free_after_the_first_goes() {
        let name = format!("lock-test-{}", std::process::id());
        let first = SessionLock::acquire(&name).unwrap();
        let e = SessionLock::acquire(&name)
            .err()
            .expect("refused")
            .to_string();
        assert!(e.contains("is running already"), "{e}");
        assert!(e.contains(&std::process::id().to_string()), "{e}");
        drop(first);
        let again = SessionLock::acquire(&name).unwrap();
        let _ = std::fs::remove_file(&again.path);
    }
}
