//! `zcoach corners` on recordings of the real process set: expert laps (the first is the
//! reference itself: every delta 0, and the sections sum to every lap's delta), the sample's
//! unfinished trials (the corners driven), CSV beside JSON, and the bad inputs: a trial that is
//! not there, recordings of two circuits, `--track` naming another circuit, a track where the
//! expert cannot finish a lap (no reference).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;
use zcoach_system_tests::{Up, bin, scratch, short_study, unique_session};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn zcoach(args: &[&str]) -> Output {
    Command::new(bin("zcoach"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .expect("zcoach runs")
}

fn ok(args: &[&str]) -> String {
    let o = zcoach(args);
    assert!(
        o.status.success(),
        "zcoach {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn failure(args: &[&str]) -> String {
    let o = zcoach(args);
    assert!(!o.status.success(), "zcoach {args:?} should fail");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn session(out: &Path, participant: &str, extra: &[&str]) -> PathBuf {
    let mut up = Up::start(out, &unique_session(participant), participant, extra).unwrap();
    let status = up.wait(Duration::from_secs(300)).unwrap();
    assert!(status.success(), "{participant}: {:?}", up.lines());
    up.recording()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn expert_laps_sum_to_their_deltas_and_the_reference_loses_nothing() {
    let dir = scratch("corners-expert");
    let study = format!("{ROOT}/config/studies/expert-laps.toml");
    let rec = session(&dir, "EXPERT", &["--input", "expert", "--study", &study]);
    let report: serde_json::Value =
        serde_json::from_str(&ok(&["corners", s(&rec), "--json"])).unwrap();
    let file = &report[0];
    assert_eq!(file["corners"]["corners"].as_array().unwrap().len(), 8);
    let trials = file["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 5);
    for (k, t) in trials.iter().enumerate() {
        assert_eq!(t["completed"], true, "trial {k}");
        let delta = t["lap_delta"].as_f64().unwrap();
        let sum = t["sum_of_sections"].as_f64().unwrap();
        assert!((sum - delta).abs() < 1e-6, "trial {k}: {sum} vs {delta}");
        assert_eq!(t["corners"].as_array().unwrap().len(), 8);
    }
    // Trial 1 is demonstration 0 of the study's seed: the reference lap itself.
    let first = &trials[0];
    assert_eq!(first["lap_delta"].as_f64(), Some(0.0));
    for sec in first["sections"].as_array().unwrap() {
        assert_eq!(sec["time_lost"].as_f64(), Some(0.0), "{sec}");
    }
    // The CSV has a row per trial and corner, with the JSON's numbers.
    let csv = ok(&["corners", s(&rec), "--csv", "--trial", "2"]);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 8, "{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let lost = header.iter().position(|h| *h == "time_lost_s").unwrap();
    let from_csv: f64 = lines[1..]
        .iter()
        .map(|l| l.split(',').nth(lost).unwrap().parse::<f64>().unwrap())
        .sum();
    let from_json: f64 = trials[1]["corners"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["driver"]["time"].as_f64().unwrap() - c["expert"]["time"].as_f64().unwrap())
        .sum();
    assert!((from_csv - from_json).abs() < 1e-9);
    // The table: every trial, the sum check, the corners named.
    let table = ok(&["corners", s(&rec)]);
    assert!(
        table.contains("trial 5 (stage 1, baseline): lap") && table.contains("T8"),
        "{table}"
    );
    assert!(table.contains("lap delta +0.00 s (gap 0.0e0 s)"), "{table}");
}

#[test]
fn unfinished_trials_are_compared_on_the_corners_driven() {
    let table = ok(&["corners", "recordings/sample/P-05-sample.mcap"]);
    assert!(
        table.contains(
            "trial 1 (stage 1, baseline): not finished: 748 m of 3681 m, 0 of 8 corners driven"
        ) && table.contains("no corner driven to its end (T1 ends at 810 m)"),
        "{table}"
    );
    assert!(
        table.contains("trial 2 (stage 2, strong-sa): not finished") && table.contains("T1   left"),
        "{table}"
    );
    let json: serde_json::Value = serde_json::from_str(&ok(&[
        "corners",
        "recordings/sample/P-05-sample.mcap",
        "--json",
        "--trial",
        "2",
    ]))
    .unwrap();
    let t = &json[0]["trials"][0];
    assert_eq!(t["lap_delta"], serde_json::Value::Null);
    assert_eq!(t["corners"].as_array().unwrap().len(), 1);
}

#[test]
fn bad_input_is_refused_naming_what() {
    let sample = "recordings/sample/P-05-sample.mcap";
    let e = failure(&["corners", sample, "--trial", "9"]);
    assert!(
        e.contains("P-05-sample.mcap: no trial 9 (the recording has trials 1 to 5)"),
        "{e}"
    );
    let e = failure(&["corners", sample, "--trial", "0"]);
    assert!(e.contains("--trial counts from 1"), "{e}");
    let e = failure(&[
        "corners",
        sample,
        "--track",
        "../shared/tracks/ThunderHill.xodr",
    ]);
    assert!(
        e.contains("recorded on embedded Z-Park, not on ../shared/tracks/ThunderHill.xodr"),
        "{e}"
    );

    let dir = scratch("corners-bad");
    let study = short_study(&dir, 5.0, 5.0, "skill-sa");
    let thunderhill = format!("{ROOT}/../shared/tracks/ThunderHill.xodr");
    let th = session(
        &dir,
        "P-01",
        &["--study", s(&study), "--track", &thunderhill],
    );
    let e = failure(&["corners", sample, s(&th)]);
    assert!(
        e.contains("recorded on ThunderHill") && e.contains("the others on Z-Park"),
        "{e}"
    );

    // A 25 km ring: the expert's reference lap cannot finish in the demonstrations' time.
    let ring = dir.join("ring.xodr");
    std::fs::write(&ring, ring_xodr(4000.0)).unwrap();
    let rec = session(&dir, "P-02", &["--study", s(&study), "--track", s(&ring)]);
    let e = failure(&["corners", s(&rec)]);
    assert!(
        e.contains("no expert reference on Ring") && e.contains("did not finish"),
        "{e}"
    );
}

/// One road, one arc, closed on itself, with Z-Park's lanes.
fn ring_xodr(radius: f64) -> String {
    let zpark = std::fs::read_to_string(format!("{ROOT}/core/tracks/zpark.xodr")).unwrap();
    let lanes = &zpark[zpark.find("<lanes>").unwrap()..zpark.find("</lanes>").unwrap() + 8];
    let length = 2.0 * std::f64::consts::PI * radius;
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<OpenDRIVE>
    <header revMajor="1" revMinor="4" name="Ring" version="1" vendor="test"/>
    <road name="ring" length="{length}" id="0" junction="-1">
        <link>
            <predecessor elementType="road" elementId="0" contactPoint="end"/>
            <successor elementType="road" elementId="0" contactPoint="start"/>
        </link>
        <planView>
            <geometry s="0" x="0" y="0" hdg="0" length="{length}"><arc curvature="{}"/></geometry>
        </planView>
        {lanes}
    </road>
</OpenDRIVE>
"#,
        1.0 / radius
    )
}

/// Issue 22, item 6: after a corner where the student lost time doing something a coach can
/// measure, the coach says so on `coach/feedback`, naming the corner (category 7, a corner
/// debrief), beside the passenger-seat phrases, which `zcoach feedback` still clusters alone.
#[test]
fn the_coach_speaks_about_the_corner_just_driven() {
    let dir = scratch("corners-coach");
    let study = short_study(&dir, 60.0, 10.0, "skill-sa");
    let rec = session(&dir, "P-03", &["--study", s(&study)]);
    let recording = zcoach_recording::Recording::read(&rec).unwrap();
    let debriefs: Vec<String> = recording
        .feedback
        .iter()
        .filter(|f| f.category == 7)
        .map(|f| zcoach_schemas::text::unpack(&f.text))
        .collect();
    assert!(
        !debriefs.is_empty(),
        "no corner debrief in {:?}",
        recording.feedback.len()
    );
    for d in &debriefs {
        let named = d
            .strip_prefix('T')
            .and_then(|r| r.split_once(": "))
            .is_some_and(|(n, _)| n.parse::<u32>().is_ok());
        assert!(named && d.ends_with(" s"), "{d}");
    }
    assert!(
        recording.feedback.iter().any(|f| f.category < 7),
        "the passenger seat still speaks"
    );
}
