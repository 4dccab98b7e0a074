//! Keyboard input for real: `zcoach up --input keyboard` runs in a terminal (a pty), keys are
//! typed into it, and the recording shows them on the student channel; the terminal shows the
//! keys, a status line and lines that start at the left edge; `q` ends the session as a normal
//! stop (exit 0, the summary, the recording finalised). A person drives, so the driver's view is
//! started by default (`--view spawn`); here no `rerun` is on the PATH, and the session runs
//! on without it.

use std::time::Duration;
use zcoach_schemas::codes::InputSourceCode;
use zcoach_system_tests::pty::*;
use zcoach_system_tests::*;

#[test]
fn keys_typed_in_the_terminal_drive_the_car_and_q_ends_the_session() {
    let mut pty = PtySession::start("keyboard", false);
    pty.wait_running();
    for name in ["Up", "Up", "Up", "Left", "Left"] {
        pty.send(key(name));
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(500));
    let (status, log_text, bytes, rec) = pty.quit();
    // Issue 21, item 15: q is a normal stop, with the summary.
    assert_eq!(status.code(), Some(0), "{log_text}");
    assert!(
        log_text.contains("the driver ended the session") && log_text.contains("session summary"),
        "{log_text}"
    );
    // The keys on the terminal, not only in input.log; a status line with the speed.
    assert!(log_text.contains("keys: arrows steer"), "{log_text}");
    assert!(log_text.contains("km/h"), "no status line: {log_text}");
    // Every line starts at the left edge: raw mode left output processing on.
    let bare = bytes
        .windows(2)
        .filter(|w| w[1] == b'\n' && w[0] != b'\r')
        .count();
    assert_eq!(bare, 0, "line feeds without a carriage return: {log_text}");
    assert!(
        log_text.contains("real time"),
        "keyboard implies the real-time clock: {log_text}"
    );
    assert!(
        log_text.contains("a person drives: the driver's view opens"),
        "the viewer is started by default when a person drives: {log_text}"
    );
    assert!(
        log_text.contains("the viewer is not running") && log_text.contains("Rerun Viewer"),
        "without rerun the viewer is given up, the cause named: {log_text}"
    );
    assert!(
        log_text.contains("reports key presses only"),
        "a terminal without releases is named as such: {log_text}"
    );
    assert!(
        rec.students
            .iter()
            .all(|s| s.source == InputSourceCode::Keyboard.code())
    );
    let max_throttle = rec.students.iter().map(|s| s.throttle).fold(0.0, f64::max);
    let max_steer = rec.students.iter().map(|s| s.steer).fold(0.0, f64::max);
    assert!(
        (max_throttle - 0.75).abs() < 1e-12,
        "three Up presses: {max_throttle}"
    );
    // Two presses of 2.8 degrees, drifting back between them.
    assert!(
        max_steer > 0.035 && max_steer <= 0.08 + 1e-12,
        "two Left presses steer left: {max_steer}"
    );
    let moving = rec.states.iter().any(|s| s.speed > 1.0);
    assert!(moving, "the car drove off");
}

#[test]
fn where_the_terminal_reports_releases_held_keys_drive_and_let_go() {
    let mut pty = PtySession::start("keyboard-hold", true);
    pty.wait_running();
    hold(&mut pty, 'A', Duration::from_millis(1200));
    std::thread::sleep(Duration::from_millis(600));
    hold(&mut pty, 'D', Duration::from_millis(700));
    std::thread::sleep(Duration::from_millis(1000));
    let (status, log_text, _, rec) = pty.quit();
    assert_eq!(status.code(), Some(0), "{log_text}");
    assert!(
        log_text.contains("reports key releases"),
        "the hold mode is said: {log_text}"
    );
    let throttle: Vec<f64> = rec.students.iter().map(|s| s.throttle).collect();
    let steer: Vec<f64> = rec.students.iter().map(|s| s.steer).collect();
    let top = throttle.iter().copied().fold(0.0, f64::max);
    assert_eq!(top, 1.0, "a held Up presses the throttle fully in");
    let first_full = throttle.iter().position(|&t| t == 1.0).unwrap();
    assert!(
        throttle[first_full..].contains(&0.0),
        "let go, the throttle comes back to 0"
    );
    let most = steer.iter().copied().fold(0.0, f64::max);
    // 0.7 s held at 1.5 of lock a second, give or take a tick of the terminal's timing.
    assert!(
        (0.8..=1.0).contains(&most),
        "a held Left turns the wheel at its rate: {most}"
    );
    let peak = steer.iter().position(|&s| s == most).unwrap();
    let back = steer[peak..].iter().position(|&s| s == 0.0);
    let back = back.expect("let go, the wheel returns to the centre");
    // From 0.9 of lock at 2.5 a second: 0.36 s, 8 ticks at 20 Hz (and a tick or two of lag).
    assert!(back <= 12, "{back} ticks to the centre");
    // The wheel only moves while the key is held and on its way back: no step of 0.1.
    let biggest_step = steer
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    assert!(biggest_step <= 0.15, "{biggest_step}");
}

