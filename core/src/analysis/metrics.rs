//! The per-trial and per-stage metrics of the paper's Table II (NOTES.md section 5).
//!
//! Choices, where the paper is silent:
//! - Trajectories are compared after resampling uniformly in time (linear interpolation of
//!   x, y) at `resample_period` seconds; the paper used one sample per second, the default.
//! - Expert distance: the mean over the expert demonstrations of the normalised symmetric2 DTW
//!   distance (m) between the resampled trial and the resampled demonstration, cut to the
//!   fraction of its length the trial covered (its progress), so an unfinished lap is
//!   compared with the same stretch of the expert's lap.
//! - Jerk: the mean magnitude (m/s^3) of the time derivative of the body-frame acceleration
//!   vector (ax, ay) the sim reports, by central differences at the tick rate (one-sided at
//!   the ends).
//! - Consistency of a stage: the mean normalised DTW over all pairs of its trials (0 with fewer
//!   than two trials).

use super::dtw::dtw;
use crate::geom::Vec2;

/// What a trial's recording gives the metrics.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrialSamples {
    /// Seconds since the trial started, one per tick.
    pub time: Vec<f64>,
    pub position: Vec<Vec2>,
    /// Body-frame acceleration (m/s^2).
    pub accel: Vec<Vec2>,
    /// Lap fraction covered at the last tick.
    pub progress: f64,
    pub lap_time: Option<f64>,
    pub lane_invasions: u32,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrialMetrics {
    /// A full lap inside the time limit.
    pub success: bool,
    pub progress: f64,
    pub lap_time: Option<f64>,
    /// Metres (normalised DTW), `None` without demonstrations.
    pub expert_distance: Option<f64>,
    /// m/s^3.
    pub jerk: f64,
    pub lane_invasions: u32,
}

/// Positions resampled every `period` seconds from the first sample to the last.
pub fn resample(time: &[f64], position: &[Vec2], period: f64) -> Vec<Vec2> {
    if time.is_empty() || period <= 0.0 {
        return Vec::new();
    }
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let mut out = Vec::new();
    let mut j = 0;
    let mut t = t0;
    while t <= t1 + 1e-9 {
        while j + 1 < time.len() && time[j + 1] < t {
            j += 1;
        }
        let p = if j + 1 < time.len() && time[j + 1] > time[j] {
            let f = ((t - time[j]) / (time[j + 1] - time[j])).clamp(0.0, 1.0);
            position[j] + (position[j + 1] - position[j]) * f
        } else {
            position[j]
        };
        out.push(p);
        t += period;
    }
    out
}

/// Mean |d a / dt| by central differences.
pub fn mean_jerk(time: &[f64], accel: &[Vec2]) -> f64 {
    let n = time.len().min(accel.len());
    if n < 2 {
        return 0.0;
    }
    let d = |i: usize, j: usize| (accel[j] - accel[i]).norm() / (time[j] - time[i]).max(1e-12);
    let total: f64 = (0..n)
        .map(|i| match i {
            0 => d(0, 1),
            i if i == n - 1 => d(n - 2, n - 1),
            i => d(i - 1, i + 1),
        })
        .sum();
    total / n as f64
}

/// The first `fraction` of a polyline by length (at least its first point).
fn leading_fraction(points: &[Vec2], fraction: f64) -> &[Vec2] {
    let total: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let want = total * fraction.clamp(0.0, 1.0);
    let mut along = 0.0;
    for (i, w) in points.windows(2).enumerate() {
        along += (w[1] - w[0]).norm();
        if along > want {
            return &points[..=i + 1];
        }
    }
    points
}

/// A trial's metrics; `expert` are the demonstrations already resampled at `period`.
pub fn trial_metrics(s: &TrialSamples, expert: &[Vec<Vec2>], period: f64) -> TrialMetrics {
    let path = resample(&s.time, &s.position, period);
    let covered = if s.lap_time.is_some() {
        1.0
    } else {
        s.progress
    };
    let distances: Vec<f64> = expert
        .iter()
        .filter_map(|e| dtw(&path, leading_fraction(e, covered), None).map(|r| r.normalized))
        .collect();
    TrialMetrics {
        success: s.lap_time.is_some(),
        progress: s.progress,
        lap_time: s.lap_time,
        expert_distance: (!distances.is_empty())
            .then(|| distances.iter().sum::<f64>() / distances.len() as f64),
        jerk: mean_jerk(&s.time, &s.accel),
        lane_invasions: s.lane_invasions,
    }
}

