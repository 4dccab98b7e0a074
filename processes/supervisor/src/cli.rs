//! The supervisor's command line (`zcoach up`'s flags).

use clap::Parser;
use std::path::PathBuf;
use zcoach_runtime::CommonArgs;

#[derive(Parser, Debug)]
#[command(
    name = "zcoach-supervisor",
    about = "Z-COACH supervisor: runs one session's process set"
)]
pub struct Cli {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Student input: `simulated` (core's novice for the participant), `expert` (the expert
    /// pilot, trial k driven as expert demonstration k: laps for `zcoach segments train`),
    /// `replay:FILE.mcap`
    /// (the student channel of a recording) or `gamepad:MAPPING.toml` (a game controller or a
    /// wheel with pedals; mappings in config/input/) or `keyboard`. A person at the controls
    /// implies the real-time clock.
    #[arg(long, default_value = "simulated")]
    pub input: String,
    /// With `gamepad:`: the wheel or pad's event device (`/dev/input/eventN`), or a stream
    /// captured with `evemu-record`, replayed in real time; without it, the connected device
    /// the mapping names.
    #[arg(long)]
    pub device: Option<PathBuf>,
    /// Real-time clock (at --rate, 20 Hz by default) instead of lockstep.
    #[arg(long)]
    pub realtime: bool,
    /// Directory for the recording and the process logs.
    #[arg(long, default_value = "sessions")]
    pub out: PathBuf,
    /// CompILE skills file (JSON) for the paper's score (`score = "paper"`); without it the one
    /// shipped for the circuit (Z-Park, Thunderhill), on another circuit the documented fallback.
    #[arg(long)]
    pub skills: Option<PathBuf>,
    /// The driver's live view of the session in rerun: `spawn` (the `rerun` viewer on the
    /// PATH), a `rerun+http://HOST:PORT/proxy` URL, or FILE.rrd. The viewer process only
    /// listens; if it cannot start or dies too often, the session goes on without it. When a
    /// person drives (keyboard, gamepad) it is `spawn` unless --no-view.
    #[arg(long)]
    pub view: Option<String>,
    /// The experimenter's live view (the whole track, the trial, the event log, the zpd
    /// scores, the time series): the same forms as --view, shown by the same viewer process.
    #[arg(long)]
    pub experimenter_view: Option<String>,
    /// No driver's view by default when a person drives.
    #[arg(long, conflicts_with = "view")]
    pub no_view: bool,
    /// The sim and the viewer note each tick's publish and log times (monotonic clock) in
    /// their stats files in the log directory: what `zcoach-bench live` measures the viewer's
    /// lag with.
    #[arg(long)]
    pub tick_times: bool,
    /// When the live views draw the expert's line: `always` (every trial, as in the paper) or
    /// `assisted` (assisted trials only).
    #[arg(long, default_value = "always", value_parser = ["always", "assisted"])]
    pub expert_line: String,
    /// Restarts allowed per process before the session fails.
    #[arg(long, default_value_t = 3)]
    pub max_restarts: u32,
    /// Gates before each trial (the briefing, a start by the driver's Enter or `zcoach
    /// session NAME start`, a 3-2-1 countdown) and the result after it: `auto` (on when a
    /// person drives), `on` (real time only), `off`.
    #[arg(long, default_value = "auto", value_parser = ["auto", "on", "off"])]
    pub gates: String,
    /// The words of the gates: an instructions file (TOML; see config/instructions/en.toml,
    /// the default).
    #[arg(long)]
    pub instructions: Option<PathBuf>,
    /// The post-study questionnaire, asked on this terminal when the session ends (by
    /// `zcoach questionnaire`, answers beside the recording): `auto` (when a person drove
    /// with gates and this is a terminal), `on`, `off`.
    #[arg(long, default_value = "auto", value_parser = ["auto", "on", "off"])]
    pub questionnaire: String,
    /// The questionnaire's form (TOML; see config/questionnaires/racecar-driving.toml, the
    /// default).
    #[arg(long)]
    pub form: Option<PathBuf>,
    /// The coach's norms from a lab's own participants (`zcoach study norms`); without it the
    /// simulated novices.
    #[arg(long)]
    pub norms: Option<PathBuf>,
    /// Seconds to wait for every process to say it is ready.
    #[arg(long, default_value_t = 120)]
    pub ready_timeout: u64,
    /// Where the process binaries are (default: next to this one).
    #[arg(long)]
    pub bin_dir: Option<PathBuf>,
}
