//! What `zcoach up` must never do to a user's data or to another session (issue 12, items 2,
//! 3, 4, 5, 8 and 9): write over a recording cut short, let two sessions of one name talk to
//! each other, write outside `--out`, drop tick 0, hide a full disk, hang on a logger that
//! cannot finish its file. Each test spawns the real binaries.

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use std::path::Path;
use std::process::Command;
use std::time::Duration;
use zcoach_schemas::codes::SystemEventKind;
use zcoach_schemas::text;
use zcoach_system_tests::*;

fn long_study(dir: &Path) -> std::path::PathBuf {
    short_study(dir, 120.0, 60.0, "self-practice")
}

/// `zcoach up ARGS` that must be refused before anything starts.
fn refused_up(dir: &Path, args: &[&str], expect: &str) -> String {
    let out = Command::new(bin("zcoach"))
        .arg("up")
        .arg("--out")
        .arg(dir)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "accepted {args:?}:\n{stderr}");
    assert!(
        stderr.contains(expect),
        "{args:?}: no {expect:?} in:\n{stderr}"
    );
    assert!(
        !stderr.contains("started "),
        "processes were started:\n{stderr}"
    );
    stderr
}

#[test]
fn a_leftover_partial_is_kept_and_the_next_start_says_how_to_recover_it() {
    let dir = scratch("leftover");
    let study = long_study(&dir);
    let session = unique_session("leftover");
    let mut up = Up::start(
        &dir,
        &session,
        "P-04",
        // In real time, so that the kill surely lands mid-session (lockstep may finish first).
        &["--study", study.to_str().unwrap(), "--realtime"],
    )
    .unwrap();
    up.wait_for_line("running", Duration::from_secs(120))
        .unwrap();
    // The logger flushes every second: some chunks of ticks are on disk.
    std::thread::sleep(Duration::from_millis(2500));
    // A hard kill of the whole set, as a power cut would.
    for pid in up.all_pids() {
        let _ = kill(Pid::from_raw(pid), Signal::SIGKILL);
    }
    kill(Pid::from_raw(up.child.id() as i32), Signal::SIGKILL).unwrap();
    let _ = up.wait(Duration::from_secs(10));
    let partial = up.partial();
    let kept = std::fs::read(&partial).expect("the cut recording is left");
    assert!(kept.len() > 1000);
    let stderr = refused_up(
        &dir,
        &[
            "--session",
            &session,
            "--participant",
            "P-04",
            "--study",
            study.to_str().unwrap(),
        ],
        "zcoach mcap recover",
    );
    assert!(stderr.contains(&partial.display().to_string()), "{stderr}");
    assert_eq!(
        std::fs::read(&partial).unwrap(),
        kept,
        "the partial was touched"
    );
    // And the advice works.
    let out = Command::new(bin("zcoach"))
        .args(["mcap", "recover"])
        .arg(&partial)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rec = Recording::read(&up.recording()).unwrap();
    assert!(
        rec.states.len() > 10,
        "{} ticks recovered",
        rec.states.len()
    );
}

#[test]
fn a_second_session_of_a_running_name_is_refused_before_it_starts_anything() {
    let (a_dir, b_dir) = (scratch("twin-a"), scratch("twin-b"));
    let study = long_study(&a_dir);
    let session = unique_session("twin");
    let mut a = Up::start(
        &a_dir,
        &session,
        "P-05",
        // In real time, so that it surely still runs while the second one tries.
        &["--study", study.to_str().unwrap(), "--realtime"],
    )
    .unwrap();
    a.wait_for_line("running", Duration::from_secs(120))
        .unwrap();
    for participant in ["P-06", "P-05"] {
        let stderr = refused_up(
            &b_dir,
            &["--session", &session, "--participant", participant],
            "is running already",
        );
        assert!(
            stderr.contains(&a.child.id().to_string()),
            "names the holder: {stderr}"
        );
    }
    assert!(
        std::fs::read_dir(&b_dir).unwrap().next().is_none(),
        "b wrote something"
    );
    // Until the first chunks of ticks are on disk.
    let partial = a.partial();
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    while std::fs::metadata(&partial).map_or(0, |m| m.len()) < 10_000
        && std::time::Instant::now() < deadline
    {
        std::thread::sleep(Duration::from_millis(100));
    }
    kill(Pid::from_raw(a.child.id() as i32), Signal::SIGTERM).unwrap();
    assert_eq!(a.wait(Duration::from_secs(60)).unwrap().code(), Some(130));
    let rec = Recording::read(&a.recording()).unwrap();
    assert!(
        rec.commands
            .iter()
            .all(|c| text::unpack(&c.participant) == "P-05"),
        "another session's messages in the file"
    );
    contiguous(rec.states.iter().map(|s| s.tick)).expect("no duplicate or missing tick");
    // Once the first has ended, the name is free again.
    let short = short_study(&b_dir, 2.0, 2.0, "self-practice");
    let mut b = Up::start(
        &b_dir,
        &session,
        "P-06",
        &["--study", short.to_str().unwrap()],
    )
    .unwrap();
    assert!(
        b.wait(Duration::from_secs(120)).unwrap().success(),
        "{}",
        b.lines().join("\n")
    );
}

