//! A study with people, end to end: three participants, each a scripted person at a terminal,
//! drive the shortened protocol in real time (a gate before each trial, Enter to start), and
//! answer the post-study questionnaire when their session ends; a blinded review set is made
//! for a human coach, whose filled rankings sheet `study report` reads back beside the
//! answers: the paper's Fig. 4 (the choosers' first skill against the coach's) and Fig. 5
//! right (the assistance and the practice rated, the paired t-test).

use std::process::Command;
use std::time::Duration;
use zcoach_system_tests::pty::*;
use zcoach_system_tests::*;

/// One participant's session: Enter at every gate, the throttle held a little in each trial,
/// then the questionnaire with these ratings (assistance helpful, challenge; practice
/// helpful, challenge).
fn drive_and_answer(dir: &std::path::Path, study: &std::path::Path, who: &str, rated: [u8; 4]) {
    let mut pty = PtySession::start_in(dir, study, who, "people", true, &[]);
    pty.wait_for("running", 1);
    for n in 1..=5 {
        pty.open_gate(n);
        hold(&mut pty, 'A', Duration::from_millis(800));
        pty.wait_for("Lane invasions:", n);
    }
    pty.wait_for("(14 questions)", 1);
    let [ah, ac, ph, pc] = rated.map(|r| r.to_string());
    let answers = [
        who,
        "yes",
        "no",
        "no",
        "3",
        "1",
        "it steered with me",
        &ah,
        &ac,
        &ph,
        &pc,
        "braking runs",
        "look further ahead",
        "none",
    ];
    for (k, a) in answers.iter().enumerate() {
        pty.wait_for(&format!("{}. ", k + 1), 1);
        pty.send(format!("{a}\r").as_bytes());
    }
    let (status, shown, _, rec) = pty.end();
    assert_eq!(status.code(), Some(0), "{shown}");
    assert!(shown.contains("thank you: the answers are in"), "{shown}");
    assert!(rec.truths.is_empty(), "a person has no truth");
}

/// `zcoach ARGS` expected to fail: what it said.
fn zcoach_output(args: &[&str]) -> String {
    let out = Command::new(bin("zcoach")).args(args).output().unwrap();
    assert!(!out.status.success(), "zcoach {args:?} succeeded");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn zcoach(args: &[&str]) -> String {
    let out = Command::new(bin("zcoach")).args(args).output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "zcoach {args:?}: {text}");
    text
}

