//! `zcoach questionnaire RECORDING.mcap`: the post-study questionnaire, asked in the terminal
//! (a line per answer on standard input) and stored beside the session's recording as
//! `NAME.answers.json` with a SHA-256 of its contents. Every answer is written as soon as it
//! is given (to a temporary file, then renamed over the old one), so an interrupted form
//! loses nothing and the next run goes on from the first unanswered item; a complete form is
//! never overwritten, and a file whose digest does not match is refused.

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use zcoach_core::protocol::questionnaire::{Answer, Form, Kind};

#[derive(Args)]
pub struct QuestionnaireArgs {
    /// The session's recording (the answers go beside it, NAME.answers.json).
    recording: PathBuf,
    /// The form (TOML); the paper's Racecar Driving Questionnaire without it.
    #[arg(long)]
    form: Option<PathBuf>,
}

/// The answers file's format name.
const FORMAT: &str = "zcoach-answers/1";

/// What `NAME.answers.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Answers {
    format: String,
    pub form: String,
    /// SHA-256 of the form's text: answers are read back against the form they answered.
    form_sha256: String,
    recording: String,
    pub participant: String,
    pub answers: BTreeMap<String, Answer>,
    pub complete: bool,
    /// SHA-256 of this file's JSON with this field empty.
    sha256: String,
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

impl Answers {
    fn digest(&self) -> String {
        let mut copy = self.clone();
        copy.sha256 = String::new();
        let text = serde_json::to_vec(&copy).expect("answers serialise");
        hex(&Sha256::digest(&text))
    }

    fn save(&mut self, path: &Path) -> Result<()> {
        self.sha256 = self.digest();
        let tmp = path.with_extension("json.writing");
        let text = serde_json::to_string_pretty(self)?;
        std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()))?;
        std::fs::rename(&tmp, path)
            .with_context(|| format!("cannot put the answers at {}", path.display()))
    }
}

/// `P-01-s.mcap` -> `P-01-s.answers.json`.
pub fn answers_path(recording: &Path) -> PathBuf {
    recording.with_extension("answers.json")
}

/// The answers kept beside `recording`, if there are any; a file that is not an answers file,
/// or whose digest does not match its contents, is an error naming it.
pub fn read_answers(recording: &Path) -> Result<Option<Answers>> {
    let path = answers_path(recording);
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let a: Answers = serde_json::from_str(&text)
        .with_context(|| format!("{}: not an answers file", path.display()))?;
    if a.format != FORMAT || a.sha256 != a.digest() {
        bail!(
            "{}: its digest does not match its contents (changed by hand?)",
            path.display()
        );
    }
    Ok(Some(a))
}

pub fn run(args: QuestionnaireArgs) -> Result<()> {
    let form_text = match &args.form {
        Some(p) => {
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?
        }
        None => zcoach_core::protocol::questionnaire::DEFAULT_FORM.to_string(),
    };
    let form = Form::parse(&form_text).map_err(|e| anyhow::anyhow!("questionnaire form: {e}"))?;
    let form_sha256 = hex(&Sha256::digest(form_text.as_bytes()));
    let rec = zcoach_recording::Recording::read(&args.recording)?;
    let participant = rec
        .meta("session", "participant")
        .unwrap_or_default()
        .to_string();
    let path = answers_path(&args.recording);
    let mut answers = if let Some(a) = read_answers(&args.recording)? {
        if a.form_sha256 != form_sha256 {
            bail!("{}: answers a different form than this one", path.display());
        }
        if a.complete {
            bail!("{}: the questionnaire is answered already", path.display());
        }
        a
    } else {
        Answers {
            format: FORMAT.into(),
            form: form.title.clone(),
            form_sha256,
            recording: args
                .recording
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            participant,
            answers: BTreeMap::new(),
            complete: false,
            sha256: String::new(),
        }
    };
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let mut out = std::io::stdout();
    writeln!(out, "{} ({} questions)", form.title, form.items.len())?;
    for (k, item) in form.items.iter().enumerate() {
        if answers.answers.contains_key(&item.id) {
            continue;
        }
        loop {
            let hint = match &item.kind {
                Kind::YesNo => " [yes/no]".to_string(),
                Kind::Number { min, max } => {
                    format!(" [{min} to {max}]")
                }
                Kind::Scale { low, high } => {
                    format!(" [1 = {low} ... 5 = {high}]")
                }
                Kind::Text => String::new(),
            };
            write!(out, "{}. {}{hint} ", k + 1, item.question)?;
            out.flush()?;
            let Some(line) = lines.next().transpose()? else {
                writeln!(out)?;
                bail!(
                    "{} of {} answered and kept in {}: run the same command again to go on",
                    answers.answers.len(),
                    form.items.len(),
                    path.display()
                );
            };
            match item.read(&line) {
                Ok(a) => {
                    answers.answers.insert(item.id.clone(), a);
                    answers.save(&path)?;
                    break;
                }
                Err(expected) => writeln!(out, "   ({expected})")?,
            }
        }
    }
    answers.complete = true;
    answers.save(&path)?;
    writeln!(out, "thank you: the answers are in {}", path.display())?;
    Ok(())
}
