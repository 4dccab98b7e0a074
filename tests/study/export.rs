//! `zcoach export parquet --study`: a study's corpus for SQL (issue 24).

use super::*;
use zcoach_system_tests::*;

/// Every participant gets its trials, stages and participants rows (and its corners); an
/// export into a corpus that has them already is refused and leaves it as it was; a study
/// with a shard missing is refused as `study report` refuses it.
#[test]
fn a_study_exports_as_a_corpus_and_an_existing_corpus_is_left_alone() {
    let scratch = scratch("study-export");
    let study = small_study(&scratch, "");
    let dir = scratch.join(format!("export-{}", std::process::id()));
    run_study(&dir, &study, 3, &[]);
    let corpus = scratch.join("corpus");
    let export = || {
        zcoach(&[
            "export",
            "parquet",
            "--study",
            s(&dir),
            "--out",
            s(&corpus),
            "--json",
        ])
    };
    let o = export();
    assert!(o.status.success(), "{}", text(&o));
    let out: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let files: Vec<String> = out
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r["files"].as_array().unwrap().iter())
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    // One trial per stage in this study: no stage has a consistency (two trials or more), so
    // no `stages` rows (CI's check_study_sql.py exports a study that has them).
    assert!(!files.iter().any(|f| f.contains("/stages/")), "{files:?}");
    // Corners rows for every participant who drove a corner to its end (`zcoach corners`
    // says who did: a slow student may finish none in 40 s), and for one at least.
    let mut cornered = 0;
    for i in 1..=3 {
        let id = format!("P-{i:02}");
        let recording = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| {
                let name = p.file_name().unwrap().to_string_lossy();
                name.starts_with(&format!("{id}-")) && name.ends_with(".mcap")
            })
            .unwrap();
        let o = zcoach(&["corners", "--json", s(&recording)]);
        assert!(o.status.success(), "{}", text(&o));
        let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let drove = report[0]["trials"]
            .as_array()
            .unwrap()
            .iter()
            .any(|t| !t["corners"].as_array().unwrap().is_empty());
        cornered += usize::from(drove);
        let mut datasets = vec!["participants", "trials"];
        if drove {
            datasets.push("corners");
        }
        for dataset in datasets {
            let part = format!("{dataset}/participant={id}/");
            assert!(
                files.iter().any(|f| f.contains(&part)),
                "no {part} in {files:?}"
            );
        }
    }
    assert!(cornered > 0, "nobody drove a corner: {files:?}");
    // No topic datasets: the corpus is the study's, not the recordings'.
    assert!(!corpus.join("sim_state").exists() && !corpus.join("ticks").exists());
    let before: Vec<_> = files.iter().map(|f| std::fs::read(f).unwrap()).collect();
    let again = export();
    assert!(!again.status.success());
    assert!(text(&again).contains("exists already"), "{}", text(&again));
    let after: Vec<_> = files.iter().map(|f| std::fs::read(f).unwrap()).collect();
    assert_eq!(before, after, "the existing corpus changed");
    // Shard 2/2 of a study in shards, without shard 1/2: refused, naming it.
    let sharded = scratch.join(format!("export-shards-{}", std::process::id()));
    let o = zcoach(&[
        "study",
        "run",
        s(&sharded),
        "--participants",
        "2",
        "--study",
        s(&study),
        "--shard",
        "2/2",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = zcoach(&[
        "export",
        "parquet",
        "--study",
        s(&sharded),
        "--out",
        s(&scratch.join("c2")),
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("shard 1/2"), "{}", text(&o));
}
