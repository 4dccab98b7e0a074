//! The way every multi-file command treats its files: one at a time under a progress bar; a
//! file that fails is reported (`error: FILE: what is wrong`) and the others go on; after the
//! command's output, the exit status says how many failed.

use anyhow::{Result, bail};
use std::path::{Path, PathBuf};

/// What became of a command's files.
pub struct Processed<T> {
    /// The results of the files that worked, in the order given.
    pub done: Vec<T>,
    failed: Vec<String>,
    total: usize,
}

/// Runs `each` over `files` (`message` labels the bar).
pub fn each_file<T>(
    files: &[PathBuf],
    message: &'static str,
    mut each: impl FnMut(&Path) -> Result<T>,
) -> Processed<T> {
    let bar = crate::progress::bar(files.len() as u64, message);
    let mut out = Processed {
        done: Vec::new(),
        failed: Vec::new(),
        total: files.len(),
    };
    for f in files {
        match each(f) {
            Ok(v) => out.done.push(v),
            Err(e) => {
                bar.suspend(|| eprintln!("error: {e:#}"));
                out.failed.push(f.display().to_string());
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    out
}

impl<T> Processed<T> {
    /// Whether no file worked.
    pub fn none_done(&self) -> bool {
        self.done.is_empty()
    }

    /// The command's exit: an error naming the failed files ("could not be `verb`").
    pub fn outcome(&self, verb: &str) -> Result<()> {
        if !self.failed.is_empty() {
            bail!(
                "{} of {} files could not be {verb}: {}",
                self.failed.len(),
                self.total,
                self.failed.join(", ")
            );
        }
        Ok(())
    }
}
