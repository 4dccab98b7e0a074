//! Writing an .rrd file the way every output of zcoach is written: never over an existing
//! file, under a `.partial` name until the stream is flushed, then linked to its name.

use anyhow::{Context, Result, bail};
use std::path::Path;

/// Logs `log` into a new .rrd at `path` (recording id `id`).
pub fn save(
    path: &Path,
    id: &str,
    log: impl FnOnce(&rerun::RecordingStream) -> Result<()>,
) -> Result<()> {
    let partial = crate::output::partial_name(path);
    for f in [path, partial.as_path()] {
        if f.exists() {
            bail!(
                "{} exists already: refusing to overwrite it (remove it, or write to another name)",
                f.display()
            );
        }
    }
    let rec = rerun::RecordingStreamBuilder::new("zcoach")
        .recording_id(id)
        .save(&partial)
        .with_context(|| format!("cannot write {}", partial.display()))?;
    let logged = log(&rec);
    rec.flush_blocking().context("flushing the rerun stream")?;
    drop(rec);
    if let Err(e) = logged {
        let _ = std::fs::remove_file(&partial);
        return Err(e);
    }
    // A link, not a rename: it fails rather than replace a file made meanwhile.
    std::fs::hard_link(&partial, path)
        .with_context(|| format!("cannot link {} to {}", partial.display(), path.display()))?;
    std::fs::remove_file(&partial)
        .with_context(|| format!("cannot remove {}", partial.display()))?;
    Ok(())
}
