//! zcoach-sa: shared autonomy. For every `sim/state` and the student's command for the same
//! tick, runs core's agent (in every mode, so its command is always recorded) and core's blend
//! with the alphas of the coach's current command, and publishes `sa/agent` then `sa/applied`.

use anyhow::Result;
use clap::Parser;
use core::time::Duration;
use std::collections::{BTreeMap, VecDeque};
use std::process::ExitCode;
use std::sync::Arc;
use zcoach_core::blend::Blend;
use zcoach_core::drivers::Observation;
use zcoach_core::expert::RacePlan;
use zcoach_core::session::{agent, expert_demonstrations};

use zcoach_runtime::convert::{blend_of, student_controls, vehicle_state};
use zcoach_runtime::resume::states_to_skip;
use zcoach_runtime::{Bus, CommonArgs, Flow, Publisher, Subscriber, Wake, ready, run_event_loop};
use zcoach_schemas::codes::{ModeCode, NO_CHANNEL};
use zcoach_schemas::{AgentCommand, AppliedCommand, CoachCommand, SimState, StudentInput};

#[derive(Parser, Debug)]
#[command(name = "zcoach-sa", about = "Z-COACH shared-autonomy process")]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// Successor of a process that died (the supervisor's restart): answer only the newest
    /// state of the history it receives.
    #[arg(long)]
    resume: bool,
}

fn run(cli: Cli) -> Result<()> {
    let config = cli.common.study()?;
    let track = cli.common.track()?;
    let car = cli.common.car()?;
    let period = car.control_period;
    let plan = Arc::new(RacePlan::compute(&track, &car));
    let mut agent = agent(
        expert_demonstrations(&track, &car, plan, config.seed),
        period,
    );
    let bus = Bus::new(&cli.common.session, "sa")?;
    let states: Subscriber<SimState> = bus.subscriber()?;
    let students: Subscriber<StudentInput> = bus.subscriber()?;
    let commands: Subscriber<CoachCommand> = bus.subscriber()?;
    let mut agent_out: Publisher<AgentCommand> = bus.publisher()?;
    let mut applied_out: Publisher<AppliedCommand> = bus.publisher()?;
    ready::announce("sa");
    // Each trial's command and the blend it asks for, built once when the command arrives.
    let mut trial_commands: BTreeMap<u32, (CoachCommand, Blend)> = BTreeMap::new();
    let mut pending_states: VecDeque<SimState> = VecDeque::new();
    let mut pending_students: VecDeque<StudentInput> = VecDeque::new();
    let mut current: Option<(u32, u32)> = None;
    let mut first = true;
    run_event_loop(
        &[states.listener(), students.listener(), commands.listener()],
        None,
        Duration::from_millis(50),
        |wake| {
            let mut finished = false;
            commands.drain(|c| {
                finished |= c.finished == 1;
                trial_commands.insert(c.trial, (c, blend_of(&c)));
            })?;
            let before = pending_states.len();
            states.drain(|s| pending_states.push_back(s))?;
            students.drain(|s| pending_students.push_back(s))?;
            // A restarted SA answers only the newest state of the replayed history.
            if first && pending_states.len() > before {
                let skip = states_to_skip(pending_states.len(), first, cli.resume);
                pending_states.drain(..skip);
                first = false;
            }
            while let Some(state) = pending_states.front().copied() {
                while pending_students
                    .front()
                    .is_some_and(|u| u.tick < state.tick)
                {
                    pending_students.pop_front();
                }
                let Some(student) = pending_students.front().copied() else {
                    break;
                };
                if student.tick != state.tick {
                    pending_states.pop_front(); // its student command never came
                    continue;
                }
                let Some((cmd, blend)) = trial_commands.get(&state.trial).copied() else {
                    break;
                };
                pending_states.pop_front();
                pending_students.pop_front();
                if current != Some((state.trial, state.run)) {
                    agent.reset();
                    current = Some((state.trial, state.run));
                }
                let vs = vehicle_state(&state);
                let obs = Observation {
                    tick: state.run_tick,
                    time: state.run_tick as f64 * period,
                    state: &vs,
                    track_s: state.s,
                    track_d: state.d,
                };
                let out = agent.act(&obs);
                let blended = blend.apply(
                    student_controls(&student),
                    out.controls,
                    out.distance_to_expert,
                );
                agent_out.send(&AgentCommand {
                    tick: state.tick,
                    steer: out.controls.steer,
                    throttle: out.controls.throttle,
                    brake: out.controls.brake,
                    distance_to_expert: out.distance_to_expert,
                    target_speed: out.target_speed,
                    target_x: out.route_target.x,
                    target_y: out.route_target.y,
                    trial: state.trial,
                    reserved: 0,
                })?;
                applied_out.send(&AppliedCommand {
                    tick: state.tick,
                    steer: blended.applied.steer,
                    throttle: blended.applied.throttle,
                    brake: blended.applied.brake,
                    alpha_steer: blended.alphas.steer,
                    alpha_throttle: blended.alphas.throttle,
                    alpha_brake: blended.alphas.brake,
                    trial: state.trial,
                    mode: cmd.mode,
                    skill: if cmd.mode == ModeCode::SkillSa.code() {
                        cmd.skill
                    } else {
                        NO_CHANNEL
                    },
                    forced_student: blended.forced_student as u8,
                    reset_request: student.reset_request,
                })?;
            }
            if wake == Wake::Idle {
                agent_out.update_connections()?;
                applied_out.update_connections()?;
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
            zcoach_runtime::elog!("zcoach-sa: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
