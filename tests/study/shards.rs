//! `zcoach study run --shard K/N`: the shards of a study are the whole study.

use super::*;
use std::path::Path;
use zcoach_system_tests::*;

/// Issue 24: shards of a study (`--shard K/N`) in one directory make the recordings a whole run
/// makes, byte for byte, and the report over them is the whole run's; a set with a shard
/// missing is refused naming it, and a shard given twice is refused.
#[test]
fn a_study_in_shards_is_the_whole_study_and_an_incomplete_set_is_refused() {
    let scratch = scratch("study-shards");
    let study = small_study(&scratch, "");
    // The same directory name: the session names (in the recordings) come from it. Its own
    // name: sessions are machine-wide, and the other study tests run at the same time.
    let name = format!("shards-{}", std::process::id());
    let whole = scratch.join("whole").join(&name);
    let sharded = scratch.join("sharded").join(&name);
    let run = |dir: &Path, shard: Option<&str>| {
        let mut args = vec![
            "study",
            "run",
            s(dir),
            "--participants",
            "3",
            "--jobs",
            "2",
            "--study",
            s(&study),
        ];
        if let Some(k) = shard {
            args.extend_from_slice(&["--shard", k]);
        }
        let o = zcoach(&args);
        assert!(o.status.success(), "{}", text(&o));
        o
    };
    run(&whole, None);
    let first = run(&sharded, Some("1/2"));
    assert!(
        text(&first).contains("2 run, 0 kept"),
        "P-01 and P-03: {}",
        text(&first)
    );
    // Only shard 1 of 2 so far: the report names what is missing and reads nothing.
    let o = zcoach(&["study", "report", s(&sharded)]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("shard 2/2 of this study missing"),
        "{}",
        text(&o)
    );
    run(&sharded, Some("2/2"));
    let mcaps = |dir: &Path| {
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
            .collect();
        v.sort();
        v
    };
    let (a, b) = (mcaps(&whole), mcaps(&sharded));
    assert_eq!(a.len(), 3);
    assert_eq!(
        a.iter().map(|p| p.file_name()).collect::<Vec<_>>(),
        b.iter().map(|p| p.file_name()).collect::<Vec<_>>()
    );
    for (x, y) in a.iter().zip(&b) {
        assert!(
            std::fs::read(x).unwrap() == std::fs::read(y).unwrap(),
            "{} differs from the whole run's",
            y.display()
        );
    }
    // The same report, but for where the files are.
    let without_paths = |mut r: serde_json::Value| {
        for c in r["skill_choices"].as_array_mut().unwrap() {
            c.as_object_mut().unwrap().remove("file");
        }
        r
    };
    assert_eq!(
        without_paths(report(&sharded)),
        without_paths(report(&whole)),
        "the same report"
    );
    // A copy of a shard's manifest elsewhere: shard 1/2 twice.
    let copy = scratch.join("copy");
    std::fs::create_dir_all(&copy).unwrap();
    std::fs::copy(
        sharded.join("shard-1-of-2.json"),
        copy.join("shard-1-of-2.json"),
    )
    .unwrap();
    let o = zcoach(&["study", "report", s(&sharded), s(&copy)]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("shard 1/2 given more than once"),
        "{}",
        text(&o)
    );
}
