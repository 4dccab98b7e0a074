//! Corners as a lap is driven: fed one sample per tick, it answers at the end of each corner
//! with that corner against the expert (the numbers `zcoach corners` gives afterwards, from the
//! same definitions), so that a live view can say "T4 +0.3 s" as lap-timing apps do and a
//! coach can speak about the corner just driven.

use super::compare::{CornerComparison, CornerDrive};
use super::finder::{CornerMap, FinderParams};
use super::trace::{LapSample, LapTrace};

/// The corners of one run so far.
#[derive(Debug, Clone)]
pub struct CornerWatch {
    corners: CornerMap,
    expert: LapTrace,
    params: FinderParams,
    /// The expert's drive of every corner, measured once.
    expert_drives: Vec<Option<CornerDrive>>,
    samples: Vec<LapSample>,
    /// The next corner whose end has not been reached.
    next: usize,
    done: Vec<CornerComparison>,
}

impl CornerWatch {
    pub fn new(corners: CornerMap, expert: LapTrace, params: FinderParams) -> Self {
        let expert_drives = (0..corners.corners.len())
            .map(|k| CornerDrive::measure(&expert, &corners, k, &params))
            .collect();
        Self {
            corners,
            expert,
            params,
            expert_drives,
            samples: Vec::new(),
            next: 0,
            done: Vec::new(),
        }
    }

    pub fn corners(&self) -> &CornerMap {
        &self.corners
    }

    pub fn expert(&self) -> &LapTrace {
        &self.expert
    }

    /// A new run from the start line (a trial, or a practice reset).
    pub fn restart(&mut self) {
        self.samples.clear();
        self.next = 0;
        self.done.clear();
    }

    /// The corners this run has finished, in driving order.
    pub fn done(&self) -> &[CornerComparison] {
        &self.done
    }

    /// One tick's sample; the corners whose end it reached, compared with the expert.
    pub fn push(&mut self, sample: LapSample) -> Vec<CornerComparison> {
        self.samples.push(sample);
        let covered = sample.dist;
        let mut finished = Vec::new();
        // The lap so far, made once per tick that ends a corner (at most a few per lap), not
        // per tick.
        let mut lap = None;
        while let Some(c) = self.corners.corners.get(self.next) {
            if covered < c.end {
                break;
            }
            let lap = lap.get_or_insert_with(|| {
                LapTrace::new(self.samples.iter().copied(), self.corners.lap_length)
            });
            let k = self.next;
            self.next += 1;
            let (Some(driver), Some(expert)) = (
                CornerDrive::measure(lap, &self.corners, k, &self.params),
                self.expert_drives[k].clone(),
            ) else {
                continue;
            };
            let cmp = CornerComparison {
                corner: c.clone(),
                driver,
                expert,
            };
            self.done.push(cmp.clone());
            finished.push(cmp);
        }
        finished
    }

    /// Seconds behind the expert at the current distance (the running delta).
    pub fn delta(&self) -> Option<f64> {
        let s = self.samples.last()?;
        Some(s.time - self.expert.time_at(s.dist)?)
    }
}
