//! Expert laps as CompILE's state+action sequences: each lap resampled at a fixed rate (the
//! paper: 1 sample per second), its state (speed, lateral offset, track curvature, yaw rate)
//! and action (steer, throttle, brake) z-scored with the training laps' mean and deviation,
//! then an end-marker step (features 0, end flag 1), which the last segment ends at and which
//! is not reconstructed. With feedback, each step's label psi(s) is the cluster of the
//! feedback given nearest to its position.

use serde::{Deserialize, Serialize};
use zcoach_core::feedback::labels::FeedbackMap;
use zcoach_core::geom::Vec2;

use crate::model::{Batch, Inputs, Targets};

/// The state features, in order.
pub const STATE: [&str; 4] = ["speed", "d", "curvature", "yaw_rate"];
/// The action features, in order.
pub const ACTIONS: [&str; 3] = ["steer", "throttle", "brake"];
/// Features per step: state, actions, and the end flag.
pub const INPUT_WIDTH: usize = STATE.len() + ACTIONS.len() + 1;

/// One expert lap at the recording's tick rate.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Lap {
    /// Where it comes from (the recording's file name).
    pub source: String,
    pub trial: u32,
    pub lap_time: f64,
    /// Seconds per tick.
    pub period: f64,
    /// The recording's tick of each sample (errors name it); empty: counted from 0.
    pub ticks: Vec<u64>,
    pub s: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub speed: Vec<f64>,
    pub d: Vec<f64>,
    pub curvature: Vec<f64>,
    pub yaw_rate: Vec<f64>,
    pub steer: Vec<f64>,
    pub throttle: Vec<f64>,
    pub brake: Vec<f64>,
}

impl Lap {
    fn columns(&self) -> [(&'static str, &Vec<f64>); 10] {
        [
            ("s", &self.s),
            ("x", &self.x),
            ("y", &self.y),
            ("speed", &self.speed),
            ("d", &self.d),
            ("curvature", &self.curvature),
            ("yaw_rate", &self.yaw_rate),
            ("steer", &self.steer),
            ("throttle", &self.throttle),
            ("brake", &self.brake),
        ]
    }

    pub fn len(&self) -> usize {
        self.s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// Checks the columns: equal lengths, finite values; the message names the lap, the
    /// column and the tick.
    pub fn check(&self) -> Result<(), String> {
        let name = format!("{} trial {}", self.source, self.trial);
        let n = self.len();
        if n < 2 {
            return Err(format!("{name}: a lap of {n} ticks"));
        }
        if !(self.period > 0.0 && self.period.is_finite()) {
            return Err(format!("{name}: tick period {}", self.period));
        }
        if !self.ticks.is_empty() && self.ticks.len() != n {
            return Err(format!(
                "{name}: {} ticks for {n} samples",
                self.ticks.len()
            ));
        }
        for (col, v) in self.columns() {
            if v.len() != n {
                return Err(format!(
                    "{name}: {col} has {} values for {n} ticks",
                    v.len()
                ));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                let tick = self.ticks.get(i).copied().unwrap_or(i as u64);
                return Err(format!(
                    "{name}: {col} is not finite at tick {tick} ({})",
                    v[i]
                ));
            }
        }
        Ok(())
    }

    /// The ticks kept at `rate_hz`: every `round(1 / (rate * period))`-th from the first.
    pub fn resampled(&self, rate_hz: f64) -> Vec<usize> {
        let every = (1.0 / (rate_hz * self.period)).round().max(1.0) as usize;
        (0..self.len()).step_by(every).collect()
    }

    /// The raw features (state then actions) of tick `i`.
    fn features(&self, i: usize) -> [f64; 7] {
        [
            self.speed[i],
            self.d[i],
            self.curvature[i],
            self.yaw_rate[i],
            self.steer[i],
            self.throttle[i],
            self.brake[i],
        ]
    }
}

/// The z-scoring of the features, kept with the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Normalisation {
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
}

/// The laps resampled, ready for training and read-out.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    pub laps: Vec<Lap>,
    pub rate_hz: f64,
    /// Per lap, the ticks kept.
    pub kept: Vec<Vec<usize>>,
    pub normalisation: Normalisation,
    pub batch: Batch<f32>,
}

impl Dataset {
    /// Builds the dataset; with `feedback`, the language labels. The laps must have passed
    /// [`Lap::check`].
    pub fn new(
        laps: Vec<Lap>,
        rate_hz: f64,
        feedback: Option<&FeedbackMap>,
    ) -> Result<Self, String> {
        if laps.is_empty() {
            return Err("no expert laps".into());
        }
        if !(rate_hz > 0.0 && rate_hz.is_finite()) {
            return Err(format!("resampling rate {rate_hz} Hz"));
        }
        for l in &laps {
            l.check()?;
        }
        let kept: Vec<Vec<usize>> = laps.iter().map(|l| l.resampled(rate_hz)).collect();
        if let Some((l, k)) = laps.iter().zip(&kept).find(|(_, k)| k.len() < 2) {
            return Err(format!(
                "{} trial {}: only {} samples at {rate_hz} Hz",
                l.source,
                l.trial,
                k.len()
            ));
        }
        let width = STATE.len() + ACTIONS.len();
        let mut sum = vec![0.0; width];
        let mut sum2 = vec![0.0; width];
        let mut n = 0.0;
        for (lap, k) in laps.iter().zip(&kept) {
            for &i in k {
                for (j, v) in lap.features(i).iter().enumerate() {
                    sum[j] += v;
                    sum2[j] += v * v;
                }
                n += 1.0;
            }
        }
        let mean: Vec<f64> = sum.iter().map(|s| s / n).collect();
        let std: Vec<f64> = sum2
            .iter()
            .zip(&mean)
            .map(|(s2, m)| (s2 / n - m * m).max(0.0).sqrt().max(1e-6))
            .collect();
        let normalisation = Normalisation { mean, std };
        let batch = build_batch(&laps, &kept, &normalisation, feedback);
        Ok(Dataset {
            laps,
            rate_hz,
            kept,
            normalisation,
            batch,
        })
    }
}

