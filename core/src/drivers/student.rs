//! Simulated students: separate proficiencies for steering, throttle and braking, mapped to the
//! pilot's human errors, and a seeded population of varied novices. A proficiency of 1 on every
//! channel is the expert exactly; the learning dynamics (later) change proficiencies between
//! trials.

use crate::drivers::pilot::HumanErrors;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Beta, Distribution, Uniform};
use serde::{Deserialize, Serialize};

/// Skill per channel, 0 (first time in a car on a track) to 1 (the expert).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Proficiency {
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
}

impl Proficiency {
    pub const EXPERT: Proficiency = Proficiency {
        steer: 1.0,
        throttle: 1.0,
        brake: 1.0,
    };

    pub fn uniform(p: f64) -> Self {
        Self {
            steer: p,
            throttle: p,
            brake: p,
        }
    }
}

/// One simulated participant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StudentProfile {
    pub proficiency: Proficiency,
    /// Temperament on the pedals, -1 (timid: lifts early, brakes early, short of throttle) to
    /// +1 (over-aggressive: too fast into corners, brakes late).
    pub aggression: f64,
    /// Seed of the student's own noise.
    pub seed: u64,
}

impl StudentProfile {
    /// The pilot errors this student makes.
    pub fn errors(&self) -> HumanErrors {
        let p = self.proficiency;
        let (gs, gt, gb) = (
            1.0 - p.steer.clamp(0.0, 1.0),
            1.0 - p.throttle.clamp(0.0, 1.0),
            1.0 - p.brake.clamp(0.0, 1.0),
        );
        let agg = self.aggression.clamp(-1.0, 1.0);
        let base = HumanErrors::NONE;
        HumanErrors {
            reaction_delay_ticks: (6.0 * gs.max(gb)).round() as usize,
            preview_time: base.preview_time * (1.0 - gs),
            steer_gain: 1.0 + 0.8 * gs,
            swing_amplitude: 2.2 * gs,
            swing_period: base.swing_period + 2.0 * gs,
            line_wander: 1.2 * gs,
            steer_noise: 0.03 * gs,
            // Timid students aim well below the expert's speed; aggressive ones above it.
            speed_confidence: 1.0 - gt * (0.35 - 0.25 * agg),
            throttle_gain: 1.0 + 0.5 * gt * agg,
            throttle_max: 1.0 - 0.6 * gt * (1.0 - agg) / 2.0,
            throttle_noise: 0.12 * gt,
            brake_point_error: 30.0 * gb * (0.3 + agg),
            brake_gain: 1.0 - 0.5 * gb,
            brake_noise: 0.08 * gb,
        }
    }
}

/// A seeded generator of varied novices.
#[derive(Debug, Clone)]
pub struct Population {
    rng: ChaCha8Rng,
}

impl Population {
    pub fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The next novice: each channel's proficiency from Beta(2, 4) (mostly 0.1-0.6, some
    /// stronger), temperament uniform in [-1, 1].
    pub fn next_novice(&mut self) -> StudentProfile {
        let beta = Beta::new(2.0, 4.0).expect("valid beta parameters");
        let unit = Uniform::new_inclusive(-1.0, 1.0).expect("valid range");
        let seed_range = Uniform::new_inclusive(0u64, u64::MAX).expect("valid range");
        StudentProfile {
            proficiency: Proficiency {
                steer: beta.sample(&mut self.rng),
                throttle: beta.sample(&mut self.rng),
                brake: beta.sample(&mut self.rng),
            },
            aggression: unit.sample(&mut self.rng),
            seed: seed_range.sample(&mut self.rng),
        }
    }

    pub fn novices(seed: u64, n: usize) -> Vec<StudentProfile> {
        let mut pop = Self::new(seed);
        (0..n).map(|_| pop.next_novice()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expert_proficiency_gives_no_errors() {
        let expert = StudentProfile {
            proficiency: Proficiency::EXPERT,
            aggression: 0.3,
            seed: 1,
        };
        assert_eq!(expert.errors(), HumanErrors::NONE);
    }

    #[test]
    fn each_channel_moves_its_own_errors() {
        let base = StudentProfile {
            proficiency: Proficiency::EXPERT,
            aggression: 0.0,
            seed: 1,
        };
        let steer_only = StudentProfile {
            proficiency: Proficiency {
                steer: 0.2,
                ..Proficiency::EXPERT
            },
            ..base
        }
        .errors();
        assert!(steer_only.swing_amplitude > 1.0 && steer_only.steer_noise > 0.0);
        assert_eq!(steer_only.speed_confidence, 1.0);
        assert_eq!(steer_only.brake_gain, 1.0);
        let brake_only = StudentProfile {
            proficiency: Proficiency {
                brake: 0.2,
                ..Proficiency::EXPERT
            },
            ..base
        }
        .errors();
        assert_eq!(brake_only.swing_amplitude, 0.0);
        assert!(brake_only.brake_gain < 1.0 && brake_only.brake_point_error != 0.0);
        assert_eq!(brake_only.throttle_max, 1.0);
    }

    #[test]
    fn population_is_seeded_and_varied() {
        let a = Population::novices(7, 20);
        assert_eq!(a, Population::novices(7, 20));
        assert_ne!(a, Population::novices(8, 20));
        let mean: f64 = a.iter().map(|s| s.proficiency.steer).sum::<f64>() / 20.0;
        assert!(
            (0.15..0.55).contains(&mean),
            "mean steer proficiency {mean}"
        );
        assert!(a.iter().any(|s| s.aggression < 0.0) && a.iter().any(|s| s.aggression > 0.0));
    }
}
