//! Faults and bad input against the real process set: a killed SA process, a killed logger,
//! SIGTERM to the supervisor, sessions that must not touch each other's dead processes, and
//! arguments that must be refused before anything starts.

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use std::process::Command;
use std::time::Duration;
use zcoach_schemas::codes::{CoachEventKind, ProcessCode, SystemEventKind};
use zcoach_system_tests::*;

/// Five times the 120 s protocol, which was over 3 s after "running" on this VM, so that a
/// fault injected seconds after "running" lands mid-session (the session is running only once
/// the coach is ready, so the ticks start at once).
/// Long enough in ticks, whoever the participant is, for the faults to land while it runs:
/// the practice trial alone is 24,000 ticks (a quick student finishes the lap trials in a
/// few thousand, and P-02 became one when the student's profile got a stream of its own).
fn long_study(dir: &std::path::Path) -> std::path::PathBuf {
    short_study(dir, 600.0, 1200.0, "self-practice")
}

fn start_long(tag: &str) -> (Up, std::path::PathBuf) {
    start_long_with_env(tag, &[])
}

fn start_long_with_env(tag: &str, env: &[(&str, &str)]) -> (Up, std::path::PathBuf) {
    let dir = scratch(tag);
    let study = long_study(&dir);
    let up = Up::start_with_env(
        &dir,
        &unique_session(tag),
        "P-02",
        &["--study", study.to_str().unwrap()],
        env,
    )
    .unwrap();
    up.wait_for_line("running", Duration::from_secs(120))
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    (up, dir)
}

fn has_event(rec: &Recording, kind: SystemEventKind, process: ProcessCode) -> bool {
    rec.system_events
        .iter()
        .any(|e| e.kind == kind.code() && e.process == process.code())
}

#[test]
fn a_killed_sa_process_is_restarted_and_the_session_goes_on() {
    let (mut up, _dir) = start_long("kill-sa");
    let pid = up.pid_of("sa").expect("sa pid");
    kill(Pid::from_raw(pid), Signal::SIGKILL).unwrap();
    let status = up.wait(Duration::from_secs(300)).unwrap();
    assert!(status.success(), "{}", up.lines().join("\n"));
    let lines = up.lines().join("\n");
    assert!(
        lines.contains(&format!("sa (pid {pid}) died: signal 9")),
        "{lines}"
    );
    assert_ne!(up.pid_of("sa"), Some(pid), "a new sa was started");

    let rec = Recording::read(&up.recording()).expect("the file stays valid");
    assert!(has_event(
        &rec,
        SystemEventKind::ProcessDied,
        ProcessCode::Sa
    ));
    assert!(has_event(
        &rec,
        SystemEventKind::ProcessRestarted,
        ProcessCode::Sa
    ));
    let died = rec
        .system_events
        .iter()
        .find(|e| e.kind == SystemEventKind::ProcessDied.code())
        .unwrap();
    assert_eq!(died.value, -9);
    let (first, last) =
        contiguous(rec.states.iter().map(|s| s.tick)).expect("sim/state has no gap");
    assert_eq!(first, 0);
    // The sim cannot advance without a command: every tick has one (a restart may repeat one).
    let mut applied: Vec<u64> = rec.applied.iter().map(|a| a.tick).collect();
    applied.dedup();
    assert_eq!(contiguous(applied).unwrap(), (first, last));
    assert!(
        rec.coach_events
            .iter()
            .any(|e| e.kind == CoachEventKind::SessionEnd.code())
    );
}

