//! The expert's time at every fraction of the lap, for the live time delta (what sim-racing
//! tools show beside the lap timer): at lap fraction p a driver `t` seconds into the run is
//! `t - T(p)` behind the expert, where `T(p)` is when the expert's lap first covered p. Both
//! start from rest at the start line, so a standing start costs the driver nothing extra.

use crate::runner::Trajectory;

/// The expert's lap as (lap fraction covered, seconds) where the fraction grows.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpertSplits {
    progress: Vec<f64>,
    time: Vec<f64>,
}

impl ExpertSplits {
    /// From one expert lap (its `progress` and `time` columns), up to the tick it completed.
    pub fn from_lap(lap: &Trajectory) -> Self {
        let (mut progress, mut time) = (vec![0.0], vec![0.0]);
        for i in 0..lap.len() {
            let p = if lap.lap_completed[i] {
                1.0
            } else {
                lap.progress[i]
            };
            if p > *progress.last().expect("starts with 0") {
                progress.push(p);
                time.push(lap.time[i]);
            }
            if lap.lap_completed[i] {
                break;
            }
        }
        Self { progress, time }
    }

    /// When the expert had covered `progress` of the lap (linear between ticks), `None` past
    /// what its lap covered.
    pub fn time_at(&self, progress: f64) -> Option<f64> {
        let last = *self.progress.last()?;
        if !(0.0..=last).contains(&progress) {
            return None;
        }
        let k = self.progress.partition_point(|&p| p < progress);
        if k == 0 {
            return Some(self.time[0]);
        }
        let (p0, p1) = (self.progress[k - 1], self.progress[k]);
        let (t0, t1) = (self.time[k - 1], self.time[k]);
        Some(t0 + (t1 - t0) * (progress - p0) / (p1 - p0))
    }

    /// Seconds behind the expert (negative: ahead) of a driver `time` s into the run with
    /// `progress` of the lap covered.
    pub fn delta(&self, progress: f64, time: f64) -> Option<f64> {
        Some(time - self.time_at(progress)?)
    }

    /// The expert's lap time, when its lap was complete.
    pub fn lap_time(&self) -> Option<f64> {
        (*self.progress.last()? >= 1.0).then(|| *self.time.last().expect("as long as progress"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lap at constant speed: `ticks` ticks of `dt`, completing at the last.
    fn lap(ticks: usize, dt: f64) -> Trajectory {
        let mut t = Trajectory::default();
        for i in 0..ticks {
            t.tick.push(i as u64);
            t.time.push(i as f64 * dt);
            t.progress.push(i as f64 / (ticks - 1) as f64);
            t.lap_completed.push(i == ticks - 1);
        }
        t
    }

    #[test]
    fn the_expert_is_level_with_itself_and_a_slower_driver_falls_behind_in_proportion() {
        let splits = ExpertSplits::from_lap(&lap(101, 1.0));
        assert_eq!(splits.lap_time(), Some(100.0));
        for k in 0..=100 {
            let p = k as f64 / 100.0;
            assert!(splits.delta(p, k as f64).unwrap().abs() < 1e-9, "{p}");
            // 10 % slower everywhere: 10 % of the expert's time behind.
            let behind = splits.delta(p, 1.1 * k as f64).unwrap();
            assert!((behind - 0.1 * k as f64).abs() < 1e-9, "{p}: {behind}");
        }
        // Between ticks: linear.
        assert!((splits.time_at(0.005).unwrap() - 0.5).abs() < 1e-9);
        assert_eq!(splits.time_at(1.2), None);
        assert_eq!(splits.time_at(-0.1), None);
    }

    #[test]
    fn a_real_expert_lap_gives_its_lap_time_and_grows_monotonically() {
        let track = crate::track::Track::default_circuit();
        let car = crate::vehicle::VehicleParams::default();
        let plan = std::sync::Arc::new(super::super::RacePlan::compute(&track, &car));
        let lap = &super::super::demonstrations::record(&track, &car, plan, 1, 1)[0];
        let splits = ExpertSplits::from_lap(&lap.trajectory);
        let t = splits.lap_time().expect("the expert completes its lap");
        assert!((90.0..110.0).contains(&t), "{t}");
        let mut last = 0.0;
        for k in 0..=100 {
            let now = splits.time_at(k as f64 / 100.0).unwrap();
            assert!(now >= last);
            last = now;
        }
    }
}
