//! eq. 3 with a score per channel (issue 23): how much each channel gains from the assistance,
//! measured from what a coach can see (the car's speed and line, the student's own commands and
//! the agent's at the same tick), never from the student model.
//!
//! The paper's eq. 3 scores a segment by path DTW to the expert and splits it among skills by
//! CompILE's channel shares; that score follows the steering deficit only (issue 23, measured),
//! so zpd(z) cannot tell the channels apart. Here every channel has two measures of its own,
//! each read as a percentile of a reference cohort of novices ([`ChannelNorms`]: 0.9 is worse
//! than nine novices in ten), so that channels measured in different units weigh alike:
//!
//! - in the assisted trials (tau_SA), what the assistance corrected on channel z: the student's
//!   own command against the agent's at the same tick. The assistance holds the car near the
//!   expert's line and speed, so this is the student's channel z judged in the expert's
//!   situation, with the other channels' faults mostly taken away:
//!   steering |u_student - u_agent|; throttle the agent's throttle the student withheld where
//!   neither brakes; braking the brake the student added where the agent did not;
//! - in the unassisted trials (tau_student), what channel z cost driving alone, from the corner
//!   telemetry against the expert's lap: steering the line off the expert's at turn-in, apex
//!   and exit (m, each capped at [`LINE_CAP_M`]); throttle the share of the expert's speed
//!   given away on the straights where the driver, on the expert's line and slower than the
//!   expert, holds a part throttle (a foot that holds back, not one catching up at full
//!   throttle); braking, in the corners entered on the expert's line, the share of the
//!   expert's corner speed given away plus how early the braking began.
//!
//! `zpd(z) = alpha_z * percentile(assisted_z) + percentile(alone_z)`: the correction the
//! assistance made on z (weighed by how much it assisted: StrongSA 0.8, WeakSA 0.05) plus what
//! z cost alone.
//! The ablation holds the tau_SA term constant, as the paper's did: only the unassisted side.
//!
//! Assumptions, stated: the norms come from simulated novices (`session::channel_reference`),
//! the only novices this product has; with people they would come from a recorded cohort. A
//! fault that does not show apart from the others cannot be told apart: an aggressive brake
//! foot costs corner speed as a poor line does, and under assistance the agent brakes before
//! it would (README, "The estimator benchmark": the braking measures among the aggressive).

use super::skill::SkillChoice;
use super::zpd::Trace;
use crate::control::Controls;
use crate::corners::{CornerMap, FinderParams, LapComparison, LapSample, LapTrace};
use crate::geom::Vec2;
use crate::runner::Trajectory;

/// A line error counts up to this (m) at each point: beyond it the car is off the road and the
/// error says nothing more about the steering.
pub const LINE_CAP_M: f64 = 5.0;

/// A braking point counts up to this far (m) before the expert's (as a share of it).
const EARLY_CAP_M: f64 = 100.0;

/// A driver below `PART_THROTTLE` and above `LIFTED` holds a part throttle; below `SLOWER`
/// times the expert's speed at the same place, it is slower than the expert.
const PART_THROTTLE: f64 = 0.9;
const SLOWER: f64 = 0.97;

/// Within this of the expert's line (m) a car is on it.
const ON_LINE_M: f64 = 2.0;
const LIFTED: f64 = 0.05;

/// One tick of a trial as the coach sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoachTick {
    /// The practice reset count so far (a new run starts from the line).
    pub run: u32,
    /// The lap fraction covered in this run, and the run's time (s).
    pub progress: f64,
    pub run_time: f64,
    /// Track station and lateral offset from the lane centre (m), position (m), speed (m/s).
    pub s: f64,
    pub x: f64,
    pub y: f64,
    pub speed: f64,
    pub d: f64,
    pub student: Controls,
    pub agent: Controls,
    /// The off-track rule handed the car to the student at this tick.
    pub forced_student: bool,
}

/// One trial's ticks, in order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrialTicks {
    pub ticks: Vec<CoachTick>,
}

impl TrialTicks {
    pub fn push(&mut self, t: CoachTick) {
        self.ticks.push(t);
    }

    /// A headless trial's ticks (one run, from its start).
    pub fn from_trajectory(t: &Trajectory) -> Self {
        let ticks = (0..t.len())
            .map(|i| CoachTick {
                run: 0,
                progress: t.progress[i],
                run_time: t.time[i],
                s: t.s[i],
                x: t.x[i],
                y: t.y[i],
                speed: t.speed[i],
                d: t.d[i],
                student: t.student.get(i),
                agent: t.agent.get(i),
                forced_student: t.forced_student[i],
            })
            .collect();
        Self { ticks }
    }

