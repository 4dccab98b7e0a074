//! The simulated students err like drivers (issue 23): a person's steering bandwidth (no power
//! to speak of above 3 Hz, no lock-to-lock sawing), and a baseline population within the
//! paper's participants on both circuits (a third to two thirds finish a lap, in 1.2 to 2 times
//! the expert's time).

mod common;

use std::sync::Arc;
use zcoach_core::analysis::spectrum::amplitude_spectrum;
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::expert::RacePlan;
use zcoach_core::protocol::StudyConfig;
use zcoach_core::runner::{TrialConfig, TrialResult, run_trial};
use zcoach_core::session::participant_profile;
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

/// Each participant's baseline trial (no assistance) and the expert's lap time.
fn baselines(track: &Track, time_limit: f64, n: usize) -> (Vec<TrialResult>, f64) {
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(track, &car));
    let trial = TrialConfig {
        time_limit,
        ..TrialConfig::default()
    };
    let expert = run_trial(
        track,
        &car,
        &mut Pilot::expert(plan.clone(), car.clone()),
        None,
        &trial,
        |_| {},
    );
    let config = StudyConfig::default();
    let results = (1..=n)
        .map(|i| {
            let profile = participant_profile(&config, &format!("P-{i:02}"));
            let mut pilot = Pilot::new(plan.clone(), car.clone(), profile.errors(), profile.seed);
            run_trial(track, &car, &mut pilot, None, &trial, |_| {})
        })
        .collect();
    (results, expert.summary.lap_time.expect("the expert laps"))
}

/// The share of the steering's power (mean removed) above `hz`.
fn power_above(steer: &[f64], dt: f64, hz: f64) -> f64 {
    let mean = steer.iter().sum::<f64>() / steer.len().max(1) as f64;
    let centred: Vec<f64> = steer.iter().map(|v| v - mean).collect();
    let s = amplitude_spectrum(&centred, dt);
    let power = |keep: &dyn Fn(f64) -> bool| -> f64 {
        s.frequency
            .iter()
            .zip(&s.amplitude)
            .filter(|(f, _)| **f > 0.0 && keep(**f))
            .map(|(_, a)| a * a)
            .sum()
    };
    power(&|f| f > hz) / power(&|_| true).max(1e-12)
}

/// 2-second windows on the track (within 6 m of the lane centre throughout: turning a car
/// round off the track is not sawing) in which the steering reverses beyond half lock four
/// times or more (sawing the wheel).
fn sawing_windows(r: &TrialResult, dt: f64) -> usize {
    let per = (2.0 / dt) as usize;
    let t = &r.trajectory;
    let steer = &t.applied.steer;
    let mut n = 0;
    for w in (0..steer.len().saturating_sub(per)).step_by(per) {
        if t.d[w..w + per].iter().any(|d| d.abs() > 6.0) {
            continue;
        }
        let mut reversals = 0;
        let mut side = 0i8;
        for v in &steer[w..w + per] {
            let now = if *v > 0.5 {
                1
            } else if *v < -0.5 {
                -1
            } else {
                0
            };
            if now != 0 && now != side {
                if side != 0 {
                    reversals += 1;
                }
                side = now;
            }
        }
        if reversals >= 4 {
            n += 1;
        }
    }
    n
}

#[test]
fn students_steer_at_a_persons_bandwidth() {
    let dt = VehicleParams::default().control_period;
    let (results, _) = baselines(&Track::default_circuit(), 180.0, 16);
    let mut above3: Vec<f64> = results
        .iter()
        .map(|r| power_above(&r.trajectory.applied.steer, dt, 3.0))
        .collect();
    above3.sort_by(f64::total_cmp);
    // The expert's own steering has about 4.5 % above 3 Hz on Z-Park (the line's curvature
    // changes in steps); the old students' white noise and 3-tick delays put 4-34 % above 2 Hz.
    let median = above3[above3.len() / 2];
    assert!(
        median < 0.015,
        "median share above 3 Hz {:.2} %",
        100.0 * median
    );
    for (k, r) in results.iter().enumerate() {
        assert_eq!(
            sawing_windows(r, dt),
            0,
            "P-{:02} saws the wheel on the track",
            k + 1
        );
    }
}

#[test]
fn the_baseline_population_drives_like_the_papers_participants_on_both_circuits() {
    for (name, track, limit, finished) in [
        ("Z-Park", Track::default_circuit(), 180.0, 0.33..0.7),
        // Thunderhill with its study's 260 s limit (config/studies/thunderhill.toml says why).
        ("Thunderhill", common::thunderhill(), 260.0, 0.33..0.7),
    ] {
        let (results, expert) = baselines(&track, limit, 50);
        let mut laps: Vec<f64> = results.iter().filter_map(|r| r.summary.lap_time).collect();
        laps.sort_by(f64::total_cmp);
        let share = laps.len() as f64 / results.len() as f64;
        assert!(
            finished.contains(&share),
            "{name}: {:.0} % finish",
            100.0 * share
        );
        let ratio = laps[laps.len() / 2] / expert;
        assert!(
            (1.2..2.0).contains(&ratio),
            "{name}: median lap {ratio:.2} x the expert's"
        );
    }
}
