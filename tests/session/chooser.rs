//! Who chooses the SkillSA skill (issue 23): the oracle practises the truth's best skill, in the
//! process set as in the headless session (the coach is told it by `zcoach up`, it reads no
//! truth), and keeps the coach's own scores beside it.

use zcoach_runtime::convert::channel_code;
use zcoach_schemas::codes::CoachEventKind;
use zcoach_system_tests::*;

/// A participant (of seed 7, in these short trials) for whom the coach's eq. 3 picks brake
/// and the truth's best skill is steering, so that the oracle changes the choice.
const PARTICIPANT: &str = "P-05";

#[test]
fn the_oracle_practises_the_truths_best_skill_as_the_headless_session_does() {
    let dir = scratch("oracle");
    let study = short_study(&dir, 20.0, 10.0, "skill-sa");
    let text = std::fs::read_to_string(&study).unwrap();
    std::fs::write(&study, format!("coach = \"oracle\"\n{text}")).unwrap();
    let (rec, _) = super::run_up(&dir, "oracle", PARTICIPANT, &study);
    let chosen = rec
        .coach_events
        .iter()
        .find(|e| e.kind == CoachEventKind::SkillChosen.code())
        .expect("a skill was chosen");
    // The newest truth the coach had heard: the last run's, published at its first tick.
    let truth = rec
        .truths
        .iter()
        .rfind(|t| t.tick < chosen.tick)
        .expect("a truth before the choice");
    assert_eq!(chosen.skill, truth.best_skill, "{truth:?}");
    let headless = super::run_headless(&study, PARTICIPANT);
    let skill = headless.skill.expect("headless chose").skill;
    assert_eq!(channel_code(skill), chosen.skill);
    // The coach's own ranking is still on record: the zpd scores event carries eq. 3's.
    let scores = rec
        .coach_events
        .iter()
        .find(|e| e.kind == CoachEventKind::ZpdScores.code())
        .expect("zpd scores");
    let own = headless.skill.unwrap().scores;
    assert_eq!(
        [scores.zpd_steer, scores.zpd_throttle, scores.zpd_brake],
        own
    );
    // This participant is one the coach would have got wrong: the oracle changed the choice.
    let coach_own = zcoach_core::protocol::SkillChoice::from_scores(own).skill;
    assert_ne!(
        coach_own, skill,
        "the coach's choice and the oracle's agree here"
    );
}
