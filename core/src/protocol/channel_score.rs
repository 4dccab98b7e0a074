//! A score per channel for eq. 3 (issue 23): at each corner, the seconds a driver's steering,
//! braking and throttle each cost against the expert at the same stations, measured from what
//! a coach reads off a telemetry overlay (braking point, corner speed, throttle pick-up, exit,
//! line), never from the student model.
//!
//! The paper's eq. 3 scores a segment by one task metric (path DTW to the expert) and splits it
//! among skills by CompILE's channel shares; that score follows the steering deficit only
//! (issue 23, measured), so zpd(z) cannot tell the channels apart. Here each channel has its
//! own score in one unit (seconds), and
//!
//! `zpd(z) = sum_k (cost_z(tau_student, k) - cost_z(tau_SA, k))`
//!
//! over the corners k that both sides drove: how much of channel z's cost the assistance took
//! away. Every corner carries all three phases (braking in, the bend, the exit), so each
//! channel is weighed in its own phase of every corner and none is blocked by a segment's
//! shares. The conversions to seconds are stated assumptions:
//! - braking: half the braking point's error over the expert's entry speed (the extra or
//!   missing distance of braking at about half the speed lost), plus the bend at the apex
//!   speed's error (the corner speed is set by the braking, judged against the speed the car
//!   arrived with);
//! - throttle: half the pick-up's delay over the apex speed, half the extra time to full
//!   throttle, and the straight after the corner at the speed the acceleration out of the
//!   corner and along the straight fell short by;
//! - steering: [`LINE_SECONDS_PER_M`] per metre off the expert's line at the turn-in, the
//!   apex and the exit.
//!
//! Not yet the coach's: measured on 50 simulated participants (README, issue 23) it agrees
//! with the weakest channel no better than chance, because the conversions weigh braking
//! most; the units are to be calibrated from laps (time lost against each measure) before
//! the coach uses it.

use super::skill::SkillChoice;
use crate::corners::{CornerComparison, CornerMap, FinderParams, LapComparison, LapTrace};

/// Seconds a metre off the expert's line costs at each of turn-in, apex and exit: an
/// assumption (a wide or tight line forces a lower speed somewhere in the bend).
pub const LINE_SECONDS_PER_M: f64 = 0.1;

/// Speeds under this (m/s) are taken as this in the conversions (a car nearly stopped).
const SLOWEST: f64 = 2.0;

/// A line error counts up to this (m) at each point: beyond it the car is off the road and
/// the error says nothing more about the steering.
const LINE_CAP_M: f64 = 3.0;

/// A braking point or a pick-up counts up to this far (m) from the expert's.
const BRAKE_CAP_M: f64 = 80.0;

/// What each channel cost at one corner (s): steer, throttle, brake. `lap` and `expert` give
/// the speeds at stations the corner's measures do not hold: where the corner's stretch
/// starts (the expert's braking point), and the fastest on the straight after it. Speed
/// errors are turned into time at the expert's speed (a speed short by dv over a stretch of
/// length L at speed v costs L dv / v^2), each error capped at half the expert's speed so that
/// a car that stopped or left the track does not outweigh a lap of driving.
pub fn corner_costs(
    cmp: &CornerComparison,
    lap: &LapTrace,
    expert: &LapTrace,
    corners: &CornerMap,
    k: usize,
) -> [f64; 3] {
    let (d, e, c) = (&cmp.driver, &cmp.expert, &cmp.corner);
    let at_speed = |length: f64, dv: f64, v: f64| {
        let v = v.max(SLOWEST);
        length.max(0.0) * dv.abs().min(0.5 * v) / (v * v)
    };
    let steer = LINE_SECONDS_PER_M
        * cmp
            .line_vs_expert()
            .iter()
            .map(|x| x.abs().min(LINE_CAP_M))
            .sum::<f64>();
    // Braking is judged on the speed the car had: arriving slow (the throttle's fault, on
    // the straight before) a driver should brake less, and is not blamed for the slow apex.
    let arrival = |t: &LapTrace, or: f64| t.at(c.start).map_or(or, |s| s.speed);
    let slower_by = (arrival(expert, e.entry_speed) - arrival(lap, d.entry_speed)).max(0.0);
    let right_apex = e.min_speed - slower_by;
    let brake_point = cmp
        .braking_vs_expert()
        .unwrap_or(0.0)
        .abs()
        .min(BRAKE_CAP_M);
    let brake = 0.5 * brake_point / e.entry_speed.max(SLOWEST)
        + at_speed(c.exit - c.turn_in, d.min_speed - right_apex, e.min_speed);
    let pickup = cmp.pickup_vs_expert().unwrap_or(0.0).abs().min(BRAKE_CAP_M);
    let to_full = match (d.to_full_throttle, e.to_full_throttle) {
        (Some(a), Some(b)) => 0.5 * (a - b).clamp(0.0, 5.0),
        _ => 0.0,
    };
    // What the acceleration fell short by: out of the corner (apex to its end), and along the
    // straight after it (its end to the fastest before the next corner).
    let short_exit = ((e.exit_speed - e.min_speed) - (d.exit_speed - d.min_speed)).max(0.0);
    let (from, to) = straight(corners, k);
    let top = |t: &LapTrace| {
        t.window(from, to)
            .iter()
            .map(|s| s.speed)
            .fold(f64::NAN, f64::max)
    };
    let (top_d, top_e) = (top(lap), top(expert));
    let short_straight = if top_d.is_finite() && top_e.is_finite() {
        ((top_e - e.exit_speed) - (top_d - d.exit_speed)).max(0.0)
    } else {
        0.0
    };
    let throttle = 0.5 * pickup / e.min_speed.max(SLOWEST)
        + to_full
        + at_speed(to - from, short_exit, e.exit_speed)
        + at_speed(to - from, short_straight, top_e.max(e.exit_speed));
    [steer, throttle, brake]
}

