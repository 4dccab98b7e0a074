//! The five "expert demonstrations": laps of the expert pilot with small seeded human-like
//! variations (a slowly wandering line, a few per cent of pace, a little steering noise), as the
//! study recorded five laps from a club racer.

use crate::agent::Demonstration;
use crate::drivers::pilot::{HumanErrors, Pilot};
use crate::expert::RacePlan;
use crate::runner::{TrialConfig, TrialResult, run_trial};
use crate::track::Track;
use crate::vehicle::VehicleParams;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Uniform};
use std::sync::Arc;

/// How many demonstrations the study recorded.
pub const DEMONSTRATIONS: usize = 5;

/// The variation of demonstration lap `k` (seeded).
pub fn variation(seed: u64, k: usize) -> HumanErrors {
    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9E37_79B9).wrapping_add(k as u64));
    let u = |rng: &mut ChaCha8Rng, a: f64, b: f64| {
        Uniform::new_inclusive(a, b)
            .expect("valid range")
            .sample(rng)
    };
    HumanErrors {
        line_wander: u(&mut rng, 0.1, 0.3),
        steer_noise: u(&mut rng, 0.002, 0.006),
        pace: u(&mut rng, 0.97, 1.0),
        ..HumanErrors::NONE
    }
}

/// The pilot that drives demonstration lap `k` of the demonstrations seeded `seed` (what the
/// expert input source drives a study's trial `k` with, and what [`record`] records).
pub fn pilot(plan: Arc<RacePlan>, car: &VehicleParams, seed: u64, k: usize) -> Pilot {
    Pilot::new(
        plan,
        car.clone(),
        variation(seed, k),
        seed.wrapping_add(k as u64),
    )
}

/// Drives `n` demonstration laps; each result's trajectory is one lap from a standing start.
pub fn record(
    track: &Track,
    car: &VehicleParams,
    plan: Arc<RacePlan>,
    n: usize,
    seed: u64,
) -> Vec<TrialResult> {
    (0..n)
        .map(|k| {
            let mut pilot = pilot(plan.clone(), car, seed, k);
            run_trial(
                track,
                car,
                &mut pilot,
                None,
                &TrialConfig::default(),
                |_| {},
            )
        })
        .collect()
}

/// The agent's view of a recorded lap.
pub fn to_demonstration(result: &TrialResult) -> Demonstration {
    let t = &result.trajectory;
    Demonstration {
        points: t
            .x
            .iter()
            .zip(&t.y)
            .map(|(&x, &y)| crate::geom::Vec2::new(x, y))
            .collect(),
        speed: t.speed.clone(),
    }
}
