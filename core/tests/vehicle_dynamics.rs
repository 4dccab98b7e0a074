//! The car's sanity numbers, pinned: acceleration, top speed, braking, cornering limit,
//! input guarding and determinism.

use zcoach_core::control::Controls;
use zcoach_core::geom::Vec2;
use zcoach_core::vehicle::{CONTROL_PERIOD, G, Ground, Vehicle, VehicleParams, VehicleState};

fn car() -> Vehicle {
    Vehicle::new(
        VehicleParams::default(),
        VehicleState::at_rest(Vec2::zeros(), 0.0),
    )
}

const FULL_THROTTLE: Controls = Controls {
    steer: 0.0,
    throttle: 1.0,
    brake: 0.0,
};

fn asphalt() -> Ground {
    Ground::asphalt(&VehicleParams::default())
}

/// Seconds from rest to `target` m/s at full throttle, straight.
fn time_to(target: f64) -> f64 {
    let mut v = car();
    let mut t = 0.0;
    while v.state().vx < target {
        v.step(FULL_THROTTLE, asphalt());
        t += CONTROL_PERIOD;
        assert!(t < 60.0, "never reached {target} m/s");
    }
    t
}

#[test]
fn zero_to_100_kmh() {
    let t = time_to(100.0 / 3.6);
    println!("0-100 km/h: {t:.2} s");
    // Traction-limited front-wheel drive launch (57 % of the weight on the driven axle).
    assert!(
        (6.5..=7.1).contains(&t),
        "0-100 km/h took {t:.2} s (measured 6.80 s)"
    );
}

#[test]
fn top_speed_is_the_rev_limit_in_top_gear() {
    let mut v = car();
    for _ in 0..(120.0 / CONTROL_PERIOD) as usize {
        v.step(FULL_THROTTLE, asphalt());
    }
    let kmh = v.state().vx * 3.6;
    println!("top speed: {kmh:.1} km/h in gear {}", v.state().gear + 1);
    assert_eq!(v.state().gear, 5);
    assert!(
        (245.0..=255.0).contains(&kmh),
        "top speed {kmh:.1} km/h (measured 250.2)"
    );
}

#[test]
fn braking_100_to_0() {
    let mut v = car();
    while v.state().vx < 100.0 / 3.6 {
        v.step(FULL_THROTTLE, asphalt());
    }
    let start = v.state().position();
    let v0 = v.state().vx;
    let brake = Controls {
        steer: 0.0,
        throttle: 0.0,
        brake: 1.0,
    };
    let mut ticks = 0;
    while v.state().vx > 0.0 {
        v.step(brake, asphalt());
        ticks += 1;
        assert!(ticks < 400);
    }
    let dist = (v.state().position() - start).norm();
    // Scale to exactly 100 km/h (distance goes with v^2).
    let dist = dist * (100.0 / 3.6 / v0).powi(2);
    println!("100-0 km/h: {dist:.1} m");
    // mu = 1 with the anti-lock holding 90 % of it: v^2 / (2 * 0.9 g) = 43.7 m, less the drag.
    assert!(
        (41.0..=44.0).contains(&dist),
        "100-0 km/h in {dist:.1} m (measured 42.5 m)"
    );
}