/// Mean pairwise normalised DTW between the (resampled) trials of a stage; `None` without a
/// pair to compare (a stage of one trial has no consistency, not a perfect one).
pub fn consistency(trials: &[Vec<Vec2>]) -> Option<f64> {
    let mut sum = 0.0;
    let mut pairs = 0;
    for i in 0..trials.len() {
        for j in i + 1..trials.len() {
            if let Some(r) = dtw(&trials[i], &trials[j], None) {
                sum += r.normalized;
                pairs += 1;
            }
        }
    }
    (pairs > 0).then(|| sum / pairs as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_interpolates_in_time() {
        let t = [0.0, 0.5, 1.0, 2.0];
        let p = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 4.0),
        ];
        let r = resample(&t, &p, 0.25);
        assert_eq!(r.len(), 9);
        assert_eq!(r[1], Vec2::new(0.5, 0.0));
        assert_eq!(r[6], Vec2::new(2.0, 2.0));
        assert_eq!(r[8], Vec2::new(2.0, 4.0));
    }

    #[test]
    fn jerk_of_a_linear_ramp_and_metrics_of_a_trial() {
        // a = (3 t, 0): jerk 3 everywhere.
        let t: Vec<f64> = (0..21).map(|i| i as f64 * 0.05).collect();
        let a: Vec<Vec2> = t.iter().map(|t| Vec2::new(3.0 * t, 0.0)).collect();
        assert!((mean_jerk(&t, &a) - 3.0).abs() < 1e-9);
        let s = TrialSamples {
            time: t.clone(),
            position: t.iter().map(|t| Vec2::new(10.0 * t, 0.0)).collect(),
            accel: a,
            progress: 1.0,
            lap_time: None,
            lane_invasions: 2,
        };
        let on_line = resample(&s.time, &s.position, 0.25);
        let off = on_line.iter().map(|p| p + Vec2::new(0.0, 2.0)).collect();
        let m = trial_metrics(&s, &[on_line.clone(), off], 0.25);
        assert!(!m.success);
        // Mean of 0 (on the line) and 2 m * (1 + 2*4)/(5 + 5): the diagonal under symmetric2.
        assert!((m.expert_distance.unwrap() - (0.0 + 2.0 * 9.0 / 10.0) / 2.0).abs() < 1e-9);
        assert_eq!(m.lane_invasions, 2);
        assert_eq!(consistency(&[on_line.clone(), on_line.clone()]), Some(0.0));
        assert_eq!(
            consistency(&[on_line]),
            None,
            "one trial: nothing to compare"
        );
        assert_eq!(consistency(&[]), None);
    }
}

#[cfg(test)]
mod fraction_tests {
    use super::*;

    #[test]
    fn an_unfinished_trial_is_compared_with_the_same_stretch_of_the_expert() {
        let line: Vec<Vec2> = (0..=100).map(|i| Vec2::new(i as f64, 0.0)).collect();
        assert_eq!(leading_fraction(&line, 0.25).len(), 27);
        assert_eq!(leading_fraction(&line, 1.0).len(), 101);
        // A trial that drove the first quarter exactly on the expert's line is 0 m away.
        let t: Vec<f64> = (0..=25).map(|i| i as f64).collect();
        let s = TrialSamples {
            time: t.clone(),
            position: t.iter().map(|x| Vec2::new(*x, 0.0)).collect(),
            accel: vec![Vec2::zeros(); t.len()],
            progress: 0.25,
            lap_time: None,
            lane_invasions: 0,
        };
        let m = trial_metrics(&s, &[line], 1.0);
        assert!(m.expert_distance.unwrap() < 0.05, "{:?}", m.expert_distance);
    }
}
