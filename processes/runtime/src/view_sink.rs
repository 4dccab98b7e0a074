//! Where a live view goes (`--view`, `--experimenter-view`), parsed once.
//!
//! The supervisor checks a sink before the session starts and the viewer process opens it;
//! both read it here, so a value that can never work (`foo.txt`, `rerun+http://`, a port that
//! is not a number, a file that exists already) is refused in one line before anything runs,
//! instead of the viewer failing once the session is under way.

use anyhow::{Result, bail};
use std::path::{Path, PathBuf};

/// The sink a `--view` names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ViewSink {
    /// A rerun viewer started from the `rerun` on the PATH.
    Spawn,
    /// A viewer already running, by its gRPC proxy URL.
    Connect(String),
    /// An `.rrd` recording written as the session runs.
    File(PathBuf),
}

impl ViewSink {
    /// Reads `view` as given by `flag` (named in the error).
    pub fn parse(flag: &str, view: &str) -> Result<Self> {
        if view == "spawn" {
            return Ok(Self::Spawn);
        }
        for scheme in ["rerun+http://", "rerun+https://"] {
            if let Some(rest) = view.strip_prefix(scheme) {
                check_authority(flag, view, rest)?;
                return Ok(Self::Connect(view.to_string()));
            }
        }
        if view.ends_with(".rrd") && view.len() > ".rrd".len() {
            return Ok(Self::File(PathBuf::from(view)));
        }
        bail!("{flag} {view:?}: give spawn, a rerun+http://HOST:PORT/proxy URL or a FILE.rrd")
    }

    /// What must hold before a session starts: a file sink's folder exists and the file does
    /// not (a viewer never overwrites a recording).
    pub fn check_before_start(&self, flag: &str) -> Result<()> {
        if let Self::File(path) = self {
            if path.exists() {
                bail!(
                    "{flag} {}: the file exists already (a live view never overwrites one)",
                    path.display()
                );
            }
            let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
            if let Some(dir) = parent.filter(|d| !Path::is_dir(d)) {
                bail!("{flag} {}: no folder {}", path.display(), dir.display());
            }
        }
        Ok(())
    }
}

/// `HOST[:PORT][/PATH]` with a host of URL characters and a port of 1 to 65535.
fn check_authority(flag: &str, view: &str, rest: &str) -> Result<()> {
    let authority = rest.split('/').next().unwrap_or("");
    let (host, port) = match authority.rsplit_once(':') {
        Some((h, p)) if !h.ends_with(']') || h.starts_with('[') => (h, Some(p)),
        _ => (authority, None),
    };
    let host_ok = !host.is_empty()
        && host
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-._[]:".contains(&b));
    if !host_ok {
        bail!("{flag} {view:?}: the URL has no host (rerun+http://HOST:PORT/proxy)");
    }
    if let Some(port) = port {
        match port.parse::<u16>() {
            Ok(p) if p > 0 => {}
            _ => bail!("{flag} {view:?}: the port {port:?} is not 1 to 65535"),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_forms_are_read() {
        assert_eq!(ViewSink::parse("--view", "spawn").unwrap(), ViewSink::Spawn);
        assert_eq!(
            ViewSink::parse("--view", "rerun+http://127.0.0.1:9876/proxy").unwrap(),
            ViewSink::Connect("rerun+http://127.0.0.1:9876/proxy".into())
        );
        assert!(ViewSink::parse("--view", "rerun+https://lab-pc/proxy").is_ok());
        assert!(ViewSink::parse("--view", "rerun+http://[::1]:9876/proxy").is_ok());
        assert_eq!(
            ViewSink::parse("--view", "out/a.rrd").unwrap(),
            ViewSink::File("out/a.rrd".into())
        );
    }

    #[test]
    fn values_that_can_never_work_are_refused_naming_the_flag() {
        for bad in [
            "foo.txt",
            "",
            ".rrd",
            "rerun+http://",
            "rerun+http:///proxy",
            "rerun+http://host:notaport/proxy",
            "rerun+http://host:0/proxy",
            "rerun+http://host:70000/proxy",
            "rerun+http://ho st:9876/proxy",
            "http://host:9876/proxy",
        ] {
            let e = ViewSink::parse("--experimenter-view", bad)
                .err()
                .unwrap_or_else(|| panic!("{bad:?} accepted"))
                .to_string();
            assert!(e.starts_with("--experimenter-view"), "{e}");
        }
    }

    #[test]
    fn a_file_sink_must_be_new_and_its_folder_exist() {
        let dir = std::env::temp_dir().join(format!("view-sink-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let taken = dir.join("taken.rrd");
        std::fs::write(&taken, b"x").unwrap();
        let e = ViewSink::File(taken).check_before_start("--view");
        assert!(e.unwrap_err().to_string().contains("exists already"));
        let lost = ViewSink::File(dir.join("nowhere/a.rrd")).check_before_start("--view");
        assert!(lost.unwrap_err().to_string().contains("no folder"));
        ViewSink::File(dir.join("new.rrd"))
            .check_before_start("--view")
            .unwrap();
        ViewSink::File("bare.rrd".into())
            .check_before_start("--view")
            .unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
