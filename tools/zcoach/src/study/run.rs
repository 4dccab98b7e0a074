//! `zcoach study run DIR`: the whole study with simulated participants, one `zcoach up`
//! session per participant, several at a time, into one directory that a later `zcoach study
//! report DIR` reads.
//!
//! The paper's assignment (the default): participants 1 to 20 draw StrongSA or WeakSA for
//! stage 2 (they are the student-modelling group of Fig. 4); the others have StrongSA. Every
//! participant draws self-practice or SkillSA for stage 4 from the study's `stage4` list (the
//! paper does not say what the first 20 practised; we let them draw too). The draws are the
//! protocol's own (`core::protocol::condition`), from the condition's random stream of the
//! study seed and the participant id, never from the simulated student's, so they are the
//! same on every run and independent of the student; the study file's `[randomisation]`
//! chooses simple draws (the paper's) or permuted blocks.
//!
//! Resumable: a complete, readable recording of a participant is kept and not run again; a
//! corrupt or unfinished one (and any `.partial` or `.ordering` left by a killed session) is
//! named, moved into `DIR/rejected/` (nothing is deleted) and the participant runs again.

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use zcoach_core::protocol::{Chooser, Score, Stage2Mode, StudyConfig};
use zcoach_recording::Recording;
use zcoach_schemas::codes::CoachEventKind;

/// How participants are assigned to conditions.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Assignment {
    /// Participants 1-20 draw StrongSA or WeakSA in stage 2, the rest have StrongSA.
    #[default]
    Paper,
    /// Every participant draws from the study file's own `stage2` and `stage4` lists.
    Study,
}

#[derive(Args)]
pub struct RunArgs {
    /// Directory for the recordings (created; an existing one is resumed).
    pub(crate) dir: PathBuf,
    /// Participants P-01 ... P-N.
    #[arg(long, default_value_t = 50)]
    pub(crate) participants: usize,
    /// Sessions run at once (each is its own process set).
    #[arg(long, default_value_t = 2)]
    pub(crate) jobs: usize,
    #[command(flatten)]
    pub(crate) setup: StudyArgs,
    /// CompILE skills file for the coach's zpd ranking (eq. 3).
    #[arg(long)]
    pub(crate) skills: Option<PathBuf>,
    /// Run only shard K of N: participants K, K+N, K+2N, ... (`zcoach study report` reads
    /// the shards' directories together and refuses an incomplete set). Shards may share the
    /// directory (a cluster's shared filesystem) or each have their own.
    #[arg(long, value_name = "K/N")]
    pub(crate) shard: Option<crate::study::shard::Shard>,
    /// Run the participants with a person at the controls (`keyboard` or
    /// `gamepad:MAPPING.toml`), one after another on this terminal, the experimenter
    /// confirming each start.
    #[arg(long, value_name = "INPUT", conflicts_with = "jobs")]
    pub(crate) people: Option<String>,
}

/// What `study run` and `study power` are both asked: the study, its seed, who chooses, how
/// participants are assigned, the circuit.
#[derive(Args, Clone, Default)]
pub struct StudyArgs {
    /// The study file (default: the paper's protocol, seed 1, the proximal learning model).
    #[arg(long)]
    pub(crate) study: Option<PathBuf>,
    /// The study seed, instead of the study file's (`study power`: the first study's).
    #[arg(long)]
    pub(crate) seed: Option<u64>,
    #[command(flatten)]
    pub(crate) chooser: ChooserArg,
    /// How participants are assigned to conditions: the paper's groups, or the study file's lists.
    #[arg(long, value_enum, default_value = "paper")]
    pub(crate) assignment: Assignment,
    /// OpenDRIVE file of the circuit (default: the embedded Z-Park circuit).
    #[arg(long)]
    pub(crate) track: Option<PathBuf>,
}

