//! Random streams: one seed per purpose, so that no two random draws of a study share bits.
//!
//! A randomised study is worth nothing if the draw that assigns a participant's condition is
//! made of the same random numbers as the participant. Every random thing about a study (the
//! condition, the simulated student's profile, its faults, the expert demonstrations, the
//! coach's reference cohort, ...) therefore draws from a stream of its own, seeded by
//!
//! ```text
//! seed = first 8 bytes (little-endian) of
//!        SHA-256( "z-coach random stream v1" 0x00 purpose 0x00 subject 0x00 study_seed as u64 LE )
//! ```
//!
//! where `purpose` is the stream's name ([`Purpose::name`]) and `subject` says whose stream it
//! is: a participant id (`participant P-05`), an allocation block (`block 3`), or the study as
//! a whole (`study`). A different purpose, subject or study seed gives an unrelated seed (the
//! hash's), so changing the condition lists cannot change a student, and changing the student
//! model cannot change a condition. The derivation is stable across platforms and versions; a
//! change to it changes every recording and must bump the `v1` above.

use sha2::{Digest, Sha256};

/// What a random stream is for. Each has its own stream; none feeds two purposes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Purpose {
    /// The condition drawn for a participant (simple randomisation).
    Condition,
    /// The order of conditions within an allocation block (blocked randomisation).
    ConditionBlock,
    /// A simulated student's hidden profile: proficiencies, temperament, learning aptitudes.
    StudentProfile,
    /// Where and how a simulated student's faults fall (its pilot's own random numbers).
    StudentFaults,
    /// The study's expert demonstrations (the agent's, and the coaches' reference lap).
    ExpertDemonstrations,
    /// The novices whose laps are the coach's channel norms.
    CoachCohort,
    /// What the virtual coach says and when.
    VirtualCoach,
    /// The skill a `coach = "random"` study practises.
    RandomSkill,
}

impl Purpose {
    /// Every purpose, for tests that check they differ.
    pub const ALL: [Purpose; 8] = [
        Purpose::Condition,
        Purpose::ConditionBlock,
        Purpose::StudentProfile,
        Purpose::StudentFaults,
        Purpose::ExpertDemonstrations,
        Purpose::CoachCohort,
        Purpose::VirtualCoach,
        Purpose::RandomSkill,
    ];

    /// The name hashed into the stream's seed (part of the derivation: never rename).
    pub fn name(self) -> &'static str {
        match self {
            Purpose::Condition => "condition",
            Purpose::ConditionBlock => "condition-block",
            Purpose::StudentProfile => "student-profile",
            Purpose::StudentFaults => "student-faults",
            Purpose::ExpertDemonstrations => "expert-demonstrations",
            Purpose::CoachCohort => "coach-cohort",
            Purpose::VirtualCoach => "virtual-coach",
            Purpose::RandomSkill => "random-skill",
        }
    }
}

/// Whose stream it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subject<'a> {
    /// The study as a whole (its demonstrations, its coach's cohort).
    Study,
    /// One participant, by id.
    Participant(&'a str),
    /// One allocation block of blocked randomisation (0-based).
    Block(u64),
}

impl Subject<'_> {
    fn text(self) -> String {
        match self {
            Subject::Study => "study".to_string(),
            Subject::Participant(id) => format!("participant {id}"),
            Subject::Block(b) => format!("block {b}"),
        }
    }
}

/// The seed of `purpose`'s stream for `subject` in the study seeded `study_seed` (the
/// derivation is in the module's doc).
pub fn stream_seed(study_seed: u64, subject: Subject, purpose: Purpose) -> u64 {
    let mut hash = Sha256::new();
    hash.update(b"z-coach random stream v1\0");
    hash.update(purpose.name().as_bytes());
    hash.update([0]);
    hash.update(subject.text().as_bytes());
    hash.update([0]);
    hash.update(study_seed.to_le_bytes());
    let digest = hash.finalize();
    u64::from_le_bytes(
        digest[..8]
            .try_into()
            .expect("a SHA-256 digest has 32 bytes"),
    )
}

/// `purpose`'s seed for participant `participant` of the study seeded `study_seed`.
pub fn participant_stream(study_seed: u64, participant: &str, purpose: Purpose) -> u64 {
    stream_seed(study_seed, Subject::Participant(participant), purpose)
}

/// `purpose`'s seed for the study seeded `study_seed` as a whole.
pub fn study_stream(study_seed: u64, purpose: Purpose) -> u64 {
    stream_seed(study_seed, Subject::Study, purpose)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    #[test]
    fn the_derivation_is_the_documented_hash() {
        // Recomputed by hand from the module's doc, so that a change of derivation is seen.
        let mut hash = Sha256::new();
        hash.update(b"z-coach random stream v1\0condition\0participant P-05\0");
        hash.update(7u64.to_le_bytes());
        let digest = hash.finalize();
        let expected = u64::from_le_bytes(digest[..8].try_into().unwrap());
        assert_eq!(participant_stream(7, "P-05", Purpose::Condition), expected);
    }

    #[test]
    fn every_purpose_subject_and_seed_has_its_own_stream() {
        let mut seen = BTreeSet::new();
        let subjects = [
            Subject::Study,
            Subject::Participant("P-01"),
            Subject::Participant("P-10"),
            Subject::Participant("P-1"),
            Subject::Block(0),
            Subject::Block(1),
        ];
        for seed in [0u64, 1, 2, u64::MAX] {
            for subject in subjects {
                for purpose in Purpose::ALL {
                    assert!(
                        seen.insert(stream_seed(seed, subject, purpose)),
                        "{seed} {subject:?} {purpose:?} repeats a seed"
                    );
                }
            }
        }
        let names: BTreeSet<_> = Purpose::ALL.iter().map(|p| p.name()).collect();
        assert_eq!(names.len(), Purpose::ALL.len());
    }

    #[test]
    fn a_participant_id_cannot_pose_as_a_block_or_the_study() {
        // "participant study" is not "study"; "block 1" as a participant id is not block 1.
        assert_ne!(
            stream_seed(1, Subject::Participant("study"), Purpose::Condition),
            stream_seed(1, Subject::Study, Purpose::Condition)
        );
        assert_ne!(
            stream_seed(1, Subject::Participant("block 1"), Purpose::ConditionBlock),
            stream_seed(1, Subject::Block(1), Purpose::ConditionBlock)
        );
    }
}
