//! `zcoach study power`: repeated studies, and the same cut into shards and merged.

use super::*;
use zcoach_system_tests::*;

#[test]
fn study_power_repeats_studies_reproducibly_and_refuses_bad_arguments() {
    let scratch = scratch("study-power");
    let study = small_study(&scratch, "");
    let args = [
        "study",
        "power",
        "--studies",
        "2",
        "--sizes",
        "3,4",
        "--models",
        "none,practice",
        "--study",
        s(&study),
        "--json",
    ];
    let o = zcoach(&args);
    assert!(o.status.success(), "{}", text(&o));
    let out: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = out["power"].as_array().unwrap();
    // Two models by two sizes, each over the two studies, every Table II metric counted.
    assert_eq!(rows.len(), 4, "{rows:?}");
    for r in rows {
        assert_eq!(r["studies"], 2);
        assert_eq!(r["per_study"].as_array().unwrap().len(), 2);
        assert_eq!(r["significant"].as_object().unwrap().len(), 7, "{r}");
        for (metric, k) in r["significant"].as_object().unwrap() {
            assert!(k.as_u64().unwrap() <= r["tested"][metric].as_u64().unwrap());
        }
    }
    // Nobody learns under `none`: there is no best skill to agree with.
    assert_eq!(rows[0]["model"], "none");
    assert_eq!(rows[0]["skill_n"], 0);
    assert!(rows[2]["skill_n"].as_u64().unwrap() > 0, "{}", rows[2]);
    // The larger size contains the smaller: N = 4 differs from N = 3 by one participant.
    assert_ne!(rows[0]["per_study"], rows[1]["per_study"]);
    // Seeded: the same command gives the same bytes; another seed another population.
    assert_eq!(zcoach(&args).stdout, o.stdout);
    let mut other = args.to_vec();
    other.extend(["--seed", "9"]);
    assert_ne!(zcoach(&other).stdout, o.stdout);
    // The text table names every model and size.
    let t = zcoach(&args[..args.len() - 1]);
    let out = text(&t);
    assert!(t.status.success(), "{out}");
    assert!(
        out.contains("Repeated studies: 2 per learning model"),
        "{out}"
    );
    for row in [
        "none         3",
        "none         4",
        "practice     3",
        "practice     4",
    ] {
        assert!(out.contains(row), "no row {row:?}: {out}");
    }
    // Issue 21, item 16: a size too small for any test says n/a, not "0 % (0) t0".
    let tiny = zcoach(&[
        "study",
        "power",
        "--studies",
        "1",
        "--sizes",
        "2",
        "--models",
        "none",
        "--study",
        s(&study),
    ]);
    let out = text(&tiny);
    assert!(tiny.status.success(), "{out}");
    assert!(out.contains("n/a") && !out.contains("t0"), "{out}");
    for bad in [
        vec!["--models", "osmosis"],
        vec!["--sizes", "1"],
        vec!["--studies", "0"],
    ] {
        let mut a = vec!["study", "power", "--study", s(&study)];
        a.extend(bad.iter().copied());
        let o = zcoach(&a);
        assert!(!o.status.success(), "{bad:?} accepted");
        assert!(text(&o).contains(bad[0]), "{bad:?}: {}", text(&o));
    }
}

/// Issue 24: a power study cut into shards (`--shard K/N --out DIR`) and merged
/// (`--merge DIR...`) prints byte for byte what one run prints; the merge refuses a shard
/// missing (named), a shard given twice, shards of another power study, and reads no
/// half-written file.
#[test]
fn a_power_study_in_shards_merges_into_the_one_machine_run() {
    let scratch = scratch("power-shards");
    let study = small_study(&scratch, "");
    let base = [
        "study",
        "power",
        "--studies",
        "2",
        "--sizes",
        "3",
        "--models",
        "proximal",
        "--study",
        s(&study),
    ];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        zcoach(&a)
    };
    let whole = with(&["--json"]);
    assert!(whole.status.success(), "{}", text(&whole));
    let dir = |k: usize| scratch.join(format!("shard-{k}"));
    for k in 1..=3 {
        let o = with(&["--shard", &format!("{k}/3"), "--out", s(&dir(k))]);
        assert!(o.status.success(), "{}", text(&o));
        // Six participants in all, two each.
        assert!(
            text(&o).contains("shard 2/3: 2 participants") || k != 2,
            "{}",
            text(&o)
        );
    }
    let merge = |dirs: &[std::path::PathBuf], json: bool| {
        let mut a = vec!["study", "power", "--merge"];
        a.extend(dirs.iter().map(|d| s(d)));
        if json {
            a.push("--json");
        }
        zcoach(&a)
    };
    let all = [dir(1), dir(2), dir(3)];
    let merged = merge(&all, true);
    assert!(merged.status.success(), "{}", text(&merged));
    assert_eq!(
        String::from_utf8_lossy(&merged.stdout),
        String::from_utf8_lossy(&whole.stdout)
    );
    // The text table too.
    let plain = with(&[]);
    assert_eq!(merge(&all, false).stdout, plain.stdout);
    // A shard missing is named.
    let o = merge(&[dir(1), dir(3)], false);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("shard 2/3 of this study missing"),
        "{}",
        text(&o)
    );
    // A shard twice.
    let copy = scratch.join("copy");
    std::fs::create_dir_all(&copy).unwrap();
    let file = "power-shard-2-of-3.parquet";
    std::fs::copy(dir(2).join(file), copy.join(file)).unwrap();
    let o = merge(&[dir(1), dir(2), dir(3), copy.clone()], false);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("shard 2/3 given more than once"),
        "{}",
        text(&o)
    );
    // Another power study's shard (another seed) in place of shard 2.
    let other = scratch.join("other");
    let o = with(&["--seed", "9", "--shard", "2/3", "--out", s(&other)]);
    assert!(o.status.success(), "{}", text(&o));
    let o = merge(&[dir(1), other, dir(3)], false);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("shards of different studies") && text(&o).contains("seeds"),
        "{}",
        text(&o)
    );
    // A half-written file (a shard killed while writing) is not read as a shard.
    std::fs::write(dir(2).join("power-shard-2-of-3.parquet.partial"), b"PAR1").unwrap();
    let again = merge(&all, true);
    assert_eq!(again.stdout, whole.stdout, "{}", text(&again));
    // A directory with no shards, and --shard without --out, are refused.
    let o = merge(&[copy.join("none")], false);
    assert!(!o.status.success());
    let o = with(&["--shard", "1/3"]);
    assert!(
        !o.status.success() && text(&o).contains("--out"),
        "{}",
        text(&o)
    );
}
