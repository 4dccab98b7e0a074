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
        Self::from_array([p; 3])
    }

    /// Steer, throttle, brake: in `Channel::ALL`'s order, for per-channel code.
    pub fn to_array(self) -> [f64; 3] {
        [self.steer, self.throttle, self.brake]
    }

    /// From steer, throttle, brake (`Channel::ALL`'s order).
    pub fn from_array([steer, throttle, brake]: [f64; 3]) -> Self {
        Self {
            steer,
            throttle,
            brake,
        }
    }
}

/// One simulated participant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StudentProfile {
    pub proficiency: Proficiency,
    /// Temperament, -1 to +1: its sign says which way the faults go, timid (below zero: brakes
    /// early, corners slow, picks the throttle up late) or aggressive (brakes late, corners
    /// fast, stamps); their size is the proficiency's alone.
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
        let values = self.proficiency.to_array();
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
        // The temperament says only which way a fault goes (timid: early, slow, short, soft;
        // aggressive: late, fast, abrupt); the channel's proficiency alone says how big it is
        // (issue 23). What a coach can see of a channel, the size of its faults, then follows
        // that channel's proficiency: with a temperament that also scaled the faults, a
        // middling student erred hardly at all on a weak channel (`gb (0.3 + agg)` vanished at
        // agg = -0.3) and no score could have found it.
        let timid = agg < 0.0;
        let lean = if timid { -1.0 } else { 1.0 };
        let base = HumanErrors::NONE;
        // A driver's faults, each channel's own, at a person's bandwidth: short delays and
        // bounded correction gains (a 3-tick delay with 1.4 times the gain sawed the wheel
        // lock to lock), no periodic swinging, no tick-to-tick white noise.
        HumanErrors {
            // Steering: late reactions, a short preview, corrections too big (aggressive) or
            // too small (timid), a line wide here and tight there, turn-in early or late.
            steer_delay_ticks: (2.0 * gs).round() as usize,
            preview_time: base.preview_time * (1.0 - 0.3 * gs),
            steer_gain: 1.0 + 0.2 * gs * lean,
            swing_amplitude: 0.0,
            swing_period: base.swing_period,
            line_wander: 0.3 * gs,
            steer_noise: 0.0,
            line_offset: 1.6 * gs,
            turn_in_error: 12.0 * gs,
            hands_tau: 0.1 * gs.sqrt(),
            // Throttle: every weak foot accelerates toward below the expert's speed; timid
            // ones pick the throttle up late, squeeze it and stop short of full travel,
            // aggressive ones pick it up early and stamp.
            throttle_delay_ticks: (3.0 * gt).round() as usize,
            speed_confidence: 1.0 - 0.6 * gt,
            pace: 1.0,
            throttle_anticipation: if timid { -40.0 * gt } else { 10.0 * gt },
            pickup_spread: 20.0 * gt,
            throttle_gain: if timid { 1.0 } else { 1.0 + 0.5 * gt },
            throttle_max: if timid { 1.0 - 0.4 * gt } else { 1.0 },
            throttle_rate: if timid {
                (1.0 / (1.2 * gt)).min(base.throttle_rate)
            } else {
                base.throttle_rate
            },
            lift_rate: 0.1 * gt,
            throttle_noise: 0.0,
            // Braking: aggressive students brake late and arrive too fast, timid ones early
            // and slow, each corner its own way; the pressure too light or too hard.
            brake_delay_ticks: (3.0 * gb).round() as usize,
            corner_confidence: if timid {
                1.0 - 0.35 * gb
            } else {
                1.0 + 0.1 * gb
            },
            brake_point_error: if timid { -40.0 * gb } else { 25.0 * gb },
            brake_point_spread: 25.0 * gb,
            brake_gain: if timid {
                1.0 + 0.4 * gb
            } else {
                1.0 - 0.5 * gb
            },
            brake_noise: 0.0,
            motor_noise: [0.03 * gs, 0.08 * gt, 0.06 * gb],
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

    /// The next novice: each channel's proficiency from Beta(1, 4) (mean 0.2, mostly
    /// 0.03-0.45, some stronger), temperament uniform in [-1, 1]. Calibrated with `zcoach
    /// population calibrate` against the paper's participants (README, "The simulated
    /// population"): about 60 % finish a baseline lap, in about 1.6 times the expert's time.
    pub fn next_novice(&mut self) -> StudentProfile {
        let beta = Beta::new(1.0, 4.0).expect("valid beta parameters");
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
        assert!(steer_only.line_offset > 0.5 && steer_only.turn_in_error > 0.0);
        assert!(steer_only.motor_noise[0] > 0.0 && steer_only.motor_noise[1..] == [0.0, 0.0]);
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
        assert_eq!(
            (brake_only.line_offset, brake_only.turn_in_error),
            (0.0, 0.0)
        );
        assert_eq!(brake_only.lift_rate, 0.0);
        assert!(brake_only.brake_point_spread > 0.0);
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
