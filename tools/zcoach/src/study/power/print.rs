//! What `zcoach study power` prints: the power table (text, CSV or JSON) and the estimator
//! benchmark after it.

use super::{ALPHA, Identity, PowerRow, choices};
use anyhow::Result;

/// Per baseline measure, the share of studies whose arms differ at p < 0.05 before the
/// correction (about 5 % each by chance), at each model's largest size.
fn print_balance(rows: &[PowerRow]) {
    let largest: Vec<&PowerRow> = rows
        .iter()
        .filter(|r| {
            rows.iter()
                .filter(|o| o.model == r.model)
                .all(|o| o.participants <= r.participants)
        })
        .collect();
    let Some(first) = largest.first() else {
        return;
    };
    println!();
    println!(
        "Baseline balance (before practice, SkillSA against self-practice): per measure, the \
         share of studies with Welch p < {ALPHA} before correction (about 5 % by chance; n/a: \
         the measure does not vary, tN: testable in N studies)"
    );
    print!("{:<24}", "measure");
    for r in &largest {
        print!(" {:>16}", format!("{} N={}", r.model, r.participants));
    }
    println!();
    for measure in first.baseline_p05.keys() {
        print!("{measure:<24}");
        for r in &largest {
            let k = r.baseline_p05.get(measure).copied().unwrap_or(0);
            let share = format!("{:.0} %", 100.0 * k as f64 / r.studies as f64);
            let cell = match r.baseline_tested.get(measure).copied().unwrap_or(0) {
                // Nothing varies (learning rates under equal rates): nothing to test.
                0 => "n/a".to_string(),
                t if t < r.studies => format!("{share} t{t}"),
                _ => share,
            };
            print!(" {cell:>16}");
        }
        println!();
    }
}

pub(super) fn print(
    rows: &[PowerRow],
    choices: &[choices::ChoiceRow],
    identity: &Identity,
    format: &crate::output::Format,
) -> Result<()> {
    let first_seed = identity.first_seed;
    if format.json {
        let out = serde_json::json!({ "power": rows, "choices": choices });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    if format.csv {
        #[derive(serde::Serialize)]
        struct CsvRow<'a> {
            model: &'a str,
            participants: usize,
            studies: usize,
            metric: &'a str,
            tested: usize,
            significant: usize,
            zcoach_better: usize,
        }
        return crate::output::write_csv(rows.iter().flat_map(|r| {
            r.tested.iter().map(move |(metric, tested)| CsvRow {
                model: &r.model,
                participants: r.participants,
                studies: r.studies,
                metric,
                tested: *tested,
                significant: r.significant[metric],
                zcoach_better: r.zcoach_better[metric],
            })
        }));
    }
    let metrics: Vec<&'static str> = rows
        .first()
        .map(|r| r.tested.keys().copied().collect())
        .unwrap_or_default();
    println!(
        "Repeated studies: {} per learning model and size (seeds {first_seed}..{}), {:?} \
         assignment; the share of studies with a significant Z-COACH vs self-practice \
         difference (Welch, Bonferroni over the metrics, p < {ALPHA}); in brackets, how many \
         of those favour Z-COACH",
        rows.first().map_or(0, |r| r.studies),
        first_seed
            + rows
                .first()
                .map_or(0, |r| r.studies as u64)
                .saturating_sub(1),
        identity.assignment
    );
    print!("{:<9} {:>4}", "model", "N");
    for m in &metrics {
        print!(" {m:>16}");
    }
    println!(
        " {:>12} {:>26} {:>10}",
        "any metric", "coach = best, = weakest", "imbalanced"
    );
    for r in rows {
        print!("{:<9} {:>4}", r.model, r.participants);
        for m in &metrics {
            let cell = format!(
                "{:.0} % ({})",
                100.0 * r.significant[m] as f64 / r.studies as f64,
                r.zcoach_better[m]
            );
            let cell = if r.tested[m] == 0 {
                // Not "0 %": nothing was tested, so nothing can be said.
                "n/a".to_string()
            } else if r.tested[m] < r.studies {
                format!("{cell} t{}", r.tested[m])
            } else {
                cell
            };
            print!(" {cell:>16}");
        }
        let agreement = if r.skill_n == 0 {
            "-".to_string()
        } else {
            format!(
                "{:.0} %, {:.0} % of {}",
                100.0 * r.skill_agreement as f64 / r.skill_n as f64,
                100.0 * r.skill_weakest as f64 / r.skill_n as f64,
                r.skill_n
            )
        };
        let any = if r.tested.values().all(|&t| t == 0) {
            "n/a".to_string()
        } else {
            format!("{:.0} %", 100.0 * r.any as f64 / r.studies as f64)
        };
        let imbalanced = format!(
            "{:.0} %",
            100.0 * r.baseline_imbalanced as f64 / r.studies as f64
        );
        println!(" {any:>12} {agreement:>26} {imbalanced:>10}");
    }
    println!(
        "  tN: the test was possible in only N studies (a group with fewer than two values); \
         n/a: in none, so the share says nothing (give more participants). \
         A study of N participants is the first N of the largest. The last column: the \
         StrongSA participants whose coach chose the model's best skill, the weakest channel. \
         imbalanced: the studies whose arms differ at baseline beyond chance (a truth or \
         stage-1 measure with Welch p < 0.05 after Bonferroni over the baseline measures; \
         at most about 5 % under random allocation)."
    );
    print_balance(rows);
    choices::print(choices);
    Ok(())
}
