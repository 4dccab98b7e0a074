//! A trial's gate as the two people read it: the driver's dashboard (the briefing, the
//! countdown, the go, the result, the last result kept above the next briefing) and the
//! experimenter's trial panel (where the session stands, and what the participant was told).

use zcoach_schemas::GateEvent;
use zcoach_schemas::codes::GateKind;

/// The driver's dashboard at a trial's gate (a session with a person at the wheel): the
/// briefing while the car waits, the countdown's number, the go, the trial's result.
/// `None` for a gate event the driver is not shown (who started, a note).
pub fn gate_text(e: &GateEvent, trials: Option<u32>) -> Option<String> {
    let text = zcoach_schemas::text::unpack(&e.text);
    let of = trials.map_or(String::new(), |n| format!(" of {n}"));
    let lines = |t: &str| t.lines().collect::<Vec<_>>().join("\n\n");
    Some(match GateKind::from_code(e.kind)? {
        // The last line says how to start: a heading of its own, read at a glance.
        GateKind::Briefing => {
            let mut all: Vec<&str> = text.lines().collect();
            let start = all.pop().map_or(String::new(), |l| format!("\n\n### {l}"));
            format!("# Trial {}{of}\n\n{}{start}", e.trial + 1, all.join("\n\n"))
        }
        GateKind::Countdown => format!("# Starting in {}", e.count),
        GateKind::Go => format!("# {text}"),
        GateKind::Result => format!("# Trial {}{of}\n\n{}", e.trial + 1, lines(&text)),
        _ => return None,
    })
}

/// A briefing with the result of the trial before it, in one line above it: the next trial
/// is announced as soon as the last one ends, and the driver reads how it went while the next
/// one waits (a line, so that the briefing and how to start still fit a small panel).
pub fn with_result(result: Option<&str>, briefing: &str) -> String {
    match result {
        Some(r) => format!("### {r}\n\n{briefing}"),
        None => briefing.to_string(),
    }
}

/// The experimenter's trial panel at a gate: where the session stands (waiting at the gate,
/// started, counting down, paused, redone, over) and what the participant was told. `None`
/// for the go (the trial's own panel follows with its command) and a note (the event log's).
pub fn gate_state(e: &GateEvent, trials: Option<u32>) -> Option<String> {
    let text = zcoach_schemas::text::unpack(&e.text);
    let of = trials.map_or(String::new(), |n| format!(" of {n}"));
    let n = e.trial + 1;
    let by = zcoach_schemas::codes::ByCode::from_code(e.by).map_or("?", |b| b.name());
    let quoted = || {
        text.lines()
            .map(|l| format!("> {l}"))
            .collect::<Vec<_>>()
            .join("\n>\n")
    };
    Some(match GateKind::from_code(e.kind)? {
        GateKind::Briefing => format!(
            "## Trial {n}{of}: waiting at its gate\n\nThe participant was told:\n\n{}",
            quoted()
        ),
        GateKind::Started => format!(
            "## Trial {n}{of}: started by the {by} after {:.0} s",
            e.wait_s
        ),
        GateKind::Countdown => format!("## Trial {n}{of}: counting down, {}", e.count),
        GateKind::Paused => format!("## Trial {n}{of}: paused by the {by}: the car is held"),
        GateKind::Resumed => format!(
            "## Trial {n}{of}: resumed by the {by} after {:.0} s",
            e.wait_s
        ),
        GateKind::Redone => format!("## Trial {n}{of}: redone by the {by}, announced again"),
        GateKind::Result => format!(
            "## Trial {n}{of}: over\n\nThe participant read:\n\n{}",
            quoted()
        ),
        GateKind::Go | GateKind::Note => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_driver_reads_the_gate_in_words_and_the_countdown_in_numbers() {
        let mut e: GateEvent = bytemuck::Zeroable::zeroed();
        e.trial = 2;
        e.kind = GateKind::Briefing.code();
        e.text = zcoach_schemas::text::pack_lossy("You drive alone.\nPress Enter.");
        let shown = gate_text(&e, Some(8)).unwrap();
        assert_eq!(
            shown,
            "# Trial 3 of 8\n\nYou drive alone.\n\n### Press Enter."
        );
        e.kind = GateKind::Countdown.code();
        e.count = 2;
        assert_eq!(gate_text(&e, Some(8)).unwrap(), "# Starting in 2");
        e.kind = GateKind::Started.code();
        assert_eq!(
            gate_text(&e, Some(8)),
            None,
            "who started is the experimenter's"
        );
        e.kind = GateKind::Briefing.code();
        let state = gate_state(&e, Some(8)).unwrap();
        assert!(
            state.starts_with("## Trial 3 of 8: waiting at its gate")
                && state.contains("> You drive alone.\n>\n> Press Enter."),
            "the experimenter reads the gate and what was said: {state}"
        );
        e.kind = GateKind::Paused.code();
        e.by = zcoach_schemas::codes::ByCode::Experimenter.code();
        assert_eq!(
            gate_state(&e, Some(8)).unwrap(),
            "## Trial 3 of 8: paused by the experimenter: the car is held"
        );
        let both = with_result(
            Some("Trial 2: You drove 32 % of the lap. Lane invasions: 0."),
            "# Trial 3 of 8\n\nPress Enter.",
        );
        assert_eq!(
            both,
            "### Trial 2: You drove 32 % of the lap. Lane invasions: 0.\n\n# Trial 3 of 8\n\nPress Enter.",
            "the last trial's result in a line above the next one's briefing"
        );
    }
}