#[test]
fn session_names_that_could_leave_out_or_half_start_are_refused() {
    let base = scratch("names");
    let dir = base.join("out");
    std::fs::create_dir_all(&dir).unwrap();
    let long = "s".repeat(300);
    for bad in [
        "../evil",
        "/tmp/zcoach-abs-evil",
        "",
        long.as_str(),
        "two words",
    ] {
        refused_up(&dir, &["--session", bad], "a session name is 1 to 64");
    }
    assert!(!base.join("evil").exists() && !Path::new("/tmp/zcoach-abs-evil").exists());
    assert!(
        std::fs::read_dir(&dir).unwrap().next().is_none(),
        "something was written"
    );
}

#[test]
fn tick_zero_is_answered_when_the_first_wake_up_finds_several_states() {
    // In real time the sim ticks whether the input process is awake or not: stop the input
    // process just as the session starts, so that its first wake-up finds a second's states.
    let dir = scratch("tick0");
    let study = short_study(&dir, 3.0, 2.0, "self-practice");
    let mut up = Up::start(
        &dir,
        &unique_session("tick0"),
        "P-07",
        &["--study", study.to_str().unwrap(), "--realtime"],
    )
    .unwrap();
    up.wait_for_line("started coach", Duration::from_secs(120))
        .unwrap();
    let input = Pid::from_raw(up.pid_of("input").expect("input pid"));
    kill(input, Signal::SIGSTOP).unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    kill(input, Signal::SIGCONT).unwrap();
    let status = up.wait(Duration::from_secs(120)).unwrap();
    assert!(status.success(), "{}", up.lines().join("\n"));
    let rec = Recording::read(&up.recording()).unwrap();
    let (first, last) = contiguous(rec.states.iter().map(|s| s.tick)).unwrap();
    assert!(last > 100, "the session ran ({last} ticks)");
    let mut students: Vec<u64> = rec.students.iter().map(|s| s.tick).collect();
    students.dedup();
    assert_eq!(
        contiguous(students).expect("every tick answered"),
        (first, last),
        "input/student lacks ticks"
    );
    assert!(
        !rec.system_events
            .iter()
            .any(|e| e.kind == SystemEventKind::TickGap.code()),
        "the logger saw a gap"
    );
}

#[test]
fn a_logger_that_cannot_finish_its_file_fails_the_session_instead_of_hanging() {
    let dir = scratch("final-taken");
    // In real time (12 s in all), so that the session surely still runs when the name is taken.
    let study = short_study(&dir, 2.0, 2.0, "self-practice");
    let mut up = Up::start(
        &dir,
        &unique_session("final-taken"),
        "P-08",
        &["--study", study.to_str().unwrap(), "--realtime"],
    )
    .unwrap();
    up.wait_for_line("running", Duration::from_secs(120))
        .unwrap();
    // The final name taken while the session runs: the logger cannot rename its file.
    std::fs::create_dir_all(up.recording()).unwrap();
    let status = up.wait(Duration::from_secs(120)).unwrap();
    let lines = up.lines().join("\n");
    assert_eq!(status.code(), Some(1), "{lines}");
    assert!(
        lines.contains("logger failed (it cannot write the recording)"),
        "{lines}"
    );
    assert!(lines.contains("the complete recording stays as"), "{lines}");
    for pid in up.all_pids() {
        assert!(!alive(pid), "process {pid} left running");
    }
    let rec = Recording::read(&up.partial()).expect("the partial is complete");
    assert!(
        rec.coach_events
            .iter()
            .any(|e| e.kind == zcoach_schemas::codes::CoachEventKind::SessionEnd.code())
    );
}

#[test]
fn a_full_disk_names_the_error_keeps_what_was_written_and_stops_in_order() {
    if !can_mount_tmpfs() {
        eprintln!(
            "SKIPPED: this machine does not let an unprivileged test mount a tmpfs \
             (unshare -Urm); the full-disk test needs one"
        );
        return;
    }
    let dir = scratch("full-disk");
    let disk = dir.join("disk");
    std::fs::create_dir_all(&disk).unwrap();
    let study = long_study(&dir);
    let session = unique_session("full");
    let out = dir.join("recovered.mcap");
    // The session's out directory (recording and logs) is a 700 kB disk; the recording is
    // recovered from inside the namespace to a file outside it, so it can be read here.
    let script = format!(
        "mount -t tmpfs -o size=700k none {disk} || exit 99; \
         {zcoach} up --session {session} --participant P-10 --out {disk} --study {study}; \
         echo \"up exited $?\" >&2; \
         {zcoach} mcap recover {disk}/P-10-{session}.mcap.partial -o {out} >&2",
        disk = disk.display(),
        zcoach = bin("zcoach").display(),
        study = study.display(),
        out = out.display(),
    );
    let o = Command::new("unshare")
        .args(["-Urm", "sh", "-c", &script])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("up exited 1"), "{stderr}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
    assert!(
        stderr.contains("logger failed (it cannot write the recording)"),
        "{stderr}"
    );
    assert!(
        !stderr.contains("panicked") && !stderr.contains("should never be None"),
        "{stderr}"
    );
    assert!(
        !stderr.contains("did not stop, killing it"),
        "not an ordered stop: {stderr}"
    );
    let rec = Recording::read(&out).expect("what reached the disk is recoverable");
    assert!(rec.states.len() > 256, "{} ticks kept", rec.states.len());
}

