//! A lap against the expert's, corner by corner, at the same stations: what a coach reads off a
//! telemetry overlay. Every number is measured the same way on both laps, so the expert's own
//! lap against itself gives zero everywhere.

use super::finder::{Corner, CornerMap, FinderParams, braking_point};
use super::trace::{LapTrace, first_reaching};
use serde::Serialize;

/// Time lost (s) below which a corner is not among the worst: noise of the lap, not a fault.
pub const WORTH_SAYING: f64 = 0.05;

/// Throttle (0..1) that counts as picking it up after the apex.
pub const PICKUP_LEVEL: f64 = 0.2;

/// How one lap drove one corner (stations in lap distance, m; speeds m/s; times s).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CornerDrive {
    /// Where the last braking before the apex began (`None`: no braking).
    pub braking_point: Option<f64>,
    pub peak_brake: f64,
    /// Speed at the turn-in.
    pub entry_speed: f64,
    /// Slowest in the bend, and where.
    pub min_speed: f64,
    pub min_speed_at: f64,
    /// Throttle picked up after the slowest point (`None`: not before the corner's end).
    pub pickup: Option<f64>,
    /// From the pick-up to full throttle (`None`: not before the next corner).
    pub to_full_throttle: Option<f64>,
    /// Speed at the corner's end.
    pub exit_speed: f64,
    /// Lateral offset (m, positive left) at the turn-in, the expert's apex and the exit.
    pub offsets: [f64; 3],
    /// Seconds from the corner's start to its end.
    pub time: f64,
}

impl CornerDrive {
    /// `None` when the lap did not reach the corner's end.
    pub fn measure(
        lap: &LapTrace,
        corners: &CornerMap,
        k: usize,
        p: &FinderParams,
    ) -> Option<Self> {
        let c = &corners.corners[k];
        if lap.covered() < c.end {
            return None;
        }
        let look_from = look_back_from(corners, k, p);
        let bend = lap.window(c.turn_in, c.exit);
        let slowest = bend.iter().min_by(|a, b| a.speed.total_cmp(&b.speed))?;
        let approach = lap.window(look_from, c.exit);
        let next_turn_in = corners
            .corners
            .get(k + 1)
            .map_or(corners.lap_length, |n| n.turn_in)
            .min(lap.covered());
        let after = lap.window(slowest.dist, next_turn_in);
        let pickup = first_reaching(&after, slowest.dist, PICKUP_LEVEL, |s| s.throttle)
            .filter(|&x| x <= c.end);
        let to_full_throttle = pickup.and_then(|from| {
            let full = first_reaching(&after, from, p.full_throttle, |s| s.throttle)?;
            Some(lap.time_at(full)? - lap.time_at(from)?)
        });
        let at = |x: f64| lap.at(x).expect("within what the lap covered");
        Some(Self {
            braking_point: braking_point(lap, look_from, c.apex.max(slowest.dist), p),
            peak_brake: approach.iter().map(|s| s.brake).fold(0.0, f64::max),
            entry_speed: at(c.turn_in).speed,
            min_speed: slowest.speed,
            min_speed_at: slowest.dist,
            pickup,
            to_full_throttle,
            exit_speed: at(c.end).speed,
            offsets: [at(c.turn_in).offset, at(c.apex).offset, at(c.exit).offset],
            time: at(c.end).time - at(c.start).time,
        })
    }
}

/// Braking is looked for from the previous corner's exit, and no further back than the
/// finder's lookback before the turn-in.
fn look_back_from(corners: &CornerMap, k: usize, p: &FinderParams) -> f64 {
    let c = &corners.corners[k];
    let prev_exit = if k > 0 {
        corners.corners[k - 1].exit
    } else {
        0.0
    };
    prev_exit.max(c.turn_in - p.brake_lookback).min(c.start)
}

/// One corner of a lap against the expert's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CornerComparison {
    pub corner: Corner,
    pub driver: CornerDrive,
    pub expert: CornerDrive,
}

impl CornerComparison {
    /// Seconds lost over the corner (negative: gained): the running delta's change.
    pub fn time_lost(&self) -> f64 {
        self.driver.time - self.expert.time
    }

    /// Braking point against the expert's (m; negative: earlier). `None` where either does not
    /// brake.
    pub fn braking_vs_expert(&self) -> Option<f64> {
        Some(self.driver.braking_point? - self.expert.braking_point?)
    }

    /// Throttle pick-up against the expert's (m; positive: later).
    pub fn pickup_vs_expert(&self) -> Option<f64> {
        Some(self.driver.pickup? - self.expert.pickup?)
    }

    /// Lateral offset from the expert's line at the turn-in, apex and exit (m), positive to
    /// the outside of the corner (wide).
    pub fn line_vs_expert(&self) -> [f64; 3] {
        let outside = match self.corner.turn {
            super::Turn::Left => -1.0,
            super::Turn::Right => 1.0,
        };
        std::array::from_fn(|i| outside * (self.driver.offsets[i] - self.expert.offsets[i]))
    }
}

/// A stretch of the lap against the expert.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SectionDelta {
    pub name: String,
    pub from: f64,
    pub to: f64,
    pub corner: Option<usize>,
    /// Seconds lost over the stretch (negative: gained).
    pub time_lost: f64,
}

/// A lap (or what was driven of it) against the expert's, corner by corner.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LapComparison {
    /// Every stretch the lap covered to its end.
    pub sections: Vec<SectionDelta>,
    /// Every corner the lap drove to its end.
    pub corners: Vec<CornerComparison>,
    /// Lap time minus the expert's, when the lap was finished.
    pub lap_delta: Option<f64>,
    /// Lap distance covered (m).
    pub covered: f64,
}

impl LapComparison {
    pub fn of(lap: &LapTrace, expert: &LapTrace, corners: &CornerMap, p: &FinderParams) -> Self {
        let delta = |x: f64| Some(lap.time_at(x)? - expert.time_at(x)?);
        let sections = corners
            .sections()
            .into_iter()
            .filter_map(|s| {
                let time_lost = delta(s.to)? - delta(s.from)?;
                Some(SectionDelta {
                    name: s.name,
                    from: s.from,
                    to: s.to,
                    corner: s.corner,
                    time_lost,
                })
            })
            .collect();
        let compared = (0..corners.corners.len())
            .filter_map(|k| {
                Some(CornerComparison {
                    corner: corners.corners[k].clone(),
                    driver: CornerDrive::measure(lap, corners, k, p)?,
                    expert: CornerDrive::measure(expert, corners, k, p)?,
                })
            })
            .collect();
        Self {
            sections,
            corners: compared,
            lap_delta: lap.lap_time().zip(expert.lap_time()).map(|(a, b)| a - b),
            covered: lap.covered(),
        }
    }

    /// The sections' time deltas summed: on a finished lap, the lap delta.
    pub fn sum_of_sections(&self) -> f64 {
        self.sections.iter().map(|s| s.time_lost).sum()
    }

    /// The corners where most time was lost, the worst first (only those that lost time).
    pub fn worst(&self, n: usize) -> Vec<&CornerComparison> {
        let mut lost: Vec<&CornerComparison> = self
            .corners
            .iter()
            .filter(|c| c.time_lost() > WORTH_SAYING)
            .collect();
        lost.sort_by(|a, b| b.time_lost().total_cmp(&a.time_lost()));
        lost.truncate(n);
        lost
    }
}
