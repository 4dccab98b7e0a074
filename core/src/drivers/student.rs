//! Simulated students: separate proficiencies for steering, throttle and braking, mapped to the
//! pilot's human errors, and a seeded population of varied novices. A proficiency of 1 on every
//! channel is the expert exactly; the learning dynamics (later) change proficiencies between
//! trials.

use crate::control::Channel;
use crate::drivers::pilot::HumanErrors;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Beta, Distribution, StandardNormal, Uniform};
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
    /// How quickly this student learns each channel (steer, throttle, brake) relative to the
    /// population: standard-normal draws that the learning model scales (see
    /// `drivers::learning`). Zero is the typical learner.
    pub aptitude: [f64; 3],
}

impl StudentProfile {
    /// The channel this student is worst at (ties: steer, throttle, brake).
    pub fn weakest(&self) -> Channel {
        let p = self.proficiency;
        let values = [p.steer, p.throttle, p.brake];
        let mut lowest = 0;
        for (i, v) in values.iter().enumerate() {
            if *v < values[lowest] {
                lowest = i;
            }
        }
        Channel::ALL[lowest]
    }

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
            steer_delay_ticks: (3.0 * gs).round() as usize,
            preview_time: base.preview_time * (1.0 - gs),
            steer_gain: 1.0 + 0.4 * gs,
            swing_amplitude: 1.2 * gs,
            swing_period: base.swing_period + 2.0 * gs,
            line_wander: 0.8 * gs,
            steer_noise: 0.02 * gs,
            throttle_delay_ticks: (5.0 * gt).round() as usize,
            // Timid students accelerate toward well below the expert's speed; aggressive ones
            // get on the throttle early and hard.
            speed_confidence: 1.0 - gt * (0.5 - 0.3 * agg),
            throttle_anticipation: gt * (15.0 + 40.0 * agg.max(0.0)),
            throttle_gain: 1.0 + 0.8 * gt * agg.max(0.0),
            throttle_max: 1.0 - 0.6 * gt * (1.0 - agg) / 2.0,
            throttle_noise: 0.12 * gt,
            brake_delay_ticks: (5.0 * gb).round() as usize,
            // Aggressive students brake late and arrive too fast; timid ones early and slow.
            corner_confidence: 1.0 + gb * (0.15 + 0.3 * agg),
            brake_point_error: 50.0 * gb * (0.3 + agg),
            brake_gain: 1.0 - 0.5 * gb * agg.max(0.0) + 0.4 * gb * (-agg).max(0.0),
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

    /// The next novice: each channel's proficiency from Beta(1.2, 4) (mean 0.23, mostly
    /// 0.05-0.5, some stronger), temperament uniform in [-1, 1]. Calibrated with `zcoach
    /// population calibrate` against the paper's participants (README, "The simulated
    /// population"): about 60 % finish a baseline lap, in about 1.6 times the expert's time.
    pub fn next_novice(&mut self) -> StudentProfile {
        let beta = Beta::new(1.2, 4.0).expect("valid beta parameters");
        let unit = Uniform::new_inclusive(-1.0, 1.0).expect("valid range");
        let seed_range = Uniform::new_inclusive(0u64, u64::MAX).expect("valid range");
        let proficiency = Proficiency {
            steer: beta.sample(&mut self.rng),
            throttle: beta.sample(&mut self.rng),
            brake: beta.sample(&mut self.rng),
        };
        let aggression = unit.sample(&mut self.rng);
        let seed = seed_range.sample(&mut self.rng);
        let aptitude = [(); 3].map(|_| StandardNormal.sample(&mut self.rng));
        StudentProfile {
            proficiency,
            aggression,
            seed,
            aptitude,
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
            aptitude: [0.0; 3],
        };
        assert_eq!(expert.errors(), HumanErrors::NONE);
    }

    #[test]
    fn each_channel_moves_its_own_errors() {
        let base = StudentProfile {
            proficiency: Proficiency::EXPERT,
            aggression: 0.0,
            seed: 1,
            aptitude: [0.0; 3],
        };
        let steer_only = StudentProfile {
            proficiency: Proficiency {
                steer: 0.2,
                ..Proficiency::EXPERT
            },
            ..base
        }
        .errors();
        assert!(steer_only.swing_amplitude > 0.5 && steer_only.steer_noise > 0.0);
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
        assert!(brake_only.corner_confidence > 1.0 && brake_only.brake_point_error != 0.0);
        assert!(brake_only.brake_delay_ticks > 0);
        assert_eq!(
            (
                brake_only.steer_delay_ticks,
                brake_only.throttle_delay_ticks
            ),
            (0, 0)
        );
        assert_eq!(brake_only.throttle_max, 1.0);
        assert_eq!(brake_only.throttle_anticipation, 0.0);
    }

    #[test]
    fn the_weakest_channel_is_the_lowest_proficiency() {
        let profile = |steer, throttle, brake| StudentProfile {
            proficiency: Proficiency {
                steer,
                throttle,
                brake,
            },
            aggression: 0.0,
            seed: 1,
            aptitude: [0.0; 3],
        };
        assert_eq!(profile(0.2, 0.3, 0.4).weakest(), Channel::Steer);
        assert_eq!(profile(0.5, 0.3, 0.4).weakest(), Channel::Throttle);
        assert_eq!(profile(0.5, 0.6, 0.4).weakest(), Channel::Brake);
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
