//! `zcoach`: the Z-COACH command line. A thin shell: it reads files, calls `zcoach-core`, and
//! prints tables or JSON.

mod calc_cmd;
mod coach_replay;
mod corners_cmd;
mod csv_input;
mod demo_cmd;
mod drive;
mod dtw_cmd;
mod each_file;
mod expert_cmd;
mod expert_laps;
mod export;
mod feedback_cmd;
mod fft_cmd;
mod jobs;
mod mcap_cmd;
mod metrics_cmd;
mod output;
mod paper;
mod population_cmd;
mod progress;
mod questionnaire_cmd;
mod recording;
mod rerun_cmd;
mod rrd_file;
mod segments_cmd;
mod session_cmd;
mod student_cmd;
mod study;
mod track_cmd;
mod up;
mod zpd_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "zcoach",
    version,
    about = "Z-COACH: shared-autonomy race-driving coaching"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Inspect a circuit.
    Track {
        #[command(subcommand)]
        command: track_cmd::TrackCommand,
    },
    /// Drive one headless trial and print lap time, progress and lane invasions.
    Drive(drive::DriveArgs),
    /// DTW distance between two trajectories (CSV), symmetric2, optional Sakoe-Chiba band.
    Dtw(dtw_cmd::DtwArgs),
    /// Welch's t-test (or, with --paired, Student's paired t-test) and t intervals of two
    /// groups of values (CSV, one per line).
    Welch(calc_cmd::WelchArgs),
    /// One-sided amplitude spectrum of a uniformly sampled signal (CSV, one per line).
    Spectrum(calc_cmd::SpectrumArgs),
    /// The expert's tuning: lap times over a grid of speed-profile settings.
    Expert {
        #[command(subcommand)]
        command: expert_cmd::ExpertCommand,
    },
    /// Run a session: start the process set under the supervisor (all arguments go to
    /// `zcoach-supervisor`; see `zcoach up --help`).
    #[command(disable_help_flag = true)]
    Up {
        /// The session's options: see `zcoach up --help`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// The experimenter's controls of a running session, from a second terminal: start the
    /// trial waiting at its gate, pause, resume or redo a trial, write a note, end the session.
    Session(session_cmd::SessionArgs),
    /// The post-study questionnaire, asked in the terminal and stored beside the recording
    /// (resumable; the paper's 14 items unless --form).
    Questionnaire(questionnaire_cmd::QuestionnaireArgs),
    /// Table II's per-trial metrics and stage consistency from session recordings.
    Metrics(metrics_cmd::MetricsArgs),
    /// Where each trial lost time against the expert, corner by corner, and doing what.
    Corners(corners_cmd::CornersArgs),
    /// Steering spectra per condition and stage, and their RMSE to the expert's.
    Fft(fft_cmd::FftArgs),
    /// zpd(z) per participant from a skills file, the ranking, and the ablation.
    Zpd(zpd_cmd::ZpdArgs),
    /// The simulated participants before practice: the calibration table.
    Population {
        #[command(subcommand)]
        command: population_cmd::PopulationCommand,
    },
    /// A simulated participant's hidden profile (the truth of a study), from recordings or a study.
    Student {
        #[command(subcommand)]
        command: student_cmd::StudentCommand,
    },
    /// A small simulated study end to end with its report (8 participants: under a minute
    /// after the build on a 2-core machine; the README has the measured time).
    Demo(demo_cmd::DemoArgs),
    /// Study-level results (Table II) from many recordings.
    Study {
        #[command(subcommand)]
        command: study::StudyCommand,
    },
    /// Recordings as Parquet datasets partitioned by participant and trial.
    Export {
        #[command(subcommand)]
        command: export::ExportCommand,
    },
    /// Recordings and analyses in the rerun viewer (or an .rrd file), with a blueprint.
    Rerun(rerun_cmd::RerunArgs),
    /// Coaching feedback in recordings: the language-model prompt, and clustering it.
    Feedback {
        #[command(subcommand)]
        command: feedback_cmd::FeedbackCommand,
    },
    /// CompILE skill discovery: the reference toy task, training on expert laps, skills files.
    Segments {
        #[command(subcommand)]
        command: segments_cmd::SegmentsCommand,
    },
    /// Inspect or repair MCAP recordings.
    Mcap {
        #[command(subcommand)]
        command: mcap_cmd::McapCommand,
    },
}

fn main() -> ExitCode {
    // Output piped into `head` and closed early ends the program quietly, as for any Unix
    // tool, instead of a panic on the failed write.
    // SAFETY: resetting a signal to its default disposition before any thread starts.
    unsafe {
        let _ = nix::sys::signal::signal(
            nix::sys::signal::Signal::SIGPIPE,
            nix::sys::signal::SigHandler::SigDfl,
        );
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Track { command } => track_cmd::run(command),
        Command::Drive(args) => drive::run(args),
        Command::Dtw(args) => dtw_cmd::run(args),
        Command::Welch(args) => calc_cmd::welch_run(args),
        Command::Spectrum(args) => calc_cmd::spectrum_run(args),
        Command::Expert { command } => expert_cmd::run(command),
        Command::Up { args } => up::run(&args),
        Command::Session(args) => session_cmd::run(args),
        Command::Questionnaire(args) => questionnaire_cmd::run(args),
        Command::Mcap { command } => mcap_cmd::run(command),
        Command::Metrics(args) => metrics_cmd::run(args),
        Command::Corners(args) => corners_cmd::run(args),
        Command::Fft(args) => fft_cmd::run(args),
        Command::Zpd(args) => zpd_cmd::run(args),
        Command::Population { command } => population_cmd::run(command),
        Command::Student { command } => student_cmd::run(command),
        Command::Demo(args) => demo_cmd::run(args),
        Command::Study { command } => study::run(command),
        Command::Export { command } => export::run(command),
        Command::Rerun(args) => rerun_cmd::run(args),
        Command::Segments { command } => segments_cmd::run(command),
        Command::Feedback { command } => feedback_cmd::run(command),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", each_file::one_line(&e));
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// Issue 21, item 16: every argument of every command says what it is in `--help`
    /// (positional files and `--json` had no text).
    #[test]
    fn every_argument_of_every_command_has_help_text() {
        fn walk(cmd: &clap::Command, path: &str, missing: &mut Vec<String>) {
            for arg in cmd.get_arguments() {
                let builtin = matches!(arg.get_id().as_str(), "help" | "version");
                if !builtin && !arg.is_hide_set() && arg.get_help().is_none() {
                    missing.push(format!("{path} {}", arg.get_id()));
                }
            }
            for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
                walk(sub, &format!("{path} {}", sub.get_name()), missing);
            }
        }
        let mut missing = Vec::new();
        walk(&super::Cli::command(), "zcoach", &mut missing);
        assert!(missing.is_empty(), "no help text: {missing:#?}");
    }
}
