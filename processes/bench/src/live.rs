//! `zcoach-bench live`: what the live viewer costs the loop, in one run. For each rate (20 and
//! 60 Hz by default) real-time sessions of a single unassisted trial are run without the
//! viewer and with the driver's view on, alternately (`--repeats` pairs, their samples
//! pooled: a p99 of one minute at 20 Hz rests on 12 ticks); from the sim's stats: the control-loop latency
//! (state -> input -> SA -> sim) and the tick jitter (|interval - period|); from the viewer's:
//! frames sent and skipped, its CPU time over its wall time, and, paired by tick on the
//! machine's monotonic clock, the lag from the sim's `sim/state` publish to the viewer's rerun
//! log call for that tick.
//!
//! The viewer streams to a rerun gRPC server (`rerun --serve-grpc`, no window, at the viewer's
//! priority as a viewer it spawned would be) when `rerun` is on the PATH, as it would to a
//! viewer on the same machine, else to an .rrd file; the sink is printed. Targets (issue 15): p99 latency and jitter with the viewer within 10 % of the run
//! without it; the lag's p99 below one frame at 60 Hz (16.7 ms).

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use zcoach_runtime::timing::{LatencySummary, TickTime, tick_lags};

/// The part of the sim's `--stats` file read here.
#[derive(Deserialize)]
struct SimStats {
    ticks: u64,
    late_commands: u64,
    #[serde(default)]
    state_published_ns: Vec<TickTime>,
    #[serde(default)]
    latency_samples_ns: Vec<u64>,
    #[serde(default)]
    jitter_samples_ns: Vec<u64>,
}

#[derive(Deserialize)]
struct ViewerView {
    frames_sent: u64,
    frames_skipped: u64,
    #[serde(default)]
    logged_ns: Vec<TickTime>,
}

#[derive(Deserialize)]
struct ViewerStats {
    views: Vec<ViewerView>,
    cpu_s: f64,
    wall_s: f64,
}

/// One session's samples.
#[derive(Default)]
struct Samples {
    sessions: u32,
    ticks: u64,
    late_commands: u64,
    latency_ns: Vec<u64>,
    jitter_ns: Vec<u64>,
    lag_ns: Vec<u64>,
    frames_sent: u64,
    frames_skipped: u64,
    cpu_s: f64,
    wall_s: f64,
}

impl Samples {
    fn add(&mut self, other: Samples) {
        self.sessions += other.sessions;
        self.ticks += other.ticks;
        self.late_commands += other.late_commands;
        self.latency_ns.extend(other.latency_ns);
        self.jitter_ns.extend(other.jitter_ns);
        self.lag_ns.extend(other.lag_ns);
        self.frames_sent += other.frames_sent;
        self.frames_skipped += other.frames_skipped;
        self.cpu_s += other.cpu_s;
        self.wall_s += other.wall_s;
    }

    fn summary(mut self, rate_hz: f64, viewer: bool) -> Result<Run> {
        Ok(Run {
            rate_hz,
            viewer,
            sessions: self.sessions,
            ticks: self.ticks,
            late_commands: self.late_commands,
            loop_latency: LatencySummary::of(&mut self.latency_ns)
                .context("no loop latency measured")?,
            tick_jitter: LatencySummary::of(&mut self.jitter_ns)
                .context("no tick jitter measured")?,
            viewer_lag: LatencySummary::of(&mut self.lag_ns),
            frames_sent: viewer.then_some(self.frames_sent),
            frames_skipped: viewer.then_some(self.frames_skipped),
            viewer_cpu_share: viewer.then(|| self.cpu_s / self.wall_s.max(1e-9)),
        })
    }
}

/// The pooled numbers of one rate with or without the viewer.
#[derive(Serialize)]
pub struct Run {
    rate_hz: f64,
    viewer: bool,
    sessions: u32,
    ticks: u64,
    late_commands: u64,
    loop_latency: LatencySummary,
    tick_jitter: LatencySummary,
    viewer_lag: Option<LatencySummary>,
    frames_sent: Option<u64>,
    frames_skipped: Option<u64>,
    /// The viewer process's CPU time over its wall time (1.0 = one core busy).
    viewer_cpu_share: Option<f64>,
}

