//! The baseline table by arm (a trial report's "Table 1", as CONSORT asks): what the two
//! stage-4 arms were like before anyone practised, so that a difference in Table II can be
//! told apart from arms that differed from the start.
//!
//! Two kinds of rows: the simulated students' truth at the first trial (proficiencies,
//! temperament, learning rates), where a study has one, and for everyone the stage-1 measures
//! (success, progress, lap time, lane invasions), which a study with people has too. Each row
//! gives both arms' mean and standard deviation, the difference with its Welch 95 % interval,
//! the Welch p and its Bonferroni correction over the rows tested. Under random allocation
//! about one row in twenty has p < 0.05 by chance; a corrected p below 0.05 is an imbalance
//! beyond chance.

use super::stats::{bonferroni, mean_sd, welch_difference};
use serde::Serialize;
use std::collections::BTreeMap;

/// The truth's rows, in order (only simulated students have them).
pub const TRUTH_MEASURES: [&str; 7] = [
    "steering proficiency",
    "throttle proficiency",
    "braking proficiency",
    "temperament",
    "steering learning rate",
    "throttle learning rate",
    "braking learning rate",
];

/// The stage-1 rows, in order: each participant's mean over their baseline trials (lap time
/// over the completed laps only).
pub const STAGE1_MEASURES: [&str; 4] = [
    "stage-1 success rate",
    "stage-1 lap progress",
    "stage-1 lap time",
    "stage-1 lane invasions",
];

/// One participant before practice: their arm and the measures they have.
#[derive(Debug, Clone, PartialEq)]
pub struct BaselineUnit {
    pub arm: String,
    pub values: BTreeMap<&'static str, f64>,
}

/// One arm's mean and standard deviation of a measure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ArmSummary {
    pub n: usize,
    pub mean: Option<f64>,
    pub sd: Option<f64>,
}

/// One row of the baseline table: arm `a` against arm `b`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaselineRow {
    pub measure: &'static str,
    pub a: ArmSummary,
    pub b: ArmSummary,
    /// mean(b) - mean(a), with its 95 % Welch interval.
    pub difference: Option<f64>,
    pub low: Option<f64>,
    pub high: Option<f64>,
    pub p: Option<f64>,
    /// p times the number of rows tested, capped at 1.
    pub p_bonferroni: Option<f64>,
}

fn summary(values: &[f64]) -> ArmSummary {
    let ms = mean_sd(values);
    ArmSummary {
        n: values.len(),
        mean: ms.map(|m| m.0).or_else(|| values.first().copied()),
        sd: ms.map(|m| m.1),
    }
}

/// The baseline table comparing arm `b` with arm `a`: a row per measure any participant has,
/// truth first, then stage 1.
pub fn baseline_table(units: &[BaselineUnit], a: &str, b: &str) -> Vec<BaselineRow> {
    let values = |arm: &str, measure: &str| -> Vec<f64> {
        units
            .iter()
            .filter(|u| u.arm == arm)
            .filter_map(|u| u.values.get(measure).copied())
            .collect()
    };
    let present = |m: &&&'static str| units.iter().any(|u| u.values.contains_key(**m));
    let mut rows: Vec<(BaselineRow, Option<f64>)> = TRUTH_MEASURES
        .iter()
        .chain(&STAGE1_MEASURES)
        .filter(present)
        .map(|&measure| {
            let (va, vb) = (values(a, measure), values(b, measure));
            let d = welch_difference(&vb, &va, 0.95);
            let row = BaselineRow {
                measure,
                a: summary(&va),
                b: summary(&vb),
                difference: d.map(|d| d.difference),
                low: d.map(|d| d.low),
                high: d.map(|d| d.high),
                p: d.map(|d| d.test.p),
                p_bonferroni: None,
            };
            (row, d.map(|d| d.test.p))
        })
        .collect();
    let tested = rows.iter().filter(|(_, p)| p.is_some()).count();
    for (row, p) in &mut rows {
        row.p_bonferroni = p.map(|p| bonferroni(p, tested));
    }
    rows.into_iter().map(|(row, _)| row).collect()
}

/// Whether the arms differ at baseline beyond chance: some row's Bonferroni-corrected p is
/// below `alpha`.
pub fn imbalanced(rows: &[BaselineRow], alpha: f64) -> bool {
    rows.iter()
        .any(|r| r.p_bonferroni.is_some_and(|p| p < alpha))
}

