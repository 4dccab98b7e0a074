//! Allocation: which condition (stage-2 assistance, stage-4 practice) a participant is given.
//!
//! Every draw comes from the condition's own random stream ([`crate::streams`]), never from
//! the numbers that make a simulated student, so a participant's condition says nothing about
//! their skill. Two methods, set by the study file's `[randomisation]`:
//!
//! - simple (the paper's "randomly assigned", the default): each participant's stage-2 and
//!   stage-4 modes are drawn from the config's lists, independently of everyone else's;
//! - blocked: the participants are taken in blocks by their sequence number (the number in the
//!   id), and each block receives every condition equally often in an order drawn per block,
//!   so that arms stay equal in size as the study goes (the usual permuted-block design).

use super::{Condition, Randomisation, StudyConfig};
use crate::streams::{Purpose, Subject, participant_stream, stream_seed};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Uniform};

/// A participant the study's randomisation cannot place.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "participant id {0:?} has no sequence number: blocked randomisation allocates by the number \
     in the id (P-07 is the 7th participant); use ids like P-01, P-02, ..."
)]
pub struct AllocationError(pub String);

/// The participant's sequence number in the allocation: the digits that end the id (`P-07` is
/// 7), counted from 1.
pub fn sequence_number(participant: &str) -> Result<u64, AllocationError> {
    let digits = participant
        .bytes()
        .rev()
        .take_while(u8::is_ascii_digit)
        .count();
    participant[participant.len() - digits..]
        .parse::<u64>()
        .ok()
        .filter(|&n| n > 0)
        .ok_or_else(|| AllocationError(participant.to_string()))
}

/// Every condition of the config, stage-2 mode by stage-2 mode (the order blocks are filled in).
fn conditions(config: &StudyConfig) -> Vec<Condition> {
    config
        .stage2
        .iter()
        .flat_map(|&stage2| {
            config
                .stage4
                .iter()
                .map(move |&stage4| Condition { stage2, stage4 })
        })
        .collect()
}

/// The condition `participant` is allocated in the study `config`.
pub fn condition(config: &StudyConfig, participant: &str) -> Result<Condition, AllocationError> {
    match config.randomisation {
        Randomisation::Simple => {
            let seed = participant_stream(config.seed, participant, Purpose::Condition);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut pick = |n: usize| {
                Uniform::new(0, n.max(1))
                    .expect("non-empty range")
                    .sample(&mut rng)
            };
            let stage2 = config.stage2[pick(config.stage2.len())];
            let stage4 = config.stage4[pick(config.stage4.len())];
            Ok(Condition { stage2, stage4 })
        }
        Randomisation::Blocked { block } => {
            let block = u64::from(block.max(1));
            let n = sequence_number(participant)? - 1;
            let all = conditions(config);
            let mut order: Vec<Condition> = (0..block)
                .map(|i| all[(i % all.len() as u64) as usize])
                .collect();
            let seed = stream_seed(
                config.seed,
                Subject::Block(n / block),
                Purpose::ConditionBlock,
            );
            order.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
            Ok(order[(n % block) as usize])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::{Stage2Mode, Stage4Mode};
    use std::collections::BTreeMap;

    fn blocked(block: u32) -> StudyConfig {
        StudyConfig {
            randomisation: Randomisation::Blocked { block },
            ..StudyConfig::default()
        }
    }

    #[test]
    fn sequence_numbers_are_the_ids_last_digits() {
        assert_eq!(sequence_number("P-07"), Ok(7));
        assert_eq!(sequence_number("P-120"), Ok(120));
        assert_eq!(sequence_number("lab2-s013"), Ok(13));
        for bad in ["Alice", "P-", "P-00", ""] {
            assert!(sequence_number(bad).is_err(), "{bad}");
        }
        let e = condition(&blocked(4), "Alice").unwrap_err().to_string();
        assert!(e.contains("\"Alice\"") && e.contains("P-01"), "{e}");
    }

    #[test]
    fn every_block_holds_every_condition_equally_often() {
        for seed in 1..20 {
            let config = StudyConfig { seed, ..blocked(8) };
            for b in 0..5u64 {
                let mut counts: BTreeMap<String, u32> = BTreeMap::new();
                for i in 1..=8 {
                    let id = format!("P-{:02}", b * 8 + i);
                    *counts
                        .entry(condition(&config, &id).unwrap().name())
                        .or_default() += 1;
                }
                assert_eq!(counts.len(), 4, "seed {seed} block {b}: {counts:?}");
                assert!(counts.values().all(|&c| c == 2), "{counts:?}");
            }
        }
    }

    #[test]
    fn blocks_are_drawn_not_fixed() {
        // The first participant of a block is not always given the same condition.
        let first: std::collections::BTreeSet<String> = (0..40u64)
            .map(|b| {
                condition(&blocked(4), &format!("P-{}", b * 4 + 1))
                    .unwrap()
                    .name()
            })
            .collect();
        assert_eq!(first.len(), 4, "{first:?}");
    }

    #[test]
    fn simple_randomisation_reaches_every_condition_in_proportion() {
        let config = StudyConfig::default();
        let mut skill_sa = 0;
        for i in 1..=2000 {
            let c = condition(&config, &format!("P-{i:04}")).unwrap();
            skill_sa += usize::from(c.stage4 == Stage4Mode::SkillSa);
        }
        // Binomial(2000, 1/2): 4.5 standard deviations is +-101.
        assert!((899..=1101).contains(&skill_sa), "{skill_sa} of 2000");
        let one = StudyConfig {
            stage2: vec![Stage2Mode::StrongSa],
            ..config
        };
        let c = condition(&one, "P-01").unwrap();
        assert_eq!(c.stage2, Stage2Mode::StrongSa);
    }
}
