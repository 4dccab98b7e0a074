//! Helpers shared by the integration tests of zcoach-core.
#![allow(dead_code)]

use std::path::PathBuf;
use zcoach_core::track::Track;

/// `../shared` beside the repository (the study's reference data, never committed), or the
/// folder named by `ZCOACH_SHARED`.
pub fn shared_dir() -> PathBuf {
    match std::env::var_os("ZCOACH_SHARED") {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared"),
    }
}

pub fn thunderhill_text() -> String {
    let path = shared_dir().join("tracks/ThunderHill.xodr");
    std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "reference track {} is needed by this test: {e}",
            path.display()
        )
    })
}

pub fn thunderhill() -> Track {
    Track::from_xodr("ThunderHill.xodr", &thunderhill_text()).expect("Thunderhill loads")
}
