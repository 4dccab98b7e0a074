//! The coach reads no truth (issue 23): two participants whose driving is identical tick for
//! tick but whose truths differ get the same choice from every chooser but the oracle, which
//! alone reads the truth.

use zcoach_core::protocol::StudyConfig;
use zcoach_core::session::{estimates, participant_profile, run_session, skill_ranker};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

#[test]
fn identical_driving_under_different_truths_gets_identical_choices() {
    let config: StudyConfig = toml::from_str(
        "seed = 11\ntime_limit = 40.0\npractice_duration = 20.0\nstage4 = [\"skill-sa\"]\n\n\
         [trials]\nbaseline = 1\nassisted = 1\nunassisted = 1\npractice = 1\nevaluation = 1\n",
    )
    .unwrap();
    let (track, car) = (Track::default_circuit(), VehicleParams::default());
    let ranker = skill_ranker(&track, &car, &config, None);
    let driven = run_session(&track, &car, &config, "P-01", &ranker, |_| {}).unwrap();
    // The same ticks, told about another participant: a different truth at every trial.
    let mut told = driven.clone();
    let other = (2..40)
        .map(|i| participant_profile(&config, &format!("P-{i:02}")))
        .find(|p| {
            let best = |q| config.learning.best_skill(q, config.practice_duration);
            p.weakest() != driven.profile.weakest() && best(p) != best(&driven.profile)
        })
        .expect("a participant with another weakest channel and best skill");
    told.profile = other;
    for t in &mut told.trials {
        t.profile_at_start = other;
    }
    let period = car.control_period;
    let a = estimates(&driven, &config, "P-01", &ranker, &ranker, period).unwrap();
    let b = estimates(&told, &config, "P-01", &ranker, &ranker, period).unwrap();
    assert_ne!(a.weakest, b.weakest, "the truths differ");
    for ((name, x), (_, y)) in a.choices.iter().zip(&b.choices) {
        if *name == "oracle" {
            assert_ne!(x, y, "the oracle reads the truth");
        } else {
            assert_eq!(x, y, "{name} changed with the truth alone");
        }
    }
    // The coach's own choice is the ranker's on what it saw, nothing else.
    assert_eq!(
        a.choices[0].1,
        driven.skill.map(|s| s.skill),
        "the live choice is the coach's"
    );
}