#[test]
fn a_killed_logger_leaves_a_recoverable_file_and_its_successor_records_the_rest() {
    let (mut up, _dir) = start_long("kill-logger");
    // Past the logger's time flush (`--flush-ms`, 1 s), so that the cut file holds states: on
    // a loaded machine 0.3 s after "running" could be before the first flush (a .ci/run).
    std::thread::sleep(Duration::from_millis(1500));
    let pid = up.pid_of("logger").expect("logger pid");
    kill(Pid::from_raw(pid), Signal::SIGKILL).unwrap();
    let status = up.wait(Duration::from_secs(300)).unwrap();
    assert!(status.success(), "{}", up.lines().join("\n"));

    let lines = up.lines().join("\n");
    assert!(
        lines.contains(&format!("logger (pid {pid}) died: signal 9")),
        "{lines}"
    );
    let cut = up.recording();
    assert!(!cut.exists(), "the cut file must not carry the final name");
    let partial = up.partial();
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
    let recovered = Recording::read(&cut).expect("recovered file is finalised and readable");
    let (first, cut_last) = contiguous(recovered.states.iter().map(|s| s.tick)).unwrap();
    assert_eq!(first, 0);
    assert!(recovered.metadata.contains_key("versions"));
    assert!(recovered.attachments.contains_key("study.toml"));

    let next = cut.with_file_name(format!(
        "{}-1.mcap",
        cut.file_stem().unwrap().to_str().unwrap()
    ));
    let rest = Recording::read(&next).expect("the restarted logger's file");
    let (rest_first, rest_last) = contiguous(rest.states.iter().map(|s| s.tick)).unwrap();
    assert!(
        rest_first <= cut_last + 1,
        "ticks {}..{rest_first} lost between the cut file (to {cut_last}) and its successor",
        cut_last + 1
    );
    assert!(
        rest.coach_events
            .iter()
            .any(|e| e.kind == CoachEventKind::SessionEnd.code())
    );
    assert!(has_event(
        &rest,
        SystemEventKind::ProcessRestarted,
        ProcessCode::Logger
    ));
    assert!(rest_last > cut_last);
    // The death is stamped with the tick it happened at (the newest state), not with the
    // start of the trial it happened in; the cut file was flushed up to before it.
    let died = rest
        .system_events
        .iter()
        .find(|e| {
            e.kind == SystemEventKind::ProcessDied.code() && e.process == ProcessCode::Logger.code()
        })
        .expect("the logger's death is recorded");
    assert!(
        died.tick >= cut_last && died.tick <= rest_first + 1100,
        "died at tick {} (cut file to {cut_last}, successor from {rest_first})",
        died.tick
    );
    // The last line names every file of the session, the cut one as it was left.
    let complete = lines
        .lines()
        .find(|l| l.contains("session complete:"))
        .expect("a last line");
    assert!(
        complete.contains("-1.mcap (complete)") && complete.contains(".mcap.partial (cut short"),
        "{complete}"
    );
    // Together the two files hold every tick of every per-tick topic.
    fn union(a: impl Iterator<Item = u64>, b: impl Iterator<Item = u64>) -> Vec<u64> {
        let set: std::collections::BTreeSet<u64> = a.chain(b).collect();
        set.into_iter().collect()
    }
    let all = |v: Vec<u64>| contiguous(v).expect("no tick missing");
    let whole = (0, rest_last);
    assert_eq!(
        all(union(
            recovered.states.iter().map(|m| m.tick),
            rest.states.iter().map(|m| m.tick)
        )),
        whole
    );
    assert_eq!(
        all(union(
            recovered.students.iter().map(|m| m.tick),
            rest.students.iter().map(|m| m.tick)
        )),
        whole
    );
    assert_eq!(
        all(union(
            recovered.agents.iter().map(|m| m.tick),
            rest.agents.iter().map(|m| m.tick)
        )),
        whole
    );
    assert_eq!(
        all(union(
            recovered.applied.iter().map(|m| m.tick),
            rest.applied.iter().map(|m| m.tick)
        )),
        whole
    );
}

#[test]
fn sigterm_to_the_supervisor_ends_every_child_and_finalises_the_recording() {
    let (mut up, _dir) = start_long("sigterm");
    let pids = up.all_pids();
    assert_eq!(pids.len(), 5, "{:?}", up.lines());
    kill(Pid::from_raw(up.child.id() as i32), Signal::SIGTERM).unwrap();
    let status = up.wait(Duration::from_secs(60)).unwrap();
    assert_eq!(status.code(), Some(130), "{}", up.lines().join("\n"));
    std::thread::sleep(Duration::from_millis(100));
    for pid in pids {
        assert!(!alive(pid), "process {pid} outlived the supervisor");
    }
    let rec = Recording::read(&up.recording()).expect("finalised on SIGTERM");
    let (first, last) = contiguous(rec.states.iter().map(|s| s.tick)).unwrap();
    assert_eq!(first, 0);
    assert!(last > 0);
    assert!(
        !rec.coach_events
            .iter()
            .any(|e| e.kind == CoachEventKind::SessionEnd.code()),
        "the session was cut short, not completed"
    );
}

