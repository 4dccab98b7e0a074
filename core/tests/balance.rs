//! A randomised study's arms are alike before anyone practises: the condition a participant is
//! allocated says nothing about the simulated student they are.
//!
//! Over 5,000 participants (100 studies of 50 on study seeds no other test or document uses),
//! the arms' mean steering, throttle and brake proficiency, temperament and learning aptitudes
//! differ by no more than chance. The bounds are about 4.5 standard errors of the difference
//! for arms of about 2,500: 0.02 for a proficiency (Beta(1, 4), sd 0.16), 0.08 for temperament
//! (uniform on [-1, 1], sd 0.58), 0.13 for an aptitude (standard normal); and every Welch p
//! above 0.001. Before the condition had its own random stream the SkillSA arm's steering was
//! 0.09 against 0.34.

use zcoach_core::drivers::learning::LearningModel;
use zcoach_core::protocol::{
    Protocol, Randomisation, Stage2Mode, Stage4Mode, StudyConfig, condition,
};
use zcoach_core::session::participant_profile;

/// Study seeds of the balance test: fresh, 100 studies.
const SEEDS: std::ops::Range<u64> = 710_001..710_101;
const PARTICIPANTS: usize = 50;

/// The measures compared, with the bound on their arms' difference.
const MEASURES: [(&str, f64); 7] = [
    ("steer", 0.02),
    ("throttle", 0.02),
    ("brake", 0.02),
    ("temperament", 0.08),
    ("aptitude steer", 0.13),
    ("aptitude throttle", 0.13),
    ("aptitude brake", 0.13),
];

fn measures(config: &StudyConfig, id: &str) -> [f64; 7] {
    let p = participant_profile(config, id);
    [
        p.proficiency.steer,
        p.proficiency.throttle,
        p.proficiency.brake,
        p.aggression,
        p.aptitude[0],
        p.aptitude[1],
        p.aptitude[2],
    ]
}

/// Each measure's values in the two arms `first_arm` splits the participants of every study
/// seed into (`config` with the seed set).
fn arms(
    config: &StudyConfig,
    first_arm: impl Fn(&StudyConfig, &str) -> bool,
) -> [(Vec<f64>, Vec<f64>); 7] {
    let mut out: [(Vec<f64>, Vec<f64>); 7] = Default::default();
    for seed in SEEDS {
        let config = StudyConfig {
            seed,
            ..config.clone()
        };
        for i in 1..=PARTICIPANTS {
            let id = format!("P-{i:02}");
            let first = first_arm(&config, &id);
            for (k, v) in measures(&config, &id).into_iter().enumerate() {
                if first {
                    out[k].0.push(v);
                } else {
                    out[k].1.push(v);
                }
            }
        }
    }
    out
}

fn assert_balanced(what: &str, groups: &[(Vec<f64>, Vec<f64>); 7]) {
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    for ((name, bound), (a, b)) in MEASURES.iter().zip(groups) {
        assert!(
            a.len() > 1000 && b.len() > 1000,
            "{what}: arms of {} and {}",
            a.len(),
            b.len()
        );
        let diff = mean(a) - mean(b);
        let p = zcoach_core::analysis::stats::welch(a, b).unwrap().p;
        assert!(
            diff.abs() < *bound && p > 0.001,
            "{what}, {name}: {:.3} (n {}) against {:.3} (n {}), difference {diff:+.3} (bound \
             {bound}), Welch p {p:.2e}",
            mean(a),
            a.len(),
            mean(b),
            b.len()
        );
    }
}

fn stage4(config: &StudyConfig, id: &str) -> Stage4Mode {
    Protocol::new(config, id).unwrap().condition().stage4
}

#[test]
fn the_stage4_arms_are_alike_at_baseline() {
    let groups = arms(&StudyConfig::default(), |c, id| {
        stage4(c, id) == Stage4Mode::SkillSa
    });
    assert_balanced("SkillSA against self-practice", &groups);
}

#[test]
fn the_stage2_arms_are_alike_at_baseline() {
    let groups = arms(&StudyConfig::default(), |c, id| {
        Protocol::new(c, id).unwrap().condition().stage2 == Stage2Mode::StrongSa
    });
    assert_balanced("StrongSA against WeakSA", &groups);
}

#[test]
fn blocked_arms_are_alike_and_equal_in_size() {
    let config = StudyConfig {
        randomisation: Randomisation::Blocked { block: 4 },
        ..StudyConfig::default()
    };
    let groups = arms(&config, |c, id| stage4(c, id) == Stage4Mode::SkillSa);
    // 50 per study in blocks of 4: 12 whole blocks (24 per arm) and a last block of two.
    let (a, b) = (&groups[0].0, &groups[0].1);
    assert!(
        a.len().abs_diff(b.len()) <= 2 * SEEDS.count(),
        "{} {}",
        a.len(),
        b.len()
    );
    assert_balanced("blocked: SkillSA against self-practice", &groups);
}

#[test]
fn the_condition_ignores_the_student_model_and_the_student_ignores_the_conditions() {
    let base = StudyConfig::default();
    let other_students = StudyConfig {
        learning: LearningModel::None {},
        ..base.clone()
    };
    let other_lists = StudyConfig {
        stage2: vec![Stage2Mode::WeakSa, Stage2Mode::StrongSa],
        stage4: vec![Stage4Mode::SkillSa],
        randomisation: Randomisation::Blocked { block: 2 },
        ..base.clone()
    };
    for i in 1..=200 {
        let id = format!("P-{i:03}");
        assert_eq!(
            condition(&base, &id).unwrap(),
            condition(&other_students, &id).unwrap(),
            "{id}"
        );
        assert_eq!(
            participant_profile(&base, &id),
            participant_profile(&other_lists, &id),
            "{id}"
        );
    }
}