/// `--coach` and `--score`, shared by `study run` and `study power`.
#[derive(Args, Clone, Default)]
pub struct ChooserArg {
    /// Who chooses the SkillSA skill, instead of the study file's: `coach` (eq. 3 from what
    /// it sees), `oracle` (the simulated student's truth: a control condition) or `random`.
    #[arg(long, value_parser = ["coach", "oracle", "random"])]
    pub(crate) coach: Option<String>,
    /// The score the coach's eq. 3 ranks by, instead of the study file's: `channel` (a score
    /// per channel, the default) or `paper` (path DTW over CompILE segments).
    #[arg(long, value_parser = ["channel", "paper"])]
    pub(crate) score: Option<String>,
}

/// The most participants a study may have.
const MAX_PARTICIPANTS: usize = 999;
/// Participants of the paper's student-modelling group (StrongSA or WeakSA in stage 2).
const MODELLING_GROUP: usize = 20;

/// What happened to one participant.
enum Done {
    Kept,
    Ran,
    Failed(String),
    /// The experimenter stopped before this participant (`--people`).
    Stopped,
}

pub fn run(args: RunArgs) -> Result<()> {
    if !(1..=MAX_PARTICIPANTS).contains(&args.participants) {
        bail!(
            "--participants must be 1 to {MAX_PARTICIPANTS}, got {}",
            args.participants
        );
    }
    // A person at a time.
    let jobs = match &args.people {
        Some(input) => {
            super::people_run::check_input(input)?;
            1
        }
        None => args.jobs,
    };
    let base = study_config(jobs, &args.setup)?;
    for (flag, file) in [("--track", &args.setup.track), ("--skills", &args.skills)] {
        if let Some(f) = file.as_ref().filter(|f| !f.is_file()) {
            bail!("{flag} {}: no such file", f.display());
        }
    }
    let supervisor = std::env::current_exe()?
        .parent()
        .context("directory of the zcoach binary")?
        .join("zcoach-supervisor");
    if !supervisor.exists() {
        bail!(
            "{} not found: build the process binaries too (cargo build --release --workspace --bins)",
            supervisor.display()
        );
    }
    std::fs::create_dir_all(&args.dir)
        .with_context(|| format!("cannot create {}", args.dir.display()))?;
    let shard = args.shard.unwrap_or(crate::study::shard::Shard::ALL);
    let _lock = super::lock::lock_study(&args.dir, args.shard)?;
    let groups = write_study_files(&args.dir, &base, args.setup.assignment)?;
    let prefix = session_prefix(&args.dir);
    let ids: Vec<usize> = (1..=args.participants).filter(|&i| shard.owns(i)).collect();
    let started = Instant::now();
    // A person's session owns the terminal: no bar over it.
    let bar = match args.people {
        Some(_) => indicatif::ProgressBar::hidden(),
        None => crate::progress::bar(ids.len() as u64, "participants"),
    };
    let stopped = std::sync::atomic::AtomicBool::new(false);
    let results = crate::jobs::in_order(jobs, &ids, |&i| {
        let group = &groups[group_of(args.setup.assignment, i)];
        let left = ids.iter().filter(|&&j| j >= i).count();
        let done = if stopped.load(std::sync::atomic::Ordering::SeqCst) {
            Done::Stopped
        } else {
            participant(&args, &supervisor, &prefix, i, group, left)
        };
        if matches!(done, Done::Stopped) {
            stopped.store(true, std::sync::atomic::Ordering::SeqCst);
        }
        if let Done::Failed(why) = &done {
            crate::progress::say(&bar, format!("P-{i:02}: {why}"));
        }
        bar.inc(1);
        (i, done)
    })?;
    bar.finish_and_clear();
    let count = |f: fn(&Done) -> bool| results.iter().filter(|(_, d)| f(d)).count();
    let failed = count(|d| matches!(d, Done::Failed(_)));
    if let Some(shard) = args.shard {
        let name = |i: &usize| format!("P-{i:02}");
        let manifest = crate::study::shard::write_manifest(
            &args.dir,
            shard,
            args.participants,
            &groups,
            ids.iter().map(name).collect(),
            results
                .iter()
                .filter(|(_, d)| matches!(d, Done::Failed(_)))
                .map(|(i, _)| name(i))
                .collect(),
        )?;
        eprintln!("shard {shard}: {}", manifest.display());
    }
    eprintln!(
        "study {}: {} participants in {:.0} s: {} run, {} kept from an earlier run, {} failed",
        args.dir.display(),
        results.len(),
        started.elapsed().as_secs_f64(),
        count(|d| matches!(d, Done::Ran)),
        count(|d| matches!(d, Done::Kept)),
        failed
    );
    let not_run = count(|d| matches!(d, Done::Stopped));
    if not_run > 0 {
        eprintln!(
            "  stopped by the experimenter: {not_run} participants not run yet (the same \
             command goes on with them)"
        );
    }
    eprintln!(
        "  report: zcoach study report {}; the truth: zcoach student show {}/P-01-*.mcap",
        args.dir.display(),
        args.dir.display()
    );
    if failed > 0 {
        bail!(
            "{failed} participants failed (their logs are in {}/logs)",
            args.dir.display()
        );
    }
    Ok(())
}