/// A simulated student's truth rows: proficiencies (steer, throttle, brake), temperament and
/// learning rates (per minute, steer, throttle, brake) at the first trial.
pub fn truth_values(
    proficiency: [f64; 3],
    temperament: f64,
    rates: [f64; 3],
) -> BTreeMap<&'static str, f64> {
    let values = [
        proficiency[0],
        proficiency[1],
        proficiency[2],
        temperament,
        rates[0],
        rates[1],
        rates[2],
    ];
    TRUTH_MEASURES.iter().copied().zip(values).collect()
}

/// A participant's stage-1 measures from their baseline trials: (success, progress, lap time
/// if completed, lane invasions) per trial. Lap time is the mean of the completed laps, absent
/// without one.
pub fn stage1_values(
    trials: impl IntoIterator<Item = (bool, f64, Option<f64>, u32)>,
) -> BTreeMap<&'static str, f64> {
    let (mut success, mut progress, mut laps, mut invasions) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (s, p, lap, inv) in trials {
        success.push(f64::from(u8::from(s)));
        progress.push(p);
        laps.extend(lap);
        invasions.push(f64::from(inv));
    }
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    STAGE1_MEASURES
        .iter()
        .zip([&success, &progress, &laps, &invasions])
        .filter_map(|(m, v)| Some((*m, mean(v)?)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(arm: &str, steer: f64, success: f64) -> BaselineUnit {
        BaselineUnit {
            arm: arm.into(),
            values: BTreeMap::from([
                ("steering proficiency", steer),
                ("stage-1 success rate", success),
            ]),
        }
    }

    #[test]
    fn rows_in_order_with_the_difference_b_minus_a_and_bonferroni() {
        let units = [
            unit("self", 0.1, 0.0),
            unit("self", 0.2, 1.0),
            unit("self", 0.3, 1.0),
            unit("coach", 0.5, 0.0),
            unit("coach", 0.6, 1.0),
            unit("coach", 0.7, 0.0),
        ];
        let rows = baseline_table(&units, "self", "coach");
        let names: Vec<_> = rows.iter().map(|r| r.measure).collect();
        assert_eq!(names, ["steering proficiency", "stage-1 success rate"]);
        let steer = &rows[0];
        assert!((steer.difference.unwrap() - 0.4).abs() < 1e-12);
        assert!((steer.a.mean.unwrap() - 0.2).abs() < 1e-12);
        assert!((steer.a.sd.unwrap() - 0.1).abs() < 1e-12);
        assert!(steer.low.unwrap() > 0.0, "{steer:?}");
        // Two rows tested: the corrected p is twice the p.
        assert_eq!(steer.p_bonferroni, Some(bonferroni(steer.p.unwrap(), 2)));
        assert!(imbalanced(&rows, 0.05), "{rows:?}");
        let success = &rows[1];
        assert!(success.p.unwrap() > 0.5, "{success:?}");
    }

    #[test]
    fn alike_arms_are_not_imbalanced_and_a_person_has_no_truth_rows() {
        let units: Vec<BaselineUnit> = (0..20)
            .map(|i| BaselineUnit {
                arm: if i % 2 == 0 { "a" } else { "b" }.into(),
                values: stage1_values([(i % 3 == 0, 0.1 * (i % 7) as f64, None, i % 5)]),
            })
            .collect();
        let rows = baseline_table(&units, "a", "b");
        let names: Vec<_> = rows.iter().map(|r| r.measure).collect();
        assert_eq!(
            names,
            [
                "stage-1 success rate",
                "stage-1 lap progress",
                "stage-1 lane invasions"
            ]
        );
        assert!(!imbalanced(&rows, 0.05), "{rows:?}");
    }

    #[test]
    fn stage1_values_average_the_trials_and_the_completed_laps() {
        let v = stage1_values([(true, 1.0, Some(100.0), 3), (false, 0.5, None, 5)]);
        assert_eq!(v["stage-1 success rate"], 0.5);
        assert_eq!(v["stage-1 lap progress"], 0.75);
        assert_eq!(v["stage-1 lap time"], 100.0);
        assert_eq!(v["stage-1 lane invasions"], 4.0);
        assert!(!stage1_values([(false, 0.2, None, 0)]).contains_key("stage-1 lap time"));
    }
}
