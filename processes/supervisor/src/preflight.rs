//! What is checked before anything starts (a session refused here leaves nothing behind),
//! and joining the session's iceoryx2 domain once the session's lock is held.

use crate::cli::Cli;
use crate::launch::input_source_args;
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use zcoach_core::control::Channel;
use zcoach_core::protocol::Chooser;
use zcoach_core::session::{prescribed_skill, skill_ranker};
use zcoach_runtime::Bus;
use zcoach_runtime::view_sink::ViewSink;
use zcoach_schemas::codes::ProcessCode;

/// What the checks found: how the session runs and where its files go.
pub struct Plan {
    /// The input process's `--source ...` arguments.
    pub input_source: Vec<String>,
    /// A person drives (keyboard or gamepad).
    pub human: bool,
    pub keyboard: bool,
    /// The real-time clock (asked for, or implied by a person at the controls).
    pub realtime: bool,
    pub bin_dir: PathBuf,
    /// The session's recording, which must not exist yet.
    pub output: PathBuf,
    /// The skill an oracle or random study prescribes to the coach.
    pub prescribed_skill: Option<Channel>,
    /// Each trial waits at a gate (a person at the wheel, in real time).
    pub gates: bool,
}

impl Plan {
    /// Every check that can refuse the session before a process starts: the session's name,
    /// the study, the track, the participant (and its place in the allocation), the input, the skills file, the views, the
    /// binaries, and an existing recording of the same name.
    pub fn check(cli: &Cli) -> Result<Plan> {
        zcoach_runtime::session::check_name(&cli.common.session)?;
        let study = cli.common.study()?;
        let track = cli.common.track()?;
        cli.common.participant_field()?;
        // The study's randomisation must place the participant (blocked: a numbered id).
        zcoach_core::protocol::condition(&study, &cli.common.participant)?;
        cli.common.control_period()?;
        let mut input_source = input_source_args(&cli.input)?;
        if let Some(device) = &cli.device {
            if !cli.input.starts_with("gamepad:") {
                bail!(
                    "--device {}: a device is for --input gamepad:MAPPING.toml",
                    device.display()
                );
            }
            std::fs::metadata(device)
                .with_context(|| format!("--device {}: cannot read it", device.display()))?;
            input_source.extend(["--device".into(), device.display().to_string()]);
        }
        if let Some(path) = &cli.skills {
            zcoach_runtime::args::load_skills(path, &track)?;
        }
        for (flag, view) in [
            ("--view", &cli.view),
            ("--experimenter-view", &cli.experimenter_view),
        ] {
            if let Some(view) = view {
                ViewSink::parse(flag, view)?.check_before_start(flag)?;
            }
        }
        let human = cli.input == "keyboard" || cli.input.starts_with("gamepad:");
        let keyboard = cli.input == "keyboard";
        let realtime = cli.realtime || human;
        let gates = match cli.gates.as_str() {
            "on" if !realtime => {
                bail!("--gates on needs the real-time clock (--realtime, or a person driving)")
            }
            "on" => true,
            "auto" => human,
            _ => false,
        };
        if let Some(path) = &cli.instructions {
            if !gates {
                bail!(
                    "--instructions {}: the session has no gates (--gates on)",
                    path.display()
                );
            }
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read --instructions {}", path.display()))?;
            zcoach_core::protocol::briefing::Instructions::parse(&text)
                .map_err(|e| anyhow::anyhow!("--instructions {}: {e}", path.display()))?;
        }
        if let Some(path) = &cli.norms {
            let (_, norms) = zcoach_runtime::args::load_norms(path)?;
            zcoach_runtime::elog!("zcoach-supervisor: the coach's norms: {}", norms.describe());
        }
        if let Some(path) = &cli.form {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read --form {}", path.display()))?;
            zcoach_core::protocol::questionnaire::Form::parse(&text)
                .map_err(|e| anyhow::anyhow!("--form {}: {e}", path.display()))?;
        }
        if human && !cli.realtime {
            zcoach_runtime::elog!(
                "zcoach-supervisor: {} input drives in real time ({} Hz)",
                cli.input,
                cli.common.rate
            );
        }
        let bin_dir = match &cli.bin_dir {
            Some(d) => d.clone(),
            None => std::env::current_exe()?
                .parent()
                .context("binary directory")?
                .to_path_buf(),
        };
        for code in [
            ProcessCode::Sim,
            ProcessCode::Input,
            ProcessCode::Sa,
            ProcessCode::Coach,
            ProcessCode::Logger,
        ] {
            let bin = bin_dir.join(crate::children::binary_name(code));
            if !bin.exists() {
                bail!(
                    "{} not found (build the workspace binaries: cargo build --workspace --bins)",
                    bin.display()
                );
            }
        }
        let output = cli.out.join(format!(
            "{}-{}.mcap",
            cli.common.participant, cli.common.session
        ));
        if output.exists() {
            bail!(
                "{} exists already: choose another --session or --out",
                output.display()
            );
        }
        // The oracle's and the random draw's skill, from core's headless session of this
        // participant: the truth stays on the simulator's side, the coach is only told.
        let prescribed_skill = if study.coach == Chooser::Coach {
            None
        } else {
            if cli.input != "simulated" {
                bail!(
                    "the study's chooser is {}: it needs the simulated student (--input simulated)",
                    study.coach.name()
                );
            }
            let skills = zcoach_runtime::args::skills_for(cli.skills.as_deref(), &track)?;
            let car = cli.common.car()?;
            let ranker = skill_ranker(&track, &car, &study, skills);
            prescribed_skill(&track, &car, &study, &cli.common.participant, &ranker)
        };
        Ok(Plan {
            prescribed_skill,
            input_source,
            human,
            keyboard,
            realtime,
            bin_dir,
            output,
            gates,
        })
    }
}

/// Joins the session's domain, held by this process's lock: what an interrupted start left
/// there goes (so that a half-made topic cannot fail this start), a set still running is
/// refused, and the stale resources of dead processes are removed and reported.
pub fn join_bus(session: &str) -> Result<Bus> {
    if let Some(n) = zcoach_runtime::bus::reset_idle_domain(session)?
        && n > 0
    {
        zcoach_runtime::elog!(
            "zcoach-supervisor: removed {n} files an earlier run of this session left in its \
             iceoryx2 domain"
        );
    }
    // Joined without iceoryx2's clean-up on creation, so that the clean-up of what a killed
    // set of this session left is the one here, and reported.
    let bus = Bus::with_cleanup(session, "supervisor", false)?;
    let (alive, _) = bus.node_counts();
    if alive > 1 {
        bail!(
            "session {session:?} has {} processes still running: another `zcoach up` of this \
             session (started with another TMPDIR, so its lock is elsewhere) or what a killed \
             supervisor left: stop them or choose another --session",
            alive - 1
        );
    }
    let (cleaned, failed) = bus.clean_dead_nodes();
    if cleaned + failed > 0 {
        zcoach_runtime::elog!(
            "zcoach-supervisor: removed stale resources of {cleaned} dead processes ({failed} could not be removed)"
        );
    }
    Ok(bus)
}