/// The study a run starts from (the file's, or the paper's protocol), with `seed` and the
/// chooser `coach` instead of its own, validated; and the `--jobs` count checked.
pub fn study_config(jobs: usize, setup: &StudyArgs) -> Result<StudyConfig> {
    let (study, seed, chooser) = (setup.study.as_deref(), setup.seed, &setup.chooser);
    if !(1..=16).contains(&jobs) {
        bail!("--jobs must be 1 to 16, got {jobs}");
    }
    let mut base = match study {
        Some(p) => zcoach_runtime::args::load_study(p)?,
        None => StudyConfig::default(),
    };
    if let Some(seed) = seed {
        base.seed = seed;
    }
    match chooser.coach.as_deref() {
        None => {}
        Some("coach") => base.coach = Chooser::Coach,
        Some("oracle") => base.coach = Chooser::Oracle,
        Some("random") => base.coach = Chooser::Random,
        Some(other) => bail!("--coach must be coach, oracle or random, got {other:?}"),
    }
    match chooser.score.as_deref() {
        None => {}
        Some("channel") => base.score = Score::Channel,
        Some("paper") => base.score = Score::Paper,
        Some(other) => bail!("--score must be channel or paper, got {other:?}"),
    }
    base.validate()?;
    // Each assignment group's own lists must suit the randomisation too (a block of 2 fits
    // the file's StrongSA-only list, not the paper's first group's four conditions).
    for (name, group) in group_configs(&base, setup.assignment) {
        group
            .validate()
            .with_context(|| format!("the {:?} assignment's {name}", setup.assignment))?;
    }
    Ok(base)
}

/// The study of each assignment group with its file name: the paper's two groups (see the
/// module's doc), or the one study file.
pub fn group_configs(
    base: &StudyConfig,
    assignment: Assignment,
) -> Vec<(&'static str, StudyConfig)> {
    match assignment {
        Assignment::Study => vec![("study.toml", base.clone())],
        Assignment::Paper => vec![
            (
                "study-participants-1-20.toml",
                StudyConfig {
                    stage2: vec![Stage2Mode::StrongSa, Stage2Mode::WeakSa],
                    ..base.clone()
                },
            ),
            (
                "study-participants-21-on.toml",
                StudyConfig {
                    stage2: vec![Stage2Mode::StrongSa],
                    ..base.clone()
                },
            ),
        ],
    }
}

/// Which of [`group_configs`] participant `i` (1-based) belongs to.
pub fn group_of(assignment: Assignment, i: usize) -> usize {
    usize::from(assignment == Assignment::Paper && i > MODELLING_GROUP)
}

/// The study file of each assignment group, written into the directory; an existing one must
/// be the same study (a resumed run cannot change the protocol under its recordings).
fn write_study_files(
    dir: &Path,
    base: &StudyConfig,
    assignment: Assignment,
) -> Result<Vec<PathBuf>> {
    let configs = group_configs(base, assignment);
    let mut paths = Vec::new();
    for (name, config) in configs {
        let path = dir.join(name);
        let text = format!(
            "# Written by zcoach study run ({assignment:?} assignment); the recordings of this \
             directory were made with it.\n{}",
            toml::to_string(&config).context("study config as TOML")?
        );
        match std::fs::read_to_string(&path) {
            Ok(old) if old == text => {}
            Ok(_) => bail!(
                "{} holds a study with other settings: resume it with the same options, or \
                 use another directory",
                path.display()
            ),
            // Atomic: shards starting together in one directory never read half a file.
            Err(_) => crate::study::shard::write_atomically(&path, text.as_bytes())?,
        }
        paths.push(path);
    }
    Ok(paths)
}

