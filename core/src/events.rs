//! Per-tick trial events: lap start/finish crossings with lap time, lap progress, lane
//! invasions (counted once per crossing of a lane edge) and distance driven off the track.

use serde::Serialize;

/// Half the car's width (m): a lane invasion is a wheel crossing the lane edge.
pub const CAR_HALF_WIDTH: f64 = 0.9;
/// The car must come back this far inside the lane before another invasion can count (m).
const INVASION_REARM: f64 = 0.2;

/// What happened at one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TickEvents {
    /// A lap was completed at this tick, in this many seconds.
    pub lap_completed: Option<f64>,
    /// A wheel crossed an edge of the driving lane at this tick.
    pub lane_invasion: bool,
    /// How far the car's centre is beyond the lane edge (m), 0 inside.
    pub off_track: f64,
    /// The car was put back on the track at this tick, after this many seconds off it
    /// (`recover_off_track`).
    pub recovered: Option<f64>,
}

/// Follows one car around the lap.
#[derive(Debug, Clone, PartialEq)]
pub struct LapTracker {
    lap_length: f64,
    last_s: f64,
    /// Distance covered along the track since the lap started (m); backwards counts negative.
    covered: f64,
    /// Furthest `covered` reached this lap.
    best_covered: f64,
    lap_start_time: f64,
    invading: bool,
    invasions: u32,
    laps: u32,
    off_track_distance: f64,
}

impl LapTracker {
    /// Starts a lap at station `s` (the start line) at time `time`.
    pub fn new(lap_length: f64, s: f64, time: f64) -> Self {
        Self {
            lap_length,
            last_s: s,
            covered: 0.0,
            best_covered: 0.0,
            lap_start_time: time,
            invading: false,
            invasions: 0,
            laps: 0,
            off_track_distance: 0.0,
        }
    }

    /// Feeds the car's track position at a tick; `moved` is the distance driven since the last.
    pub fn update(&mut self, time: f64, s: f64, d: f64, half_width: f64, moved: f64) -> TickEvents {
        let l = self.lap_length;
        let mut ds = (s - self.last_s).rem_euclid(l);
        if ds > l / 2.0 {
            ds -= l;
        }
        self.last_s = s;
        self.covered += ds;
        self.best_covered = self.best_covered.max(self.covered);
        let mut ev = TickEvents::default();
        if self.covered >= l {
            ev.lap_completed = Some(time - self.lap_start_time);
            self.laps += 1;
            self.covered -= l;
            self.best_covered = self.covered;
            self.lap_start_time = time;
        }
        let edge = half_width - CAR_HALF_WIDTH;
        if !self.invading && d.abs() > edge {
            self.invading = true;
            self.invasions += 1;
            ev.lane_invasion = true;
        } else if self.invading && d.abs() < edge - INVASION_REARM {
            self.invading = false;
        }
        ev.off_track = (d.abs() - half_width).max(0.0);
        if ev.off_track > 0.0 {
            self.off_track_distance += moved;
        }
        ev
    }

    /// Fraction of the current lap covered, in [0, 1] (best so far, so a spin does not undo it).
    pub fn progress(&self) -> f64 {
        (self.best_covered / self.lap_length).clamp(0.0, 1.0)
    }

    pub fn laps(&self) -> u32 {
        self.laps
    }

    pub fn invasions(&self) -> u32 {
        self.invasions
    }

    /// Distance driven with the car's centre outside the driving lane (m).
    pub fn off_track_distance(&self) -> f64 {
        self.off_track_distance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lap_completes_once_around_with_its_time() {
        let mut t = LapTracker::new(100.0, 0.0, 0.0);
        let mut laps = vec![];
        for k in 1..=250 {
            let s = (k as f64 * 1.0) % 100.0;
            if let Some(time) = t.update(k as f64 * 0.1, s, 0.0, 5.0, 1.0).lap_completed {
                laps.push(time);
            }
        }
        assert_eq!(laps.len(), 2);
        assert!((laps[0] - 10.0).abs() < 1e-9 && (laps[1] - 10.0).abs() < 1e-9);
        assert!((t.progress() - 0.5).abs() < 1e-9);
    }

    #[test]
    fn reversing_over_the_line_does_not_count_a_lap() {
        let mut t = LapTracker::new(100.0, 0.0, 0.0);
        for s in [99.0, 98.0, 99.5, 0.5, 1.0] {
            assert_eq!(t.update(1.0, s, 0.0, 5.0, 1.0).lap_completed, None);
        }
        assert_eq!(t.laps(), 0);
    }

    #[test]
    fn an_invasion_counts_once_per_crossing() {
        let mut t = LapTracker::new(1000.0, 0.0, 0.0);
        let ds = [0.0, 3.9, 4.2, 4.5, 4.2, 4.15, 3.5, 4.3, -4.3, -3.0, -4.4];
        let flags: Vec<bool> = ds
            .iter()
            .enumerate()
            .map(|(k, d)| t.update(0.0, k as f64, *d, 5.0, 1.0).lane_invasion)
            .collect();
        // Enter at 4.2; jitter near the edge does not re-count; back in at 3.5, out at 4.3;
        // straight across to -4.3 stays "out"; in at -3.0, out again at -4.4.
        assert_eq!(
            flags,
            [
                false, false, true, false, false, false, false, true, false, false, true
            ]
        );
        assert_eq!(t.invasions(), 3);
    }

    #[test]
    fn off_track_distance_accumulates_beyond_the_edge() {
        let mut t = LapTracker::new(1000.0, 0.0, 0.0);
        assert_eq!(t.update(0.0, 1.0, 5.5, 5.0, 2.0).off_track, 0.5);
        t.update(0.0, 2.0, 4.0, 5.0, 2.0);
        t.update(0.0, 3.0, -6.0, 5.0, 2.0);
        assert_eq!(t.off_track_distance(), 4.0);
    }
}