#[test]
fn steady_state_cornering_never_exceeds_friction() {
    // Sweep steering at several speeds, hold each until steady, and measure ay = v * r.
    let p = VehicleParams::default();
    let mut best: f64 = 0.0;
    for speed in [10.0, 20.0, 30.0, 40.0] {
        for k in 1..=20 {
            let steer = k as f64 * 0.02;
            let mut v = Vehicle::new(
                p.clone(),
                VehicleState {
                    vx: speed,
                    gear: 2,
                    ..VehicleState::at_rest(Vec2::zeros(), 0.0)
                },
            );
            let (mut centripetal, mut samples) = (0.0, 0);
            let mut last_velocity = v.state().velocity();
            for tick in 0..200 {
                // Hold speed with a simple throttle law so the test probes pure cornering.
                let throttle = ((speed - v.state().vx) * 0.5).clamp(0.0, 1.0);
                v.step(
                    Controls {
                        steer,
                        throttle,
                        brake: 0.0,
                    },
                    asphalt(),
                );
                let s = v.state();
                // The tyres' total lateral force can never exceed mu * m * g ...
                assert!(s.ay.abs() <= p.mu_asphalt * G * (1.0 + 1e-9), "ay {}", s.ay);
                let vel = s.velocity();
                if tick >= 150 {
                    // Normal acceleration of the centre of mass's path, from the world-frame
                    // velocity change over the period.
                    let dv = (vel - last_velocity) / CONTROL_PERIOD;
                    centripetal += (vel.x * dv.y - vel.y * dv.x).abs() / vel.norm();
                    samples += 1;
                }
                last_velocity = vel;
                assert!(s.vx.is_finite() && s.yaw_rate.is_finite());
            }
            // ... and so the steady centripetal acceleration (averaged over the last
            // 2.5 s, after the transient) stays within the friction limit too.
            let steady = centripetal / samples as f64;
            best = best.max(steady);
            assert!(
                steady <= p.mu_asphalt * G * 1.01,
                "{speed} m/s steer {steer}: steady {steady:.2} m/s^2 above mu g"
            );
        }
    }
    println!("best steady lateral acceleration {best:.2} m/s^2");
    // The limit is actually reached (the test would be empty otherwise).
    assert!(best > 0.85 * G, "best {best}");
}

#[test]
fn grass_slows_the_car() {
    let p = VehicleParams::default();
    let coast = |ground: Ground| {
        let mut v = Vehicle::new(
            p.clone(),
            VehicleState {
                vx: 20.0,
                gear: 1,
                ..VehicleState::at_rest(Vec2::zeros(), 0.0)
            },
        );
        for _ in 0..40 {
            v.step(Controls::IDLE, ground);
        }
        v.state().vx
    };
    assert!(coast(Ground::grass(&p)) < coast(Ground::asphalt(&p)) - 1.0);
}

#[test]
fn uphill_grade_costs_speed() {
    let p = VehicleParams::default();
    let run = |grade: f64| {
        let mut v = car();
        for _ in 0..100 {
            v.step(
                FULL_THROTTLE,
                Ground {
                    grade,
                    ..Ground::asphalt(&p)
                },
            );
        }
        v.state().vx
    };
    assert!(run(0.08) < run(0.0) - 1.0);
    assert!(run(-0.08) > run(0.0) + 1.0);
}

#[test]
fn nan_input_never_reaches_the_state() {
    let mut v = car();
    for _ in 0..40 {
        v.step(FULL_THROTTLE, asphalt());
    }
    let applied = v.step(
        Controls {
            steer: f64::NAN,
            throttle: f64::NAN,
            brake: f64::INFINITY,
        },
        asphalt(),
    );
    assert_eq!(applied, FULL_THROTTLE);
    assert_eq!(v.rejected_inputs(), 1);
    let s = v.state();
    assert!(
        [s.x, s.y, s.yaw, s.vx, s.vy, s.yaw_rate]
            .iter()
            .all(|x| x.is_finite())
    );
}

#[test]
fn out_of_range_input_is_clamped() {
    let mut a = car();
    let mut b = car();
    for _ in 0..40 {
        a.step(
            Controls {
                steer: 5.0,
                throttle: 7.0,
                brake: -3.0,
            },
            asphalt(),
        );
        b.step(
            Controls {
                steer: 1.0,
                throttle: 1.0,
                brake: 0.0,
            },
            asphalt(),
        );
    }
    assert_eq!(a.state(), b.state());
}

#[test]
fn same_inputs_give_bit_identical_states() {
    let run = || {
        let mut v = car();
        let mut bits = Vec::new();
        for k in 0..600 {
            let t = k as f64 * CONTROL_PERIOD;
            v.step(
                Controls {
                    steer: (t * 0.7).sin() * 0.2,
                    throttle: 0.6 + 0.4 * (t * 0.3).cos(),
                    brake: if k % 97 < 10 { 0.5 } else { 0.0 },
                },
                asphalt(),
            );
            let s = v.state();
            bits.extend([s.x, s.y, s.yaw, s.vx, s.vy, s.yaw_rate].map(f64::to_bits));
        }
        bits
    };
    assert_eq!(run(), run());
}

