//! Writing an .rrd file the way every output of zcoach is written: never over an existing
//! file, under a `.partial` name until the stream is flushed, then linked to its name.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

/// A new .rrd being written: its final name and the `.partial` one it is written under.
pub struct NewRrd {
    path: PathBuf,
    partial: PathBuf,
}

impl NewRrd {
    /// Refuses a name (or its `.partial`) that exists already.
    pub fn reserve(path: &Path) -> Result<Self> {
        let partial = crate::output::partial_name(path);
        for f in [path, partial.as_path()] {
            if f.exists() {
                bail!(
                    "{} exists already: refusing to overwrite it (remove it, or write to another name)",
                    f.display()
                );
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            partial,
        })
    }

    /// A stream saving to the `.partial` file.
    pub fn stream(&self, builder: rerun::RecordingStreamBuilder) -> Result<rerun::RecordingStream> {
        builder
            .save(&self.partial)
            .with_context(|| format!("cannot write {}", self.partial.display()))
    }

    /// Gives the flushed and dropped stream's file its name. A link, not a rename: it fails
    /// rather than replace a file made meanwhile.
    pub fn commit(self) -> Result<()> {
        std::fs::hard_link(&self.partial, &self.path).with_context(|| {
            format!(
                "cannot link {} to {}",
                self.partial.display(),
                self.path.display()
            )
        })?;
        std::fs::remove_file(&self.partial)
            .with_context(|| format!("cannot remove {}", self.partial.display()))
    }

    /// rerun's file writer stops without saying why (its own log is not shown): the cause
    /// is looked for by writing a probe of 1 MiB beside the file, removed at once. A full disk
    /// reads `: No space left on device`; nothing when the probe is written.
    pub fn why_not(&self) -> String {
        let mut probe = self.partial.as_os_str().to_owned();
        probe.push(".probe");
        let probe = PathBuf::from(probe);
        let written = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&probe)
            .and_then(|mut f| {
                std::io::Write::write_all(&mut f, &vec![0u8; 1 << 20])?;
                f.sync_all()
            });
        let _ = std::fs::remove_file(&probe);
        match written {
            Err(e) => format!(" ({e})"),
            Ok(()) => String::new(),
        }
    }

    /// Removes the `.partial` file of a stream that logged nothing worth keeping.
    pub fn discard(self) {
        let _ = std::fs::remove_file(&self.partial);
    }
}

/// Logs `log` into a new .rrd at `path` (recording id `id`).
pub fn save(
    path: &Path,
    id: &str,
    log: impl FnOnce(&rerun::RecordingStream) -> Result<()>,
) -> Result<()> {
    let file = NewRrd::reserve(path)?;
    let rec = file.stream(rerun::RecordingStreamBuilder::new("zcoach").recording_id(id))?;
    let logged = log(&rec);
    let flushed = rec
        .flush_blocking()
        .map_err(|e| anyhow::anyhow!("writing {}: {e}{}", path.display(), file.why_not()));
    drop(rec);
    match logged.and(flushed) {
        Ok(()) => file.commit(),
        Err(e) => {
            // Whatever went wrong (a full disk too), the half-written file goes.
            file.discard();
            Err(e)
        }
    }
}
