//! The estimator benchmark of `zcoach study power` (issue 23): for each learning model and
//! stage-2 condition, every chooser's agreement with the truth's weakest channel and best skill
//! over all participants of the largest study size (95 % Wilson intervals), and how often it
//! chose each channel (a chooser that picks one channel for everyone is degenerate whatever
//! its agreement).

use std::collections::BTreeMap;
use zcoach_core::analysis::stats::wilson;
use zcoach_core::control::Channel;
use zcoach_core::protocol::Stage2Mode;
use zcoach_core::session::{ESTIMATORS, Estimates};

/// One chooser under one model and condition.
#[derive(Debug, serde::Serialize)]
pub struct ChoiceRow {
    pub model: String,
    pub stage2: &'static str,
    pub chooser: &'static str,
    /// Participants it chose for.
    pub n: usize,
    /// Its choice was the truth's weakest channel, with the 95 % interval (shares).
    pub weakest: usize,
    pub weakest_interval: Option<(f64, f64)>,
    /// Of the participants whose truth has a best skill: how many, and its choice was it.
    pub best_n: usize,
    pub best: usize,
    pub best_interval: Option<(f64, f64)>,
    /// How often it chose steer, throttle, brake; how often each was the weakest; and, of
    /// the participants whose weakest channel each was, how many it found (where the signal
    /// is lost: a channel it seldom finds).
    pub chosen: [usize; 3],
    pub truth_weakest: [usize; 3],
    pub found: [usize; 3],
}

/// The rows of every (model, condition) with participants, choosers in [`ESTIMATORS`]' order.
pub fn rows(by_model: &[(String, Vec<(Stage2Mode, Estimates)>)]) -> Vec<ChoiceRow> {
    let mut out = Vec::new();
    for (model, participants) in by_model {
        let mut by_condition: BTreeMap<&'static str, Vec<&Estimates>> = BTreeMap::new();
        for (mode, e) in participants {
            by_condition.entry(mode.name()).or_default().push(e);
        }
        // StrongSA first, as the paper reports it.
        for (stage2, group) in by_condition.iter().rev() {
            for chooser in ESTIMATORS {
                let mut row = ChoiceRow {
                    model: model.clone(),
                    stage2,
                    chooser,
                    n: 0,
                    weakest: 0,
                    weakest_interval: None,
                    best_n: 0,
                    best: 0,
                    best_interval: None,
                    chosen: [0; 3],
                    truth_weakest: [0; 3],
                    found: [0; 3],
                };
                for e in group {
                    let Some((_, Some(choice))) = e.choices.iter().find(|(n, _)| *n == chooser)
                    else {
                        continue;
                    };
                    row.n += 1;
                    row.chosen[*choice as usize] += 1;
                    row.truth_weakest[e.weakest as usize] += 1;
                    row.weakest += usize::from(*choice == e.weakest);
                    row.found[e.weakest as usize] += usize::from(*choice == e.weakest);
                    if let Some(best) = e.best {
                        row.best_n += 1;
                        row.best += usize::from(*choice == best);
                    }
                }
                if row.n == 0 {
                    continue;
                }
                row.weakest_interval = wilson(row.weakest, row.n);
                row.best_interval = wilson(row.best, row.best_n);
                out.push(row);
            }
        }
    }
    out
}

/// `k/n = p % [low, high]`.
fn share(k: usize, n: usize, interval: Option<(f64, f64)>) -> String {
    match interval {
        Some((lo, hi)) => format!(
            "{k}/{n} = {:.0} % [{:.0}, {:.0}]",
            100.0 * k as f64 / n as f64,
            100.0 * lo,
            100.0 * hi
        ),
        None => "-".into(),
    }
}

/// The channel shares of `counts` over `n`, as "s 40 / t 30 / b 30 %".
fn shares(counts: [usize; 3], n: usize) -> String {
    per_channel(counts, [n; 3])
}

/// Each channel's `counts` over its own `n`, as "s 40 / t 30 / b 30 %".
fn per_channel(counts: [usize; 3], n: [usize; 3]) -> String {
    let pc = |c: Channel| 100.0 * counts[c as usize] as f64 / n[c as usize].max(1) as f64;
    format!(
        "s {:.0} / t {:.0} / b {:.0} %",
        pc(Channel::Steer),
        pc(Channel::Throttle),
        pc(Channel::Brake)
    )
}

pub fn print(rows: &[ChoiceRow]) {
    println!(
        "\nThe skill to practise against the truth (issue 23's benchmark): every chooser on \
         the same participants' stages 1-3, all studies of the largest size pooled; 95 % \
         Wilson intervals; the channels it chose"
    );
    let mut last = None;
    for r in rows {
        if last != Some((&r.model, r.stage2)) {
            println!(
                "{} / {}: the weakest channel was {}",
                r.model,
                r.stage2,
                shares(r.truth_weakest, r.n)
            );
            println!(
                "  {:<21} {:>24} {:>24}  {:<22}  found where weakest",
                "chooser", "= weakest", "= best skill", "chosen"
            );
            last = Some((&r.model, r.stage2));
        }
        println!(
            "  {:<21} {:>24} {:>24}  {:<22}  {}",
            r.chooser,
            share(r.weakest, r.n, r.weakest_interval),
            share(r.best, r.best_n, r.best_interval),
            shares(r.chosen, r.n),
            per_channel(r.found, r.truth_weakest)
        );
    }
}
