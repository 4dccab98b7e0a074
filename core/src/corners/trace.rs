//! A lap by distance: what telemetry tools overlay. Every sample is placed at the lap distance
//! the car had covered (the lap's progress times the lap length, which only grows: a spin does
//! not undo it), so two laps are compared at the same place on the track, not at the same time.
//! The time at a distance is when the car *first* covered it, as the live delta measures it.

use crate::runner::Trajectory;

/// One moment of a lap, at the distance covered by then.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LapSample {
    /// Lap distance covered (m), from the start line.
    pub dist: f64,
    /// Seconds since the run started.
    pub time: f64,
    /// m/s.
    pub speed: f64,
    /// The applied commands: throttle and brake in 0..1, steer in -1..1.
    pub throttle: f64,
    pub brake: f64,
    pub steer: f64,
    /// Lateral offset from the lane centre (m, positive left).
    pub offset: f64,
}

/// A lap (or the part of it driven), its samples in growing distance.
#[derive(Debug, Clone, PartialEq)]
pub struct LapTrace {
    samples: Vec<LapSample>,
    lap_length: f64,
    completed: bool,
}

impl LapTrace {
    /// From samples in driving order: only those that cover new distance are kept (the first
    /// arrival at a place); `completed` when the lap was finished (its last sample at the lap
    /// length).
    pub fn new(samples: impl IntoIterator<Item = LapSample>, lap_length: f64) -> Self {
        let mut kept: Vec<LapSample> = Vec::new();
        for s in samples {
            let grows = kept.last().is_none_or(|last| s.dist > last.dist);
            if grows && s.dist.is_finite() && s.time.is_finite() {
                kept.push(s);
            }
        }
        let completed = kept.last().is_some_and(|s| s.dist >= lap_length - 1e-9);
        Self {
            samples: kept,
            lap_length,
            completed,
        }
    }

    /// A headless trial's trajectory, up to the tick its lap completed.
    pub fn from_trajectory(t: &Trajectory, lap_length: f64) -> Self {
        let end = t
            .lap_completed
            .iter()
            .position(|&c| c)
            .map_or(t.len(), |i| i + 1);
        Self::new(
            (0..end).map(|i| LapSample {
                dist: t.progress[i] * lap_length,
                time: t.time[i],
                speed: t.speed[i],
                throttle: t.applied.throttle[i],
                brake: t.applied.brake[i],
                steer: t.applied.steer[i],
                offset: t.d[i],
            }),
            lap_length,
        )
    }

    pub fn samples(&self) -> &[LapSample] {
        &self.samples
    }

    pub fn lap_length(&self) -> f64 {
        self.lap_length
    }

    /// Whether the lap was finished.
    pub fn completed(&self) -> bool {
        self.completed
    }

    /// The distance covered (m).
    pub fn covered(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.dist)
    }

    /// The lap time, when finished.
    pub fn lap_time(&self) -> Option<f64> {
        self.completed
            .then(|| self.samples.last().map(|s| s.time))?
    }

    /// The lap at distance `x`, linear between samples; `None` outside what was covered.
    pub fn at(&self, x: f64) -> Option<LapSample> {
        let first = self.samples.first()?;
        if x < first.dist || x > self.covered() {
            return None;
        }
        let k = self.samples.partition_point(|s| s.dist < x);
        if k == 0 || self.samples[k].dist == x {
            return Some(self.samples[k]);
        }
        let (a, b) = (self.samples[k - 1], self.samples[k]);
        let u = (x - a.dist) / (b.dist - a.dist);
        let mix = |p: f64, q: f64| p + (q - p) * u;
        Some(LapSample {
            dist: x,
            time: mix(a.time, b.time),
            speed: mix(a.speed, b.speed),
            throttle: mix(a.throttle, b.throttle),
            brake: mix(a.brake, b.brake),
            steer: mix(a.steer, b.steer),
            offset: mix(a.offset, b.offset),
        })
    }

    /// When distance `x` was first covered.
    pub fn time_at(&self, x: f64) -> Option<f64> {
        self.at(x).map(|s| s.time)
    }

    /// The samples between two distances, with the interpolated ends.
    pub fn window(&self, from: f64, to: f64) -> Vec<LapSample> {
        let (Some(a), Some(b)) = (self.at(from), self.at(to.min(self.covered()))) else {
            return Vec::new();
        };
        let mut out = vec![a];
        out.extend(
            self.samples
                .iter()
                .filter(|s| s.dist > a.dist && s.dist < b.dist),
        );
        if b.dist > a.dist {
            out.push(b);
        }
        out
    }
}

/// Where a channel first reaches `level` going forward through `samples` (linear between
/// samples), from the first sample at or after `from`.
pub fn first_reaching(
    samples: &[LapSample],
    from: f64,
    level: f64,
    channel: impl Fn(&LapSample) -> f64,
) -> Option<f64> {
    let mut before: Option<&LapSample> = None;
    for s in samples.iter().filter(|s| s.dist >= from) {
        let v = channel(s);
        if v >= level {
            return Some(match before {
                Some(b) if channel(b) < level => {
                    let (p, q) = (channel(b), v);
                    b.dist + (s.dist - b.dist) * (level - p) / (q - p)
                }
                _ => s.dist,
            });
        }
        before = Some(s);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(dist: f64, time: f64) -> LapSample {
        LapSample {
            dist,
            time,
            speed: 10.0,
            ..LapSample::default()
        }
    }

    #[test]
    fn only_new_distance_is_kept_and_a_lap_is_read_between_samples() {
        let t = LapTrace::new(
            [
                sample(0.0, 0.0),
                sample(10.0, 1.0),
                sample(10.0, 1.5), // standing: not new distance
                sample(8.0, 2.0),  // backwards (cannot happen with progress, refused anyway)
                sample(30.0, 3.0),
            ],
            30.0,
        );
        assert_eq!(t.samples().len(), 3);
        assert!(t.completed());
        assert_eq!(t.lap_time(), Some(3.0));
        assert_eq!(t.time_at(20.0), Some(2.0));
        assert_eq!(t.time_at(31.0), None);
        let w = t.window(5.0, 25.0);
        assert_eq!(
            w.iter().map(|s| s.dist).collect::<Vec<_>>(),
            [5.0, 10.0, 25.0]
        );
        let unfinished = LapTrace::new([sample(0.0, 0.0), sample(10.0, 1.0)], 30.0);
        assert!(!unfinished.completed());
        assert_eq!(unfinished.lap_time(), None);
        assert_eq!(unfinished.covered(), 10.0);
    }

    #[test]
    fn a_channel_reaches_a_level_between_samples() {
        let s = |dist: f64, brake: f64| LapSample {
            dist,
            brake,
            ..LapSample::default()
        };
        let v = [s(0.0, 0.0), s(10.0, 0.0), s(20.0, 0.5), s(30.0, 1.0)];
        assert_eq!(first_reaching(&v, 0.0, 0.25, |s| s.brake), Some(15.0));
        assert_eq!(first_reaching(&v, 25.0, 0.25, |s| s.brake), Some(30.0));
        assert_eq!(first_reaching(&v, 0.0, 2.0, |s| s.brake), None);
    }
}
