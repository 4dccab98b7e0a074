//! Skill discovery end to end on the default track, through the real process set and the CLI:
//! five expert laps recorded by `zcoach up --input expert`, a student session whose virtual
//! coach speaks on `coach/feedback`, the feedback clustered, CompILE trained on the laps with
//! the language term to the plateau, and the skills file read back. Most segment boundaries
//! must fall near a change of braking or curvature (far more than random boundaries would).
//! Then the bad inputs: a skills or feedback file from another track, an empty feedback file, a
//! recording whose brake is NaN at one tick, a file that is not a recording.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;
use zcoach_core::protocol::SkillsFile;
use zcoach_system_tests::{Up, bin, scratch, short_study, unique_session};

fn zcoach(args: &[&str]) -> Output {
    Command::new(bin("zcoach"))
        .args(args)
        .output()
        .expect("zcoach runs")
}

fn ok_json(args: &[&str]) -> serde_json::Value {
    let o = zcoach(args);
    assert!(
        o.status.success(),
        "zcoach {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON report")
}

fn failure(args: &[&str]) -> String {
    let o = zcoach(args);
    assert!(!o.status.success(), "zcoach {args:?} should fail");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A copy of a JSON file learnt on the track named `name`, said to be from "Elsewhere".
fn from_elsewhere(file: &Path, name: &str, copy: &Path) -> PathBuf {
    let text = std::fs::read_to_string(file).unwrap();
    std::fs::write(
        copy,
        text.replace(&format!("\"name\": \"{name}\""), "\"name\": \"Elsewhere\""),
    )
    .unwrap();
    copy.to_path_buf()
}

fn session(out: &Path, participant: &str, extra: &[&str]) -> PathBuf {
    let mut up = Up::start(out, &unique_session(participant), participant, extra).unwrap();
    let status = up.wait(Duration::from_secs(300)).unwrap();
    assert!(status.success(), "{participant}: {:?}", up.lines());
    up.recording()
}

/// A copy of the recording `src` whose `nth` sa/applied message brakes with NaN (what a broken
/// logger or a hand-edited file could hold); schemas, channels, metadata and attachments kept.
fn with_nan_brake(src: &Path, dst: &Path, nth: usize) -> u64 {
    use mcap::records::Record;
    use zcoach_recording::copy::copy_record;
    use zcoach_schemas::{cdr, sa::AppliedCommand, topics};
    let bytes = std::fs::read(src).unwrap();
    let mut w =
        mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(dst).unwrap())).unwrap();
    let mut applied_channel = None;
    let (mut seen, mut tick) = (0, None);
    for record in mcap::read::ChunkFlattener::new(&bytes).unwrap() {
        match record.unwrap() {
            Record::Channel(c) if c.topic == topics::SA_APPLIED => {
                applied_channel = Some(c.id);
                copy_record(&mut w, Record::Channel(c)).unwrap();
            }
            Record::Message { header, data } if Some(header.channel_id) == applied_channel => {
                let mut data = data.into_owned();
                if seen == nth {
                    let mut a: AppliedCommand = cdr::decode(&data).unwrap();
                    a.brake = f64::NAN;
                    tick = Some(a.tick);
                    data = cdr::encode(&a);
                }
                seen += 1;
                w.write_to_known_channel(&header, &data).unwrap();
            }
            Record::DataEnd(_) => break,
            other => {
                copy_record(&mut w, other).unwrap();
            }
        }
    }
    w.finish().unwrap();
    tick.expect("the recording has that many sa/applied messages")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn skills_are_learnt_from_expert_laps_with_feedback_and_line_up_with_the_track() {
    let dir = scratch("skills");
    let expert_study = dir.join("expert.toml");
    std::fs::write(
        &expert_study,
        "seed = 1\n[trials]\nbaseline = 5\nassisted = 0\nunassisted = 0\npractice = 0\nevaluation = 0\n",
    )
    .unwrap();
    let expert = session(
        &dir,
        "EXPERT",
        &["--study", s(&expert_study), "--input", "expert"],
    );
    let student_study = short_study(&dir, 120.0, 60.0, "skill-sa");
    let student = session(&dir, "P-01", &["--study", s(&student_study)]);

    // The expert's laps carry no hidden profile, and `zcoach student show` says so; the
    // simulated student's session carries one per trial.
    let shown = std::process::Command::new(bin("zcoach"))
        .args(["student", "show", s(&expert), s(&student)])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&shown.stdout);
    assert!(
        shown.status.success(),
        "{}",
        String::from_utf8_lossy(&shown.stderr)
    );
    assert!(
        text.contains("no hidden profile recorded: the input was expert"),
        "{text}"
    );
    assert!(
        text.contains("P-01") && text.contains("learning model proximal"),
        "{text}"
    );

    let feedback = dir.join("feedback.json");
    let f = ok_json(&[
        "feedback",
        "cluster",
        s(&student),
        "--out",
        s(&feedback),
        "--json",
    ]);
    assert!(f["utterances"].as_u64().unwrap() >= 10, "{f}");
    assert!(f["agreement"]["purity_seen"].as_f64().unwrap() > 0.5, "{f}");

    let skills = dir.join("skills.json");
    let r = ok_json(&[
        "segments",
        "train",
        "--expert",
        s(&expert),
        "--feedback",
        s(&feedback),
        "--out",
        s(&skills),
        "--json",
    ]);
    assert_eq!(r["laps"], 5);
    assert_eq!(r["language"], true);
    assert_eq!(r["plateau"], true, "trained to the plateau: {r}");
    let near = r["boundaries_near_changes"].as_f64().unwrap();
    let random = r["random_near_changes"].as_f64().unwrap();
    assert!(
        near >= 0.6 && near > random + 0.15,
        "boundaries near braking or curvature changes: {near} (random {random})"
    );
    assert!(r["compression_ratio"].as_f64().unwrap() >= 1.0);
    assert!(r["reconstruction_mse"].as_f64().unwrap() < 1.0);

    // The skills file: every lap's segments, the skills' clusters, the zpd segmentation.
    let file = SkillsFile::parse("skills.json", &std::fs::read_to_string(&skills).unwrap())
        .expect("a valid skills file");
    assert_eq!(file.laps.len(), 5);
    assert_eq!(file.latents.len(), 8);
    assert!(file.latents.iter().all(|z| z.cluster.is_some()));
    assert!(file.segments.len() >= 3 && file.track.is_some());
    let model = dir.join("skills.json.model.json");
    assert!(model.exists());
    let show = zcoach(&["segments", "show", s(&skills)]);
    assert!(show.status.success());
    assert!(String::from_utf8_lossy(&show.stdout).contains("zpd segments"));
    // zpd runs on it for the student.
    let z = ok_json(&["zpd", "--skills", s(&skills), s(&student), "--json"]);
    assert!(z.to_string().contains("ranking"), "{z}");

    // The with/without comparison on the same seeds (short runs: the table's shape, the pairing).
    let c = ok_json(&[
        "segments",
        "compare",
        "--expert",
        s(&expert),
        "--feedback",
        s(&feedback),
        "--seeds",
        "1,2",
        "--max-iterations",
        "40",
        "--json",
    ]);
    let runs = c["runs"].as_array().unwrap();
    let of = |seed: u64, language: bool| {
        runs.iter()
            .find(|r| r["seed"] == seed && r["language"] == language)
            .unwrap_or_else(|| panic!("no run for seed {seed}, language {language}: {c}"))
    };
    assert_eq!(runs.len(), 4, "{c}");
    let diff = |name: &str| {
        [1, 2]
            .map(|seed| {
                of(seed, true)[name].as_f64().unwrap() - of(seed, false)[name].as_f64().unwrap()
            })
            .iter()
            .sum::<f64>()
            / 2.0
    };
    for name in ["reconstruction_mse", "compression_ratio"] {
        let reported = c["paired"][name]["mean_difference"].as_f64().unwrap();
        assert!((reported - diff(name)).abs() < 1e-12, "{name}: {c}");
    }

    // A skills file from another track is refused by zpd, rerun and up.
    let name = file.track.as_ref().unwrap().name.clone();
    let elsewhere = from_elsewhere(&skills, &name, &dir.join("elsewhere.json"));
    let e = failure(&["zpd", "--skills", s(&elsewhere), s(&student)]);
    assert!(e.contains("learnt on Elsewhere"), "{e}");
    let rrd = dir.join("x.rrd");
    let e = failure(&[
        "rerun",
        s(&student),
        "--skills",
        s(&elsewhere),
        "--save",
        s(&rrd),
    ]);
    assert!(e.contains("learnt on Elsewhere"), "{e}");
    assert!(!rrd.exists(), "no .rrd left behind");
    let e = failure(&[
        "up",
        "--participant",
        "P-02",
        "--out",
        s(&dir),
        "--skills",
        s(&elsewhere),
    ]);
    assert!(e.contains("learnt on Elsewhere"), "{e}");

    // Feedback from another track, an empty feedback file, a file that is not a recording:
    // refused, and nothing written.
    let fb_elsewhere = from_elsewhere(&feedback, &name, &dir.join("fb-elsewhere.json"));
    let empty = dir.join("empty.json");
    std::fs::write(&empty, "").unwrap();
    let out2 = dir.join("skills2.json");
    let nan = dir.join("nan.mcap");
    let nan_tick = with_nan_brake(&expert, &nan, 3000);
    let nan_error = format!("brake is not finite at tick {nan_tick}");
    for (expert_file, feedback_file, expected) in [
        (&nan, &feedback, nan_error.as_str()),
        (&expert, &fb_elsewhere, "given on Elsewhere"),
        (&expert, &empty, "empty file"),
        (&feedback, &feedback, "not an MCAP file"),
    ] {
        let e = failure(&[
            "segments",
            "train",
            "--expert",
            s(expert_file),
            "--feedback",
            s(feedback_file),
            "--out",
            s(&out2),
        ]);
        assert!(e.contains(expected), "{e}");
        assert!(!out2.exists(), "nothing written on bad input");
    }
}
