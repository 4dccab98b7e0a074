//! `zcoach mcap cat`: every message decoded with this project's schema types, one JSON object
//! per line (`{"topic", "log_time", "sequence", "message": {fields}}`), for scripts and for the
//! cross-check against independent ROS 2 CDR decoders.

use anyhow::{Context, Result, bail};
use mcap::records::Record;
use std::io::Write;
use std::path::Path;
use zcoach_recording::scan::{Channels, Scanner};
use zcoach_schemas::*;

fn decode_json<M: Message + serde::Serialize>(data: &[u8]) -> Result<serde_json::Value> {
    Ok(serde_json::to_value(cdr::decode::<M>(data)?)?)
}

/// The message decoded by its topic's type.
pub fn decode(topic: &str, data: &[u8]) -> Result<serde_json::Value> {
    match topic {
        topics::SIM_STATE => decode_json::<SimState>(data),
        topics::SIM_EVENT => decode_json::<SimEvent>(data),
        topics::INPUT_STUDENT => decode_json::<StudentInput>(data),
        topics::SA_AGENT => decode_json::<AgentCommand>(data),
        topics::SA_APPLIED => decode_json::<AppliedCommand>(data),
        topics::COACH_COMMAND => decode_json::<CoachCommand>(data),
        topics::COACH_EVENT => decode_json::<CoachEvent>(data),
        topics::COACH_FEEDBACK => decode_json::<CoachFeedback>(data),
        topics::INPUT_TRUTH => decode_json::<StudentTruth>(data),
        topics::SYSTEM_EVENT => decode_json::<SystemEvent>(data),
        other => bail!("topic {other} is not a Z-COACH topic"),
    }
}

pub fn run(file: &Path, topic: Option<&str>, limit: Option<usize>) -> Result<()> {
    let bytes = super::read(file)?;
    let out = std::io::stdout();
    let mut out = std::io::BufWriter::new(out.lock());
    let mut n = 0;
    let mut channels = Channels::default();
    let name = file.display();
    let mut scanner = Scanner::new(&bytes).with_context(|| name.to_string())?;
    let mut stopped_at_limit = false;
    for item in &mut scanner {
        let item = item.with_context(|| format!("{name}: reading messages"))?;
        channels.observe(&item.record);
        let Record::Message { header, data } = item.record else {
            continue;
        };
        let Some(c) = channels.get(header.channel_id) else {
            bail!(
                "{name}: a message of channel {} before that channel's record (at byte {})",
                header.channel_id,
                item.offset
            );
        };
        // The derived channels for viewers (`zcoach_recording::viz`) repeat these topics.
        if topic.is_some_and(|t| t != c.topic) || zcoach_recording::viz::is_derived(&c.topic) {
            continue;
        }
        if limit.is_some_and(|l| n >= l) {
            stopped_at_limit = true;
            break;
        }
        let message = decode(&c.topic, &data)
            .with_context(|| format!("{name}: message {} on {}", header.sequence, c.topic))?;
        let line = serde_json::json!({
            "topic": c.topic,
            "log_time": header.log_time,
            "sequence": header.sequence,
            "message": message,
        });
        writeln!(out, "{line}")?;
        n += 1;
    }
    out.flush()?;
    // A file cut short reads as far as it goes, but it is not a whole recording: said, and
    // the exit status says it too (a magic-only file printed nothing and exited 0).
    if !stopped_at_limit && !scanner.finalised() {
        bail!(
            "{name}: the file ends at byte {} without its summary and footer (cut short): {n} \
             messages printed; zcoach mcap recover {name} makes a whole file of it",
            scanner.offset()
        );
    }
    Ok(())
}
