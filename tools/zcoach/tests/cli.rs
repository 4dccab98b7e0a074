//! The `zcoach` binary end to end: good runs print what they promise, bad input gives a clear
//! error and a non-zero exit.

use std::path::PathBuf;
use std::process::{Command, Output};
use zcoach_core::track::DEFAULT_TRACK_XODR;

fn zcoach(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_zcoach"))
        .args(args)
        .output()
        .expect("zcoach runs")
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("zcoach-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn track_info_json_reports_the_default_circuit() {
    let o = zcoach(&["track", "info", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let len = v["length_m"].as_f64().unwrap();
    assert!((3000.0..5000.0).contains(&len));
    assert_eq!(v["roads"].as_array().unwrap().len(), 3);
}

#[test]
fn drive_expert_json_completes_the_lap() {
    let o = zcoach(&["drive", "--driver", "expert", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["summary"]["completed"], true);
    assert_eq!(v["summary"]["lane_invasions"], 0);
    assert!(v["summary"]["lap_time"].as_f64().unwrap() < 110.0);
}

#[test]
fn drive_student_with_assistance_prints_a_table() {
    let o = zcoach(&[
        "drive",
        "--driver",
        "student",
        "--seed",
        "3",
        "--mode",
        "strong-sa",
        "--time-limit",
        "30",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("lane invasions") && out.contains("strong-sa") && out.contains("proficiency")
    );
}

#[test]
fn truncated_xodr_is_a_clear_error() {
    let cut = &DEFAULT_TRACK_XODR[..DEFAULT_TRACK_XODR.len() / 2];
    let path = scratch("truncated.xodr", cut);
    let o = zcoach(&["track", "info", "--track", path.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("truncated.xodr") && e.contains("not a well-formed XML document"),
        "{e}"
    );
}

#[test]
fn link_to_a_missing_road_is_a_clear_error() {
    let bad = DEFAULT_TRACK_XODR.replacen(
        r#"<successor elementType="road" elementId="1" contactPoint="end"/>"#,
        r#"<successor elementType="road" elementId="99" contactPoint="end"/>"#,
        1,
    );
    assert_ne!(bad, DEFAULT_TRACK_XODR);
    let path = scratch("missing-road.xodr", &bad);
    let o = zcoach(&["drive", "--track", path.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("road \"99\", which is not in the file") && e.contains("line "),
        "{e}"
    );
}

#[test]
fn unknown_geometry_is_a_clear_error() {
    let bad = DEFAULT_TRACK_XODR.replacen("<line/>", "<poly3 a=\"0\" b=\"0\" c=\"0\" d=\"0\"/>", 1);
    let path = scratch("poly3.xodr", &bad);
    let o = zcoach(&["track", "info", "--track", path.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("unknown geometry \"poly3\"") && e.contains("road \"0\""),
        "{e}"
    );
}

#[test]
fn missing_file_and_bad_mode_are_clear_errors() {
    let o = zcoach(&["track", "info", "--track", "/nonexistent/track.xodr"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cannot read track file /nonexistent/track.xodr"));
    let o = zcoach(&["drive", "--mode", "turbo"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("unknown mode \"turbo\""));
}

/// The committed sample recording.
const SAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../recordings/sample/P-05-sample.mcap"
);

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn mcap_info_describes_the_sample_recording() {
    let v = json(&zcoach(&["mcap", "info", "--json", SAMPLE]));
    assert_eq!(v["finalised"], true);
    let channels = v["channels"].as_array().unwrap();
    // The ten Z-COACH topics and the four derived viz/ channels for viewers.
    assert_eq!(channels.len(), 14);
    let count = |t: &str| {
        channels.iter().find(|c| c["topic"] == t).unwrap()["messages"]
            .as_u64()
            .unwrap()
    };
    assert!(count("coach/feedback") > 0, "the virtual coach spoke");
    // The simulated student's truth: one profile per run (five trials, practice resets).
    assert!(count("input/truth") >= 5);
    assert_eq!(count("sim/state"), count("sa/applied"));
    assert_eq!(count("viz/controls"), count("sa/applied"));
    assert_eq!(count("viz/position"), count("sim/state"));
    assert!(count("sim/state") > 1000);
    assert_eq!(v["metadata"]["session"]["participant"], "P-05");
    // Fixed-size text fields print as text, not as a list of byte values.
    let o = zcoach(&[
        "mcap",
        "cat",
        "--topic",
        "coach/command",
        "--limit",
        "1",
        SAMPLE,
    ]);
    let line: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(line["message"]["participant"], "P-05", "{line}");
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
    let o = zcoach(&["mcap", "info", manifest]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("not an MCAP file"));
}

#[test]
fn dtw_of_two_csv_trajectories_and_bad_rows() {
    let a = scratch("dtw-a.csv", "x,y\n0,0\n1,0\n2,0\n");
    let b = scratch("dtw-b.csv", "x,y\n0,1\n1,1\n2,1\n");
    let v = json(&zcoach(&[
        "dtw",
        "--json",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]));
    // symmetric2 along the diagonal: d + 2d + 2d with d = 1.
    assert_eq!(v["distance"], 5.0);
    assert_eq!(v["normalized"], 5.0 / 6.0);
    let bad = scratch("dtw-bad.csv", "x,y\n0,1\nfast,1\n");
    let o = zcoach(&["dtw", a.to_str().unwrap(), bad.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("line 3"), "{}", stderr(&o));
}

#[test]
fn welch_and_spectrum_on_csv_values_and_their_errors() {
    let a = scratch("welch-a.csv", "1\n2\n3\n4\n5\n");
    let b = scratch("welch-b.csv", "3\n4\n5\n6\n7\n");
    let v = json(&zcoach(&[
        "welch",
        "--json",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]));
    assert!((v["t"].as_f64().unwrap() + 2.0).abs() < 1e-12);
    assert_eq!(v["df"].as_f64().unwrap().round(), 8.0);
    let one = scratch("welch-one.csv", "3\n");
    let o = zcoach(&["welch", a.to_str().unwrap(), one.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("at least two values"));
    let o = zcoach(&["spectrum", "--dt", "0", a.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--dt"));
}

#[test]
fn metrics_of_the_sample_and_a_bad_file_beside_it() {
    let bad = scratch("corrupt.mcap", "not an MCAP file");
    let o = zcoach(&["metrics", "--json", bad.to_str().unwrap(), SAMPLE]);
    assert!(!o.status.success(), "a bad file makes the exit non-zero");
    assert!(stderr(&o).contains(bad.to_str().unwrap()), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let reports = v.as_array().unwrap();
    assert_eq!(reports.len(), 1, "the good file is still reported");
    let trials = reports[0]["trials"].as_array().unwrap();
    // Stages 1, 2, 3 and 5 (practice is not measured as a lap).
    let stages: Vec<u64> = trials
        .iter()
        .map(|t| t["stage"].as_u64().unwrap())
        .collect();
    assert_eq!(stages, [1, 2, 3, 5]);
    // One trial a stage: no consistency (a pairwise measure), not a perfect 0.
    assert!(
        reports[0]["consistency"].as_object().unwrap().is_empty(),
        "{}",
        reports[0]["consistency"]
    );
    let o = zcoach(&["metrics", SAMPLE]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("stage 1: n/a (one trial)"), "{text}");
    // Issue 21, item 16: the table counts trials from 1, as the session summary does.
    let first_row = text
        .lines()
        .find(|l| l.trim_start().starts_with(char::is_numeric))
        .unwrap_or_default();
    assert!(
        first_row.split_whitespace().take(2).eq(["1", "1"]),
        "trial 1 of stage 1 first: {text}"
    );
    assert!(
        !text
            .lines()
            .any(|l| l.split_whitespace().next() == Some("0")),
        "{text}"
    );
    for t in trials {
        assert!(t["expert_distance"].as_f64().unwrap() > 0.0);
        assert!(t["jerk"].as_f64().unwrap() > 0.0);
        assert!(t["progress"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn fft_of_the_sample_puts_strong_assistance_closest_to_the_expert() {
    let v = json(&zcoach(&["fft", "--json", SAMPLE]));
    let n = v["frequency"].as_array().unwrap().len();
    assert_eq!(n, 41, "0 to 2 Hz in 0.05 Hz steps");
    assert_eq!(v["expert"].as_array().unwrap().len(), n);
    let groups = v["groups"].as_array().unwrap();
    let rmse = |stage: u64| {
        groups.iter().find(|g| g["stage"] == stage).unwrap()["rmse_to_expert"]
            .as_f64()
            .unwrap()
    };
    // The sample's stage 2 is StrongSA: its steering is mostly the agent's.
    assert!(
        rmse(2) < rmse(1) / 3.0,
        "stage 2 {} vs stage 1 {}",
        rmse(2),
        rmse(1)
    );
    // The change from stage 1 to stage 5 per stage-4 condition: the sample's SkillSA, from
    // the same spectra as the groups.
    let changes = v["changes"].as_array().unwrap();
    assert_eq!(changes.len(), 1, "{changes:?}");
    let c = &changes[0];
    assert_eq!(c["practice"], "skill-sa");
    assert_eq!(c["rmse_stage1"].as_f64().unwrap(), rmse(1));
    assert_eq!(c["rmse_stage5"].as_f64().unwrap(), rmse(5));
    assert!((c["change"].as_f64().unwrap() - (rmse(5) - rmse(1))).abs() < 1e-15);
}

/// Bad recordings beside the sample: cut short, corrupt chunks, no sim/state channel, a
/// foreign schema on sim/state.
fn bad_recordings() -> Vec<(PathBuf, &'static str)> {
    let bytes = std::fs::read(SAMPLE).unwrap();
    let dir = std::env::temp_dir().join(format!("zcoach-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let truncated = dir.join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let mut flipped = bytes.clone();
    for i in (bytes.len() / 5..bytes.len() * 4 / 5).step_by(10_000) {
        flipped[i] ^= 0x5A;
    }
    let corrupt = dir.join("corrupt.mcap");
    std::fs::write(&corrupt, &flipped).unwrap();
    let write = |name: &str, topic: &str, schema: &str| {
        let path = dir.join(name);
        let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        let mut w = mcap::Writer::new(file).unwrap();
        let s = w.add_schema(schema, "ros2msg", b"uint64 tick").unwrap();
        let c = w.add_channel(s, topic, "cdr", &Default::default()).unwrap();
        let header = mcap::records::MessageHeader {
            channel_id: c,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        };
        w.write_to_known_channel(&header, &[0, 1, 0, 0, 7, 0, 0, 0, 0, 0, 0, 0])
            .unwrap();
        w.finish().unwrap();
        path
    };
    vec![
        (truncated, "truncated"),
        (corrupt, "corrupt"),
        (
            write("no-sim.mcap", "other/topic", "acme/msg/Tick"),
            "sim/state",
        ),
        (
            write("foreign.mcap", "sim/state", "acme/msg/Pose"),
            "acme/msg/Pose",
        ),
    ]
}

#[test]
fn every_analysis_reports_each_bad_recording_and_still_processes_the_good_one() {
    let bad = bad_recordings();
    let out = std::env::temp_dir().join(format!("zcoach-cli-bad-out-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let rrd = out.with_extension("rrd");
    let (out_s, rrd_s) = (out.to_str().unwrap(), rrd.to_str().unwrap());
    let commands: [&[&str]; 5] = [
        &["metrics", "--json"],
        &["fft", "--json"],
        &["mcap", "tables", "--json"],
        &["export", "parquet", "--json", "--out", out_s],
        &["rerun", "--save", rrd_s],
    ];
    for command in commands {
        let mut args: Vec<&str> = command.to_vec();
        args.extend(bad.iter().map(|(p, _)| p.to_str().unwrap()));
        args.push(SAMPLE);
        let o = zcoach(&args);
        let err = stderr(&o);
        assert!(
            !o.status.success(),
            "{command:?}: bad files make the exit non-zero"
        );
        for (path, problem) in &bad {
            let line = err
                .lines()
                .find(|l| l.contains(path.to_str().unwrap()) && !l.contains("could not"))
                .unwrap_or_else(|| panic!("{command:?}: {} not reported:\n{err}", path.display()));
            assert!(line.contains(problem), "{command:?}: {line}");
        }
        assert!(err.contains("4 of 5 files"), "{command:?}: {err}");
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.contains("P-05-sample") || command[0] == "fft" || command[0] == "rerun",
            "{command:?}: {stdout}"
        );
    }
    let fft: serde_json::Value =
        serde_json::from_slice(&zcoach(&["fft", "--json", SAMPLE]).stdout).unwrap();
    assert!(!fft["groups"].as_array().unwrap().is_empty());
    assert!(rrd.exists(), "the .rrd of the good file is written");
    let exported: Vec<_> = std::fs::read_dir(out.join("sim_state/participant=P-05"))
        .unwrap()
        .collect();
    assert!(!exported.is_empty(), "the good file is exported");
    assert!(
        !out.join("sim_state/participant=P-05/trial=0/truncated.parquet")
            .exists()
    );
}

#[test]
fn analyses_write_csv_with_the_json_values() {
    let rows = |args: &[&str]| -> Vec<Vec<String>> {
        let o = zcoach(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        String::from_utf8(o.stdout)
            .unwrap()
            .lines()
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let metrics = rows(&["metrics", "--csv", SAMPLE]);
    let report = json(&zcoach(&["metrics", "--json", SAMPLE]));
    let trials = report[0]["trials"].as_array().unwrap();
    assert_eq!(metrics.len(), 1 + trials.len());
    let col = |name: &str| metrics[0].iter().position(|c| c == name).unwrap();
    for (row, t) in metrics[1..].iter().zip(trials) {
        assert_eq!(row[col("stage")], t["stage"].to_string());
        // (serde_json's reader is not exact to the last bit; the CSV holds the shortest exact form.)
        let jerk = row[col("jerk")].parse::<f64>().unwrap();
        assert!((jerk - t["jerk"].as_f64().unwrap()).abs() <= 1e-12 * jerk.abs());
        assert_eq!(row[col("participant")], "P-05");
    }
    let fft = rows(&["fft", "--csv", SAMPLE]);
    let spectra = json(&zcoach(&["fft", "--json", SAMPLE]));
    let groups = spectra["groups"].as_array().unwrap();
    let grid = spectra["frequency"].as_array().unwrap().len();
    assert_eq!(
        fft.len(),
        1 + groups.len() * grid,
        "long form: a row per group and frequency"
    );
    assert_eq!(fft[0][3], "frequency");
    let study = rows(&["study", "report", "--csv", SAMPLE]);
    assert_eq!(study[0][0], "metric");
    let metrics_tested: Vec<&str> = study[1..].iter().map(|r| r[0].as_str()).collect();
    assert!(metrics_tested.contains(&"expert distance") && metrics_tested.contains(&"jerk"));
    let both = zcoach(&["metrics", "--csv", "--json", SAMPLE]);
    assert!(!both.status.success() && stderr(&both).contains("cannot be used with"));
}

#[test]
fn rerun_save_never_overwrites_a_file() {
    let dir = std::env::temp_dir().join(format!("zcoach-cli-rrd-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let taken = dir.join("taken.rrd");
    std::fs::write(&taken, b"mine").unwrap();
    let o = zcoach(&["rerun", SAMPLE, "--save", taken.to_str().unwrap()]);
    assert!(!o.status.success(), "an existing .rrd was written over");
    assert!(
        stderr(&o).contains("refusing to overwrite"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(&taken).unwrap(), b"mine");
    // A leftover .partial of an interrupted run is not written over either.
    let fresh = dir.join("fresh.rrd");
    std::fs::write(dir.join("fresh.rrd.partial"), b"left").unwrap();
    let o = zcoach(&["rerun", SAMPLE, "--save", fresh.to_str().unwrap()]);
    assert!(!o.status.success());
    assert_eq!(
        std::fs::read(dir.join("fresh.rrd.partial")).unwrap(),
        b"left"
    );
    std::fs::remove_file(dir.join("fresh.rrd.partial")).unwrap();
    let o = zcoach(&["rerun", SAMPLE, "--save", fresh.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fresh.exists() && !dir.join("fresh.rrd.partial").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn population_calibrate_drives_each_participant_alone_and_with_one_channel_assisted() {
    let v = json(&zcoach(&[
        "population",
        "calibrate",
        "--participants",
        "3",
        "--jobs",
        "2",
        "--json",
    ]));
    let s = &v["summary"];
    assert_eq!(s["baseline"]["participants"], 3);
    assert_eq!(s["agent_on"].as_array().unwrap().len(), 3);
    let shares: f64 = s["weakest_share"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .sum();
    assert!((shares - 1.0).abs() < 1e-12, "{s}");
    // In participant order whatever thread drove them, each the study's own profile.
    let ids: Vec<&str> = v["participants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[0].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["P-01", "P-02", "P-03"]);
    let shown = json(&zcoach(&[
        "student",
        "show",
        "--participant",
        "P-02",
        "--json",
    ]));
    assert_eq!(v["participants"][1][1]["profile"], shown["profile"]);
    assert!(s["expert_lap_time"].as_f64().unwrap() > 90.0);
}

/// Issue 21, item 9: a participant id that is a path is refused, as the process set does.
#[test]
fn student_show_refuses_a_participant_id_that_is_a_path() {
    for bad in ["../x", "a/b", ""] {
        let o = zcoach(&["student", "show", "--participant", bad]);
        assert_eq!(o.status.code(), Some(1), "{bad:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("--participant"), "{}", stderr(&o));
    }
    let o = zcoach(&["student", "show", "--participant", "P-07"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Issue 21, item 16: `zcoach up --help` names `zcoach up`, the command the user typed.
#[test]
fn up_help_names_the_command_the_user_typed() {
    let o = zcoach(&["up", "--help"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(text.contains("Usage: zcoach up"), "{text}");
    assert!(!text.contains("zcoach-supervisor"), "{text}");
}

/// `zcoach questionnaire` with `input` on standard input.
fn questionnaire(recording: &std::path::Path, input: &str) -> Output {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_zcoach"))
        .arg("questionnaire")
        .arg(recording)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn the_questionnaire_is_asked_kept_answer_by_answer_resumed_and_never_overwritten() {
    let sample = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../recordings/sample/P-05-sample.mcap");
    let dir = std::env::temp_dir().join(format!("zcoach-questionnaire-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rec = dir.join("P-05-sample.mcap");
    std::fs::copy(&sample, &rec).unwrap();
    let answers = dir.join("P-05-sample.answers.json");
    let _ = std::fs::remove_file(&answers);
    // Interrupted after five items, one typed wrong first: what was answered is kept.
    let o = questionnaire(&rec, "P-05\nmaybe\nyes\nno\nno\n6\n");
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("5 of 14 answered") && err.contains("again"),
        "{err}"
    );
    let shown = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        shown.contains("(answer yes or no)"),
        "a wrong answer is asked again: {shown}"
    );
    let kept: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&answers).unwrap()).unwrap();
    assert_eq!(kept["answers"].as_object().unwrap().len(), 5);
    assert_eq!(kept["answers"]["licence"], true);
    assert_eq!(kept["participant"], "P-05");
    assert_eq!(kept["complete"], false);
    // The rest, from where it stopped.
    let rest = "3\nthe car steered with me\n4\n2\n5\n4\nbraking runs\nbrake earlier\nnone\n";
    let o = questionnaire(&rec, rest);
    assert!(o.status.success(), "{}", stderr(&o));
    let done: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&answers).unwrap()).unwrap();
    assert_eq!(done["answers"].as_object().unwrap().len(), 14);
    assert_eq!(done["complete"], true);
    assert_eq!(done["answers"]["assistance_helpful"], 4.0);
    assert_eq!(done["answers"]["learned"], "brake earlier");
    // Answered: never again over it; and a file changed by hand is refused by its digest.
    let o = questionnaire(&rec, "x\n");
    assert!(
        !o.status.success() && stderr(&o).contains("answered already"),
        "{}",
        stderr(&o)
    );
    let before = std::fs::read_to_string(&answers).unwrap();
    std::fs::write(&answers, before.replace("brake earlier", "brake later")).unwrap();
    let o = questionnaire(&rec, "x\n");
    assert!(
        stderr(&o).contains("digest does not match"),
        "{}",
        stderr(&o)
    );
}
