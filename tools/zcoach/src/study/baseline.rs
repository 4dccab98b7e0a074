//! The baseline table of `zcoach study report` (the trial's "Table 1"): the two stage-4 arms
//! before practice, from the recordings (`core::analysis::baseline` computes it).

use crate::metrics_cmd::{FileReport, TrialRow};
use std::collections::BTreeMap;
use zcoach_core::analysis::baseline::{BaselineRow, BaselineUnit, stage1_values};

/// A participant's stage-1 measures from their measured trials.
pub fn stage1_of(trials: &[TrialRow]) -> BTreeMap<&'static str, f64> {
    stage1_values(trials.iter().filter(|t| t.stage == 1).map(|t| {
        (
            t.metrics.success,
            t.metrics.progress,
            t.metrics.lap_time,
            t.metrics.lane_invasions,
        )
    }))
}

/// A recording's participant before practice: their stage-4 arm, their truth at the first
/// trial (a simulated student's) and their stage-1 measures.
pub fn unit(r: &FileReport) -> BaselineUnit {
    let mut values = r.truth_at_start.clone().unwrap_or_default();
    values.extend(stage1_of(&r.trials));
    BaselineUnit {
        arm: crate::metrics_cmd::condition_parts(&r.condition)
            .1
            .to_string(),
        values,
    }
}

fn arm_cell(a: &zcoach_core::analysis::baseline::ArmSummary) -> String {
    match (a.mean, a.sd) {
        (Some(m), Some(sd)) => format!("{m:.3} ({sd:.3}) n={}", a.n),
        (Some(m), None) => format!("{m:.3} n={}", a.n),
        _ => "-".into(),
    }
}

fn difference_cell(r: &BaselineRow) -> String {
    match (r.difference, r.low, r.high) {
        (Some(d), Some(l), Some(h)) => format!("{d:+.3} [{l:+.3}, {h:+.3}]"),
        _ => "-".into(),
    }
}

fn p_cell(r: &BaselineRow) -> String {
    match (r.p, r.p_bonferroni) {
        (Some(p), Some(pb)) => format!("{p:.3} ({pb:.3}){}", if pb < 0.05 { " *" } else { "" }),
        _ => "-".into(),
    }
}

/// A row's cells: measure, both arms, the difference, the test.
fn cells(r: &BaselineRow) -> [String; 5] {
    [
        r.measure.to_string(),
        arm_cell(&r.a),
        arm_cell(&r.b),
        difference_cell(r),
        p_cell(r),
    ]
}

/// The table as text, with how to read it.
pub fn print(rows: &[BaselineRow], truth: bool) {
    println!(
        "Baseline by arm (before practice): mean (sd) per stage-4 arm, the difference Z-COACH \
         minus self-practice with its 95 % Welch interval, Welch p (Bonferroni over the {} \
         rows)",
        rows.iter().filter(|r| r.p.is_some()).count()
    );
    let width = rows
        .iter()
        .map(|r| r.measure.len())
        .fold("measure".len(), usize::max);
    println!(
        "{:<width$} {:<26} {:<26} {:<26} p (Bonferroni)",
        "measure", "self-practice", "Z-COACH (SkillSA)", "difference [95 %]"
    );
    for r in rows {
        let [measure, a, b, difference, p] = cells(r);
        println!("{measure:<width$} {a:<26} {b:<26} {difference:<26} {p}");
    }
    let tested = rows.iter().any(|r| r.p.is_some());
    let verdict = if !tested {
        "nothing could be tested (an arm with fewer than two participants, or no variation)"
    } else if zcoach_core::analysis::baseline::imbalanced(rows, 0.05) {
        "* the arms differ at baseline beyond chance: read Table II's differences with this in \
         mind"
    } else {
        "no difference beyond chance (about one row in twenty has p < 0.05 by chance)"
    };
    let kind = if truth {
        "truth rows: the simulated students' hidden profile at the first trial"
    } else {
        "no truth rows: these recordings have no simulated student (a study with people)"
    };
    println!("  {kind}; {verdict}");
}

/// The table as markdown (the `--rrd` text view).
pub fn markdown(rows: &[BaselineRow]) -> String {
    let mut md = String::from(
        "# Baseline by arm (before practice)\n\n\
         | measure | self-practice | Z-COACH (SkillSA) | difference [95 %] | p (Bonferroni) |\n\
         |---|---|---|---|---|\n",
    );
    for r in rows {
        md += &format!("| {} |\n", cells(r).join(" | "));
    }
    md
}
