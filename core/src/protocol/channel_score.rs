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
//! shares. Each cost is measured on the channel's own command or effect, and the conversions
//! to seconds are stated assumptions:
//! - steering: [`LINE_SECONDS_PER_M`] per metre off the expert's line at the turn-in, the
//!   apex and the exit;
//! - braking: the braking point against the one the expert's deceleration gives for the speed
//!   the car arrived with, as seconds of travel at that speed, and the apex speed against the
//!   expert's (lowered by what the car arrived slower) over the bend;
//! - throttle: the seconds, at the expert's pace, the foot was short of the expert's throttle
//!   from the expert's slowest point to the next corner, wherever the driver was not braking.
//!
//! Not yet the coach's: measured on 50 simulated participants per circuit (README, issue 23)
//! it agrees with the weakest channel no better than chance; the braking cost hardly follows
//! the braking deficit, and the units are to be calibrated from laps (time lost against each
//! measure) before the coach uses it.

use super::skill::SkillChoice;
use crate::corners::{
    CornerComparison, CornerDrive, CornerMap, FinderParams, LapComparison, LapTrace,
};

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

/// What each channel cost at one corner (s): steer, throttle, brake. Each is measured on the
/// channel's own command or its own effect, judged against what the expert did at the same
/// stations given the speed the car had, each error capped so that a car that stopped or
/// left the track does not outweigh a lap of driving.
pub fn corner_costs(
    cmp: &CornerComparison,
    lap: &LapTrace,
    expert: &LapTrace,
    corners: &CornerMap,
    k: usize,
) -> [f64; 3] {
    [
        steering_cost(cmp),
        throttle_cost(cmp, lap, expert, corners, k),
        braking_cost(cmp, lap, expert),
    ]
}

/// Steering: [`LINE_SECONDS_PER_M`] per metre off the expert's line at the turn-in, the apex
/// and the exit (each capped at [`LINE_CAP_M`]).
fn steering_cost(cmp: &CornerComparison) -> f64 {
    LINE_SECONDS_PER_M
        * cmp
            .line_vs_expert()
            .iter()
            .map(|x| x.abs().min(LINE_CAP_M))
            .sum::<f64>()
}

/// Braking: the braking point against the one the expert's deceleration gives for the speed
/// the car arrived with and the apex speed it should reach (the expert's, or the arrival speed
/// when that is lower), as seconds of travel at the arrival speed; and the apex speed against
/// that target over the bend, at the expert's apex speed.
fn braking_cost(cmp: &CornerComparison, lap: &LapTrace, expert: &LapTrace) -> f64 {
    let (d, e, c) = (&cmp.driver, &cmp.expert, &cmp.corner);
    let speed_at = |t: &LapTrace, x: f64, or: f64| t.at(x).map_or(or, |s| s.speed);
    let arrive_e = speed_at(expert, c.start, e.entry_speed).max(SLOWEST);
    // The expert's deceleration from its braking point to its slowest point.
    let decel = match e.braking_point {
        Some(bp) if e.min_speed_at > bp + 1.0 && arrive_e > e.min_speed => {
            (arrive_e * arrive_e - e.min_speed * e.min_speed) / (2.0 * (e.min_speed_at - bp))
        }
        _ => f64::INFINITY,
    };
    // How far a drive's braking point is from the one that deceleration gives for the speed
    // it arrived with and the apex speed it should reach.
    let point_error = |drive: &CornerDrive, t: &LapTrace| {
        let arrive = speed_at(t, c.start, drive.entry_speed).max(SLOWEST);
        // Arriving slower than the expert, the apex to reach is slower by as much.
        let target = (e.min_speed - (arrive_e - arrive).max(0.0)).max(SLOWEST);
        let needed = (arrive * arrive - target * target).max(0.0) / (2.0 * decel);
        let ideal = (needed > 0.5).then_some(e.min_speed_at - needed);
        let error = match (drive.braking_point, ideal) {
            (Some(b), Some(i)) => (b - i).abs(),
            (None, Some(i)) => e.min_speed_at - i,
            (Some(b), None) => (drive.min_speed_at - b).max(0.0),
            (None, None) => 0.0,
        };
        (error.min(BRAKE_CAP_M), arrive, target)
    };
    let (error_d, arrive_d, target) = point_error(d, lap);
    // Measured the same way the expert's own error is not zero (its braking point is where
    // its pedal passes the finder's level, not where the deceleration starts): only what the
    // driver adds counts.
    let (error_e, _, _) = point_error(e, expert);
    let bend = (c.exit - c.turn_in).max(0.0);
    let v = e.min_speed.max(SLOWEST);
    (error_d - error_e).max(0.0) / arrive_d
        + bend * (d.min_speed.max(SLOWEST) - target).abs().min(0.5 * v) / (v * v)
}

/// Throttle: the seconds, at the expert's pace, that the foot was short of the expert's
/// throttle from the expert's slowest point to the next corner's start wherever the expert
/// was on the throttle and the driver was not braking (a late or timid pick-up, a foot that
/// squeezes, a lift-off, a straight short of full throttle).
fn throttle_cost(
    cmp: &CornerComparison,
    lap: &LapTrace,
    expert: &LapTrace,
    corners: &CornerMap,
    k: usize,
) -> f64 {
    let (_, to) = straight(corners, k);
    let w = expert.window(cmp.expert.min_speed_at, to.min(lap.covered()));
    w.windows(2)
        .filter_map(|pair| {
            let (a, b) = (pair[0], pair[1]);
            let mine = lap.at(a.dist)?;
            (a.throttle > 0.0 && mine.brake < 0.05)
                .then(|| (a.throttle - mine.throttle).max(0.0) * (b.time - a.time))
        })
        .sum()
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