#[test]
fn a_person_meets_every_trial_at_a_gate_with_plain_words_and_its_result() {
    use zcoach_schemas::codes::{ByCode, GateKind};
    use zcoach_schemas::text::unpack;
    // Five trials of 6 s (practice 6 s): the whole protocol, each trial behind a gate.
    // The driver's view to a file: the viewer draws the gates too ({dir}: the scratch dir).
    let mut pty = PtySession::start_study(
        "gates",
        true,
        (6.0, 6.0, "self-practice"),
        &["--view", "{dir}/driver.rrd"],
    );
    let session = pty.session.clone();
    let pty_dir = pty.dir.clone();
    pty.wait_for("running", 1);
    // Gates opened so far (a redo opens its trial's gate again).
    let mut gos = 0;
    for n in 1..=5 {
        pty.wait_for(&format!("── trial {n} of 5 ──"), 1);
        // The car waits at the gate: no tick runs until someone starts the trial.
        std::thread::sleep(Duration::from_millis(700));
        if n == 2 {
            // The experimenter writes a note and starts this one from a second terminal.
            let said = experimenter(&session, &["note", "participant adjusted the seat"]);
            assert!(said.contains("note sent"), "{said}");
            pty.wait_for(
                "note recorded (experimenter): participant adjusted the seat",
                1,
            );
            assert!(experimenter(&session, &["start"]).contains("start sent"));
        } else {
            pty.send(b"\r");
        }
        gos += 1;
        pty.wait_for("Go!", gos);
        if n == 3 {
            // The experimenter pauses the trial for a second and a half, then resumes it.
            std::thread::sleep(Duration::from_millis(500));
            assert!(experimenter(&session, &["pause"]).contains("pause sent"));
            pty.wait_for("paused by the experimenter: the car is held", 1);
            std::thread::sleep(Duration::from_millis(1500));
            assert!(experimenter(&session, &["resume"]).contains("resume sent"));
            pty.wait_for("resumed by the experimenter after", 1);
        }
        if n == 4 {
            // The practice goes wrong: the experimenter redoes it. It is announced again.
            std::thread::sleep(Duration::from_millis(800));
            assert!(experimenter(&session, &["redo"]).contains("redo sent"));
            pty.wait_for("redone by the experimenter", 1);
            pty.wait_for("── trial 4 of 5 ──", 2);
            std::thread::sleep(Duration::from_millis(300));
            pty.send(b"\r");
            gos += 1;
            pty.wait_for("Go!", gos);
        }
        hold(&mut pty, 'A', Duration::from_millis(1500));
        pty.wait_for("Lane invasions:", n);
    }
    // The session over, the post-study questionnaire is asked on the same terminal.
    pty.wait_for("Racecar Driving Questionnaire (14 questions)", 1);
    for (k, answer) in [
        "P-01",
        "yes",
        "no",
        "no",
        "5",
        "2",
        "The car steered with me",
        "4",
        "2",
        "5",
        "3",
        "I braked later each run",
        "Brake before the turn",
        "none",
    ]
    .iter()
    .enumerate()
    {
        pty.wait_for(&format!("{}. ", k + 1), 1);
        pty.send(format!("{answer}\r").as_bytes());
    }
    let (status, shown, _, rec) = pty.end();
    assert_eq!(status.code(), Some(0), "{shown}");
    // The words a driver reads, on the terminal: the stage, the assistance, the time, the
    // start, the countdown, the result, the end.
    for words in [
        "First, drive on your own",
        "You drive alone.",
        "Drive one lap. You have 6 seconds.",
        "Practise on your own: nobody helps you.",
        "After each run the car is put back at the start line.",
        "Press Enter when you are ready",
        "3 ...",
        "started by the driver after",
        "started by the experimenter after",
        "You drove",
        "Practice over: your best run reached",
        "That was the last drive. Thank you!",
        "session summary",
    ] {
        assert!(
            shown.contains(words),
            "no {words:?} on the terminal: {shown}"
        );
    }
    assert!(
        shown.contains("The car steers, brakes and accelerates with you.")
            || shown.contains("The car helps you a little"),
        "stage 2's assistance in words: {shown}"
    );
    // The driver's words hold no jargon (the summary after the session is the experimenter's).
    let during = shown.split("session summary").next().unwrap_or_default();
    assert!(
        !during.contains("strong-sa") && !during.contains("stage 2 ·"),
        "no jargon for the driver: {during}"
    );
    // All of it recorded.
    let kinds = |k: GateKind| rec.gates.iter().filter(|g| g.kind == k.code()).count();
    // Trial 4 twice: once redone, once driven.
    assert_eq!(kinds(GateKind::Briefing), 6);
    assert_eq!(kinds(GateKind::Started), 6);
    assert_eq!(kinds(GateKind::Countdown), 18);
    assert_eq!(kinds(GateKind::Go), 6);
    assert_eq!(kinds(GateKind::Result), 5);
    assert_eq!(kinds(GateKind::Redone), 1);
    // The redone attempt is kept in the file and set aside by the reader: the analyses read
    // the redo.
    assert_eq!(rec.redone.len(), 1, "{:?}", rec.redone);
    let attempt = &rec.redone[0];
    assert_eq!(attempt.trial, 3);
    assert!(attempt.states > 5, "it ran before the redo: {attempt:?}");
    let kept = rec.states.iter().filter(|s| s.trial == 3).map(|s| s.tick);
    assert!(
        kept.clone().min() > Some(attempt.last_tick),
        "trial 4's states are the redo's"
    );
    assert_eq!(
        rec.coach_events
            .iter()
            .filter(|e| e.trial == 3 && e.kind == 0)
            .count(),
        1,
        "one trial start of trial 4 for the analyses"
    );
    assert!(shown.contains("redone by the experimenter"), "{shown}");
    // The answers, beside the recording.
    let answers = pty_dir.join(format!("P-01-{session}.answers.json"));
    let answers: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&answers).expect("the answers file"))
            .unwrap();
    assert_eq!(answers["complete"], true, "{answers}");
    assert_eq!(answers["answers"]["assistance_helpful"], 4.0, "{answers}");
    assert_eq!(
        answers["answers"]["practice_use"],
        "I braked later each run"
    );
    let note = rec
        .gates
        .iter()
        .find(|g| g.kind == GateKind::Note.code())
        .expect("the note");
    assert_eq!(unpack(&note.text), "participant adjusted the seat");
    assert_eq!(note.by, ByCode::Experimenter.code());
    let starts: Vec<_> = rec
        .gates
        .iter()
        .filter(|g| g.kind == GateKind::Started.code())
        .collect();
    assert_eq!(
        starts[1].by,
        ByCode::Experimenter.code(),
        "trial 2 by the experimenter"
    );
    assert!(
        starts
            .iter()
            .enumerate()
            .all(|(i, g)| i == 1 || g.by == ByCode::Driver.code())
    );
    assert!(
        starts.iter().all(|g| g.wait_s >= 0.6),
        "each waited at its gate: {starts:?}"
    );
    let briefing = rec
        .gates
        .iter()
        .find(|g| g.kind == GateKind::Briefing.code())
        .unwrap();
    assert!(unpack(&briefing.text).contains("You drive alone."));
    assert!(rec.requests.iter().any(|r| r.by == ByCode::Driver.code()));
    let rrd = pty_dir.join("driver.rrd");
    let size = std::fs::metadata(&rrd).map(|m| m.len()).unwrap_or(0);
    assert!(size > 10_000, "the driver's view was written: {size} bytes");
    let viewer_log =
        std::fs::read_to_string(pty_dir.join("logs").join(&session).join("viewer.log"))
            .unwrap_or_default();
    assert!(!viewer_log.contains("error"), "{viewer_log}");
    // The trials' ticks follow on, the redone attempt's with them: a gate holds the clock,
    // it does not open a gap.
    let mut ticks: Vec<u64> = rec
        .states
        .iter()
        .chain(&rec.redone_states)
        .map(|s| s.tick)
        .collect();
    ticks.sort_unstable();
    let (first, _) = contiguous(ticks).expect("no gap in sim/state");
    assert_eq!(first, 0);
}

