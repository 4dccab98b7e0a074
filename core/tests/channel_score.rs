//! The per-channel score of eq. 3 (issue 23): on constructed laps and ticks each channel's fault
//! moves that channel's measure and no other, and eq. 3 by channel then ranks it first.

mod common;

use std::sync::Arc;
use zcoach_core::control::{Channel, Controls};
use zcoach_core::corners::{CornerMap, FinderParams, LapComparison, LapSample, LapTrace};
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::protocol::channel_score::{
    ChannelNorms, ChannelReference, TrialTicks, alone_measures, assisted_measures, zpd_by_channel,
    zpd_by_channel_ablation,
};
use zcoach_core::runner::Trajectory;
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

/// The expert's lap on `track` and its corners, as the coach's reference (norms of 1).
fn reference(track: &Track) -> (ChannelReference, Trajectory) {
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(track, &car));
    let lap = demonstrations::record(track, &car, plan, 1, 1).swap_remove(0);
    let expert = LapTrace::from_trajectory(&lap.trajectory, track.length());
    let corners = CornerMap::find(track.centre(), Some(&expert), &FinderParams::default());
    let reference = ChannelReference {
        expert,
        corners,
        norms: ChannelNorms::of(&[], &[]),
    };
    (reference, lap.trajectory)
}

/// The expert's lap with `change` applied to the samples between `from` and `to`.
fn with_fault(expert: &LapTrace, from: f64, to: f64, change: impl Fn(&mut LapSample)) -> LapTrace {
    let samples = expert.samples().iter().map(|&s| {
        let mut out = s;
        if (from..=to).contains(&s.dist) {
            change(&mut out);
        }
        out
    });
    LapTrace::new(samples, expert.lap_length())
}

/// A lap's measures as the alone side of a trial.
fn alone(lap: &LapTrace, reference: &ChannelReference) -> [f64; 3] {
    alone_measures(lap, reference)
}

/// Asserts that `measures` moved `channel` (above `at_least`) and nothing else.
fn only(channel: Channel, measures: [f64; 3], at_least: f64, what: &str) {
    for z in Channel::ALL {
        let v = measures[z as usize];
        if z == channel {
            assert!(v > at_least, "{what}: the {z:?} measure is {v}");
        } else {
            assert!(v.abs() < 1e-9, "{what} moved the {z:?} measure to {v}");
        }
    }
}

#[test]
fn each_channels_fault_alone_moves_its_own_measure_and_no_other() {
    let track = common::thunderhill();
    let (reference, _) = reference(&track);
    let expert = &reference.expert;
    assert_eq!(
        alone(expert, &reference),
        [0.0; 3],
        "the expert against itself"
    );
    let own = LapComparison::of(expert, expert, &reference.corners, &FinderParams::default());
    let braked: Vec<_> = own
        .corners
        .iter()
        .filter(|c| c.expert.braking_point.is_some())
        .filter(|c| c.expert.min_speed < 0.9 * c.expert.entry_speed)
        .collect();
    assert!(braked.len() >= 5, "{} braked corners", braked.len());
    for c in [
        braked[0],
        braked[braked.len() / 2],
        braked[braked.len() - 1],
    ] {
        let k = &c.corner;
        let name = k.name();
        // The line 1.5 m to the side through the bend.
        let wide = with_fault(expert, k.turn_in, k.exit, |s| s.offset += 1.5);
        only(
            Channel::Steer,
            alone(&wide, &reference),
            0.02,
            &format!("{name} wide"),
        );
        // Braking 30 m early.
        let bp = c.expert.braking_point.expect("braked");
        let early = with_fault(expert, bp - 60.0, k.apex, |s| {
            s.brake = expert.at(s.dist + 30.0).map_or(0.0, |e| e.brake)
        });
        // 30 m of the 100 m cap, in one of the braked corners.
        let share = 0.3 / braked.len() as f64;
        only(
            Channel::Brake,
            alone(&early, &reference),
            0.9 * share,
            &format!("{name} early"),
        );
        // Slowed 10 % through the bend on the expert's line (braked too hard, or too fast in
        // and scrubbing): the brake's, not the line's nor the throttle's.
        let slow = with_fault(expert, k.turn_in, k.exit, |s| s.speed *= 0.9);
        only(
            Channel::Brake,
            alone(&slow, &reference),
            0.9 * 0.1 / braked.len() as f64,
            &format!("{name} slow"),
        );
        // After the corner: a part throttle and a car 10 % slower than the expert over 50 m
        // (a foot that holds back).
        let held = with_fault(expert, k.exit, k.exit + 50.0, |s| {
            s.throttle = 0.6;
            s.brake = 0.0;
            s.speed *= 0.9;
        });
        only(
            Channel::Throttle,
            alone(&held, &reference),
            0.05,
            &format!("{name} held"),
        );
    }
}

