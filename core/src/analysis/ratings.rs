//! The paper's Fig. 5 (right): how helpful and how challenging the participants found the
//! stage-2 assistance and the stage-4 practice, from the post-study questionnaire's 1-5
//! scales. Per group of participants (a stage-2 or a stage-4 condition) the two means with
//! their 95 % t intervals, and Student's paired t-test of assistance against practice, as the
//! paper compared them (each participant rated both).

use super::stats::{mean_interval, paired_t};

/// The questionnaire's items Fig. 5 reads, by id (the shipped form's; a lab's own form keeps
/// these ids for the figure).
pub const ASSISTANCE_HELPFUL: &str = "assistance_helpful";
pub const ASSISTANCE_CHALLENGE: &str = "assistance_challenge";
pub const PRACTICE_HELPFUL: &str = "practice_helpful";
pub const PRACTICE_CHALLENGE: &str = "practice_challenge";

/// One participant's ratings, with the conditions they were in.
#[derive(Debug, Clone, PartialEq)]
pub struct Ratings {
    /// `strong-sa` or `weak-sa`.
    pub stage2: String,
    /// `self-practice` or `skill-sa`.
    pub stage4: String,
    /// Helpfulness and challenge of the stage-2 assistance (1-5).
    pub assistance: [f64; 2],
    /// Helpfulness and challenge of the practice (1-5).
    pub practice: [f64; 2],
}

/// Mean with its 95 % interval (`None` with fewer than two values).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Rated {
    pub mean: f64,
    pub low: Option<f64>,
    pub high: Option<f64>,
}

fn rated(x: &[f64]) -> Option<Rated> {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    (!x.is_empty()).then(|| {
        let i = mean_interval(x, 0.95);
        Rated {
            mean,
            low: i.map(|i| i.low),
            high: i.map(|i| i.high),
        }
    })
}

/// One row of the figure: a group, a question (helpfulness or challenge), both ratings and
/// the paired test.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RatingRow {
    /// `stage 2: strong-sa`, `stage 4: skill-sa`.
    pub group: String,
    /// `helpful` or `challenge`.
    pub question: &'static str,
    pub n: usize,
    pub assistance: Option<Rated>,
    pub practice: Option<Rated>,
    /// Paired t-test of assistance against practice (`None` with fewer than two pairs or no
    /// variation in the differences).
    pub t: Option<f64>,
    pub df: Option<f64>,
    pub p: Option<f64>,
}

/// The figure's rows: per stage-2 condition, then per stage-4 condition, in name order.
pub fn figure5(ratings: &[Ratings]) -> Vec<RatingRow> {
    let mut groups: Vec<(String, Vec<&Ratings>)> = Vec::new();
    for (stage, pick) in [
        (
            2u8,
            (|r: &Ratings| r.stage2.clone()) as fn(&Ratings) -> String,
        ),
        (4, |r: &Ratings| r.stage4.clone()),
    ] {
        let mut names: Vec<String> = ratings.iter().map(pick).collect();
        names.sort();
        names.dedup();
        for name in names {
            let members = ratings.iter().filter(|r| pick(r) == name).collect();
            groups.push((format!("stage {stage}: {name}"), members));
        }
    }
    let mut rows = Vec::new();
    for (group, members) in groups {
        for (k, question) in ["helpful", "challenge"].into_iter().enumerate() {
            let a: Vec<f64> = members.iter().map(|r| r.assistance[k]).collect();
            let p: Vec<f64> = members.iter().map(|r| r.practice[k]).collect();
            let test = paired_t(&a, &p);
            rows.push(RatingRow {
                group: group.clone(),
                question,
                n: members.len(),
                assistance: rated(&a),
                practice: rated(&p),
                t: test.map(|t| t.t),
                df: test.map(|t| t.df),
                p: test.map(|t| t.p),
            });
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(stage2: &str, stage4: &str, assistance: [f64; 2], practice: [f64; 2]) -> Ratings {
        Ratings {
            stage2: stage2.into(),
            stage4: stage4.into(),
            assistance,
            practice,
        }
    }

    #[test]
    fn groups_means_and_the_paired_test() {
        let rows = figure5(&[
            r("strong-sa", "skill-sa", [4.0, 2.0], [5.0, 3.0]),
            r("strong-sa", "self-practice", [3.0, 2.0], [5.0, 4.0]),
            r("strong-sa", "skill-sa", [5.0, 1.0], [5.0, 4.0]),
            r("weak-sa", "skill-sa", [2.0, 3.0], [4.0, 3.0]),
        ]);
        let groups: Vec<(&str, &str, usize)> = rows
            .iter()
            .map(|r| (r.group.as_str(), r.question, r.n))
            .collect();
        assert_eq!(
            groups,
            [
                ("stage 2: strong-sa", "helpful", 3),
                ("stage 2: strong-sa", "challenge", 3),
                ("stage 2: weak-sa", "helpful", 1),
                ("stage 2: weak-sa", "challenge", 1),
                ("stage 4: self-practice", "helpful", 1),
                ("stage 4: self-practice", "challenge", 1),
                ("stage 4: skill-sa", "helpful", 3),
                ("stage 4: skill-sa", "challenge", 3),
            ]
        );
        let strong = &rows[0];
        assert_eq!(strong.assistance.unwrap().mean, 4.0);
        assert_eq!(strong.practice.unwrap().mean, 5.0);
        // Differences -1, -2, 0: mean -1, sd 1, t = -1 / (1 / sqrt 3).
        assert!((strong.t.unwrap() + 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(strong.df, Some(2.0));
        let weak = &rows[2];
        assert!(weak.t.is_none() && weak.assistance.unwrap().low.is_none());
    }
}