    /// The path eq. 3's paper score reads: every tick's station and position.
    pub fn trace(&self) -> Trace {
        let mut t = Trace::default();
        for k in &self.ticks {
            t.push(k.s, Vec2::new(k.x, k.y));
        }
        t
    }

    /// The first run's lap, with the student's own commands (in an unassisted trial, what the
    /// car got).
    pub fn lap(&self, lap_length: f64) -> LapTrace {
        LapTrace::new(
            self.ticks.iter().filter(|t| t.run == 0).map(|t| LapSample {
                dist: t.progress * lap_length,
                time: t.run_time,
                speed: t.speed,
                throttle: t.student.throttle,
                brake: t.student.brake,
                steer: t.student.steer,
                offset: t.d,
            }),
            lap_length,
        )
    }
}

/// What the coach compares with: the expert's lap, its corners, and the reference cohort's
/// typical measures.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelReference {
    pub expert: LapTrace,
    pub corners: CornerMap,
    pub norms: ChannelNorms,
}

/// The reference cohort's measures (steer, throttle, brake), assisted and alone, each sorted:
/// a measure is read as the share of the cohort it is worse than (a percentile), so that the
/// three channels, each in its own unit and with its own spread, are weighed alike.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelNorms {
    pub assisted: [Vec<f64>; 3],
    pub alone: [Vec<f64>; 3],
}

impl ChannelNorms {
    /// From a cohort's measures (an empty cohort reads every measure as itself).
    pub fn of(assisted: &[[f64; 3]], alone: &[[f64; 3]]) -> Self {
        let sorted = |rows: &[[f64; 3]], z: usize| {
            let mut v: Vec<f64> = rows
                .iter()
                .map(|r| r[z])
                .filter(|x| x.is_finite())
                .collect();
            v.sort_by(f64::total_cmp);
            v
        };
        Self {
            assisted: std::array::from_fn(|z| sorted(assisted, z)),
            alone: std::array::from_fn(|z| sorted(alone, z)),
        }
    }
}

/// The share of `cohort` (sorted) that `x` is worse than, ties counted half (mid-rank); `x`
/// itself for an empty cohort.
pub fn percentile(cohort: &[f64], x: f64) -> f64 {
    if cohort.is_empty() {
        return x;
    }
    let below = cohort.partition_point(|v| *v < x);
    let not_above = cohort.partition_point(|v| *v <= x);
    (below + not_above) as f64 / (2 * cohort.len()) as f64
}

/// An assisted trial's measures (steer, throttle, brake): the student's own command against
/// the agent's, at the ticks the assistance was in force, per tick.
pub fn assisted_measures(trial: &TrialTicks) -> [f64; 3] {
    let mut sums = [0.0; 3];
    let (mut n, mut pedals_free) = (0usize, 0usize);
    for t in trial
        .ticks
        .iter()
        .filter(|t| t.run == 0 && !t.forced_student)
    {
        let (s, a) = (t.student, t.agent);
        n += 1;
        sums[0] += (s.steer - a.steer).abs();
        if s.brake < LIFTED && a.brake < LIFTED {
            sums[1] += (a.throttle - s.throttle).max(0.0);
            pedals_free += 1;
        }
        sums[2] += (s.brake - a.brake).max(0.0);
    }
    [
        sums[0] / n.max(1) as f64,
        sums[1] / pedals_free.max(1) as f64,
        sums[2] / n.max(1) as f64,
    ]
}

