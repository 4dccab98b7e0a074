//! A coach's sentence from a corner's numbers: the faults that stand out against the expert,
//! biggest first, and the time the corner cost ("T5: brakes 18 m early and carries 9 km/h less
//! to the apex: +0.8 s").

use super::compare::{CornerComparison, WORTH_SAYING};

/// What a fault must reach before a coach would mention it, in its own unit: metres of braking
/// point, km/h of speed, metres of throttle pick-up, seconds to full throttle, metres of line.
const BRAKING_M: f64 = 8.0;
const SPEED_KMH: f64 = 2.0;
const PICKUP_M: f64 = 12.0;
const FULL_THROTTLE_S: f64 = 0.5;
const LINE_M: f64 = 1.5;

/// What kind of fault: the part of driving a coach would name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// Braking too early or too much: slower into the corner than the expert.
    Overbraking,
    /// Braking too late or too little: faster into the corner than the expert.
    Underbraking,
    /// Off the expert's line.
    Line,
    /// The throttle after the apex: late, timid or slow to full.
    Throttle,
}

/// One measured fault: how far past its threshold (1 is just noticeable), its kind, in words.
#[derive(Debug, Clone, PartialEq)]
pub struct Fault {
    pub size: f64,
    pub kind: FaultKind,
    pub words: String,
}

fn fault(size: f64, kind: FaultKind, words: String) -> Fault {
    Fault { size, kind, words }
}

/// The measured faults of a corner, biggest first.
pub fn faults(c: &CornerComparison) -> Vec<Fault> {
    use FaultKind::*;
    let kmh = |v: f64| v * 3.6;
    let mut out = Vec::new();
    match (c.driver.braking_point, c.expert.braking_point) {
        (None, Some(_)) if c.driver.min_speed > c.expert.min_speed => {
            out.push(fault(2.0, Underbraking, "does not brake".into()));
        }
        (Some(_), None) => out.push(fault(
            1.5,
            Overbraking,
            "brakes where the expert does not".into(),
        )),
        _ => {}
    }
    if let Some(m) = c.braking_vs_expert() {
        let (word, kind) = if m < 0.0 {
            ("early", Overbraking)
        } else {
            ("late", Underbraking)
        };
        out.push(fault(
            m.abs() / BRAKING_M,
            kind,
            format!("brakes {:.0} m {word}", m.abs()),
        ));
    }
    let entry = kmh(c.driver.entry_speed - c.expert.entry_speed);
    if entry < 0.0 {
        out.push(fault(
            -entry / SPEED_KMH / 1.5,
            Overbraking,
            format!("turns in {:.0} km/h slower", -entry),
        ));
    }
    let apex = kmh(c.driver.min_speed - c.expert.min_speed);
    out.push(if apex < 0.0 {
        fault(
            -apex / SPEED_KMH,
            Overbraking,
            format!("carries {:.0} km/h less to the apex", -apex),
        )
    } else {
        fault(
            apex / SPEED_KMH,
            Underbraking,
            format!("carries {apex:.0} km/h more into the apex"),
        )
    });
    if let Some(m) = c.pickup_vs_expert() {
        let word = if m > 0.0 { "late" } else { "early" };
        out.push(fault(
            m.abs() / PICKUP_M,
            Throttle,
            format!("picks up the throttle {:.0} m {word}", m.abs()),
        ));
    }
    if let (Some(d), Some(e)) = (c.driver.to_full_throttle, c.expert.to_full_throttle)
        && d > e
    {
        out.push(fault(
            (d - e) / FULL_THROTTLE_S,
            Throttle,
            format!("takes {:.1} s longer to full throttle", d - e),
        ));
    }
    let line = c.line_vs_expert()[1];
    let side = if line > 0.0 { "wide of" } else { "inside" };
    out.push(fault(
        line.abs() / LINE_M,
        Line,
        format!("is {:.1} m {side} the expert's apex", line.abs()),
    ));
    let exit = kmh(c.driver.exit_speed - c.expert.exit_speed);
    if exit < 0.0 {
        out.push(fault(
            -exit / SPEED_KMH,
            Throttle,
            format!("exits {:.0} km/h slower", -exit),
        ));
    }
    out.retain(|f| f.size >= 1.0);
    out.sort_by(|a, b| b.size.total_cmp(&a.size));
    out
}

/// The sentence: the corner, its two biggest faults and the time it cost.
pub fn sentence(c: &CornerComparison) -> String {
    let found = faults(c);
    let said: Vec<&str> = found.iter().take(2).map(|f| f.words.as_str()).collect();
    let what = match said.as_slice() {
        [] => "no single fault stands out".to_string(),
        [one] => one.to_string(),
        [a, b, ..] => format!("{a} and {b}"),
    };
    format!("{}: {what}: {:+.1} s", c.corner.name(), c.time_lost())
}

/// What a coach says about a corner just driven, in at most `max_len` bytes: the corner, its
/// biggest fault (the second too where it fits) and the time it cost, with the fault's kind;
/// nothing where the corner cost no time worth saying or no fault stands out.
pub fn spoken(c: &CornerComparison, max_len: usize) -> Option<(FaultKind, String)> {
    if c.time_lost() <= WORTH_SAYING {
        return None;
    }
    let found = faults(c);
    let first = found.first()?;
    let time = format!(": {:+.1} s", c.time_lost());
    let name = c.corner.name();
    let both = found
        .get(1)
        .map(|second| format!("{name}: {} and {}{time}", first.words, second.words));
    let one = format!("{name}: {}{time}", first.words);
    let text = both.filter(|t| t.len() <= max_len).unwrap_or(one);
    (text.len() <= max_len).then_some((first.kind, text))
}
