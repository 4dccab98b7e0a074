//! zcoach-bench: the lockstep control loop through the real processes, measured in the same
//! run as its floor.
//!
//! - floor: a bare iceoryx2 ping-pong between two processes (this binary and a copy of itself)
//!   over the same typed topics and the same wake-up (wait set on the topics' events) as the
//!   process set; one round trip is two hops.
//! - loop: `zcoach-supervisor` runs one 3-minute baseline trial with the logger on; the sim
//!   reports, per tick, the time from publishing `sim/state` to receiving `sa/applied` (three
//!   hops: state -> input -> SA -> sim, with the student model, agent and blend computed on
//!   the way), and the trial's wall time.
//!
//! Targets (issue 3): loop p50 within 2x of three raw hops (1.5 round trips) of the floor, and
//! the 3,600-tick trial in under 2 s of wall time.

mod live;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use core::time::Duration;
use iceoryx2::prelude::ZeroCopySend;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;
use zcoach_runtime::timing::LatencySummary;
use zcoach_runtime::{Bus, Flow, Publisher, Subscriber, run_event_loop};
use zcoach_schemas::Message;

#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable, ZeroCopySend)]
#[type_name("zcoach_bench/Ping")]
#[repr(C)]
struct Ping {
    tick: u64,
}

#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable, ZeroCopySend)]
#[type_name("zcoach_bench/Pong")]
#[repr(C)]
struct Pong {
    tick: u64,
}

impl Message for Ping {
    const TOPIC: &'static str = "bench/ping";
    const SCHEMA_NAME: &'static str = "zcoach_bench/msg/Ping";
    const SCHEMA: &'static str = "uint64 tick\n";
    fn tick(&self) -> u64 {
        self.tick
    }
}

impl Message for Pong {
    const TOPIC: &'static str = "bench/pong";
    const SCHEMA_NAME: &'static str = "zcoach_bench/msg/Pong";
    const SCHEMA: &'static str = "uint64 tick\n";
    fn tick(&self) -> u64 {
        self.tick
    }
}

#[derive(Parser)]
#[command(
    name = "zcoach-bench",
    about = "Z-COACH control-loop latency benchmark"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Floor and loop in one run; prints a table and writes JSON.
    All {
        /// Ping-pong round trips measured (after 1,000 of warm-up).
        #[arg(long, default_value_t = 20_000)]
        round_trips: u64,
        /// Where the session and the JSON go.
        #[arg(long, default_value = "target/bench-loop")]
        out: PathBuf,
    },
    /// The live viewer's cost: real-time sessions at each rate without and with the
    /// driver's view (latency, jitter, the viewer's lag, frames skipped, its CPU share).
    Live {
        /// Length of each session's trial (s).
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
        /// Control rates (Hz).
        #[arg(long, value_delimiter = ',', default_values_t = [20.0, 60.0])]
        rates: Vec<f64>,
        /// Sessions per rate and condition (alternating), their samples pooled.
        #[arg(long, default_value_t = 2)]
        repeats: u32,
        /// Where the sessions and the JSON go.
        #[arg(long, default_value = "target/bench-live")]
        out: PathBuf,
    },
    /// The ping side of the floor alone.
    Floor {
        #[arg(long, default_value_t = 20_000)]
        round_trips: u64,
    },
    /// The echo side of the floor (started by `floor`).
    #[command(hide = true)]
    Pong { session: String },
}

const WARMUP: u64 = 1_000;

fn pong(session: &str) -> Result<()> {
    let bus = Bus::new(session, "bench-pong")?;
    let pings: Subscriber<Ping> = bus.subscriber()?;
    let mut pongs: Publisher<Pong> = bus.publisher()?;
    println!("READY pong");
    run_event_loop(&[pings.listener()], None, Duration::from_secs(5), |_| {
        let mut stop = false;
        while let Some(p) = pings.receive()? {
            if p.tick == u64::MAX {
                stop = true;
            } else {
                pongs.send(&Pong { tick: p.tick })?;
            }
        }
        Ok(if stop { Flow::Stop } else { Flow::Continue })
    })?;
    Ok(())
}

fn floor(round_trips: u64) -> Result<LatencySummary> {
    let session = format!("bench-{}", std::process::id());
    let bus = Bus::new(&session, "bench-ping")?;
    let pongs: Subscriber<Pong> = bus.subscriber()?;
    let mut pings: Publisher<Ping> = bus.publisher()?;
    let mut child = Command::new(std::env::current_exe()?)
        .args(["pong", &session])
        .stdout(Stdio::piped())
        .spawn()
        .context("start the pong process")?;
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stdout.take().expect("piped")),
        &mut line,
    )?;
    if !line.starts_with("READY") {
        bail!("pong process did not start: {line:?}");
    }
    let total = WARMUP + round_trips;
    let mut samples = Vec::with_capacity(round_trips as usize);
    let mut next = 0u64;
    let mut sent_at = Instant::now();
    pings.send(&Ping { tick: next })?;
    run_event_loop(&[pongs.listener()], None, Duration::from_secs(5), |_| {
        while let Some(p) = pongs.receive()? {
            if p.tick != next {
                continue;
            }
            if next >= WARMUP {
                samples.push(sent_at.elapsed().as_nanos() as u64);
            }
            next += 1;
            if next == total {
                return Ok(Flow::Stop);
            }
            sent_at = Instant::now();
            pings.send(&Ping { tick: next })?;
        }
        Ok(Flow::Continue)
    })?;
    pings.send(&Ping { tick: u64::MAX })?;
    child.wait()?;
    LatencySummary::of(&mut samples).context("no round trips measured")
}

