//! The paper's Table II: per participant, the change of each metric from Baseline (stage 1)
//! to Evaluation (stage 5), the mean change per condition with its 95 % interval, Welch's
//! t-test between the two conditions and the Bonferroni-corrected p over the metrics.

use super::stats::{MeanInterval, TTest, bonferroni, mean_interval, welch};
use serde::Serialize;
use std::collections::BTreeMap;

/// The metrics of Table II, in its order.
pub const METRICS: [&str; 7] = [
    "success rate",
    "lap progress",
    "lap time",
    "expert distance",
    "consistency",
    "jerk",
    "lane invasions",
];

/// One participant: their condition and, per metric, Evaluation minus Baseline (a metric
/// missing when one of the stages has no value for it, e.g. no completed lap).
#[derive(Debug, Clone, PartialEq)]
pub struct ParticipantChange {
    pub condition: String,
    pub change: BTreeMap<&'static str, f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Side {
    pub n: usize,
    pub mean: Option<f64>,
    pub low: Option<f64>,
    pub high: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableRow {
    pub metric: &'static str,
    pub a: Side,
    pub b: Side,
    pub t: Option<f64>,
    pub df: Option<f64>,
    pub p: Option<f64>,
    /// p times the number of metrics tested, capped at 1.
    pub p_bonferroni: Option<f64>,
}

fn side(values: &[f64]) -> Side {
    let i: Option<MeanInterval> = mean_interval(values, 0.95);
    Side {
        n: values.len(),
        mean: i.map(|i| i.mean).or_else(|| values.first().copied()),
        low: i.map(|i| i.low),
        high: i.map(|i| i.high),
    }
}

/// Table II comparing condition `a` with condition `b`.
pub fn table(participants: &[ParticipantChange], a: &str, b: &str) -> Vec<TableRow> {
    let values = |cond: &str, metric: &str| -> Vec<f64> {
        participants
            .iter()
            .filter(|p| p.condition == cond)
            .filter_map(|p| p.change.get(metric).copied())
            .collect()
    };
    /// One metric's two groups and their test.
    struct Tested {
        metric: &'static str,
        a: Vec<f64>,
        b: Vec<f64>,
        welch: Option<TTest>,
    }
    let tests: Vec<Tested> = METRICS
        .iter()
        .map(|m| {
            let (a, b) = (values(a, m), values(b, m));
            let welch = welch(&a, &b);
            Tested {
                metric: m,
                a,
                b,
                welch,
            }
        })
        .collect();
    let tested = tests.iter().filter(|t| t.welch.is_some()).count();
    tests
        .into_iter()
        .map(|t| TableRow {
            metric: t.metric,
            a: side(&t.a),
            b: side(&t.b),
            t: t.welch.map(|w| w.t),
            df: t.welch.map(|w| w.df),
            p: t.welch.map(|w| w.p),
            p_bonferroni: t.welch.map(|w| bonferroni(w.p, tested)),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(condition: &str, lap: f64, jerk: Option<f64>) -> ParticipantChange {
        let mut change = BTreeMap::from([("lap time", lap)]);
        if let Some(j) = jerk {
            change.insert("jerk", j);
        }
        ParticipantChange {
            condition: condition.into(),
            change,
        }
    }

    #[test]
    fn a_table_of_two_conditions() {
        let ps = [
            p("self", -10.0, Some(1.0)),
            p("self", -12.0, Some(2.0)),
            p("self", -11.0, None),
            p("coach", -30.0, Some(-6.0)),
            p("coach", -28.0, Some(-7.0)),
            p("coach", -29.0, Some(-6.5)),
        ];
        let t = table(&ps, "self", "coach");
        assert_eq!(t.len(), METRICS.len());
        let lap = t.iter().find(|r| r.metric == "lap time").unwrap();
        assert_eq!((lap.a.n, lap.b.n), (3, 3));
        assert_eq!(lap.a.mean, Some(-11.0));
        assert!(lap.p.unwrap() < 0.001);
        // Two metrics could be tested: Bonferroni doubles p.
        assert!((lap.p_bonferroni.unwrap() - 2.0 * lap.p.unwrap()).abs() < 1e-15);
        let jerk = t.iter().find(|r| r.metric == "jerk").unwrap();
        assert_eq!(jerk.a.n, 2);
        let none = t.iter().find(|r| r.metric == "consistency").unwrap();
        assert_eq!((none.a.n, none.p), (0, None));
    }
}
