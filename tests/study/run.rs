//! A study run, resumed, refused, and its report.

use super::*;
use std::path::Path;
use zcoach_system_tests::*;

#[test]
fn a_small_study_runs_resumes_and_its_report_follows_the_recordings() {
    let scratch = scratch("study");
    let study = small_study(&scratch, "");
    let dir = scratch.join("run");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "study",
            "run",
            s(&dir),
            "--participants",
            "4",
            "--jobs",
            "2",
            "--study",
            s(&study),
        ];
        args.extend_from_slice(extra);
        zcoach(&args)
    };
    let o = run(&[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("4 run, 0 kept"), "{}", text(&o));
    let files: Vec<_> = (1..=4)
        .map(|i| {
            let f = std::fs::read_dir(&dir)
                .unwrap()
                .map(|e| e.unwrap().path())
                .find(|p| {
                    let n = p.file_name().unwrap().to_string_lossy().into_owned();
                    n.starts_with(&format!("P-0{i}-")) && n.ends_with(".mcap")
                })
                .unwrap_or_else(|| panic!("no recording of P-0{i}"));
            let rec = Recording::read(&f).unwrap();
            assert!(rec.truths.len() >= 5, "P-0{i}: a hidden profile per run");
            f
        })
        .collect();
    let before = report(&dir);
    // The printed skill-choice table: every row's columns where the header's are (a long
    // chooser name once overran its column and shifted its row), no trailing blanks.
    let o = zcoach(&["study", "report", s(&dir)]);
    assert!(o.status.success(), "{}", text(&o));
    let printed = String::from_utf8_lossy(&o.stdout).into_owned();
    let mut lines = printed.lines().skip_while(|l| !l.starts_with("chosen by"));
    let header = lines.next().expect("the skill-choice table");
    let column = header.find("= the model's").unwrap();
    let rows: Vec<&str> = lines.take_while(|l| !l.trim().is_empty()).collect();
    assert!(
        rows.iter()
            .any(|r| r.starts_with("eq. 3 by channel offline")),
        "{printed}"
    );
    for row in rows.iter().chain([&header]) {
        assert_eq!(row.trim_end(), *row, "trailing blanks: {row:?}");
    }
    for row in &rows {
        // The first share, "k/n = ...", begins where its header does.
        let eq = row.find(" = ").expect("a share");
        let share = row[..eq].rfind(' ').map_or(0, |i| i + 1);
        assert_eq!(share, column, "a shifted row: {row:?}\n{header:?}");
    }
    // `--rrd`: the report as a rerun recording (CI renders its views); never over a file.
    let rrd = scratch.join("report.rrd");
    let o = zcoach(&["study", "report", s(&dir), "--rrd", s(&rrd)]);
    assert!(o.status.success(), "{}", text(&o));
    let written = std::fs::read(&rrd).unwrap();
    assert!(written.len() > 1000, "{} bytes", written.len());
    let o = zcoach(&["study", "report", s(&dir), "--rrd", s(&rrd)]);
    assert!(!o.status.success() && text(&o).contains("refusing to overwrite"));
    assert_eq!(
        std::fs::read(&rrd).unwrap(),
        written,
        "the first file is kept"
    );
    // `study power` runs the same participants in one process: one study of these four is
    // the table the report computed from the process set's recordings, value for value.
    let o = zcoach(&[
        "study",
        "power",
        "--studies",
        "1",
        "--sizes",
        "4",
        "--models",
        "proximal",
        "--study",
        s(&study),
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let power: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let in_process = power["power"][0]["per_study"][0].as_array().unwrap();
    let table = before["table"].as_array().unwrap();
    assert_eq!(in_process.len(), table.len(), "{power}");
    for (p, t) in in_process.iter().zip(table) {
        assert_eq!(p["metric"], t["metric"]);
        assert_eq!(p["self_practice"], t["a"]["mean"], "{}", t["metric"]);
        assert_eq!(p["zcoach"], t["b"]["mean"], "{}", t["metric"]);
        assert_eq!(p["p_bonferroni"], t["p_bonferroni"], "{}", t["metric"]);
    }
    assert!(
        table.iter().any(|t| t["a"]["mean"].is_number()),
        "the comparison compared values: {before}"
    );
    // The baseline table by arm: the students' truth at the first trial and the stage-1
    // measures, every participant in one arm or the other.
    let baseline = before["baseline"].as_array().unwrap();
    let measures: Vec<&str> = baseline
        .iter()
        .map(|r| r["measure"].as_str().unwrap())
        .collect();
    for m in [
        "steering proficiency",
        "temperament",
        "stage-1 success rate",
    ] {
        assert!(measures.contains(&m), "{m}: {measures:?}");
    }
    for r in baseline
        .iter()
        .filter(|r| r["measure"] != "stage-1 lap time")
    {
        let n = r["a"]["n"].as_u64().unwrap() + r["b"]["n"].as_u64().unwrap();
        assert_eq!(n, 4, "{r}");
        if let (Some(a), Some(b), Some(d)) = (
            r["a"]["mean"].as_f64(),
            r["b"]["mean"].as_f64(),
            r["difference"].as_f64(),
        ) {
            assert!((d - (b - a)).abs() < 1e-12, "{r}");
        }
    }
    // The paper's Table II beside ours, from the data file, every metric compared.
    let paper = before["paper"].as_array().unwrap();
    assert_eq!(paper.len(), 7, "{before}");
    let lap = paper.iter().find(|r| r["metric"] == "lap time").unwrap();
    assert_eq!(lap["paper_zcoach"], -29.0);
    // Learning curves: every participant in every measured stage (1, 2, 3, 5) once.
    let curves = before["learning_curves"].as_array().unwrap();
    let counted: u64 = curves
        .iter()
        .map(|c| c["participants"].as_u64().unwrap())
        .sum();
    assert_eq!(counted, 4 * 4, "{curves:?}");
    // Jerk has a value in every trial (40 s trials finish no lap): ours is compared.
    let jerk = paper.iter().find(|r| r["metric"] == "jerk").unwrap();
    assert!(jerk["same_direction"].is_boolean(), "{jerk}");

    // Run again: everything is kept. A corrupt recording and an interrupted session are
    // named, moved aside (not deleted) and run again.
    let o = run(&[]);
    assert!(text(&o).contains("0 run, 4 kept"), "{}", text(&o));
    let whole = std::fs::read(&files[1]).unwrap();
    std::fs::write(&files[1], &whole[..whole.len() / 2]).unwrap();
    let partial = format!("{}.partial", files[2].display());
    std::fs::rename(&files[2], &partial).unwrap();
    let o = run(&[]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("2 run, 2 kept"), "{out}");
    assert!(
        out.contains(&format!("{} was not usable", files[1].display())),
        "{out}"
    );
    assert!(out.contains("was left by an interrupted session"), "{out}");
    let rejected = dir.join("rejected");
    assert_eq!(
        std::fs::read(rejected.join(files[1].file_name().unwrap()))
            .unwrap()
            .len(),
        whole.len() / 2,
        "the corrupt file is kept as it was"
    );
    assert!(
        rejected
            .join(Path::new(&partial).file_name().unwrap())
            .exists()
    );
    // The same seeds: the rerun participants recorded the same bytes, the report is the same.
    assert_eq!(std::fs::read(&files[1]).unwrap(), whole);
    assert_eq!(report(&dir), before);

    // The report is computed from the recordings: another participant's session in place of
    // one changes it.
    let other = scratch.join("other");
    let o = zcoach(&[
        "study",
        "run",
        s(&other),
        "--participants",
        "1",
        "--study",
        s(&study),
        "--seed",
        "11",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let replacement = std::fs::read_dir(&other)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .unwrap();
    std::fs::copy(&replacement, &files[0]).unwrap();
    assert_ne!(report(&dir), before, "the report follows the recordings");

    // A resumed run cannot change the study under its recordings.
    let o = run(&["--seed", "4"]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("holds a study with other settings"),
        "{}",
        text(&o)
    );
}

#[test]
fn an_unknown_learning_model_or_a_bad_parameter_is_refused_before_anything_starts() {
    let scratch = scratch("study-bad");
    for (extra, expect) in [
        ("\n[learning]\nmodel = \"osmosis\"\n", "osmosis"),
        (
            "\n[learning]\nmodel = \"proximal\"\nrate = -1.0\n",
            "learning.rate",
        ),
        ("\n[learning]\nmodel = \"none\"\nrate = 0.1\n", "rate"),
    ] {
        let study = small_study(&scratch, extra);
        let dir = scratch.join("never");
        let o = zcoach(&["study", "run", s(&dir), "--study", s(&study)]);
        assert!(!o.status.success(), "{extra}: accepted");
        assert!(text(&o).contains(expect), "{extra}: {}", text(&o));
        assert!(!dir.exists(), "{extra}: something was started");
        // The process set refuses it too.
        let o = zcoach(&[
            "up",
            "--participant",
            "P-01",
            "--study",
            s(&study),
            "--out",
            s(&dir),
        ]);
        assert!(
            !o.status.success() && text(&o).contains(expect),
            "{}",
            text(&o)
        );
    }
}

#[test]
fn the_demo_runs_a_small_study_and_reports_it() {
    let dir = scratch("demo").join("demo");
    let o = zcoach(&["demo", "--dir", s(&dir), "--participants", "2"]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("2 run, 0 kept"), "{out}");
    assert!(out.contains("Table II: change from Baseline"), "{out}");
    assert!(
        out.contains("The paper's Table II beside this study"),
        "{out}"
    );
    let recordings = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "mcap")
        })
        .count();
    assert_eq!(recordings, 2);
    // Issue 21, item 16: the last lines name a file that exists, not FILE.
    let named = out
        .lines()
        .find_map(|l| l.strip_prefix("Their session in rerun: zcoach rerun "))
        .and_then(|l| l.strip_suffix(" --spawn"))
        .unwrap_or_else(|| panic!("no rerun line: {out}"));
    assert!(Path::new(named).is_file(), "{named}: {out}");
}

/// The session names of a study folder's participants (as `zcoach study run` makes them).
fn study_session(dir: &Path, i: usize) -> String {
    let name = std::fs::canonicalize(dir).unwrap();
    format!("{}-{i:02}", name.file_name().unwrap().to_string_lossy())
}

fn alive(pid: i32) -> bool {
    nix::sys::signal::kill(nix::unistd::Pid::from_raw(pid), None).is_ok()
}

/// Issue 21, items 1 and 2: a second runner of a folder is refused naming the first, whose
/// files it leaves alone; the first one's sessions end with it when it is killed (SIGKILL);
/// a resume started at once waits for them and finishes the study.
#[test]
fn one_runner_per_study_folder_and_its_sessions_end_with_it() {
    let scratch = scratch("study-lock");
    let study = scratch.join("long.toml");
    std::fs::write(
        &study,
        "seed = 5\ntime_limit = 240.0\npractice_duration = 60.0\n\n[trials]\nbaseline = 1\n\
         assisted = 1\nunassisted = 1\npractice = 1\nevaluation = 1\n",
    )
    .unwrap();
    let dir = scratch.join("runs");
    let args = [
        "study",
        "run",
        s(&dir),
        "--participants",
        "2",
        "--jobs",
        "2",
        "--study",
        s(&study),
    ];
    let mut first = Command::new(bin("zcoach"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let partial = |i| {
        dir.join(format!("P-0{i}-{}.mcap.partial", study_session(&dir, i)))
            .exists()
    };
    // Killed mid-study, not mid-start: each session is running (a set stopped while its
    // processes are still opening their topics can leave a topic half made: see the README).
    let running = |i| {
        std::fs::read_to_string(
            dir.join("logs")
                .join(format!("{}.supervisor.log", study_session(&dir, i))),
        )
        .is_ok_and(|t| t.contains(" running ("))
    };
    let started = std::time::Instant::now();
    while !(dir.exists() && partial(1) && partial(2) && running(1) && running(2)) {
        assert!(started.elapsed().as_secs() < 60, "no session started");
        assert!(
            first.try_wait().unwrap().is_none(),
            "the runner ended early"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let second = zcoach(&args);
    assert_eq!(second.status.code(), Some(1), "{}", text(&second));
    assert!(
        text(&second).contains("is being run already")
            && text(&second).contains(&first.id().to_string()),
        "{}",
        text(&second)
    );
    assert!(
        partial(1) && partial(2),
        "the second runner moved a live file"
    );
    assert!(!dir.join("rejected").exists());
    // The first runner's supervisors, by the session locks they hold.
    let supervisors: Vec<i32> = (1..=2)
        .map(|i| {
            zcoach_runtime::session::running(&study_session(&dir, i))
                .unwrap()
                .expect("a running session")
                .parse()
                .unwrap()
        })
        .collect();
    first.kill().unwrap();
    first.wait().unwrap();
    let resume = Command::new(bin("zcoach"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let killed = std::time::Instant::now();
    while supervisors.iter().any(|&p| alive(p)) {
        assert!(
            killed.elapsed().as_secs() < 30,
            "the killed runner's supervisors run on: {supervisors:?}"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let resumed = resume.wait_with_output().unwrap();
    assert!(resumed.status.success(), "{}", text(&resumed));
    assert!(
        text(&resumed).contains("2 run, 0 kept"),
        "{}",
        text(&resumed)
    );
    for i in 1..=2 {
        let f = dir.join(format!("P-0{i}-{}.mcap", study_session(&dir, i)));
        Recording::read(&f).unwrap_or_else(|e| panic!("{}: {e:#}", f.display()));
    }
}

/// Issue 21, item 9: with stderr not a terminal, each failed participant's reason is printed,
/// with its supervisor's last words.
#[test]
fn a_failed_participant_says_why_without_a_terminal() {
    let scratch = scratch("study-why");
    let study = small_study(&scratch, "");
    let dir = scratch.join("runs");
    std::fs::create_dir_all(dir.join("logs")).unwrap();
    // The supervisor's log folder is taken by a file: it fails before it starts anything.
    std::fs::write(dir.join("logs").join(study_session(&dir, 1)), b"in the way").unwrap();
    let o = zcoach(&[
        "study",
        "run",
        s(&dir),
        "--participants",
        "1",
        "--study",
        s(&study),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let why = text(&o);
    assert!(
        why.contains("P-01: the session failed") && why.contains("cannot create"),
        "{why}"
    );
}