#[test]
fn three_people_a_review_and_the_report_of_figures_4_and_5() {
    let dir = scratch("people");
    let study_dir = dir.join("study");
    std::fs::create_dir_all(&study_dir).unwrap();
    // Trials of 3 s, coached practice (so the live coach chooses a skill).
    let study = short_study(&dir, 3.0, 3.0, "skill-sa");
    for (who, rated) in [
        ("P-01", [4, 2, 5, 3]),
        ("P-02", [3, 3, 5, 4]),
        ("P-03", [5, 1, 4, 4]),
    ] {
        drive_and_answer(&study_dir, &study, who, rated);
    }
    let _ = std::fs::remove_dir_all(study_dir.join("logs"));
    // The review set: codes, a sheet, the key apart.
    let review = dir.join("review");
    let d = |p: &std::path::Path| p.display().to_string();
    let said = zcoach(&["study", "review", &d(&study_dir), "--out", &d(&review)]);
    assert!(said.contains("3 recordings"), "{said}");
    let key_file = dir.join("review.key.csv");
    let key = std::fs::read_to_string(&key_file).unwrap();
    assert_eq!(key.lines().count(), 4, "{key}");
    for code in ["R01", "R02", "R03"] {
        assert!(review.join(format!("{code}.rrd")).exists());
    }
    assert!(
        std::fs::read_dir(&review).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains("key")),
        "the key is not in the set"
    );
    // The coach's rankings: brake first for everyone.
    let sheet = std::fs::read_to_string(review.join("rankings.csv")).unwrap();
    let filled: String = sheet
        .lines()
        .map(|l| {
            if l.starts_with("code") {
                format!("{l}\n")
            } else {
                format!("{},brake,steer,throttle\n", &l[..3])
            }
        })
        .collect();
    let filled_path = dir.join("filled.csv");
    std::fs::write(&filled_path, filled).unwrap();
    let report = zcoach(&[
        "study",
        "report",
        &d(&study_dir),
        "--rankings",
        &d(&filled_path),
        "--key",
        &d(&key_file),
    ]);
    // Fig. 4: three ranked, each chooser over them.
    assert!(
        report.contains("against a human coach's first skill (Fig. 4")
            && report.contains("3 participants ranked"),
        "{report}"
    );
    let live: usize = report
        .lines()
        .filter(|l| l.starts_with("coach live ("))
        .map(|l| {
            l.split_whitespace()
                .nth(3)
                .unwrap()
                .parse::<usize>()
                .unwrap()
        })
        .sum();
    assert_eq!(live, 3, "the live coach chose for all three: {report}");
    assert!(report.contains("eq. 3 by channel offline"), "{report}");
    assert!(
        !report.contains("the truth's weakest channel"),
        "people have no truth: {report}"
    );
    // Fig. 5: helpfulness 4, 3, 5 against 5, 5, 4: differences -1, -2, 1, mean -2/3,
    // sd 1.528, t(2) = -0.756; challenge 2, 3, 1 against 3, 4, 4: -1, -1, -3, t(2) = -2.500.
    assert!(
        report.contains("3 of 3 participants answered, 3 rated both"),
        "{report}"
    );
    let row = |group: &str, question: &str| {
        report
            .lines()
            .find(|l| l.trim_start().starts_with(group) && l.contains(question))
            .unwrap_or_else(|| panic!("no {group} {question} row: {report}"))
            .to_string()
    };
    let helpful = row("stage 4: skill-sa", "helpful");
    assert!(helpful.contains("t(2) = -0.76"), "{helpful}");
    assert!(helpful.contains("4.00 ["), "{helpful}");
    let challenge = row("stage 4: skill-sa", "challenge");
    assert!(challenge.contains("t(2) = -2.50"), "{challenge}");
    assert!(
        report.contains("P-02 learned: look further ahead"),
        "{report}"
    );
    assert!(
        report.contains("the coach's norms in 3 sessions: simulated novices"),
        "{report}"
    );
    // The lab's own norms from its three people, and a session whose coach reads them.
    let norms = dir.join("norms.json");
    let said = zcoach(&["study", "norms", &d(&study_dir), "--out", &d(&norms)]);
    assert!(said.contains("3 people of"), "{said}");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&norms).unwrap()).unwrap();
    assert_eq!(file["sessions"].as_array().unwrap().len(), 3);
    assert_eq!(file["assisted"].as_array().unwrap().len(), 3);
    let again = zcoach_output(&["study", "norms", &d(&study_dir), "--out", &d(&norms)]);
    assert!(
        again.contains("exists already"),
        "never overwritten: {again}"
    );
    let coached = dir.join("coached");
    let session = unique_session("normed");
    let up = zcoach(&[
        "up",
        "--study",
        &d(&study),
        "--participant",
        "P-04",
        "--session",
        &session,
        "--out",
        &d(&coached),
        "--norms",
        &d(&norms),
    ]);
    assert!(up.contains("the coach's norms: 3 people of"), "{up}");
    let rec = Recording::read(&coached.join(format!("P-04-{session}.mcap"))).unwrap();
    assert!(
        rec.meta("run", "coach_norms")
            .is_some_and(|n| n.starts_with("3 people of")),
        "named in the recording"
    );
    assert!(rec.attachments.contains_key("norms.json"));
    let _ = std::fs::remove_dir_all(coached.join("logs"));
    let report = zcoach(&["study", "report", &d(&coached)]);
    assert!(
        report.contains("the coach's norms in 1 sessions: 3 people of"),
        "{report}"
    );
    // A directory of simulated sessions only makes no norms of people.
    let other = dir.join("n2.json");
    let refused = zcoach_output(&["study", "norms", &d(&coached), "--out", &d(&other)]);
    assert!(refused.contains("no people's sessions"), "{refused}");
}

/// A G29 wheel's capture in `evemu-record`'s format, `seconds` long: pedals up and the wheel
/// centred at first, then the throttle half in and the wheel swinging gently; the start
/// button pressed every half second (a press with no trial waiting is ignored), the reset
/// button every 1.3 s (outside practice it is ignored).
fn g29_capture(seconds: f64) -> String {
    let mut text = String::from(
        "# EVEMU 1.3\n# Input device name: \"Logitech G29 Driving Force Racing Wheel\"\n\
         N: Logitech G29 Driving Force Racing Wheel\nI: 0003 046d c24f 0111\n\
         A: 00 0 65535 3 0 0\nA: 02 0 255 0 0 0\nA: 05 0 255 0 0 0\n",
    );
    let mut events: Vec<(f64, &str, &str, i64)> = vec![
        (0.0, "0003", "0002", 255),
        (0.0, "0003", "0005", 255),
        (0.0, "0003", "0000", 32767),
        (0.2, "0003", "0002", 120),
    ];
    let mut t = 0.25;
    while t < seconds {
        let wheel = 32767.0 + 3000.0 * (t * std::f64::consts::PI / 2.0).sin();
        events.push((t, "0003", "0000", wheel as i64));
        t += 0.05;
    }
    let mut t = 0.5;
    while t < seconds {
        events.push((t, "0001", "013b", 1));
        events.push((t + 0.05, "0001", "013b", 0));
        t += 0.5;
    }
    let mut t = 1.3;
    while t < seconds {
        events.push((t, "0001", "013a", 1));
        events.push((t + 0.05, "0001", "013a", 0));
        t += 1.3;
    }
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (t, kind, code, value) in events {
        text += &format!("E: {:.6} {kind} {code} {value}\t# comment\n", 1000.0 + t);
        text += &format!("E: {:.6} 0000 0000 0000\t# SYN_REPORT\n", 1000.0 + t);
    }
    text
}

