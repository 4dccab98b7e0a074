//! A car that leaves the track is put back on it where it left, after the study's time off
//! it (`recover_off_track`); without the setting nothing changes.

use zcoach_core::control::Controls;
use zcoach_core::sim::Sim;
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

/// Full throttle and full left lock from the start line: off the track within seconds.
/// Per tick: station, offset, distance off the track, recovery, speed.
fn drive_off(sim: &mut Sim, ticks: usize) -> Vec<(f64, f64, f64, Option<f64>, f64)> {
    (0..ticks)
        .map(|_| {
            sim.step(Controls {
                steer: 1.0,
                throttle: 0.6,
                brake: 0.0,
            });
            let (s, d) = sim.track_position();
            let ev = sim.events();
            (s, d, ev.off_track, ev.recovered, sim.state().speed())
        })
        .collect()
}

#[test]
fn a_car_off_the_track_too_long_is_put_back_where_it_left_at_rest() {
    let track = Track::default_circuit();
    let car = VehicleParams::default();
    let mut sim = Sim::new(&track, car.clone(), 0.0).with_recovery(Some(2.0));
    let ticks = drive_off(&mut sim, 400);
    let left = ticks
        .iter()
        .position(|t| t.2 > 0.0)
        .expect("it leaves the track");
    let back = ticks
        .iter()
        .position(|t| t.3.is_some())
        .expect("it is put back");
    // Two seconds off the track, 40 ticks of 0.05 s, unless it came back by itself.
    let off_for = ticks[back].3.unwrap();
    assert!((off_for - 2.0).abs() < 1e-9, "{off_for}");
    assert!(back >= left + 39, "left at {left}, back at {back}");
    let (s, d, off, _, speed) = ticks[back];
    let last_on = ticks[back - 40].0;
    assert!((s - last_on).abs() < 0.5, "where it left: {s} vs {last_on}");
    assert!(d.abs() < 0.05 && off == 0.0, "on the lane centre: {d}");
    assert_eq!(speed, 0.0, "at rest");

    let mut without = Sim::new(&track, car, 0.0);
    let ticks = drive_off(&mut without, 400);
    assert!(
        ticks.iter().all(|t| t.3.is_none()),
        "no recovery unless set"
    );
}