/// How long a resume waits for a session of an earlier, killed runner to finish its stop.
const LIVE_SESSION_WAIT: Duration = Duration::from_secs(120);

/// Waits until nobody runs `session` (a supervisor of a runner that was killed ends with it,
/// but its logger may still be finalising the file a resume would otherwise move away).
fn wait_until_stopped(session: &str) -> Result<(), String> {
    let started = Instant::now();
    let mut said = false;
    loop {
        match zcoach_runtime::session::running(session) {
            Ok(None) => return Ok(()),
            Ok(Some(pid)) if started.elapsed() >= LIVE_SESSION_WAIT => {
                return Err(format!(
                    "its session {session} is still running (supervisor pid {pid}) after {} s: \
                     its files were left alone; stop it and run again",
                    LIVE_SESSION_WAIT.as_secs()
                ));
            }
            Ok(Some(pid)) => {
                if !said {
                    eprintln!(
                        "{session}: an earlier run of it is stopping (supervisor pid {pid}): waiting"
                    );
                    said = true;
                }
                std::thread::sleep(Duration::from_millis(200));
            }
            Err(e) => return Err(format!("{e:#}")),
        }
    }
}

/// Session names are unique on the machine while they run: the directory's name, sanitised.
fn session_prefix(dir: &Path) -> String {
    let name = std::fs::canonicalize(dir)
        .ok()
        .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "study".into());
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(40)
        .collect();
    if clean.is_empty() {
        "study".into()
    } else {
        clean
    }
}

/// Whether a recording is a whole session: readable, finalised, ended by the coach.
fn complete(path: &Path, participant: &str) -> Result<(), String> {
    let rec = Recording::read(path).map_err(|e| format!("{e:#}"))?;
    if rec.meta("session", "participant") != Some(participant) {
        return Err(format!(
            "it is participant {:?}'s",
            rec.meta("session", "participant").unwrap_or("")
        ));
    }
    if !rec
        .coach_events
        .iter()
        .any(|e| e.kind == CoachEventKind::SessionEnd.code())
    {
        return Err("the session did not end".into());
    }
    Ok(())
}

/// Moves a file the study cannot use into `DIR/rejected/`, never over another.
fn reject(dir: &Path, file: &Path) -> Result<PathBuf> {
    let rejected = dir.join("rejected");
    std::fs::create_dir_all(&rejected)?;
    let name = file
        .file_name()
        .context("a file name")?
        .to_string_lossy()
        .into_owned();
    let mut target = rejected.join(&name);
    let mut n = 1;
    while target.exists() {
        target = rejected.join(format!("{name}.{n}"));
        n += 1;
    }
    std::fs::rename(file, &target)?;
    Ok(target)
}

/// The recording of participant `i` (1-based) of the study in `dir`.
pub fn recording_of(dir: &Path, i: usize) -> PathBuf {
    dir.join(format!("P-{i:02}-{}-{i:02}.mcap", session_prefix(dir)))
}