#[test]
fn a_stopped_logger_may_hold_the_real_time_loop_and_the_stall_is_recorded() {
    let dir = scratch("stall");
    let study = short_study(&dir, 3.0, 2.0, "self-practice");
    let session = unique_session("stall");
    let mut up = Up::start(
        &dir,
        &session,
        "P-11",
        &[
            "--study",
            study.to_str().unwrap(),
            "--realtime",
            "--rate",
            "60",
        ],
    )
    .unwrap();
    up.wait_for_line("running", Duration::from_secs(120))
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    // At 60 Hz the logger's 256-sample buffers are full after 4.3 s; then the publishers wait.
    let logger = Pid::from_raw(up.pid_of("logger").expect("logger pid"));
    kill(logger, Signal::SIGSTOP).unwrap();
    std::thread::sleep(Duration::from_millis(7000));
    kill(logger, Signal::SIGCONT).unwrap();
    let status = up.wait(Duration::from_secs(120)).unwrap();
    assert!(status.success(), "{}", up.lines().join("\n"));
    let rec = Recording::read(&up.recording()).unwrap();
    contiguous(rec.states.iter().map(|s| s.tick)).expect("nothing lost: the loop waited");
    let stall = rec
        .system_events
        .iter()
        .filter(|e| e.kind == SystemEventKind::LoopStall.code())
        // A loaded machine may stall the loop briefly elsewhere: the held one is the longest.
        .max_by_key(|e| e.value)
        .expect("the stall is in the recording");
    assert!(stall.value >= 1000, "a stall of {} ms", stall.value);
    let stats: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("logs").join(&session).join("sim-stats.json")).unwrap(),
    )
    .unwrap();
    assert!(stats["stalls"].as_u64().unwrap() >= 1, "{stats}");
    assert!(
        stats["longest_stall_ms"].as_f64().unwrap() >= 1000.0,
        "{stats}"
    );
}

#[test]
fn a_death_is_stamped_with_the_tick_it_happened_at() {
    // Real time with the expert driving: 20 ticks a second and no sim event after the trial
    // start, so the tick of the last event (what deaths used to carry) stays 0.
    let dir = scratch("death-tick");
    let study = short_study(&dir, 60.0, 10.0, "self-practice");
    let mut up = Up::start(
        &dir,
        &unique_session("death-tick"),
        "P-12",
        &[
            "--study",
            study.to_str().unwrap(),
            "--realtime",
            "--input",
            "expert",
        ],
    )
    .unwrap();
    up.wait_for_line("running", Duration::from_secs(120))
        .unwrap();
    std::thread::sleep(Duration::from_millis(3000));
    let sa = up.pid_of("sa").expect("sa pid");
    kill(Pid::from_raw(sa), Signal::SIGKILL).unwrap();
    up.wait_for_line("started sa", Duration::from_secs(10))
        .unwrap();
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    while up.pid_of("sa") == Some(sa) && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(1000));
    kill(Pid::from_raw(up.child.id() as i32), Signal::SIGTERM).unwrap();
    assert_eq!(up.wait(Duration::from_secs(60)).unwrap().code(), Some(130));
    let rec = Recording::read(&up.recording()).unwrap();
    let died = rec
        .system_events
        .iter()
        .find(|e| e.kind == SystemEventKind::ProcessDied.code())
        .expect("the death is recorded");
    // About 60 ticks had passed (3 s at 20 Hz after the first command).
    assert!(
        (30..=200).contains(&died.tick),
        "died at tick {}, {} ticks recorded",
        died.tick,
        rec.states.len()
    );
    // Issue 21, item 7, what the README says is kept: every tick's state; the commands of
    // the ticks the SA was down for are not recorded (nobody computed them), and each such
    // tick's next state says the sim held the last command.
    let (first, last) = contiguous(rec.states.iter().map(|s| s.tick)).expect("every state");
    let applied: std::collections::BTreeSet<u64> = rec.applied.iter().map(|a| a.tick).collect();
    let held: std::collections::BTreeSet<u64> = rec
        .states
        .iter()
        .filter(|s| s.held == 1)
        .map(|s| s.tick)
        .collect();
    let missing: Vec<u64> = (first..last).filter(|t| !applied.contains(t)).collect();
    assert!(!missing.is_empty(), "the SA was down for no tick");
    for t in &missing {
        assert!(
            held.contains(&(t + 1)),
            "tick {t} has no command and {} is not held",
            t + 1
        );
    }
}
