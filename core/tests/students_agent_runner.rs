//! Simulated students against the expert, the agent and shared autonomy in the headless
//! runner, and determinism of whole trials.

use std::sync::Arc;
use zcoach_core::agent::{Agent, AgentParams};
use zcoach_core::blend::{Blend, Mode};
use zcoach_core::control::Channel;
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::drivers::student::{Population, Proficiency, StudentProfile};
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::runner::{Assist, TrialConfig, TrialResult, run_trial};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

struct World {
    track: Track,
    car: VehicleParams,
    plan: Arc<RacePlan>,
}

fn world() -> World {
    let track = Track::default_circuit();
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(&track, &car));
    World { track, car, plan }
}

fn drive(w: &World, profile: &StudentProfile, assist: Option<Assist>) -> TrialResult {
    let mut pilot = Pilot::new(
        w.plan.clone(),
        w.car.clone(),
        profile.errors(),
        profile.seed,
    );
    run_trial(
        &w.track,
        &w.car,
        &mut pilot,
        assist,
        &TrialConfig::default(),
        |_| {},
    )
}

fn expert(w: &World) -> TrialResult {
    let mut pilot = Pilot::expert(w.plan.clone(), w.car.clone());
    run_trial(
        &w.track,
        &w.car,
        &mut pilot,
        None,
        &TrialConfig::default(),
        |_| {},
    )
}

fn agent(w: &World) -> Agent {
    let demos = demonstrations::record(&w.track, &w.car, w.plan.clone(), 5, 1)
        .iter()
        .map(demonstrations::to_demonstration)
        .collect();
    Agent::new(demos, AgentParams::default())
}

#[test]
fn novices_are_slower_and_less_clean_than_the_expert() {
    let w = world();
    let e = expert(&w).summary;
    let novices = Population::novices(11, 6);
    let mut slower = 0;
    let mut invasions = 0;
    for n in &novices {
        let s = drive(&w, n, None).summary;
        println!(
            "{:?} -> lap {:?} progress {:.2} invasions {}",
            n.proficiency, s.lap_time, s.progress, s.lane_invasions
        );
        if s.lap_time.is_none_or(|t| t > e.lap_time.unwrap() + 5.0) {
            slower += 1;
        }
        invasions += s.lane_invasions;
    }
    assert_eq!(
        slower,
        novices.len(),
        "every novice is slower than the expert"
    );
    assert!(
        invasions >= 3 * novices.len() as u32,
        "novices invade the lane: {invasions}"
    );
    assert_eq!(e.lane_invasions, 0);
}

#[test]
fn expert_proficiency_reproduces_the_expert_exactly() {
    let w = world();
    let as_student = StudentProfile {
        proficiency: Proficiency::EXPERT,
        aggression: 0.7,
        seed: 99,
        aptitude: [0.0; 3],
    };
    assert_eq!(
        drive(&w, &as_student, None).trajectory.to_bytes(),
        expert(&w).trajectory.to_bytes()
    );
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let w = world();
    let p = Population::novices(3, 1)[0];
    let a = drive(&w, &p, None).trajectory.to_bytes();
    assert_eq!(a, drive(&w, &p, None).trajectory.to_bytes());
    let other = StudentProfile {
        seed: p.seed + 1,
        ..p
    };
    assert_ne!(a, drive(&w, &other, None).trajectory.to_bytes());
}

#[test]
fn demonstrations_vary_but_all_lap_cleanly() {
    let w = world();
    let laps = demonstrations::record(&w.track, &w.car, w.plan.clone(), 5, 1);
    let times: Vec<f64> = laps.iter().map(|r| r.summary.lap_time.unwrap()).collect();
    println!("demonstration laps {times:?}");
    for r in &laps {
        assert!(
            r.summary.completed && r.summary.lane_invasions == 0,
            "{:?}",
            r.summary
        );
    }
    assert!(
        times.windows(2).any(|p| p[0] != p[1]),
        "the five laps differ"
    );
}