#[test]
fn each_channels_fault_under_assistance_moves_its_own_measure_and_eq3_ranks_it_first() {
    let track = Track::default_circuit();
    let (reference, lap) = reference(&track);
    // The expert's lap with the agent commanding what the expert did and the student
    // agreeing: nothing to correct.
    let mut agreed = TrialTicks::from_trajectory(&lap);
    for t in &mut agreed.ticks {
        t.agent = t.student;
    }
    assert_eq!(assisted_measures(&agreed), [0.0; 3]);
    type Fault = fn(&mut Controls);
    let faults: [(Channel, Fault); 3] = [
        (Channel::Steer, |u| u.steer += 0.05),
        (Channel::Throttle, |u| {
            if u.brake == 0.0 {
                u.throttle *= 0.7
            }
        }),
        (Channel::Brake, |u| u.brake = (u.brake + 0.2).min(1.0)),
    ];
    let unassisted = TrialTicks::from_trajectory(&lap);
    for (channel, fault) in faults {
        let mut ticks = agreed.clone();
        for t in &mut ticks.ticks {
            fault(&mut t.student);
        }
        only(
            channel,
            assisted_measures(&ticks),
            0.01,
            &format!("{channel:?}"),
        );
        let choice = zpd_by_channel(
            &reference,
            [0.8; 3],
            std::slice::from_ref(&ticks),
            std::slice::from_ref(&unassisted),
        );
        assert_eq!(choice.skill, channel, "{:?}", choice.scores);
    }
    // The ablation reads the unassisted side only: an expert's lap there leaves it nothing.
    let ablation = zpd_by_channel_ablation(&reference, std::slice::from_ref(&unassisted));
    assert!(
        ablation.scores.iter().all(|s| s.abs() < 1e-9),
        "{:?}",
        ablation.scores
    );
}

/// Spearman's rank correlation, 0 where it is undefined (a constant measure).
fn spearman(a: &[f64], b: &[f64]) -> f64 {
    zcoach_core::analysis::stats::spearman(a, b).unwrap_or(0.0)
}

/// Where the signal is lost (README, issue 23; `-- --nocapture` prints the table): each
/// measure's rank correlation with each channel's deficit (1 - proficiency) over 60 novices,
/// one baseline and one StrongSA trial each. It asserts what holds: both steering measures and
/// both throttle measures follow their own channel's deficit more than any other.
#[test]
fn each_measure_follows_its_own_channels_deficit() {
    use zcoach_core::agent::{Agent, AgentParams};
    use zcoach_core::blend::{Blend, Mode};
    use zcoach_core::drivers::pilot::Pilot;
    use zcoach_core::drivers::student::Population;
    use zcoach_core::runner::{Assist, TrialConfig, run_trial};
    use zcoach_core::session::expert_demonstrations;
    for (name, track, limit) in [
        ("Z-Park", Track::default_circuit(), 180.0),
        ("Thunderhill", common::thunderhill(), 260.0),
    ] {
        let car = VehicleParams::default();
        let plan = Arc::new(RacePlan::compute(&track, &car));
        let demos = expert_demonstrations(&track, &car, plan.clone(), 1);
        let (reference, _) = reference(&track);
        let trial = TrialConfig {
            time_limit: limit,
            ..TrialConfig::default()
        };
        let mut rows: Vec<([f64; 6], [f64; 3])> = Vec::new();
        let mut timid = Vec::new();
        for profile in Population::novices(23, 60) {
            let pilot = || Pilot::new(plan.clone(), car.clone(), profile.errors(), profile.seed);
            let r = run_trial(&track, &car, &mut pilot(), None, &trial, |_| {});
            let lap = LapTrace::from_trajectory(&r.trajectory, track.length());
            let u = alone_measures(&lap, &reference);
            let mut agent = Agent::new(demos.clone(), AgentParams::default());
            let assist = Assist {
                agent: &mut agent,
                blend: Blend::new(Mode::StrongSa),
            };
            let r = run_trial(&track, &car, &mut pilot(), Some(assist), &trial, |_| {});
            let a = assisted_measures(&TrialTicks::from_trajectory(&r.trajectory));
            let q = profile.proficiency;
            timid.push(profile.aggression < 0.0);
            rows.push((
                [a[0], a[1], a[2], u[0], u[1], u[2]],
                q.to_array().map(|p| 1.0 - p),
            ));
        }
        let labels = [
            "assisted steer",
            "assisted throttle",
            "assisted brake",
            "alone steer",
            "alone throttle",
            "alone brake",
        ];
        // The braking measures among the timid and among the aggressive.
        for (who, keep) in [("timid", true), ("aggressive", false)] {
            for (m, side) in [(2, "assisted"), (5, "alone")] {
                let (x, y): (Vec<f64>, Vec<f64>) = rows
                    .iter()
                    .zip(&timid)
                    .filter(|(_, t)| **t == keep)
                    .map(|(r, _)| (r.0[m], r.1[2]))
                    .unzip();
                println!(
                    "{name}: {side} brake vs brake deficit among the {who}: {:+.2}",
                    spearman(&x, &y)
                );
            }
        }
        for (m, label) in labels.iter().enumerate() {
            let x: Vec<f64> = rows.iter().map(|r| r.0[m]).collect();
            let rho: Vec<f64> = (0..3)
                .map(|d| spearman(&x, &rows.iter().map(|r| r.1[d]).collect::<Vec<_>>()))
                .collect();
            println!(
                "{name}: {label:<18} vs steer / throttle / brake deficit {:+.2} / {:+.2} / {:+.2}",
                rho[0], rho[1], rho[2]
            );
            let own = m % 3;
            if own < 2 {
                let others = (0..3).filter(|d| *d != own).map(|d| rho[d]);
                assert!(
                    rho[own] > 0.3 && others.clone().all(|r| r < rho[own]),
                    "{name}: the {label} measure against the deficits {rho:?}"
                );
            }
        }
    }
}
