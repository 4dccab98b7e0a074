//! Can a person drive the circuit with the keyboard? A scripted person (the expert's intent,
//! seen 0.2 s late, pressed and let go on the keys: `drivers::key_person`) drives a lap of
//! Z-Park, whose first corner is a 180-degree hairpin, with the keys held (a terminal that
//! reports releases) and with the keys stepped (one that does not). Neither spins or leaves
//! the track in the hairpin; held keys drive the whole lap. The time lost against the
//! expert, in the hairpin and over the lap, is printed
//! (`cargo test --release -p zcoach-core --test keyboard_driving -- --nocapture`) and bounded.

use std::sync::Arc;
use zcoach_core::corners::{CornerMap, FinderParams, LapComparison, LapTrace};
use zcoach_core::drivers::key_person::KeyPerson;
use zcoach_core::drivers::keys::KeyMode;
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::geom::Vec2;
use zcoach_core::runner::{TrialConfig, TrialResult, run_trial};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

/// The largest angle (degrees) between the car's heading and the track's over the ticks of
/// the lap's first half between stations `from` and `to`: a spin turns the car round (over
/// 90), and the expert stays within 12.
fn worst_heading_error(track: &Track, lap: &TrialResult, from: f64, to: f64) -> f64 {
    let t = &lap.trajectory;
    let mut hint = None;
    let mut worst: f64 = 0.0;
    for i in 0..t.len() {
        if t.progress[i] > 0.5 || t.s[i] < from || t.s[i] > to {
            continue;
        }
        let p = track.project(Vec2::new(t.x[i], t.y[i]), hint);
        hint = Some(p.segment);
        let heading = track.pose_at(p.s).heading;
        let e = (t.yaw[i] - heading).sin().atan2((t.yaw[i] - heading).cos());
        worst = worst.max(e.abs().to_degrees());
    }
    worst
}

#[test]
fn a_scripted_person_drives_the_hairpin_with_held_and_stepped_keys() {
    let track = Track::default_circuit();
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(&track, &car));
    let expert_lap = demonstrations::record(&track, &car, plan.clone(), 1, 1).swap_remove(0);
    let expert = LapTrace::from_trajectory(&expert_lap.trajectory, track.length());
    let params = FinderParams::default();
    let map = CornerMap::find(track.centre(), Some(&expert), &params);
    let hairpin = &map.corners[0];
    assert!((hairpin.angle_deg - 180.0).abs() < 3.0, "{hairpin:?}");
    let whole = (0.0, track.length());
    let turn = (hairpin.start, hairpin.end);
    let expert_heading = worst_heading_error(&track, &expert_lap, whole.0, whole.1);
    let t = &expert_lap.trajectory;
    let most_steer = |slow: bool| {
        (0..t.len())
            .filter(|&i| (t.speed[i] < 10.0) == slow && (slow || t.speed[i] > 40.0))
            .map(|i| t.applied.steer[i].abs())
            .fold(0.0, f64::max)
    };
    println!(
        "expert: lap {:.2} s, worst heading error {expert_heading:.0} deg, steers at most \
         {:.2} of the lock below 36 km/h and {:.2} above 144 km/h",
        expert_lap.summary.lap_time.unwrap_or(f64::NAN),
        most_steer(true),
        most_steer(false),
    );
    for mode in [KeyMode::Hold, KeyMode::Step] {
        let mut person = KeyPerson::new(
            Pilot::expert(plan.clone(), car.clone()),
            mode,
            car.control_period,
        );
        let lap = run_trial(
            &track,
            &car,
            &mut person,
            None,
            &TrialConfig::default(),
            |_| {},
        );
        let trace = LapTrace::from_trajectory(&lap.trajectory, track.length());
        let cmp = LapComparison::of(&trace, &expert, &map, &params);
        let lost_lap = cmp.lap_delta.expect("a whole lap");
        let lost_hairpin = cmp.corners[0].time_lost();
        let heading = worst_heading_error(&track, &lap, whole.0, whole.1);
        let in_hairpin = worst_heading_error(&track, &lap, turn.0, turn.1);
        let off_in_hairpin: f64 = (0..lap.trajectory.len())
            .filter(|&i| {
                let t = &lap.trajectory;
                t.progress[i] <= 0.5 && t.s[i] >= turn.0 && t.s[i] <= turn.1
            })
            .map(|i| lap.trajectory.off_track[i])
            .fold(0.0, f64::max);
        let presses_per_s = person.presses() as f64 / lap.summary.duration;
        println!(
            "{mode:?}: hairpin {lost_hairpin:+.2} s on the expert, worst heading error in it \
             {in_hairpin:.0} deg; lap {:.2} s ({lost_lap:+.2} s), worst heading error \
             {heading:.0} deg, off track {:.1} m; {presses_per_s:.1} presses/s",
            lap.summary.lap_time.unwrap_or(f64::NAN),
            lap.summary.off_track_distance,
        );
        // The hairpin, with either kind of terminal: no spin, on the track, little time lost.
        assert!(
            in_hairpin < 30.0,
            "{mode:?}: no spin ({in_hairpin:.0} degrees)"
        );
        assert_eq!(off_in_hairpin, 0.0, "{mode:?}: on the track in the hairpin");
        assert!(lost_hairpin.abs() < 1.0, "{mode:?}: {lost_hairpin} s");
        if mode == KeyMode::Hold {
            // Held keys drive the whole lap: pedals pressed in and let out at a rate a car
            // takes at 200 km/h. Stepped pedals (a quarter a press, all off with space) rock
            // the car at speed and spin it: said in the docs, not hidden.
            assert!(lap.summary.completed, "the lap is driven");
            assert!(
                heading < 30.0,
                "no spin over the lap ({heading:.0} degrees)"
            );
            assert_eq!(lap.summary.off_track_distance, 0.0);
            assert!(lost_lap.abs() < 3.0, "{lost_lap} s");
        }
    }
}