/// An unassisted lap's measures (steer, throttle, brake) against the expert's.
pub fn alone_measures(lap: &LapTrace, reference: &ChannelReference) -> [f64; 3] {
    let (expert, corners) = (&reference.expert, &reference.corners);
    let cmp = LapComparison::of(lap, expert, corners, &FinderParams::default());
    let mut line = (0.0, 0usize);
    let mut brake = (0.0, 0usize);
    for c in &cmp.corners {
        let line_vs_expert = c.line_vs_expert();
        let error: f64 = line_vs_expert.iter().map(|x| x.abs().min(LINE_CAP_M)).sum();
        line = (line.0 + error / 3.0, line.1 + 1);
        // Braking, in the corners the expert brakes for and the driver enters on the
        // expert's line (a wide entry is the steering's, and slows the car for it): the corner
        // speed given away at the slowest point, plus how far before the expert the braking
        // began (a share of [`EARLY_CAP_M`]). A brake foot that is timid brakes early; one that
        // is aggressive brakes late, arrives too fast and scrubs off more than the expert; both
        // leave the corner slower than the line allows. A throttle fault does not (its slow
        // straights end in a late braking point, not a slow corner), which is why late braking
        // itself is not counted.
        let braked = c.expert.min_speed < 0.9 * c.expert.entry_speed;
        let entered_on_line = line_vs_expert[0].abs() < ON_LINE_M;
        if braked && entered_on_line {
            let slow = (1.0 - c.driver.min_speed / c.expert.min_speed.max(1.0)).max(0.0);
            let early_by = match (c.driver.braking_point, c.expert.braking_point) {
                (Some(d), Some(e)) => (e - d).clamp(0.0, EARLY_CAP_M) / EARLY_CAP_M,
                _ => 0.0,
            };
            brake = (brake.0 + slow + early_by, brake.1 + 1);
        }
    }
    // On the straights (between a corner's exit and the next one's start: the brake's corner
    // speed is not the throttle's), on the expert's line (a car recovering from a spin is the
    // steering's).
    let straight = |x: f64| {
        !corners
            .corners
            .iter()
            .any(|c| (c.start..=c.exit).contains(&x))
    };
    let mut held = (0.0, 0usize);
    for s in lap.samples() {
        let Some(e) = expert.at(s.dist) else { continue };
        let part = s.throttle > LIFTED && s.throttle < PART_THROTTLE && s.brake < LIFTED;
        let tidy = (s.offset - e.offset).abs() < ON_LINE_M;
        if part && tidy && s.speed < SLOWER * e.speed && straight(s.dist) {
            held = (held.0 + s.speed / e.speed.max(1.0), held.1 + 1);
        }
    }
    let mean = |(sum, n): (f64, usize)| if n > 0 { sum / n as f64 } else { 0.0 };
    let held_back = if held.1 > 0 {
        (1.0 - mean(held)).max(0.0)
    } else {
        0.0
    };
    [mean(line), held_back, mean(brake)]
}

/// Each channel's measures averaged over trials (`None` without trials).
fn mean_of(rows: impl Iterator<Item = [f64; 3]>) -> Option<[f64; 3]> {
    let (mut sum, mut n) = ([0.0; 3], 0usize);
    for r in rows {
        for z in 0..3 {
            sum[z] += r[z];
        }
        n += 1;
    }
    (n > 0).then(|| sum.map(|s| s / n as f64))
}

/// The two sides of eq. 3 by channel, each as a percentile of the reference cohort:
/// (assisted, alone).
pub fn evidence(
    reference: &ChannelReference,
    assisted: &[TrialTicks],
    unassisted: &[TrialTicks],
) -> (Option<[f64; 3]>, Option<[f64; 3]>) {
    let n = &reference.norms;
    let (with, alone) = raw_measures(reference, assisted, unassisted);
    let with = with.map(|m| std::array::from_fn(|z| percentile(&n.assisted[z], m[z])));
    let alone = alone.map(|m| std::array::from_fn(|z| percentile(&n.alone[z], m[z])));
    (with, alone)
}

/// A participant's measures (assisted, alone) before they are read against a cohort, each
/// averaged over the trials: one row of a cohort's norms ([`ChannelNorms::of`]), which is
/// what a lab's own norms are made of.
pub fn raw_measures(
    reference: &ChannelReference,
    assisted: &[TrialTicks],
    unassisted: &[TrialTicks],
) -> (Option<[f64; 3]>, Option<[f64; 3]>) {
    let length = reference.expert.lap_length();
    (
        mean_of(assisted.iter().map(assisted_measures)),
        mean_of(
            unassisted
                .iter()
                .map(|t| alone_measures(&t.lap(length), reference)),
        ),
    )
}

/// zpd per channel (the module's formula): `alphas` are the assisted trials' alphas (steer,
/// throttle, brake). With no trials at all every score is zero and steering is chosen.
pub fn zpd_by_channel(
    reference: &ChannelReference,
    alphas: [f64; 3],
    assisted: &[TrialTicks],
    unassisted: &[TrialTicks],
) -> SkillChoice {
    let (with, alone) = evidence(reference, assisted, unassisted);
    let with = with.unwrap_or_default();
    let alone = alone.unwrap_or_default();
    SkillChoice::from_scores(std::array::from_fn(|z| alphas[z] * with[z] + alone[z]))
}

/// The ablation of [`zpd_by_channel`]: the tau_SA term held constant (zero), so the choice is
/// the channel that cost the unassisted trials most, in typical novices.
pub fn zpd_by_channel_ablation(
    reference: &ChannelReference,
    unassisted: &[TrialTicks],
) -> SkillChoice {
    let (_, alone) = evidence(reference, &[], unassisted);
    SkillChoice::from_scores(alone.unwrap_or_default())
}
