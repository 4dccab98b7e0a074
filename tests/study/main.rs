//! `zcoach study run`, `study report` and `study power` through the real processes: a small
//! study of simulated participants, the report recomputed from the recordings, resuming after a
//! corrupt recording and an interrupted session, bad learning models refused before anything
//! starts, and studies and power studies cut into shards (issue 24).

mod export;
mod power;
mod run;
mod shards;

use std::path::Path;
use std::process::{Command, Output};
use zcoach_system_tests::*;

pub fn zcoach(args: &[&str]) -> Output {
    Command::new(bin("zcoach"))
        .args(args)
        .output()
        .expect("zcoach runs")
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Four participants through every stage, short trials; the default (proximal) learning.
pub fn small_study(dir: &Path, extra: &str) -> std::path::PathBuf {
    let p = dir.join("small.toml");
    std::fs::write(
        &p,
        format!(
            "seed = 3\ntime_limit = 40.0\npractice_duration = 30.0\n\n[trials]\nbaseline = 1\n\
             assisted = 1\nunassisted = 1\npractice = 1\nevaluation = 1\n{extra}"
        ),
    )
    .unwrap();
    p
}

/// `zcoach study run DIR --participants N --jobs 2 --study STUDY` and `extra`, which must
/// succeed.
pub fn run_study(dir: &Path, study: &Path, participants: usize, extra: &[&str]) -> Output {
    let n = participants.to_string();
    let mut args = vec![
        "study",
        "run",
        s(dir),
        "--participants",
        &n,
        "--jobs",
        "2",
        "--study",
        s(study),
    ];
    args.extend_from_slice(extra);
    let o = zcoach(&args);
    assert!(o.status.success(), "{}", text(&o));
    o
}

pub fn report(dir: &Path) -> serde_json::Value {
    let o = zcoach(&["study", "report", "--json", s(dir)]);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}