/// After a stop, the recording has its final name and nothing is left beside it.
fn finished_alone(up: &Up) -> Recording {
    let rec = Recording::read(&up.recording())
        .unwrap_or_else(|e| panic!("{e:#}\n{}", up.lines().join("\n")));
    for left in [up.partial(), ordering(&up.recording())] {
        assert!(!left.exists(), "{} left", left.display());
    }
    rec
}

fn ordering(output: &std::path::Path) -> std::path::PathBuf {
    let mut p = output.as_os_str().to_owned();
    p.push(".ordering");
    p.into()
}

/// Issue 21, item 3: the logger's end-of-session rewrite of a large recording takes longer
/// than the seconds a stopping process gets (a 59 MB file was killed 5 s into it); it is
/// given the time its size needs. The delay stands for the large file.
#[test]
fn a_stop_gives_the_logger_the_time_its_rewrite_needs() {
    let (up, said) = stopped_with_a_slow_rewrite("slow-finish", "7000");
    assert!(said.contains("in canonical order: waiting up to"), "{said}");
    assert!(!said.contains("killing it"), "{said}");
    finished_alone(&up);
}

/// A long session stopped with SIGTERM, its logger's rewrite delayed by `delay_ms`: exit 130;
/// the session and what the supervisor said.
fn stopped_with_a_slow_rewrite(tag: &str, delay_ms: &str) -> (Up, String) {
    let env = [("ZCOACH_FAULT_FINISH_DELAY_MS", delay_ms)];
    let (mut up, _dir) = start_long_with_env(tag, &env);
    kill(Pid::from_raw(up.child.id() as i32), Signal::SIGTERM).unwrap();
    let status = up.wait(Duration::from_secs(60)).unwrap();
    let said = up.lines().join("\n");
    assert_eq!(status.code(), Some(130), "{said}");
    (up, said)
}

/// Issue 21, item 3: a rewrite that does not finish in its time is killed, and the finished
/// `.partial` becomes the recording as it is: the next start is not refused over it.
#[test]
fn a_rewrite_that_cannot_finish_publishes_the_finished_recording_as_written() {
    let (up, said) = stopped_with_a_slow_rewrite("stuck-finish", "600000");
    assert!(said.contains("published as written"), "{said}");
    let rec = finished_alone(&up);
    let (first, last) = contiguous(rec.states.iter().map(|s| s.tick)).unwrap();
    assert!(first == 0 && last > 0);
}

/// `zcoach up` with arguments that must be refused: non-zero exit, the message, nothing
/// started, no recording.
fn refused(args: &[&str], expect: &[&str]) {
    let dir = scratch("refused");
    let out = Command::new(bin("zcoach"))
        .arg("up")
        .args(["--session", &unique_session("refused"), "--out"])
        .arg(&dir)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "accepted {args:?}:\n{stderr}");
    for e in expect {
        assert!(stderr.contains(e), "{args:?}: no {e:?} in:\n{stderr}");
    }
    assert!(
        !stderr.contains("started "),
        "processes were started:\n{stderr}"
    );
    let any_mcap = std::fs::read_dir(&dir)
        .unwrap()
        .any(|e| e.unwrap().path().to_string_lossy().contains(".mcap"));
    assert!(!any_mcap, "a recording was created");
}