/// Speed lost in each control period of a coast from `start`, until the car stops.
fn speed_drops(start: VehicleState, ground: Ground) -> Vec<(f64, f64)> {
    let mut v = Vehicle::new(VehicleParams::default(), start);
    let mut drops = Vec::new();
    for _ in 0..(30.0 / CONTROL_PERIOD) as usize {
        let before = v.state().speed();
        v.step(Controls::IDLE, ground);
        drops.push((before, before - v.state().speed()));
        if v.state().speed() < 1e-6 {
            break;
        }
    }
    drops
}

/// The most the tyres, drag and rolling resistance can take from the car in one period
/// (m/s): all of the friction of both axles, plus the resistances at that speed.
fn most_a_tick_can_take(speed: f64, ground: Ground) -> f64 {
    let p = VehicleParams::default();
    let resist = p.drag(speed) / p.mass + ground.rolling_resistance * G;
    (ground.mu * G + resist) * CONTROL_PERIOD
}

#[test]
fn a_spinning_car_with_no_input_slows_down_no_faster_than_its_tyres_allow() {
    // Sideways at 30 m/s with a yaw rate: the car spins through backwards and forwards.
    for (vx, vy, yaw_rate) in [(0.0, 30.0, 2.0), (8.0, -29.0, -1.5), (-5.0, 29.0, 3.0)] {
        let start = VehicleState {
            vx,
            vy,
            yaw_rate,
            gear: 2,
            ..VehicleState::at_rest(Vec2::zeros(), 0.0)
        };
        let drops = speed_drops(start, asphalt());
        let ticks = drops.len();
        assert!(ticks > 20, "start ({vx}, {vy}) stopped in {ticks} ticks");
        for (tick, &(before, drop)) in drops.iter().enumerate() {
            let limit = most_a_tick_can_take(before, asphalt());
            // Under 1 m/s the car may come to rest (no reverse gear, kinematic steering).
            assert!(
                before < 1.0 || drop <= limit * 1.05 + 1e-9,
                "start ({vx}, {vy}): tick {tick} at {before:.2} m/s lost {drop:.3} m/s, \
                 more than {limit:.3}"
            );
        }
        // Not stopped in a blink: the first second keeps more than a third of the speed,
        // whatever way the car ends up rolling.
        let after_a_second = drops[(1.0 / CONTROL_PERIOD) as usize].0;
        println!("start ({vx}, {vy}): {after_a_second:.1} m/s after 1 s, {ticks} ticks");
        assert!(
            after_a_second > 10.0,
            "start ({vx}, {vy}): {after_a_second:.2} m/s after 1 s"
        );
    }
}

#[test]
fn a_car_sliding_sideways_on_grass_at_low_forward_speed_does_not_stop_dead() {
    // The recorded case: vx 4.5 m/s, vy -32.3 m/s on the grass. The old blend by forward
    // speed took it to 3.2 m/s in one tick.
    let grass = Ground::grass(&VehicleParams::default());
    for yaw_rate in [-0.8, 0.0, 0.8] {
        let start = VehicleState {
            vx: 4.5,
            vy: -32.3,
            yaw_rate,
            gear: 2,
            ..VehicleState::at_rest(Vec2::zeros(), 0.0)
        };
        for (tick, &(before, drop)) in speed_drops(start, grass).iter().enumerate() {
            let limit = most_a_tick_can_take(before, grass);
            // Under 1 m/s the car may come to rest (no reverse gear, kinematic steering).
            assert!(
                before < 1.0 || drop <= limit * 1.05 + 1e-9,
                "yaw rate {yaw_rate}: tick {tick} at {before:.2} m/s lost {drop:.3} m/s, \
                 more than {limit:.3}"
            );
        }
    }
}

#[test]
fn a_car_braked_to_a_stop_stays_stopped_and_does_not_roll_back() {
    let mut v = car();
    while v.state().vx < 10.0 {
        v.step(FULL_THROTTLE, asphalt());
    }
    let brake = Controls {
        steer: 0.0,
        throttle: 0.0,
        brake: 1.0,
    };
    for _ in 0..100 {
        v.step(brake, asphalt());
        assert!(v.state().vx >= 0.0, "rolled backwards: {}", v.state().vx);
    }
    assert_eq!(v.state().vx, 0.0);
    // Uphill with no input it stays where it stopped (no reverse gear, no roll-back).
    let uphill = Ground {
        grade: 0.1,
        ..asphalt()
    };
    for _ in 0..100 {
        v.step(Controls::IDLE, uphill);
    }
    assert_eq!(v.state().vx, 0.0);
}
