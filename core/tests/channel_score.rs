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
        only(
            Channel::Brake,
            alone(&early, &reference),
            1.0,
            &format!("{name} early"),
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
