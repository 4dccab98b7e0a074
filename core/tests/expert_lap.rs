//! The expert laps both tracks cleanly and well under the time limit.

mod common;

use std::sync::Arc;
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::expert::RacePlan;
use zcoach_core::runner::{TrialConfig, run_trial};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

fn expert_lap(track: &Track) -> zcoach_core::runner::TrialResult {
    let car = VehicleParams::default();
    let t0 = std::time::Instant::now();
    let plan = Arc::new(RacePlan::compute(track, &car));
    println!(
        "plan in {:?}, predicted flying lap {:.1} s",
        t0.elapsed(),
        plan.predicted_lap_time()
    );
    let mut expert = Pilot::expert(plan, car.clone());
    let r = run_trial(
        track,
        &car,
        &mut expert,
        None,
        &TrialConfig::default(),
        |_| {},
    );
    println!("{:?}", r.summary);
    let worst = r.trajectory.d.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    println!("worst |d| {worst:.2}");
    r
}

#[test]
fn expert_laps_the_default_circuit_cleanly() {
    let r = expert_lap(&Track::default_circuit());
    assert!(r.summary.completed, "{:?}", r.summary);
    assert_eq!(r.summary.lane_invasions, 0, "{:?}", r.summary);
    // Measured 96.90 s from a standing start (`zcoach drive`).
    assert!(r.summary.lap_time.unwrap() < 98.5, "{:?}", r.summary);
}

#[test]
fn expert_laps_thunderhill_cleanly() {
    let r = expert_lap(&common::thunderhill());
    assert!(r.summary.completed, "{:?}", r.summary);
    assert_eq!(r.summary.lane_invasions, 0, "{:?}", r.summary);
    // Measured 153.60 s from a standing start, 26 s under the study's 180 s limit.
    assert!(r.summary.lap_time.unwrap() < 155.0, "{:?}", r.summary);
}