#[test]
fn agent_alone_drives_the_lap() {
    let w = world();
    let mut a = agent(&w);
    let novice = Population::novices(5, 1)[0];
    // alpha = 1 on every channel: the agent drives.
    let blend = Blend::new(Mode::Custom(zcoach_core::blend::Alphas::all(1.0)));
    let r = drive(
        &w,
        &novice,
        Some(Assist {
            agent: &mut a,
            blend,
        }),
    );
    println!("agent alone: {:?}", r.summary);
    assert!(r.summary.completed, "{:?}", r.summary);
    assert!(r.summary.lap_time.unwrap() < 150.0);
}

#[test]
fn strong_assistance_helps_a_novice_and_blends_exactly() {
    let w = world();
    let mut a = agent(&w);
    let novice = StudentProfile {
        proficiency: Proficiency::uniform(0.15),
        aggression: 0.5,
        seed: 4,
        aptitude: [0.0; 3],
    };
    let alone = drive(&w, &novice, None);
    let helped = drive(
        &w,
        &novice,
        Some(Assist {
            agent: &mut a,
            blend: Blend::new(Mode::StrongSa),
        }),
    );
    println!("alone {:?}\nhelped {:?}", alone.summary, helped.summary);
    // Helped, the lap is finished, and farther or faster than alone.
    let better = helped.summary.progress > alone.summary.progress
        || helped.summary.lap_time.unwrap_or(f64::INFINITY)
            < alone.summary.lap_time.unwrap_or(f64::INFINITY) - 10.0;
    assert!(helped.summary.completed && better);
    // Fewer lane invasions per lap covered.
    let rate =
        |s: &zcoach_core::runner::TrialSummary| s.lane_invasions as f64 / s.progress.max(0.01);
    assert!(rate(&helped.summary) < rate(&alone.summary));
    // Every tick obeys eq. 1 with the alphas in force.
    let t = &helped.trajectory;
    for i in 0..t.len() {
        for c in Channel::ALL {
            let (al, ag, st, ap) = match c {
                Channel::Steer => (
                    t.alpha.steer[i],
                    t.agent.steer[i],
                    t.student.steer[i],
                    t.applied.steer[i],
                ),
                Channel::Throttle => (
                    t.alpha.throttle[i],
                    t.agent.throttle[i],
                    t.student.throttle[i],
                    t.applied.throttle[i],
                ),
                Channel::Brake => (
                    t.alpha.brake[i],
                    t.agent.brake[i],
                    t.student.brake[i],
                    t.applied.brake[i],
                ),
            };
            assert!((ap - (al * ag + (1.0 - al) * st)).abs() < 1e-12);
            let expected = if t.forced_student[i] { 0.0 } else { 0.8 };
            assert_eq!(al, expected);
        }
    }
}

#[test]
fn skill_mode_leaves_its_channel_to_the_student() {
    let w = world();
    let mut a = agent(&w);
    let novice = Population::novices(9, 1)[0];
    let r = drive(
        &w,
        &novice,
        Some(Assist {
            agent: &mut a,
            blend: Blend::new(Mode::SkillSa(Channel::Brake)),
        }),
    );
    let t = &r.trajectory;
    assert!(
        t.applied
            .brake
            .iter()
            .zip(&t.student.brake)
            .all(|(a, s)| a == s)
    );
    assert!(
        t.applied
            .steer
            .iter()
            .zip(&t.student.steer)
            .any(|(a, s)| a != s)
    );
}

#[test]
fn off_track_rule_fires_far_from_the_expert_path() {
    let w = world();
    let mut a = agent(&w);
    // A hopeless steerer swings off the circuit; beyond 20 m the student gets control back.
    let wild = StudentProfile {
        proficiency: Proficiency {
            steer: 0.0,
            throttle: 0.1,
            brake: 0.1,
        },
        aggression: 1.0,
        seed: 21,
        aptitude: [0.0; 3],
    };
    let mut blend = Blend::new(Mode::WeakSa);
    blend.off_track_distance = 6.0;
    let r = drive(
        &w,
        &wild,
        Some(Assist {
            agent: &mut a,
            blend,
        }),
    );
    let t = &r.trajectory;
    assert!(r.summary.forced_student_ticks > 0, "{:?}", r.summary);
    for i in 0..t.len() {
        if t.forced_student[i] {
            assert_eq!(t.applied.get(i), t.student.get(i));
        }
    }
}
