//! The way every multi-file command treats its files: one at a time under a progress bar; a
//! file that fails is reported (`error: FILE: what is wrong`) and the others go on; after the
//! command's output, the exit status says how many failed. A command given one file ends with
//! that file's error alone (one line, not the error and a count of one).

use anyhow::{Result, bail};
use std::path::{Path, PathBuf};

/// What became of a command's files.
pub struct Processed<T> {
    /// The results of the files that worked, in the order given.
    pub done: Vec<T>,
    failed: Vec<String>,
    total: usize,
    /// The error of the only file, when there is one.
    only_error: Option<String>,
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
        only_error: None,
    };
    for f in files {
        match each(f) {
            Ok(v) => out.done.push(v),
            Err(e) => {
                let name = f.display().to_string();
                let text = one_line(&e);
                // Every line names its file (an error about a file it writes may not).
                let text = if text.contains(&name) {
                    text
                } else {
                    format!("{name}: {text}")
                };
                if files.len() == 1 {
                    out.only_error = Some(text);
                } else {
                    bar.suspend(|| eprintln!("error: {text}"));
                }
                out.failed.push(name);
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
        if let Some(only) = &self.only_error {
            bail!("{only}");
        }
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

/// An error and its causes on one line, a cause left out when the text before already ends
/// with it (a library error that repeats its source: "...: No space left on device: No space
/// left on device").
pub fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.ends_with(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out.replace('\n', " / ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cause_the_text_already_ends_with_is_said_once() {
        let io = std::io::Error::other("No space left on device");
        let e = anyhow::Error::new(io)
            .context("External: No space left on device")
            .context("writing x.parquet");
        assert_eq!(
            one_line(&e),
            "writing x.parquet: External: No space left on device"
        );
    }
}
