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
    let run = |dir: &Path, shard: Option<&str>| match shard {
        Some(k) => run_study(dir, &study, 3, &["--shard", k]),
        None => run_study(dir, &study, 3, &[]),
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
    // The whole run's directory beside its shards': the same recordings twice, refused.
    let o = zcoach(&["study", "report", s(&whole), s(&sharded)]);
    assert!(!o.status.success());
    assert!(text(&o).contains("counted twice"), "{}", text(&o));
    // Another study (another seed) in a directory of the same name: recordings of the same
    // names but other bytes, reported together (review: the file names alone refused it).
    let other = scratch.join("other").join(&name);
    run_study(&other, &study, 3, &["--seed", "11"]);
    let o = zcoach(&["study", "report", "--json", s(&whole), s(&other)]);
    assert!(o.status.success(), "{}", text(&o));
}

/// Issue 24 (review): a whole run and a shard run of one directory exclude each other (each
/// would run participants the other runs), while shards run together.
#[test]
fn a_whole_run_and_a_shard_run_of_one_directory_exclude_each_other() {
    let scratch = scratch("study-exclude");
    let study = small_study(&scratch, "");
    let dir = scratch.join(format!("exclude-{}", std::process::id()));
    let args = |shard: Option<&str>| {
        let mut a = vec![
            "study".to_string(),
            "run".into(),
            s(&dir).into(),
            "--participants".into(),
            "4".into(),
            "--jobs".into(),
            "1".into(),
            "--study".into(),
            s(&study).into(),
        ];
        if let Some(k) = shard {
            a.extend(["--shard".to_string(), k.to_string()]);
        }
        a
    };
    let spawn = |a: Vec<String>| {
        std::process::Command::new(bin("zcoach"))
            .args(a)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let running = |i: usize| {
        std::fs::read_dir(&dir).is_ok_and(|d| {
            d.filter_map(|e| e.ok()).any(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.starts_with(&format!("P-0{i}-")) && n.ends_with(".partial")
            })
        })
    };
    let wait_for = |i: usize, child: &mut std::process::Child| {
        let started = std::time::Instant::now();
        while !running(i) {
            assert!(started.elapsed().as_secs() < 60, "P-0{i} never started");
            assert!(
                child.try_wait().unwrap().is_none(),
                "the runner ended early"
            );
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    };
    // A shard runs: a second shard may run beside it, a whole run may not.
    let mut shard = spawn(args(Some("1/2")));
    wait_for(1, &mut shard);
    let whole: Vec<String> = args(None);
    let o = zcoach(&whole.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("is being run already (shards of it"),
        "{}",
        text(&o)
    );
    let other: Vec<String> = args(Some("2/2"));
    let o = zcoach(&other.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        o.status.success(),
        "a second shard beside the first: {}",
        text(&o)
    );
    assert!(shard.wait().unwrap().success());
    // A whole run (resuming: nothing left to run, so start it on a fresh directory) holds it
    // alone: a shard is refused naming its pid.
    std::fs::remove_dir_all(&dir).unwrap();
    let mut whole_run = spawn(args(None));
    wait_for(1, &mut whole_run);
    let one: Vec<String> = args(Some("1/2"));
    let o = zcoach(&one.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains(&format!("zcoach study run, pid {}", whole_run.id())),
        "{}",
        text(&o)
    );
    assert!(whole_run.wait().unwrap().success());
}