/// The part of the sim's `--stats` file used here.
#[derive(serde::Deserialize)]
struct SimStats {
    loop_latency: Option<LatencySummary>,
    trials: Vec<TrialTiming>,
}

#[derive(serde::Deserialize)]
struct TrialTiming {
    ticks: u64,
    wall_s: f64,
}

fn session_loop(out: &Path) -> Result<SimStats> {
    let bin_dir = std::env::current_exe()?
        .parent()
        .context("bin dir")?
        .to_path_buf();
    std::fs::create_dir_all(out)?;
    let study = out.join("bench-study.toml");
    std::fs::write(
        &study,
        "# One 3-minute unassisted trial.\nseed = 1\ntime_limit = 180.0\n\n[trials]\nbaseline = 1\nassisted = 0\nunassisted = 0\npractice = 0\nevaluation = 0\n",
    )?;
    let session = format!("bench-loop-{}", std::process::id());
    let status = Command::new(bin_dir.join("zcoach-supervisor"))
        .args(["--session", &session, "--participant", "BENCH", "--study"])
        .arg(&study)
        .arg("--out")
        .arg(out)
        .status()
        .context("run zcoach-supervisor")?;
    if !status.success() {
        bail!("the benchmark session failed ({status})");
    }
    let stats = out.join("logs").join(&session).join("sim-stats.json");
    let text =
        std::fs::read_to_string(&stats).with_context(|| format!("read {}", stats.display()))?;
    Ok(serde_json::from_str(&text)?)
}

#[derive(Serialize)]
struct Report {
    machine: String,
    floor_round_trip: LatencySummary,
    three_raw_hops_p50_us: f64,
    loop_latency: LatencySummary,
    loop_p50_over_three_hops: f64,
    trial_ticks: u64,
    trial_wall_s: f64,
    ticks_per_s: f64,
}

pub(crate) fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(0);
    format!("{cores} cores, {cpu}")
}

fn all(round_trips: u64, out: &Path) -> Result<()> {
    let floor = floor(round_trips)?;
    let sim = session_loop(out)?;
    let trial = sim.trials.first().context("the session ran no trial")?;
    let lat = sim.loop_latency.context("no loop latency measured")?;
    let hops3 = 1.5 * floor.p50_us;
    let report = Report {
        machine: machine(),
        floor_round_trip: floor,
        three_raw_hops_p50_us: hops3,
        loop_latency: lat,
        loop_p50_over_three_hops: lat.p50_us / hops3,
        trial_ticks: trial.ticks,
        trial_wall_s: trial.wall_s,
        ticks_per_s: trial.ticks as f64 / trial.wall_s,
    };
    println!("machine: {}", report.machine);
    println!(
        "floor, iceoryx2 ping-pong round trip (2 hops): p50 {:.1} us, p99 {:.1} us ({} samples)",
        floor.p50_us, floor.p99_us, floor.samples
    );
    println!(
        "three raw hops (1.5 round trips) at p50:      {:.1} us",
        hops3
    );
    println!(
        "control loop state -> input -> sa -> sim:       p50 {:.1} us, p99 {:.1} us ({} ticks)",
        lat.p50_us, lat.p99_us, lat.samples
    );
    println!(
        "loop p50 / three raw hops:                      {:.2} (target <= 2)",
        report.loop_p50_over_three_hops
    );
    println!(
        "lockstep trial with logger: {} ticks in {:.3} s ({:.0} ticks/s; target: 3,600 ticks < 2 s)",
        trial.ticks, trial.wall_s, report.ticks_per_s
    );
    let json = out.join("bench-loop.json");
    std::fs::write(&json, serde_json::to_string_pretty(&report)?)?;
    println!("written: {}", json.display());
    Ok(())
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Cmd::All { round_trips, out } => all(round_trips, &out),
        Cmd::Live {
            seconds,
            rates,
            repeats,
            out,
        } => live::live(seconds, &rates, repeats, &out),
        Cmd::Floor { round_trips } => floor(round_trips).map(|s| {
            println!(
                "round trip: p50 {:.1} us, p99 {:.1} us, max {:.1} us ({} samples)",
                s.p50_us, s.p99_us, s.max_us, s.samples
            );
        }),
        Cmd::Pong { session } => pong(&session),
    };
    match r {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("zcoach-bench: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
