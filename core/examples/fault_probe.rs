//! What one channel's fault alone does to a lap (issue 23, "where the signal is lost"): for each
//! channel, temperament and proficiency, a student expert in the other two channels drives one
//! unassisted lap; printed are the lap time and, over the corners the expert brakes for, the
//! mean minimum speed against the expert's, the braking point against the expert's (m, positive
//! later) and the line at the apex (m, positive outside).
//!
//! `cargo run --release -p zcoach-core --example fault_probe [TRACK.xodr [TIME_LIMIT]]`
//! (default: the embedded Z-Park, 180 s).

mod common;

use std::sync::Arc;
use zcoach_core::corners::{CornerMap, FinderParams, LapComparison, LapTrace};
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::drivers::student::{Proficiency, StudentProfile};
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::runner::{TrialConfig, run_trial};
use zcoach_core::vehicle::VehicleParams;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (track, limit) = common::track_and_limit()?;
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(&track, &car));
    let lap = demonstrations::record(&track, &car, plan.clone(), 1, 1).swap_remove(0);
    let expert = LapTrace::from_trajectory(&lap.trajectory, track.length());
    let corners = CornerMap::find(track.centre(), Some(&expert), &FinderParams::default());
    let trial = TrialConfig {
        time_limit: limit,
        ..TrialConfig::default()
    };
    println!(
        "{}: the expert's lap {:.1} s",
        track.id(),
        expert.lap_time().unwrap_or(f64::NAN)
    );
    println!("channel   temperament  proficiency  lap (s)  min speed  braking point  line at apex");
    for (name, channel) in [("steer", 0), ("throttle", 1), ("brake", 2)] {
        for (temperament, aggression) in [("timid", -0.5), ("aggressive", 0.5)] {
            for p in [0.6, 0.3, 0.1] {
                let mut q = Proficiency::EXPERT;
                match channel {
                    0 => q.steer = p,
                    1 => q.throttle = p,
                    _ => q.brake = p,
                }
                let profile = StudentProfile {
                    proficiency: q,
                    aggression,
                    seed: 7,
                    aptitude: [0.0; 3],
                };
                let mut pilot = Pilot::new(plan.clone(), car.clone(), profile.errors(), 7);
                let r = run_trial(&track, &car, &mut pilot, None, &trial, |_| {});
                let lap = LapTrace::from_trajectory(&r.trajectory, track.length());
                let cmp = LapComparison::of(&lap, &expert, &corners, &FinderParams::default());
                let (mut speed, mut point, mut line, mut n) = (0.0, 0.0, 0.0, 0usize);
                for c in &cmp.corners {
                    if c.expert.min_speed >= 0.9 * c.expert.entry_speed {
                        continue;
                    }
                    n += 1;
                    speed += c.driver.min_speed / c.expert.min_speed - 1.0;
                    if let (Some(d), Some(e)) = (c.driver.braking_point, c.expert.braking_point) {
                        point += d - e;
                    }
                    line += c.line_vs_expert()[1];
                }
                let n = n.max(1) as f64;
                println!(
                    "{name:<9} {temperament:<12} {p:<12} {:>7}  {:>+8.0} %  {:>+11.1} m  {:>+10.1} m",
                    lap.lap_time()
                        .map_or("-".to_string(), |t| format!("{t:.1}")),
                    100.0 * speed / n,
                    point / n,
                    line / n
                );
            }
        }
    }
    Ok(())
}