#[test]
fn bad_input_is_refused_before_anything_starts() {
    let dir = scratch("bad-config");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "seed = 1\ntime_limit = \"fast\"\n").unwrap();
    refused(
        &["--study", bad.to_str().unwrap()],
        &["bad.toml", "line 2", "time_limit"],
    );
    let unknown = dir.join("unknown.toml");
    std::fs::write(&unknown, "seed = 1\nlaps = 3\n").unwrap();
    refused(
        &["--study", unknown.to_str().unwrap()],
        &["unknown.toml", "laps"],
    );
    let negative = dir.join("negative.toml");
    std::fs::write(&negative, "practice_duration = -5.0\n").unwrap();
    refused(
        &["--study", negative.to_str().unwrap()],
        &["negative.toml", "practice_duration"],
    );
    refused(
        &["--study", "/nonexistent/study.toml"],
        &["cannot read study config", "/nonexistent/study.toml"],
    );
    refused(
        &["--input", "wheel"],
        &["unknown input source \"wheel\"", "simulated"],
    );
    refused(&["--participant", "no spaces please"], &["participant id"]);
    // Blocked randomisation allocates by the id's number: an id without one is refused, and
    // a block that cannot hold every condition equally often names the field.
    let blocked = dir.join("blocked.toml");
    std::fs::write(
        &blocked,
        "[randomisation]\nmethod = \"blocked\"\nblock = 4\n",
    )
    .unwrap();
    refused(
        &[
            "--study",
            blocked.to_str().unwrap(),
            "--participant",
            "Alice",
        ],
        &["\"Alice\"", "sequence number"],
    );
    let odd = dir.join("odd-block.toml");
    std::fs::write(&odd, "[randomisation]\nmethod = \"blocked\"\nblock = 3\n").unwrap();
    refused(
        &["--study", odd.to_str().unwrap()],
        &[
            "odd-block.toml",
            "randomisation.block",
            "multiple of the 4 conditions",
        ],
    );
    refused(
        &["--track", "/nonexistent/track.xodr"],
        &["cannot read track"],
    );
}