/// p50 and p99 of `v` (nearest rank).
fn percentiles(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
    (at(0.5), at(0.99))
}

/// The latency from a key press, as the terminal sends it, to the command it changes, at 20
/// and 60 Hz: 60 Up presses and Space releases, 150-196 ms apart, typed into the session's
/// terminal; each press's time (monotonic clock) against the publish time of the first state
/// whose command shows it (the sim's `--tick-times`), plus the median state -> applied loop
/// latency of that run. A measurement, not a check: run it with
/// `cargo test -p zcoach-system-tests --test keyboard key_press_latency -- --ignored --nocapture`.
#[test]
#[ignore = "a measurement (README, keyboard): run it by name with --ignored"]
fn key_press_latency() {
    for rate in ["20", "60"] {
        let mut pty = PtySession::start_study(
            &format!("latency-{rate}"),
            false,
            (60.0, 10.0, "self-practice"),
            &["--rate", rate, "--tick-times", "--gates", "off"],
        );
        pty.wait_for("km/h", 1);
        std::thread::sleep(Duration::from_millis(500));
        let mut sent = Vec::new();
        for k in 0..60 {
            let key: &[u8] = if k % 2 == 0 { b"\x1b[A" } else { b" " };
            sent.push((k % 2 == 0, zcoach_runtime::timing::monotonic_ns()));
            pty.send(key);
            // Spaced out of step with the ticks, so that presses fall at every phase of one.
            std::thread::sleep(Duration::from_millis(150 + (k * 13 % 47)));
        }
        let (dir, session) = (pty.dir.clone(), pty.session.clone());
        let (status, shown, _, rec) = pty.quit();
        assert_eq!(status.code(), Some(0), "{shown}");
        let stats: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("logs").join(&session).join("sim-stats.json"))
                .unwrap(),
        )
        .unwrap();
        let published: std::collections::BTreeMap<u64, u64> = stats["state_published_ns"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p[0].as_u64().unwrap(), p[1].as_u64().unwrap()))
            .collect();
        let loop_us = stats["loop_latency"]["p50_us"].as_f64().unwrap();
        // Each press: the first tick published after it whose throttle shows it (Up: on,
        // Space: off).
        let mut latencies = Vec::new();
        for (up, at) in sent {
            let shows = rec.students.iter().find(|s| {
                published.get(&s.tick).is_some_and(|&ns| ns >= at) && ((s.throttle > 0.0) == up)
            });
            if let Some(s) = shows {
                latencies.push((published[&s.tick] - at) as f64 / 1e6 + loop_us / 1e3);
            }
        }
        assert!(
            latencies.len() >= 55,
            "{} of 60 presses found",
            latencies.len()
        );
        let (p50, p99) = percentiles(latencies.clone());
        let period_ms = 1000.0 / rate.parse::<f64>().unwrap();
        println!(
            "{rate} Hz: key press -> applied command p50 {p50:.1} ms, p99 {p99:.1} ms over {} \
             presses (a tick is {period_ms:.1} ms; the state -> applied loop {loop_us:.0} us)",
            latencies.len()
        );
    }
}
