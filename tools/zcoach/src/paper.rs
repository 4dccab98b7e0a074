//! The paper's published numbers, read from the data files under `data/paper/` (compiled in,
//! so the binary carries them; the file is the one place they are written).

use serde::{Deserialize, Serialize};

const TABLE2_CSV: &str = include_str!("../../../data/paper/table2.csv");

/// One row of the paper's Table II: the mean change from stage 1 to stage 5 with its 95 %
/// interval, per condition.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct PaperRow {
    /// Z-COACH's metric name (as `zcoach study report` names it).
    pub metric: String,
    /// "higher" or "lower": the paper's arrow for an improvement.
    pub better: String,
    pub self_practice_mean: f64,
    pub self_practice_low: f64,
    pub self_practice_high: f64,
    pub zcoach_mean: f64,
    pub zcoach_low: f64,
    pub zcoach_high: f64,
    /// The paper's significance mark (Welch, p < 0.05).
    pub significant: bool,
    pub paper_name: String,
}

/// Table II of the paper.
pub fn table2() -> Vec<PaperRow> {
    csv::Reader::from_reader(TABLE2_CSV.as_bytes())
        .deserialize()
        .collect::<Result<_, _>>()
        .expect("data/paper/table2.csv parses (tested)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_has_the_seven_metrics_with_the_papers_headline_values() {
        let t = table2();
        assert_eq!(t.len(), 7);
        let lap = t.iter().find(|r| r.metric == "lap time").unwrap();
        assert_eq!((lap.self_practice_mean, lap.zcoach_mean), (-11.0, -29.0));
        assert!(lap.significant && lap.better == "lower");
        assert!(
            t.iter()
                .all(|r| r.better == "higher" || r.better == "lower")
        );
        assert!(t.iter().all(|r| r.self_practice_low <= r.self_practice_mean
            && r.self_practice_mean <= r.self_practice_high
            && r.zcoach_low <= r.zcoach_mean
            && r.zcoach_mean <= r.zcoach_high));
    }
}
