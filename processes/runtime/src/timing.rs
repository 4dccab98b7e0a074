//! Wall-clock measurements of the process loop (latency per tick, trial wall time), kept
//! apart from core because they are about this machine, not the domain.

use serde::{Deserialize, Serialize};

/// The `q`-quantile (0..=1) of `samples` by nearest rank; `None` when empty.
pub fn percentile(samples: &mut [u64], q: f64) -> Option<u64> {
    if samples.is_empty() {
        return None;
    }
    samples.sort_unstable();
    let rank = (q.clamp(0.0, 1.0) * samples.len() as f64).ceil() as usize;
    Some(samples[rank.saturating_sub(1).min(samples.len() - 1)])
}

/// Latency summary in microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LatencySummary {
    pub samples: usize,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
}

impl LatencySummary {
    pub fn of(samples_ns: &mut [u64]) -> Option<Self> {
        let n = samples_ns.len();
        Some(Self {
            samples: n,
            p50_us: percentile(samples_ns, 0.50)? as f64 / 1e3,
            p99_us: percentile(samples_ns, 0.99)? as f64 / 1e3,
            max_us: *samples_ns.iter().max()? as f64 / 1e3,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let mut v: Vec<u64> = (1..=100).rev().collect();
        assert_eq!(percentile(&mut v, 0.5), Some(50));
        assert_eq!(percentile(&mut v, 0.99), Some(99));
        assert_eq!(percentile(&mut v, 1.0), Some(100));
        assert_eq!(percentile(&mut v, 0.0), Some(1));
        assert_eq!(percentile(&mut [], 0.5), None);
        let s = LatencySummary::of(&mut [1000, 3000, 2000]).unwrap();
        assert_eq!((s.samples, s.p50_us, s.max_us), (3, 2.0, 3.0));
    }
}