#[derive(Serialize)]
struct Report {
    machine: String,
    sink: String,
    seconds: f64,
    repeats: u32,
    runs: Vec<Run>,
}

/// The viewer process's nice value (`zcoach-viewer`'s own).
const VIEWER_NICE: i32 = 10;

/// A rerun gRPC server on a free port, stopped when dropped.
struct RerunServer {
    child: Child,
    url: String,
}

impl RerunServer {
    fn start(log: &Path) -> Option<Self> {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .ok()?
            .local_addr()
            .ok()?
            .port();
        let mut command = Command::new("rerun");
        // At the viewer process's priority, as a viewer it spawns (`--view spawn`) inherits it.
        // SAFETY: between fork and exec only nice(2), which is async-signal-safe.
        unsafe {
            command.pre_exec(|| zcoach_runtime::priority::lower_priority(VIEWER_NICE).map(|_| ()));
        }
        let child = command
            .args(["--serve-grpc", "--port", &port.to_string()])
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(log).ok()?)
            .spawn()
            .ok()?;
        let deadline = Instant::now() + Duration::from_secs(30);
        while Instant::now() < deadline {
            if std::net::TcpStream::connect(("127.0.0.1", port)).is_ok() {
                return Some(Self {
                    child,
                    url: format!("rerun+http://127.0.0.1:{port}/proxy"),
                });
            }
            std::thread::sleep(Duration::from_millis(200));
        }
        None
    }
}

impl Drop for RerunServer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Where the viewer's stream goes in the sessions with it.
enum Sink {
    Server(RerunServer),
    /// An .rrd file per session (a viewer refuses to overwrite one).
    Files,
}

impl Sink {
    fn describe(&self) -> String {
        match self {
            Sink::Server(s) => format!("rerun --serve-grpc ({})", s.url),
            Sink::Files => "an .rrd file per session (no rerun on the PATH)".into(),
        }
    }

    /// The `--view` of session `name`.
    fn view(&self, out: &Path, name: &str) -> String {
        match self {
            Sink::Server(s) => s.url.clone(),
            Sink::Files => out.join(format!("{name}.rrd")).display().to_string(),
        }
    }
}

fn read<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).with_context(|| format!("read {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parse {}", path.display()))
}

fn session(out: &Path, study: &Path, rate: f64, sink: Option<&Sink>, k: u32) -> Result<Samples> {
    let bin_dir = std::env::current_exe()?
        .parent()
        .context("bin dir")?
        .to_path_buf();
    let session = format!(
        "bench-live-{}-{rate}-{k}-{}",
        std::process::id(),
        if sink.is_some() { "view" } else { "plain" }
    );
    let mut command = Command::new(bin_dir.join("zcoach-supervisor"));
    command
        .args(["--session", &session, "--participant", "BENCH", "--study"])
        .arg(study)
        .arg("--out")
        .arg(out)
        .args(["--realtime", "--rate", &rate.to_string(), "--tick-times"]);
    if let Some(sink) = sink {
        command.args(["--view", &sink.view(out, &session)]);
    }
    let status = command
        .stderr(Stdio::null())
        .status()
        .context("run zcoach-supervisor")?;
    if !status.success() {
        bail!(
            "the benchmark session {session} failed ({status}); see its logs under {}",
            out.display()
        );
    }
    let logs = out.join("logs").join(&session);
    let sim: SimStats = read(&logs.join("sim-stats.json"))?;
    let mut samples = Samples {
        sessions: 1,
        ticks: sim.ticks,
        late_commands: sim.late_commands,
        latency_ns: sim.latency_samples_ns,
        jitter_ns: sim.jitter_samples_ns,
        ..Samples::default()
    };
    if sink.is_some() {
        let v: ViewerStats = read(&logs.join("viewer-stats.json"))?;
        let first = v.views.first().context("the viewer had no view")?;
        samples.lag_ns = tick_lags(&sim.state_published_ns, &first.logged_ns);
        samples.frames_sent = first.frames_sent;
        samples.frames_skipped = first.frames_skipped;
        samples.cpu_s = v.cpu_s;
        samples.wall_s = v.wall_s;
    }
    Ok(samples)
}