/// The straight after corner `k`: from its end to the next corner's start (the lap's end for
/// the last one).
fn straight(corners: &CornerMap, k: usize) -> (f64, f64) {
    let end = corners.corners[k].end;
    let next = corners
        .corners
        .get(k + 1)
        .map_or(corners.lap_length, |n| n.start);
    (end, next.max(end))
}

/// Each corner's channel costs, averaged over the laps that drove it (`None` where none did).
pub fn mean_costs(
    laps: &[LapTrace],
    expert: &LapTrace,
    corners: &CornerMap,
    p: &FinderParams,
) -> Vec<Option<[f64; 3]>> {
    let mut sums = vec![([0.0; 3], 0usize); corners.corners.len()];
    for lap in laps {
        for cmp in LapComparison::of(lap, expert, corners, p).corners {
            let Some(k) = corners
                .corners
                .iter()
                .position(|c| c.number == cmp.corner.number)
            else {
                continue;
            };
            let cost = corner_costs(&cmp, lap, expert, corners, k);
            let (sum, n) = &mut sums[k];
            for (s, c) in sum.iter_mut().zip(cost) {
                *s += c;
            }
            *n += 1;
        }
    }
    sums.into_iter()
        .map(|(sum, n)| (n > 0).then(|| sum.map(|s| s / n as f64)))
        .collect()
}

/// zpd per channel: the cost the assistance took away, summed over the corners both the
/// assisted and the unassisted laps drove. With no such corner, every score is zero (steering,
/// the first channel, is then chosen: the caller says so).
pub fn zpd_by_channel(
    assisted: &[LapTrace],
    unassisted: &[LapTrace],
    expert: &LapTrace,
    corners: &CornerMap,
    p: &FinderParams,
) -> SkillChoice {
    let with = mean_costs(assisted, expert, corners, p);
    let without = mean_costs(unassisted, expert, corners, p);
    let mut scores = [0.0; 3];
    for (a, u) in with.iter().zip(&without) {
        if let (Some(a), Some(u)) = (a, u) {
            for z in 0..3 {
                scores[z] += u[z] - a[z];
            }
        }
    }
    SkillChoice::from_scores(scores)
}

/// The ablation of [`zpd_by_channel`]: the assisted side held at zero cost (tau_SA constant),
/// so the choice is the channel that costs the unassisted laps most.
pub fn zpd_by_channel_ablation(
    unassisted: &[LapTrace],
    expert: &LapTrace,
    corners: &CornerMap,
    p: &FinderParams,
) -> SkillChoice {
    let mut scores = [0.0; 3];
    for u in mean_costs(unassisted, expert, corners, p)
        .into_iter()
        .flatten()
    {
        for z in 0..3 {
            scores[z] += u[z];
        }
    }
    SkillChoice::from_scores(scores)
}