fn build_batch(
    laps: &[Lap],
    kept: &[Vec<usize>],
    norm: &Normalisation,
    feedback: Option<&FeedbackMap>,
) -> Batch<f32> {
    let rows = laps.len();
    let steps = kept.iter().map(Vec::len).max().unwrap_or(0) + 1;
    let (ns, na) = (STATE.len(), ACTIONS.len());
    let mut inputs = vec![0f32; rows * steps * INPUT_WIDTH];
    let mut actions = vec![0f32; rows * steps * na];
    let mut states = vec![0f32; rows * steps * ns];
    let mut labels = vec![0u32; rows * steps];
    let mut lengths = Vec::with_capacity(rows);
    for (r, (lap, k)) in laps.iter().zip(kept).enumerate() {
        for (t, &i) in k.iter().enumerate() {
            let z: Vec<f32> = lap
                .features(i)
                .iter()
                .enumerate()
                .map(|(j, v)| ((v - norm.mean[j]) / norm.std[j]) as f32)
                .collect();
            let at = r * steps + t;
            inputs[at * INPUT_WIDTH..at * INPUT_WIDTH + ns + na].copy_from_slice(&z);
            states[at * ns..(at + 1) * ns].copy_from_slice(&z[..ns]);
            actions[at * na..(at + 1) * na].copy_from_slice(&z[ns..]);
            if let Some(f) = feedback {
                labels[at] = f.label(Vec2::new(lap.x[i], lap.y[i]));
            }
        }
        // The end marker.
        let end = r * steps + k.len();
        inputs[end * INPUT_WIDTH + ns + na] = 1.0;
        lengths.push(k.len() + 1);
    }
    Batch {
        rows,
        steps,
        lengths,
        inputs: Inputs::Features(inputs),
        targets: Targets::Continuous { actions, states },
        labels: feedback.map(|_| labels),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lap of `n` ticks at 20 Hz whose features ramp.
    pub(crate) fn lap(n: usize) -> Lap {
        let f = |k: f64| (0..n).map(|i| k * i as f64).collect::<Vec<_>>();
        Lap {
            source: "test.mcap".into(),
            trial: 3,
            lap_time: n as f64 * 0.05,
            ticks: (1000..1000 + n as u64).collect(),
            period: 0.05,
            s: f(1.0),
            x: f(1.0),
            y: f(0.0),
            speed: f(0.2),
            d: f(0.01),
            curvature: f(1e-4),
            yaw_rate: f(1e-3),
            steer: f(1e-3),
            throttle: (0..n).map(|i| (i % 7) as f64 / 7.0).collect(),
            brake: (0..n).map(|i| (i % 5 == 0) as u8 as f64).collect(),
        }
    }

    #[test]
    fn laps_become_z_scored_sequences_with_an_end_marker_and_labels() {
        let laps = vec![lap(200), lap(180)];
        let feedback =
            FeedbackMap::new(vec![(Vec2::new(0.0, 0.0), 1), (Vec2::new(150.0, 0.0), 2)]).unwrap();
        let d = Dataset::new(laps, 1.0, Some(&feedback)).unwrap();
        // 1 Hz at 20 Hz ticks: every 20th tick.
        assert_eq!(d.kept[0], (0..200).step_by(20).collect::<Vec<_>>());
        assert_eq!(d.batch.lengths, vec![11, 10]);
        assert_eq!(d.batch.steps, 11);
        let Inputs::Features(f) = &d.batch.inputs else {
            panic!("features")
        };
        // The end marker's flag, and nothing else on it.
        let end = &f[10 * INPUT_WIDTH..11 * INPUT_WIDTH];
        assert_eq!(end[INPUT_WIDTH - 1], 1.0);
        assert!(end[..INPUT_WIDTH - 1].iter().all(|v| *v == 0.0));
        // z-scored: the speed column has mean 0 over the kept steps.
        let speed: f64 = (0..2)
            .flat_map(|r| (0..d.kept[r].len()).map(move |t| (r, t)))
            .map(|(r, t)| f[(r * 11 + t) * INPUT_WIDTH] as f64)
            .sum();
        assert!(speed.abs() < 1e-4, "{speed}");
        // Labels: the nearest feedback by position (x = tick index).
        let labels = d.batch.labels.as_ref().unwrap();
        assert_eq!(labels[0], 1);
        assert_eq!(labels[9], 2); // tick 180, nearer x = 150
    }

    #[test]
    fn bad_laps_are_named_with_the_column_and_tick() {
        let mut l = lap(100);
        l.brake[42] = f64::NAN;
        let e = Dataset::new(vec![lap(100), l], 1.0, None).unwrap_err();
        assert!(
            e.contains("test.mcap trial 3: brake is not finite at tick 1042"),
            "{e}"
        );
        let mut short = lap(100);
        short.steer.pop();
        assert!(short.check().unwrap_err().contains("steer has 99 values"));
        assert!(
            Dataset::new(vec![], 1.0, None)
                .unwrap_err()
                .contains("no expert laps")
        );
        assert!(
            Dataset::new(vec![lap(15)], 1.0, None)
                .unwrap_err()
                .contains("only 1 samples at 1 Hz")
        );
    }
}
