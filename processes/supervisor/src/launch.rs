//! Each process's command line, built from the supervisor's own arguments, and the checks
//! that can refuse a session before anything starts.

use crate::children::Proc;
use crate::cli::Cli;
use crate::preflight::Plan;
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use zcoach_runtime::CommonArgs;
use zcoach_schemas::codes::ProcessCode;

/// Input sources the set can run with, as `--input` spells them.
pub const INPUT_SOURCES: [&str; 4] = [
    "simulated",
    "replay:FILE.mcap",
    "gamepad:MAPPING.toml",
    "keyboard",
];

/// The input process's arguments for an `--input` value, checked before anything starts.
pub fn input_source_args(input: &str) -> Result<Vec<String>> {
    if input == "simulated" || input == "expert" {
        return Ok(vec!["--source".into(), input.into()]);
    }
    if let Some(path) = input.strip_prefix("replay:") {
        let mut magic = [0u8; 8];
        let readable = std::fs::File::open(path)
            .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut magic))
            .is_ok();
        if !readable {
            bail!("replay recording {path}: cannot read it");
        }
        if &magic != b"\x89MCAP0\r\n" {
            bail!("replay recording {path}: not an MCAP file");
        }
        return Ok(vec![
            "--source".into(),
            "replay".into(),
            "--replay".into(),
            path.into(),
        ]);
    }
    if input == "keyboard" {
        if !std::path::Path::new("/dev/tty").exists() || std::fs::File::open("/dev/tty").is_err() {
            bail!("keyboard input needs a terminal, and /dev/tty cannot be opened");
        }
        return Ok(vec!["--source".into(), "keyboard".into()]);
    }
    if let Some(path) = input.strip_prefix("gamepad:") {
        // The input process checks the mapping and the device before it says it is ready.
        std::fs::metadata(path).with_context(|| format!("input mapping {path}: cannot read it"))?;
        return Ok(vec![
            "--source".into(),
            "gamepad".into(),
            "--mapping".into(),
            path.into(),
        ]);
    }
    bail!(
        "unknown input source \"{input}\" (available: {})",
        INPUT_SOURCES.join(", ")
    )
}

/// `out/name.mcap` -> `out/name-N.mcap` for the N-th logger restart.
pub fn numbered(output: &Path, n: u32) -> PathBuf {
    let stem = output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("session");
    output.with_file_name(format!("{stem}-{n}.mcap"))
}

/// `out/name.mcap` -> `out/name.mcap.partial`, the name the logger writes under.
pub fn partial_of(output: &Path) -> PathBuf {
    let mut p = output.as_os_str().to_owned();
    p.push(".partial");
    PathBuf::from(p)
}

/// The logger's file while it rewrites a finished recording in order: `NAME.ordering`.
pub fn ordering_of(output: &Path) -> PathBuf {
    let mut p = output.as_os_str().to_owned();
    p.push(".ordering");
    PathBuf::from(p)
}

/// Refuses to start over what an earlier run of the same session left: a `.partial` file is
/// a recording cut short (a killed set), and the logger's successors' files go with it.
pub fn refuse_leftovers(output: &Path) -> Result<()> {
    let mut files = vec![partial_of(output), ordering_of(output)];
    for n in 1..=64 {
        let f = numbered(output, n);
        files.push(partial_of(&f));
        files.push(ordering_of(&f));
        files.push(f);
    }
    if let Some(left) = files.iter().find(|f| f.exists()) {
        let what = if left.to_string_lossy().ends_with(".ordering") {
            "is the logger's unfinished rewrite of a recording in order (the `.partial` file \
             beside it holds the recording): remove it"
                .to_string()
        } else if left.to_string_lossy().ends_with(".partial") {
            format!(
                "is a recording cut short by an earlier run of this session: repair it with \
                 `zcoach mcap recover {}`, or move it away",
                left.display()
            )
        } else {
            "is a recording of an earlier run of this session: move it away".to_string()
        };
        bail!(
            "{} {what}; then start again (or choose another --session or --out)",
            left.display()
        );
    }
    Ok(())
}

pub fn set_output(args: &mut [String], output: &Path) {
    if let Some(i) = args.iter().position(|a| a == "--output") {
        args[i + 1] = output.display().to_string();
    }
}

pub fn common_args(c: &CommonArgs) -> Vec<String> {
    let mut v = vec![
        "--session".to_string(),
        c.session.clone(),
        "--participant".to_string(),
        c.participant.clone(),
        "--rate".to_string(),
        c.rate.to_string(),
    ];
    if let Some(s) = &c.study {
        v.extend(["--study".to_string(), s.display().to_string()]);
    }
    if let Some(t) = &c.track {
        v.extend(["--track".to_string(), t.display().to_string()]);
    }
    v
}

/// How often a real-time session's viewer drains the bus (ms): a quarter of a 60 Hz frame,
/// so the lag it adds stays well inside a frame.
const VIEWER_POLL_MS: u64 = 4;