fn participant(
    args: &RunArgs,
    supervisor: &Path,
    prefix: &str,
    i: usize,
    study: &Path,
    left: usize,
) -> Done {
    let id = format!("P-{i:02}");
    let session = format!("{prefix}-{i:02}");
    let file = args.dir.join(format!("{id}-{session}.mcap"));
    debug_assert_eq!(file, recording_of(&args.dir, i));
    // Nothing of a session that still runs is touched.
    if let Err(why) = wait_until_stopped(&session) {
        return Done::Failed(why);
    }
    let mut notes = Vec::new();
    if file.exists() {
        match complete(&file, &id) {
            Ok(()) => return Done::Kept,
            Err(why) => match reject(&args.dir, &file) {
                Ok(to) => notes.push(format!(
                    "{} was not usable ({why}): moved to {} and run again",
                    file.display(),
                    to.display()
                )),
                Err(e) => {
                    return Done::Failed(format!("cannot move {} aside: {e}", file.display()));
                }
            },
        }
    }
    for leftover in ["partial", "ordering"] {
        let left = args.dir.join(format!("{id}-{session}.mcap.{leftover}"));
        if left.exists() {
            match reject(&args.dir, &left) {
                Ok(to) => notes.push(format!(
                    "{} was left by an interrupted session: moved to {} and run again",
                    left.display(),
                    to.display()
                )),
                Err(e) => {
                    return Done::Failed(format!("cannot move {} aside: {e}", left.display()));
                }
            }
        }
    }
    for n in &notes {
        eprintln!("{id}: {n}");
    }
    if args.people.is_some() {
        match super::people_run::confirm(&id, left) {
            Ok(true) => {}
            Ok(false) => return Done::Stopped,
            Err(e) => return Done::Failed(format!("cannot read the experimenter's answer: {e}")),
        }
    }
    let logs = args.dir.join("logs");
    if let Err(e) = std::fs::create_dir_all(&logs) {
        return Done::Failed(format!("cannot create {}: {e}", logs.display()));
    }
    let log_path = logs.join(format!("{session}.supervisor.log"));
    // Appended to: an interrupted earlier run's log is kept above this one's.
    let log = match std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
    {
        Ok(f) => f,
        Err(e) => return Done::Failed(format!("cannot create {}: {e}", log_path.display())),
    };
    let mut cmd = Command::new(supervisor);
    cmd.args(["--participant", &id, "--session", &session])
        .arg("--out")
        .arg(&args.dir)
        .arg("--study")
        .arg(study)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log);
    if let Some(t) = &args.setup.track {
        cmd.arg("--track").arg(t);
    }
    if let Some(s) = &args.skills {
        cmd.arg("--skills").arg(s);
    }
    if let Some(input) = &args.people {
        super::people_run::session_args(&mut cmd, input);
    }
    // The session ends with the runner, however the runner ends (SIGKILL too): the kernel
    // sends the supervisor SIGTERM, its ordered stop, when this thread's process dies.
    // SAFETY: only async-signal-safe work between fork and exec (one prctl call).
    unsafe {
        std::os::unix::process::CommandExt::pre_exec(&mut cmd, || {
            nix::sys::prctl::set_pdeathsig(nix::sys::signal::Signal::SIGTERM)
                .map_err(std::io::Error::from)
        });
    }
    match cmd.status() {
        Ok(status) if status.success() => match complete(&file, &id) {
            Ok(()) => Done::Ran,
            Err(why) => Done::Failed(format!("{} is not whole: {why}", file.display())),
        },
        Ok(status) => Done::Failed(format!(
            "the session failed ({status}): {} (log: {})",
            last_words(&log_path),
            log_path.display()
        )),
        Err(e) => Done::Failed(format!("cannot run {}: {e}", supervisor.display())),
    }
}

/// The supervisor's last line in its log (its reason for failing), read from the file's end.
fn last_words(log: &Path) -> String {
    use std::io::{Read, Seek, SeekFrom};
    let tail = (|| -> std::io::Result<String> {
        let mut f = std::fs::File::open(log)?;
        let len = f.seek(SeekFrom::End(0))?;
        f.seek(SeekFrom::Start(len.saturating_sub(4096)))?;
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes)?;
        Ok(String::from_utf8_lossy(&bytes).into_owned())
    })();
    // The last error line (the summary that follows it says less), else the last line.
    tail.ok()
        .and_then(|t| {
            let lines: Vec<&str> = t
                .lines()
                .map(|l| l.trim_matches(|c: char| c.is_whitespace() || c == '\0'))
                .filter(|l| !l.is_empty())
                .collect();
            let error = lines.iter().rposition(|l| l.contains("error:"));
            // An error line ending in ':' goes on with its cause on the next line.
            error
                .map(|i| {
                    let more = usize::from(lines[i].ends_with(':'));
                    lines[i..=(i + more).min(lines.len() - 1)].join(" ")
                })
                .or_else(|| lines.last().map(|l| l.to_string()))
        })
        .unwrap_or_else(|| "it said nothing".into())
}
