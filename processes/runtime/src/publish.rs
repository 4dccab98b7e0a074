//! A finished file given its final name without ever replacing one: what the logger does at
//! the end of a session and `zcoach mcap recover` at the end of a repair.

use std::io::{Error, ErrorKind};
use std::path::Path;

/// Gives `temp` the name `output`, which must not exist: a hard link (refused by the kernel
/// if the name is taken, even by a file created a moment ago), then `temp` removed. On a file
/// system without hard links, a rename after checking that the name is free.
pub fn publish(temp: &Path, output: &Path) -> std::io::Result<()> {
    match std::fs::hard_link(temp, output) {
        Ok(()) => std::fs::remove_file(temp),
        Err(e) if e.kind() == ErrorKind::AlreadyExists => Err(e),
        Err(_) if output.symlink_metadata().is_ok() => Err(Error::new(
            ErrorKind::AlreadyExists,
            format!("{} exists", output.display()),
        )),
        Err(_) => std::fs::rename(temp, output),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_taken_name_is_never_replaced() {
        let dir = std::env::temp_dir().join(format!("zcoach-publish-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let (temp, out) = (dir.join("t"), dir.join("out.mcap"));
        std::fs::write(&temp, b"new").unwrap();
        std::fs::write(&out, b"old").unwrap();
        assert_eq!(
            publish(&temp, &out).unwrap_err().kind(),
            ErrorKind::AlreadyExists
        );
        assert_eq!(std::fs::read(&out).unwrap(), b"old");
        assert_eq!(std::fs::read(&temp).unwrap(), b"new");
        std::fs::remove_file(&out).unwrap();
        publish(&temp, &out).unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"new");
        assert!(!temp.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