/// The session's processes with their command lines, in start order's list (logger, sim,
/// SA, input, coach), and the viewer when someone watches.
pub fn process_set(cli: &Cli, plan: &Plan, log_dir: &Path) -> Vec<Proc> {
    let common = common_args(&cli.common);
    let clock = if plan.realtime {
        "realtime"
    } else {
        "lockstep"
    };
    let mut sim_args = common.clone();
    sim_args.extend([
        "--stats".to_string(),
        log_dir.join("sim-stats.json").display().to_string(),
    ]);
    if plan.realtime {
        sim_args.push("--realtime".to_string());
    }
    if plan.human {
        // A person is brought back onto the track (the study file's `recover_off_track`,
        // when it has one, comes first).
        sim_args.extend([
            "--recover-off-track".to_string(),
            zcoach_core::protocol::PERSON_RECOVERY_S.to_string(),
        ]);
    }
    if cli.tick_times {
        sim_args.push("--tick-times".to_string());
    }
    let mut logger_args = common.clone();
    logger_args.extend([
        "--output".to_string(),
        plan.output.display().to_string(),
        "--input".to_string(),
        cli.input.clone(),
        "--clock".to_string(),
        clock.to_string(),
    ]);
    let mut input_args = common.clone();
    input_args.extend(plan.input_source.iter().cloned());
    let mut coach_args = common.clone();
    if plan.gates {
        sim_args.push("--gates".to_string());
        logger_args.push("--gates".to_string());
        input_args.push("--gates".to_string());
        coach_args.push("--gates".to_string());
        if let Some(path) = &cli.instructions {
            coach_args.extend(["--instructions".to_string(), path.display().to_string()]);
        }
    }
    if let Some(path) = &cli.skills {
        coach_args.extend(["--skills".to_string(), path.display().to_string()]);
    }
    if let Some(path) = &cli.norms {
        coach_args.extend(["--norms".to_string(), path.display().to_string()]);
        logger_args.extend(["--norms".to_string(), path.display().to_string()]);
    }
    if let Some(skill) = plan.prescribed_skill {
        coach_args.extend(["--prescribed-skill".to_string(), skill.name().to_string()]);
    }
    let mut set = vec![
        Proc::new(ProcessCode::Logger, logger_args, log_dir),
        Proc::new(ProcessCode::Sim, sim_args, log_dir),
        Proc::new(ProcessCode::Sa, common.clone(), log_dir),
        Proc::new(ProcessCode::Input, input_args, log_dir),
        Proc::new(ProcessCode::Coach, coach_args, log_dir),
    ];
    if let Some(args) = viewer_args(cli, plan, log_dir, common) {
        set.push(Proc::new(ProcessCode::Viewer, args, log_dir));
    }
    set
}

/// The viewer's command line, when there is a view to draw. A person at the controls sees
/// the car: the driver's view opens unless told otherwise.
fn viewer_args(cli: &Cli, plan: &Plan, log_dir: &Path, common: Vec<String>) -> Option<Vec<String>> {
    let driver_view = match (&cli.view, plan.human && !cli.no_view) {
        (Some(v), _) => Some(v.clone()),
        (None, true) => {
            zcoach_runtime::elog!(
                "zcoach-supervisor: a person drives: the driver's view opens in rerun \
                 (--view spawn; --no-view to go without)"
            );
            Some("spawn".to_string())
        }
        (None, false) => None,
    };
    if driver_view.is_none() && cli.experimenter_view.is_none() {
        return None;
    }
    let mut args = common;
    args.extend([
        "--stats".to_string(),
        log_dir.join("viewer-stats.json").display().to_string(),
    ]);
    if cli.tick_times {
        args.push("--tick-times".to_string());
    }
    args.extend(["--expert-line".to_string(), cli.expert_line.clone()]);
    if plan.realtime {
        args.extend(["--poll-ms".to_string(), VIEWER_POLL_MS.to_string()]);
    }
    if plan.gates {
        args.push("--gates".to_string());
        if let Some(path) = &cli.instructions {
            args.extend(["--instructions".to_string(), path.display().to_string()]);
        }
    }
    if let Some(view) = &driver_view {
        args.extend(["--view".to_string(), view.clone()]);
    }
    if let Some(view) = &cli.experimenter_view {
        args.extend(["--experimenter-view".to_string(), view.clone()]);
    }
    Some(args)
}

#[cfg(test)]
mod leftover_tests {
    use super::*;

    #[test]
    fn an_unfinished_rewrite_in_order_is_refused_and_named() {
        let dir = std::env::temp_dir().join(format!("zcoach-leftover-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("P-01-s.mcap");
        refuse_leftovers(&out).expect("nothing left over");
        std::fs::write(ordering_of(&out), b"half").unwrap();
        let e = refuse_leftovers(&out).unwrap_err().to_string();
        assert!(e.contains(".ordering") && e.contains("remove it"), "{e}");
        assert_eq!(std::fs::read(ordering_of(&out)).unwrap(), b"half");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