#[test]
fn a_wheel_replayed_from_its_captured_events_drives_the_gated_protocol() {
    use std::io::Write;
    use zcoach_schemas::codes::{ByCode, EndReason, GateKind, InputSourceCode, SimEventKind};
    let dir = scratch("wheel");
    let study = short_study(&dir, 3.0, 3.0, "self-practice");
    let capture = dir.join("g29.evemu");
    std::fs::write(&capture, g29_capture(180.0)).unwrap();
    let mapping = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/input/g29.toml");
    let session = unique_session("wheel");
    let d = |p: &std::path::Path| p.display().to_string();
    let mut child = Command::new(bin("zcoach"))
        .args(["up", "--input", &format!("gamepad:{}", d(&mapping))])
        .args(["--device", &d(&capture), "--study", &d(&study)])
        .args([
            "--session",
            &session,
            "--participant",
            "P-01",
            "--out",
            &d(&dir),
        ])
        .args(["--no-view", "--questionnaire", "on"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The questionnaire's answers, typed ahead: read when the session is over.
    let answers =
        "P-01\nyes\nyes\nno\n8\n0\nit braked for me\n5\n4\n3\n2\nlaps\nlater braking\nnone\n";
    child
        .stdin
        .take()
        .unwrap()
        .write_all(answers.as_bytes())
        .unwrap();
    let lines = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    let sink = lines.clone();
    let err = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        use std::io::Read;
        let mut err = err;
        let mut buf = [0u8; 4096];
        while let Ok(n @ 1..) = err.read(&mut buf) {
            sink.lock()
                .unwrap()
                .push_str(&String::from_utf8_lossy(&buf[..n]));
        }
    });
    let wait_for = |needle: &str, times: usize| {
        let deadline = std::time::Instant::now() + Duration::from_secs(120);
        while lines.lock().unwrap().matches(needle).count() < times {
            assert!(
                std::time::Instant::now() < deadline,
                "no {needle:?} ({times}): {}",
                lines.lock().unwrap()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    let experimenter = |args: &[&str]| {
        let out = Command::new(bin("zcoach"))
            .args(["session", &session])
            .args(args)
            .output()
            .unwrap();
        assert!(out.status.success(), "{out:?}");
    };
    // Trial 3: paused and resumed from a second terminal; trial 4 redone.
    wait_for("── trial 3 of 5 ──", 1);
    wait_for("Go!", 3);
    experimenter(&["pause"]);
    wait_for("paused by the experimenter", 1);
    std::thread::sleep(Duration::from_millis(800));
    experimenter(&["resume"]);
    wait_for("── trial 4 of 5 ──", 1);
    wait_for("Go!", 4);
    std::thread::sleep(Duration::from_millis(500));
    experimenter(&["redo"]);
    wait_for("redone by the experimenter", 1);
    let status = child.wait().unwrap();
    let shown = lines.lock().unwrap().clone();
    assert!(status.success(), "{shown}");
    assert!(
        shown.contains("thank you: the answers are in")
            || dir.join(format!("P-01-{session}.answers.json")).exists(),
        "{shown}"
    );
    let rec = Recording::read(&dir.join(format!("P-01-{session}.mcap"))).unwrap();
    // The wheel drove: its source, its steering swinging, the throttle in.
    assert!(
        rec.students
            .iter()
            .all(|s| s.source == InputSourceCode::Gamepad.code())
    );
    let steer = |f: fn(f64, f64) -> f64, start| rec.students.iter().map(|s| s.steer).fold(start, f);
    assert!(steer(f64::max, -1.0) > 0.05 && steer(f64::min, 1.0) < -0.05);
    assert!(rec.students.iter().any(|s| s.throttle > 0.3));
    // Every trial started by the wheel's start button, the driver's; the pause, the redo.
    let kinds = |k: GateKind| rec.gates.iter().filter(|g| g.kind == k.code()).count();
    assert_eq!(kinds(GateKind::Started), 6, "five trials and the redo");
    assert!(
        rec.gates
            .iter()
            .filter(|g| g.kind == GateKind::Started.code())
            .all(|g| g.by == ByCode::Driver.code())
    );
    assert_eq!(kinds(GateKind::Paused), 1);
    assert_eq!(kinds(GateKind::Resumed), 1);
    assert_eq!(kinds(GateKind::Redone), 1);
    assert_eq!(rec.redone.len(), 1);
    // The reset button restarts a practice run.
    assert!(
        rec.sim_events
            .iter()
            .any(|e| e.kind == SimEventKind::Reset.code()
                && e.reason == EndReason::ResetRequested.code()),
        "the wheel's reset button reset a practice run"
    );
    let answers: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join(format!("P-01-{session}.answers.json"))).unwrap(),
    )
    .unwrap();
    assert_eq!(answers["complete"], true);
    assert_eq!(answers["answers"]["assistance_helpful"], 5.0);
}

#[test]
fn study_run_with_people_runs_each_participant_after_the_experimenter_confirms() {
    let dir = scratch("study-people");
    let study = short_study(&dir, 3.0, 3.0, "self-practice");
    let study_dir = dir.join("study");
    let args: Vec<String> = [
        "study",
        "run",
        &study_dir.display().to_string(),
        "--participants",
        "2",
        "--people",
        "keyboard",
        "--assignment",
        "study",
        "--study",
        &study.display().to_string(),
    ]
    .map(String::from)
    .to_vec();
    let mut pty = PtySession::run(&dir, &args, "P-01", "unused", true);
    // The experimenter confirms P-01; the person drives every gate and answers.
    pty.wait_for("next: P-01 (2 to go)", 1);
    pty.send(b"\r");
    for n in 1..=5 {
        pty.open_gate(n);
        pty.wait_for("Lane invasions:", n);
    }
    pty.wait_for("(14 questions)", 1);
    for (k, a) in [
        "P-01", "no", "no", "no", "1", "1", "none", "3", "3", "3", "3", "runs", "brakes", "none",
    ]
    .iter()
    .enumerate()
    {
        pty.wait_for(&format!("{}. ", k + 1), 1);
        pty.send(format!("{a}\r").as_bytes());
    }
    // Then stops before P-02: the study says what is left.
    pty.wait_for("next: P-02 (1 to go)", 1);
    pty.send(b"q\r");
    pty.wait_for("stopped by the experimenter: 1 participants not run yet", 1);
    let shown = pty.shown();
    let files: Vec<String> = std::fs::read_dir(&study_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        files
            .iter()
            .any(|f| f.starts_with("P-01-") && f.ends_with(".mcap")),
        "{files:?} {shown}"
    );
    assert!(
        files
            .iter()
            .any(|f| f.starts_with("P-01-") && f.ends_with(".answers.json")),
        "{files:?}"
    );
    assert!(!files.iter().any(|f| f.starts_with("P-02-")), "{files:?}");
    // The study's report reads the person's session: no truth, not an error.
    let report = zcoach(&["study", "report", &study_dir.display().to_string()]);
    assert!(report.contains("1 of 1 participants answered"), "{report}");
}

#[test]
fn the_experimenter_ends_a_session_from_a_second_terminal() {
    let dir = scratch("end");
    let study = short_study(&dir, 30.0, 30.0, "self-practice");
    let session = unique_session("end");
    let study_arg = study.display().to_string();
    let mut up = Up::start(
        &dir,
        &session,
        "P-01",
        &["--study", &study_arg, "--realtime", "--gates", "on"],
    )
    .unwrap();
    up.wait_for_line("── trial 1 of 5", Duration::from_secs(120))
        .unwrap();
    let experimenter = |what: &str| {
        let out = Command::new(bin("zcoach"))
            .args(["session", &session, what])
            .output()
            .unwrap();
        assert!(out.status.success(), "{out:?}");
    };
    experimenter("start");
    up.wait_for_line("Go!", Duration::from_secs(60)).unwrap();
    std::thread::sleep(Duration::from_secs(1));
    let out = Command::new(bin("zcoach"))
        .args(["session", &session, "end"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let status = up.wait(Duration::from_secs(120)).unwrap();
    let lines = up.lines().join("\n");
    assert!(status.success(), "{lines}");
    assert!(
        lines.contains("the experimenter ended the session"),
        "{lines}"
    );
    let rec = Recording::read(&up.recording()).expect("finalised");
    assert!(
        rec.requests
            .iter()
            .any(|r| r.kind == zcoach_schemas::codes::ControlKind::End.code()),
        "the end request is in the recording"
    );
}
