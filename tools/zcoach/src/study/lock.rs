//! One runner per study folder (or per shard of it): a second `zcoach study run` (or a resume)
//! of a folder that is being run would move the first one's live recordings aside. The locks
//! are held until the runner exits; the kernel lets go of them however the runner dies.

use super::shard::Shard;
use anyhow::Result;
use std::path::Path;
use zcoach_runtime::lock::{FileLock, SharedLock};

/// A study directory's locks: a whole run holds the study's lock alone; each shard holds it
/// shared (shards own disjoint participants and run at once) and its own shard lock alone, so
/// that a whole run and a shard run of one directory exclude each other.
/// Held, never read: dropping it lets go.
#[expect(dead_code, reason = "the locks are held for their Drop, never read")]
pub enum StudyLocks {
    Whole(FileLock),
    Shard(SharedLock, FileLock),
}

/// Takes `dir`'s locks for a whole run (`shard` None) or one shard of it, or fails naming who
/// runs it.
pub fn lock_study(dir: &Path, shard: Option<Shard>) -> Result<StudyLocks> {
    let study = dir.join(".zcoach-study.lock");
    let busy = |pid: &str| {
        let who = if pid.is_empty() {
            "shards of it (zcoach study run --shard)".to_string()
        } else {
            format!("zcoach study run, pid {pid}")
        };
        format!(
            "study {} is being run already ({who}): wait for it to end or stop it, then run \
             this again to resume",
            dir.display()
        )
    };
    let Some(s) = shard else {
        return Ok(StudyLocks::Whole(FileLock::acquire_at(study, busy)?));
    };
    let shared = SharedLock::acquire_at(&study, busy)?;
    let path = dir.join(format!(
        ".zcoach-study-shard-{}-of-{}.lock",
        s.index, s.count
    ));
    let own = FileLock::acquire_at(path, |pid| {
        format!(
            "shard {s} of study {} is being run already (zcoach study run, pid {pid}): wait \
             for it to end or stop it, then run this again to resume",
            dir.display()
        )
    })?;
    Ok(StudyLocks::Shard(shared, own))
}