fn ms(us: f64) -> String {
    format!("{:.2}", us / 1e3)
}

/// Runs the sessions, prints the table, writes `bench-live.json`.
pub fn live(seconds: f64, rates: &[f64], repeats: u32, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out)?;
    let study = out.join("bench-live-study.toml");
    std::fs::write(
        &study,
        format!(
            "# One unassisted trial of {seconds} s.\nseed = 1\ntime_limit = {seconds}\n\n[trials]\nbaseline = 1\nassisted = 0\nunassisted = 0\npractice = 0\nevaluation = 0\n"
        ),
    )?;
    let sink = match RerunServer::start(&out.join("rerun-server.log")) {
        Some(server) => Sink::Server(server),
        None => Sink::Files,
    };
    let mut runs = Vec::new();
    for &rate in rates {
        let (mut off, mut on) = (Samples::default(), Samples::default());
        for k in 0..repeats.max(1) {
            off.add(session(out, &study, rate, None, k)?);
            on.add(session(out, &study, rate, Some(&sink), k)?);
        }
        runs.push(off.summary(rate, false)?);
        runs.push(on.summary(rate, true)?);
    }
    let report = Report {
        machine: crate::machine(),
        sink: sink.describe(),
        seconds,
        repeats: repeats.max(1),
        runs,
    };
    println!("machine: {}", report.machine);
    println!(
        "viewer sink: {}; a {seconds} s real-time trial per session, {} sessions per row \
         (alternating without and with the viewer), samples pooled",
        report.sink, report.repeats
    );
    println!(
        "{:>5} {:>6} {:>6} | {:>9} {:>9} | {:>9} {:>9} | {:>8} {:>8} | {:>7} {:>7} | {:>5}",
        "Hz",
        "viewer",
        "ticks",
        "loop p50",
        "loop p99",
        "jit p50",
        "jit p99",
        "lag p50",
        "lag p99",
        "sent",
        "skipped",
        "CPU"
    );
    for r in &report.runs {
        let lag = r.viewer_lag;
        println!(
            "{:>5} {:>6} {:>6} | {:>9} {:>9} | {:>9} {:>9} | {:>8} {:>8} | {:>7} {:>7} | {:>5}",
            r.rate_hz,
            if r.viewer { "on" } else { "off" },
            r.ticks,
            ms(r.loop_latency.p50_us),
            ms(r.loop_latency.p99_us),
            ms(r.tick_jitter.p50_us),
            ms(r.tick_jitter.p99_us),
            lag.map_or("-".into(), |l| ms(l.p50_us)),
            lag.map_or("-".into(), |l| ms(l.p99_us)),
            r.frames_sent.map_or("-".into(), |n| n.to_string()),
            r.frames_skipped.map_or("-".into(), |n| n.to_string()),
            r.viewer_cpu_share
                .map_or("-".into(), |c| format!("{:.0} %", 100.0 * c)),
        );
    }
    println!(
        "(times in ms; CPU: the viewer process's CPU time over its wall time, 100 % = one core)"
    );
    for pair in report.runs.chunks(2) {
        if let [off, on] = pair {
            let frame_ms = 1e3 / 60.0;
            println!(
                "{} Hz: with the viewer, loop p99 x{:.2}, jitter p99 x{:.2} of the run without (target <= 1.10); lag p99 {} ms (target < {frame_ms:.1} ms)",
                off.rate_hz,
                on.loop_latency.p99_us / off.loop_latency.p99_us,
                on.tick_jitter.p99_us / off.tick_jitter.p99_us,
                on.viewer_lag.map_or("-".into(), |l| ms(l.p99_us)),
            );
        }
    }
    let json = out.join("bench-live.json");
    std::fs::write(&json, serde_json::to_string_pretty(&report)?)?;
    println!("written: {}", json.display());
    Ok(())
}