#[test]
fn real_time_at_60_hz_holds_a_late_command_and_counts_it() {
    let dir = scratch("realtime");
    // Five 1.5 s trials at 60 Hz: 91 ticks of 1/60 s each, 7.6 s of wall time.
    let study = short_study(&dir, 1.5, 1.5, "self-practice");
    let session = unique_session("realtime");
    let mut up = Up::start(
        &dir,
        &session,
        "P-02",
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
    let running_at = std::time::Instant::now();
    // Freeze the SA process for 0.3 s in the middle of the second 1.5 s trial (not at a trial
    // boundary, where the sim waits for the coach anyway): about 18 periods without a command.
    std::thread::sleep(Duration::from_millis(2100));
    let sa = Pid::from_raw(up.pid_of("sa").unwrap());
    kill(sa, Signal::SIGSTOP).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    kill(sa, Signal::SIGCONT).unwrap();
    assert!(
        up.wait(Duration::from_secs(120)).unwrap().success(),
        "{}",
        up.lines().join("\n")
    );
    let wall = running_at.elapsed().as_secs_f64();
    let rec = Recording::read(&up.recording()).unwrap();
    let (first, last) = contiguous(rec.states.iter().map(|s| s.tick)).unwrap();
    let ticks = last - first + 1;
    assert_eq!(ticks, 5 * 91, "1.5 s trials of 1/60 s ticks");
    assert!(
        wall >= 0.95 * ticks as f64 / 60.0,
        "{ticks} ticks in {wall:.2} s: faster than real time"
    );
    // Sim time in the file is 1/60 s per tick.
    let last_time = rec
        .log_times
        .iter()
        .filter(|(topic, _)| topic == "sim/state")
        .map(|(_, t)| *t)
        .max()
        .unwrap();
    assert_eq!(last_time, ((last as f64 / 60.0) * 1e9).round() as u64);
    // In real time too the file is in log-time order (issue 13, item 5).
    let backwards = rec.log_times.windows(2).filter(|w| w[1].1 < w[0].1).count();
    assert_eq!(backwards, 0, "log time went backwards {backwards} times");
    assert_eq!(rec.metadata["run"]["rate_hz"], "60");
    let stats: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("logs").join(&session).join("sim-stats.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(stats["clock"], "realtime");
    let late = stats["late_commands"].as_u64().unwrap();
    let held = rec.states.iter().filter(|s| s.held == 1).count() as u64;
    assert!(
        (10..=40).contains(&late),
        "the frozen SA made {late} commands late"
    );
    assert_eq!(
        held, late,
        "every held step is flagged on the state it led to"
    );
}

#[test]
fn a_gamepad_session_without_a_device_fails_cleanly_before_the_study_starts() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mapping = root.join("config/input/g29.toml");
    let dir = scratch("no-device");
    let mut up = Up::start(
        &dir,
        &unique_session("no-device"),
        "P-01",
        // No viewer: a person would drive, and rerun is on the PATH in CI.
        &[
            "--input",
            &format!("gamepad:{}", mapping.display()),
            "--no-view",
        ],
    )
    .unwrap();
    let status = up.wait(Duration::from_secs(60)).unwrap();
    let lines = up.lines().join("\n");
    assert!(!status.success(), "{lines}");
    assert!(lines.contains("input ended before it was ready"), "{lines}");
    assert!(
        lines.contains("no game controller or wheel connected"),
        "{lines}"
    );
    assert!(
        up.pid_of("coach").is_none(),
        "the study must not start: {lines}"
    );
    std::thread::sleep(Duration::from_millis(100));
    for pid in up.all_pids() {
        assert!(!alive(pid), "process {pid} left running");
    }
    // Issue 21, item 6: no tick ran, so no (empty, "complete") recording is left, and the
    // same command fails for the same reason, not over a file the first run left.
    assert!(lines.contains("no recording was written"), "{lines}");
    assert!(!up.recording().exists() && !up.partial().exists());
    let mut again = Up::start(
        &dir,
        &up.session,
        "P-01",
        &[
            "--input",
            &format!("gamepad:{}", mapping.display()),
            "--no-view",
        ],
    )
    .unwrap();
    assert!(!again.wait(Duration::from_secs(60)).unwrap().success());
    let lines = again.lines().join("\n");
    assert!(
        lines.contains("no game controller or wheel connected") && !lines.contains("exists"),
        "{lines}"
    );
}

#[test]
fn stale_resources_of_a_killed_set_are_cleaned_on_the_next_start() {
    let (mut up, dir) = start_long("stale");
    // Kill everything outright, children first (a dying supervisor would SIGTERM them).
    let pids = up.all_pids();
    for pid in &pids {
        kill(Pid::from_raw(*pid), Signal::SIGKILL).unwrap();
    }
    kill(Pid::from_raw(up.child.id() as i32), Signal::SIGKILL).unwrap();
    let _ = up.wait(Duration::from_secs(10));
    std::thread::sleep(Duration::from_millis(100));
    // The same session again: its iceoryx2 services still hold the dead processes' nodes.
    let short = short_study(&dir, 2.0, 2.0, "self-practice");
    let mut again = Up::start(
        &dir,
        &up.session,
        "P-09",
        &["--study", short.to_str().unwrap()],
    )
    .unwrap();
    let status = again.wait(Duration::from_secs(120)).unwrap();
    let lines = again.lines().join("\n");
    assert!(status.success(), "{lines}");
    // Nothing of the session is alive: its domain is reset (the dead nodes' files with it).
    assert!(
        lines.contains("left in its iceoryx2 domain")
            || lines.contains("removed stale resources of"),
        "{lines}"
    );
    assert!(Recording::read(&again.recording()).is_ok());
}

#[test]
fn a_dead_sim_fails_the_session_for_good_and_stops_the_set() {
    let (mut up, _dir) = start_long("kill-sim");
    let pids = up.all_pids();
    let sim = up.pid_of("sim").expect("sim pid");
    kill(Pid::from_raw(sim), Signal::SIGKILL).unwrap();
    let status = up.wait(Duration::from_secs(60)).unwrap();
    let lines = up.lines().join("\n");
    assert_eq!(status.code(), Some(1), "{lines}");
    assert!(
        lines.contains("sim failed (signal 9, 0 restarts)"),
        "{lines}"
    );
    assert_eq!(
        lines.matches("started sim (pid").count(),
        1,
        "the sim is not restarted"
    );
    std::thread::sleep(Duration::from_millis(100));
    for pid in pids {
        assert!(!alive(pid), "process {pid} left running");
    }
    // The logger was stopped in order: the recording up to the failure is finalised.
    let rec = Recording::read(&up.recording()).expect("finalised after the failure");
    assert!(
        rec.system_events
            .iter()
            .any(|e| e.kind == SystemEventKind::ProcessFailed.code()
                && e.process == ProcessCode::Sim.code())
    );
}

#[test]
fn an_sa_that_keeps_dying_fails_the_session_after_its_restarts() {
    let dir = scratch("sa-restarts");
    let study = long_study(&dir);
    let mut up = Up::start(
        &dir,
        &unique_session("sa-restarts"),
        "P-02",
        &["--study", study.to_str().unwrap(), "--max-restarts", "1"],
    )
    .unwrap();
    up.wait_for_line("running", Duration::from_secs(120))
        .unwrap();
    let first = up.pid_of("sa").unwrap();
    kill(Pid::from_raw(first), Signal::SIGKILL).unwrap();
    // Wait for the restart, then kill the new one too.
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    while up.pid_of("sa") == Some(first) {
        assert!(std::time::Instant::now() < deadline, "no restart");
        std::thread::sleep(Duration::from_millis(10));
    }
    kill(Pid::from_raw(up.pid_of("sa").unwrap()), Signal::SIGKILL).unwrap();
    let status = up.wait(Duration::from_secs(60)).unwrap();
    let lines = up.lines().join("\n");
    assert_eq!(status.code(), Some(1), "{lines}");
    assert!(
        lines.contains("sa failed (signal 9, 1 restarts)"),
        "{lines}"
    );
}

/// A process killed in one session stays for that session's clean-up: a process starting in
/// another session (which cleans dead nodes on creation) must not remove it, or a killed
/// logger's successor could find its publishers already unblocked and ticks gone.
#[test]
fn a_process_killed_in_one_session_is_left_for_that_session_to_clean() {
    use zcoach_runtime::bus::Bus;
    let dir = scratch("domains");
    let (a, b) = (unique_session("domain-a"), unique_session("domain-b"));
    let probe = Bus::with_cleanup(&a, "probe", false).unwrap();
    let mut logger = Command::new(bin("zcoach-logger"))
        .args(["--session", &a, "--output"])
        .arg(dir.join("a.mcap"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Killed once it has opened every service (a half-opened service may not be cleanable).
    let mut ready = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(logger.stdout.take().unwrap()),
        &mut ready,
    )
    .unwrap();
    assert_eq!(ready.trim(), "READY logger");
    assert_eq!(probe.node_counts(), (2, 0), "the probe and the logger");
    kill(Pid::from_raw(logger.id() as i32), Signal::SIGKILL).unwrap();
    logger.wait().unwrap();
    assert_eq!(
        probe.node_counts(),
        (1, 1),
        "the killed logger is a dead node"
    );

    let _neighbour = Bus::new(&b, "neighbour").unwrap();
    assert_eq!(
        probe.node_counts(),
        (1, 1),
        "a process starting in another session removed this session's dead logger"
    );
    let (cleaned, failed) = probe.clean_dead_nodes();
    assert_eq!((cleaned, failed), (1, 0));
    assert_eq!(probe.node_counts(), (1, 0));
}

/// Issue 21, item 9: a second `zcoach up` of a running session whose lock it cannot see (it
/// runs with another TMPDIR) is refused by the live processes it finds, and the message does
/// not call the live session a killed one.
#[test]
fn a_session_running_under_another_tmpdir_is_named_as_running_not_killed() {
    let (mut up, dir) = start_long("other-tmpdir");
    let elsewhere = dir.join("tmp");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let mut second = Up::start_with_env(
        &dir.join("second"),
        &up.session,
        "P-03",
        &[],
        &[("TMPDIR", elsewhere.to_str().unwrap())],
    )
    .unwrap();
    let status = second.wait(Duration::from_secs(60)).unwrap();
    let lines = second.lines().join("\n");
    assert_eq!(status.code(), Some(1), "{lines}");
    assert!(
        lines.contains("processes still running: another `zcoach up` of this session"),
        "{lines}"
    );
    kill(Pid::from_raw(up.child.id() as i32), Signal::SIGTERM).unwrap();
    assert_eq!(up.wait(Duration::from_secs(60)).unwrap().code(), Some(130));
}
