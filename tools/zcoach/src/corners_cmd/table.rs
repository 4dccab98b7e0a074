//! `zcoach corners` for people: per trial a table of its corners against the expert, the three
//! corners that cost most in a coach's words, and the sum check; per stage a summary.

use super::{FileCorners, TrialCorners};
use std::collections::BTreeMap;

const KMH: f64 = 3.6;

fn opt(v: Option<f64>, width: usize, decimals: usize) -> String {
    v.map_or_else(
        || format!("{:>width$}", "-"),
        |v| format!("{v:>+width$.decimals$}"),
    )
}

pub fn print(f: &FileCorners) {
    println!("{} ({}, {})", f.file, f.participant, f.condition);
    println!(
        "  {} corners on {}; the expert's reference lap {}",
        f.corners.corners.len(),
        f.track,
        f.expert_lap_time
            .map_or_else(|| "-".into(), |t| format!("{t:.2} s"))
    );
    for t in &f.trials {
        print_trial(f, t);
    }
    print_stages(f);
}

fn print_trial(f: &FileCorners, t: &TrialCorners) {
    let cmp = &t.comparison;
    let result = match cmp.lap_delta {
        Some(d) => format!("lap {:+.2} s on the expert", d),
        None => format!(
            "not finished: {:.0} m of {:.0} m, {} of {} corners driven",
            t.covered,
            f.corners.lap_length,
            cmp.corners.len(),
            f.corners.corners.len()
        ),
    };
    let run = if t.practice {
        format!(", practice run {}", t.run + 1)
    } else {
        String::new()
    };
    println!(
        "  trial {} (stage {}, {}{run}): {result}",
        t.trial + 1,
        t.stage,
        t.mode
    );
    if cmp.corners.is_empty() {
        let next = f.corners.corners.iter().find(|c| c.end > t.covered);
        if let Some(c) = next {
            println!(
                "    no corner driven to its end ({} ends at {:.0} m)",
                c.name(),
                c.end
            );
        }
        return;
    }
    println!(
        "    corner       brake   peak   turn-in km/h   apex km/h   pick-up  to full   exit     line wide (m)    lost"
    );
    println!(
        "                  (m)  brake    (vs expert)   (vs expert)      (m)      (s)   km/h  turn-in  apex  exit     (s)"
    );
    for c in &cmp.corners {
        let (d, e) = (&c.driver, &c.expert);
        let line = c.line_vs_expert();
        println!(
            "    {:<4} {:<5} {} {:>6.2} {:>7.0} ({:>+4.0}) {:>5.0} ({:>+4.0}) {} {} {:>6.0} {:>8.1} {:>5.1} {:>5.1} {:>+7.2}",
            c.corner.name(),
            c.corner.turn.name(),
            opt(c.braking_vs_expert(), 7, 0),
            d.peak_brake,
            d.entry_speed * KMH,
            (d.entry_speed - e.entry_speed) * KMH,
            d.min_speed * KMH,
            (d.min_speed - e.min_speed) * KMH,
            opt(c.pickup_vs_expert(), 11, 0),
            opt(
                d.to_full_throttle
                    .zip(e.to_full_throttle)
                    .map(|(a, b)| a - b),
                8,
                1
            ),
            d.exit_speed * KMH,
            line[0],
            line[1],
            line[2],
            c.time_lost()
        );
    }
    for w in &t.worst {
        println!("    - {w}");
    }
    let straights: f64 = cmp
        .sections
        .iter()
        .filter(|s| s.corner.is_none())
        .map(|s| s.time_lost)
        .sum();
    let corners: f64 = cmp.corners.iter().map(|c| c.time_lost()).sum();
    match cmp.lap_delta {
        Some(d) => println!(
            "    corners {corners:+.2} s + straights {straights:+.2} s = {:+.2} s; lap delta {d:+.2} s (gap {:.1e} s)",
            t.sum_of_sections,
            (t.sum_of_sections - d).abs()
        ),
        None => println!(
            "    corners {corners:+.2} s + straights {straights:+.2} s over the {:.0} m driven",
            cmp.sections.last().map_or(0.0, |s| s.to)
        ),
    }
}

/// Per stage: trials, corners driven, time lost in them, and the corner that cost most on
/// average.
fn print_stages(f: &FileCorners) {
    let mut stages: BTreeMap<u8, Vec<&TrialCorners>> = BTreeMap::new();
    for t in f.trials.iter().filter(|t| !t.practice) {
        stages.entry(t.stage).or_default().push(t);
    }
    if stages.is_empty() {
        return;
    }
    println!("  by stage (trials that are not practice):");
    for (stage, trials) in stages {
        let driven: usize = trials.iter().map(|t| t.comparison.corners.len()).sum();
        let lost: f64 = trials
            .iter()
            .flat_map(|t| t.comparison.corners.iter().map(|c| c.time_lost()))
            .sum();
        let mut by_corner: BTreeMap<u32, (String, f64, usize)> = BTreeMap::new();
        for c in trials.iter().flat_map(|t| &t.comparison.corners) {
            let e = by_corner
                .entry(c.corner.number)
                .or_insert((c.corner.name(), 0.0, 0));
            e.1 += c.time_lost();
            e.2 += 1;
        }
        let worst = by_corner
            .values()
            .map(|(name, sum, n)| (name, sum / *n as f64))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or_else(
                || "no corner driven".to_string(),
                |(name, mean)| format!("most lost in {name} ({mean:+.2} s a trial)"),
            );
        if driven == 0 {
            println!(
                "    stage {stage}: {} trial(s), no corner driven to its end",
                trials.len()
            );
            continue;
        }
        println!(
            "    stage {stage}: {} trial(s), {driven} corners driven, {lost:+.2} s lost in them; {worst}",
            trials.len()
        );
    }
}
