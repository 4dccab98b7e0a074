//! zcoach-input: the student's commands, one `input/student` per `sim/state`, from a
//! selectable source. The simulated student is core's pilot with the participant's seeded
//! human errors; it sees exactly the observation an in-process driver would.

use anyhow::Result;
use clap::{Parser, ValueEnum};
use core::time::Duration;
use std::process::ExitCode;
use std::sync::Arc;
use zcoach_core::drivers::{Driver, Observation};
use zcoach_core::expert::RacePlan;
use zcoach_core::session::simulated_student;
use zcoach_core::vehicle::{CONTROL_PERIOD, VehicleParams};
use zcoach_runtime::convert::vehicle_state;
use zcoach_runtime::{Bus, CommonArgs, Flow, Publisher, Subscriber, Wake, ready, run_event_loop};
use zcoach_schemas::codes::InputSourceCode;
use zcoach_schemas::{CoachCommand, SimState, StudentInput};

/// Where the commands come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Source {
    /// Core's simulated novice for this participant (seeded).
    Simulated,
}

#[derive(Parser, Debug)]
#[command(name = "zcoach-input", about = "Z-COACH student input process")]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    #[arg(long, value_enum, default_value = "simulated")]
    source: Source,
}

fn run(cli: Cli) -> Result<()> {
    let config = cli.common.study()?;
    let track = cli.common.track()?;
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(&track, &car));
    let (mut pilot, _profile) = simulated_student(&config, &cli.common.participant, plan, &car);
    let bus = Bus::new(&cli.common.session, "input")?;
    let states: Subscriber<SimState> = bus.subscriber()?;
    let commands: Subscriber<CoachCommand> = bus.subscriber()?;
    let mut out: Publisher<StudentInput> = bus.publisher()?;
    ready::announce("input");
    let mut current: Option<(u32, u32)> = None;
    let mut first = true;
    run_event_loop(
        &[states.listener(), commands.listener()],
        None,
        Duration::from_millis(50),
        |wake| {
            let mut finished = false;
            commands.drain(|c| finished |= c.finished == 1)?;
            let mut batch = Vec::new();
            states.drain(|s| batch.push(s))?;
            // A restarted input answers only the newest state of the replayed history.
            if first && batch.len() > 1 {
                batch.drain(..batch.len() - 1);
            }
            first = batch.is_empty() && first;
            for s in batch {
                if current != Some((s.trial, s.run)) {
                    pilot.reset();
                    current = Some((s.trial, s.run));
                }
                let vs = vehicle_state(&s);
                let obs = Observation {
                    tick: s.run_tick,
                    time: s.run_tick as f64 * CONTROL_PERIOD,
                    state: &vs,
                    track_s: s.s,
                    track_d: s.d,
                };
                let u = pilot.act(&obs);
                out.send(&StudentInput {
                    tick: s.tick,
                    steer: u.steer,
                    throttle: u.throttle,
                    brake: u.brake,
                    trial: s.trial,
                    source: InputSourceCode::Simulated.code(),
                    reset_request: 0,
                    reserved: [0; 2],
                })?;
            }
            if wake == Wake::Idle {
                out.update_connections()?;
            }
            Ok(if finished { Flow::Stop } else { Flow::Continue })
        },
    )?;
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("zcoach-input: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
