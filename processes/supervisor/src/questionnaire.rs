//! The post-study questionnaire when a person's session has run to its end: asked on its terminal
//! by `zcoach questionnaire` (a binary beside this one, so the supervisor links none of the
//! analysis code), which keeps every answer beside the recording as it is given. An
//! interrupted form loses nothing: the message says how to go on.

use crate::cli::Cli;
use std::io::IsTerminal;
use std::path::Path;

/// Whether to ask: `on`, or `auto` when a person drove with gates on a terminal.
pub fn wanted(cli: &Cli, gates: bool) -> bool {
    match cli.questionnaire.as_str() {
        "on" => true,
        "auto" => gates && std::io::stdin().is_terminal(),
        _ => false,
    }
}

/// Asks the questionnaire about `recording` on this terminal; says where the answers are,
/// or how to go on with the form.
pub fn ask(bin_dir: &Path, recording: &Path, form: Option<&Path>) {
    let mut command = std::process::Command::new(bin_dir.join("zcoach"));
    command.arg("questionnaire").arg(recording);
    if let Some(form) = form {
        command.arg("--form").arg(form);
    }
    let later = format!(
        "zcoach questionnaire {}{}",
        recording.display(),
        form.map(|f| format!(" --form {}", f.display()))
            .unwrap_or_default()
    );
    match command.status() {
        Ok(s) if s.success() => {}
        Ok(_) => zcoach_runtime::elog!(
            "zcoach-supervisor: the questionnaire is not complete; the answers given are \
             kept: `{later}` goes on"
        ),
        Err(e) => zcoach_runtime::elog!(
            "zcoach-supervisor: cannot ask the questionnaire ({e}): ask it with `{later}`"
        ),
    }
}
