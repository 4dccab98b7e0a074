//! `zcoach mcap cat`: every message decoded with this project's schema types, one JSON object
//! per line (`{"topic", "log_time", "sequence", "message": {fields}}`), for scripts and for the
//! cross-check against independent ROS 2 CDR decoders.

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::Path;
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
        topics::SYSTEM_EVENT => decode_json::<SystemEvent>(data),
        other => bail!("topic {other} is not a Z-COACH topic"),
    }
}

pub fn run(file: &Path, topic: Option<&str>, limit: Option<usize>) -> Result<()> {
    let bytes = super::read(file)?;
    let out = std::io::stdout();
    let mut out = std::io::BufWriter::new(out.lock());
    let mut n = 0;
    for m in mcap::MessageStream::new(&bytes).with_context(|| format!("{}", file.display()))? {
        let m = m.with_context(|| format!("{}: reading messages", file.display()))?;
        if topic.is_some_and(|t| t != m.channel.topic) {
            continue;
        }
        if limit.is_some_and(|l| n >= l) {
            break;
        }
        let message = decode(&m.channel.topic, &m.data).with_context(|| {
            format!(
                "{}: message {} on {}",
                file.display(),
                m.sequence,
                m.channel.topic
            )
        })?;
        let line = serde_json::json!({
            "topic": m.channel.topic,
            "log_time": m.log_time,
            "sequence": m.sequence,
            "message": message,
        });
        writeln!(out, "{line}")?;
        n += 1;
    }
    out.flush()?;
    Ok(())
}
