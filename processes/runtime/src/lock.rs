//! An advisory file lock (`flock`) that says who holds it.
//!
//! The kernel releases it when the holder dies, however it dies, so a killed process never
//! leaves a stale lock behind. The holder writes its pid into the file, so that the one who
//! is refused can be told whom to wait for. Sessions ([`crate::session`]) and study folders
//! (`zcoach study run`) are locked this way.

use anyhow::{Context, Result};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Held while its owner runs; dropping it (or dying) releases it.
pub struct FileLock {
    _file: File,
    pub path: PathBuf,
}

fn open(path: &Path) -> Result<File> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .with_context(|| format!("cannot open the lock {}", path.display()))
}

/// Opens the lock at `path` and takes it (shared or alone), or fails with `refused(the pid
/// the file names)`.
fn take(path: &Path, shared: bool, refused: impl FnOnce(&str) -> String) -> Result<File> {
    let mut file = open(path)?;
    let taken = if shared {
        file.try_lock_shared()
    } else {
        file.try_lock()
    };
    match taken {
        Ok(()) => Ok(file),
        Err(TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            anyhow::bail!("{}", refused(holder.trim()));
        }
        Err(TryLockError::Error(e)) => {
            Err(e).with_context(|| format!("cannot take the lock {}", path.display()))
        }
    }
}

impl FileLock {
    /// Takes the lock at `path`, or fails with `refused(holder's pid)`.
    pub fn acquire_at(path: PathBuf, refused: impl FnOnce(&str) -> String) -> Result<Self> {
        let mut file = take(&path, false, refused)?;
        file.set_len(0)?;
        file.rewind()?;
        write!(file, "{}", std::process::id())?;
        Ok(Self { _file: file, path })
    }
}

/// A lock several holders may share (`flock`'s shared mode), against one exclusive holder:
/// held by each of the shards of a study while a whole run of it holds it alone. Shared
/// holders write no pid (there are several); they empty the file, so that the one refused
/// is not told a stale pid. Fails with `refused(exclusive holder's pid)`.
pub struct SharedLock {
    _file: File,
}

impl SharedLock {
    pub fn acquire_at(path: &Path, refused: impl FnOnce(&str) -> String) -> Result<Self> {
        let file = take(path, true, refused)?;
        file.set_len(0)?;
        Ok(Self { _file: file })
    }
}

/// The pid written by whoever holds the lock at `path`, or `None` when nobody does. The lock
/// is taken and let go at once when it is free.
pub fn holder(path: &Path) -> Result<Option<String>> {
    if !path.exists() {
        return Ok(None);
    }
    let mut file = open(path)?;
    match file.try_lock() {
        Ok(()) => Ok(None),
        Err(TryLockError::WouldBlock) => {
            let mut pid = String::new();
            let _ = file.read_to_string(&mut pid);
            Ok(Some(pid.trim().to_string()))
        }
        Err(TryLockError::Error(e)) => {
            Err(e).with_context(|| format!("cannot look at the lock {}", path.display()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_holder_is_named_while_held_and_gone_after() {
        let path = std::env::temp_dir().join(format!("lock-test-{}.lock", std::process::id()));
        assert_eq!(holder(&path).unwrap(), None);
        let held = FileLock::acquire_at(path.clone(), |pid| format!("held by {pid}")).unwrap();
        let me = std::process::id().to_string();
        assert_eq!(holder(&path).unwrap().as_deref(), Some(me.as_str()));
        let e = FileLock::acquire_at(path.clone(), |pid| format!("held by {pid}"));
        assert_eq!(e.err().unwrap().to_string(), format!("held by {me}"));
        drop(held);
        assert_eq!(holder(&path).unwrap(), None);
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn shared_holders_coexist_and_exclude_an_exclusive_one_and_back() {
        let path = std::env::temp_dir().join(format!("shared-test-{}.lock", std::process::id()));
        let a = SharedLock::acquire_at(&path, |pid| format!("held by {pid}")).unwrap();
        let b = SharedLock::acquire_at(&path, |pid| format!("held by {pid}")).unwrap();
        // Separate open files: flock excludes between them as between processes.
        let e = FileLock::acquire_at(path.clone(), |pid| format!("held by [{pid}]"));
        assert_eq!(e.err().unwrap().to_string(), "held by []");
        drop((a, b));
        let whole = FileLock::acquire_at(path.clone(), |pid| pid.to_string()).unwrap();
        let me = std::process::id().to_string();
        let e = SharedLock::acquire_at(&path, |pid| format!("held by {pid}"));
        assert_eq!(e.err().unwrap().to_string(), format!("held by {me}"));
        drop(whole);
        std::fs::remove_file(&path).unwrap();
    }
}
