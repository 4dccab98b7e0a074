//! A coach's sentence from a corner's numbers: the faults that stand out against the expert,
//! biggest first, and the time the corner cost ("T5: brakes 18 m early and carries 9 km/h less
//! to the apex: 0.8 s").

use super::compare::CornerComparison;

/// What a fault must reach before a coach would mention it, in its own unit: metres of braking
/// point, km/h of speed, metres of throttle pick-up, seconds to full throttle, metres of line.
const BRAKING_M: f64 = 8.0;
const SPEED_KMH: f64 = 2.0;
const PICKUP_M: f64 = 12.0;
const FULL_THROTTLE_S: f64 = 0.5;
const LINE_M: f64 = 1.5;

/// The measured faults of a corner: (how far past its threshold, in words), biggest first.
pub fn faults(c: &CornerComparison) -> Vec<(f64, String)> {
    let kmh = |v: f64| v * 3.6;
    let mut out = Vec::new();
    match (c.driver.braking_point, c.expert.braking_point) {
        (None, Some(_)) if c.driver.min_speed > c.expert.min_speed => {
            out.push((2.0, "does not brake".to_string()));
        }
        (Some(_), None) => out.push((1.5, "brakes where the expert does not".to_string())),
        _ => {}
    }
    if let Some(m) = c.braking_vs_expert() {
        let word = if m < 0.0 { "early" } else { "late" };
        out.push((
            m.abs() / BRAKING_M,
            format!("brakes {:.0} m {word}", m.abs()),
        ));
    }
    let entry = kmh(c.driver.entry_speed - c.expert.entry_speed);
    if entry < 0.0 {
        out.push((
            -entry / SPEED_KMH / 1.5,
            format!("turns in {:.0} km/h slower", -entry),
        ));
    }
    let apex = kmh(c.driver.min_speed - c.expert.min_speed);
    let words = if apex < 0.0 {
        format!("carries {:.0} km/h less to the apex", -apex)
    } else {
        format!("carries {apex:.0} km/h more into the apex")
    };
    out.push((apex.abs() / SPEED_KMH, words));
    if let Some(m) = c.pickup_vs_expert() {
        let word = if m > 0.0 { "late" } else { "early" };
        out.push((
            m.abs() / PICKUP_M,
            format!("picks up the throttle {:.0} m {word}", m.abs()),
        ));
    }
    if let (Some(d), Some(e)) = (c.driver.to_full_throttle, c.expert.to_full_throttle)
        && d > e
    {
        out.push((
            (d - e) / FULL_THROTTLE_S,
            format!("takes {:.1} s longer to full throttle", d - e),
        ));
    }
    let line = c.line_vs_expert()[1];
    let side = if line > 0.0 { "wide of" } else { "inside" };
    out.push((
        line.abs() / LINE_M,
        format!("is {:.1} m {side} the expert's apex", line.abs()),
    ));
    let exit = kmh(c.driver.exit_speed - c.expert.exit_speed);
    if exit < 0.0 {
        out.push((-exit / SPEED_KMH, format!("exits {:.0} km/h slower", -exit)));
    }
    out.retain(|(size, _)| *size >= 1.0);
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    out
}

/// The sentence: the corner, its two biggest faults and the time it cost.
pub fn sentence(c: &CornerComparison) -> String {
    let found = faults(c);
    let said: Vec<&str> = found.iter().take(2).map(|(_, w)| w.as_str()).collect();
    let what = match said.as_slice() {
        [] => "no single fault stands out".to_string(),
        [one] => one.to_string(),
        [a, b, ..] => format!("{a} and {b}"),
    };
    format!("{}: {what}: {:+.1} s", c.corner.name(), c.time_lost())
}
