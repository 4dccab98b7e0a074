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

/// Nanoseconds on the machine's monotonic clock (`CLOCK_MONOTONIC`): one clock for every
/// process, so that a time taken in the sim can be compared with one taken in the viewer.
pub fn monotonic_ns() -> u64 {
    nix::time::clock_gettime(nix::time::ClockId::CLOCK_MONOTONIC)
        .map(|t| t.tv_sec() as u64 * 1_000_000_000 + t.tv_nsec() as u64)
        .unwrap_or(0)
}

/// CPU time this process has used so far, user and system (s).
pub fn cpu_seconds() -> f64 {
    use nix::sys::resource::{UsageWho, getrusage};
    getrusage(UsageWho::RUSAGE_SELF).map_or(0.0, |u| {
        let t = |tv: nix::sys::time::TimeVal| tv.tv_sec() as f64 + tv.tv_usec() as f64 * 1e-6;
        t(u.user_time()) + t(u.system_time())
    })
}

/// One tick's time on the monotonic clock: `[tick, ns]`.
pub type TickTime = [u64; 2];

/// Per tick in both, the time from `from` to `to` (ns): ticks in one only are left out.
pub fn tick_lags(from: &[TickTime], to: &[TickTime]) -> Vec<u64> {
    let at: std::collections::HashMap<u64, u64> = from.iter().map(|&[t, ns]| (t, ns)).collect();
    to.iter()
        .filter_map(|&[t, ns]| at.get(&t).map(|&sent| ns.saturating_sub(sent)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clocks_move_and_lags_pair_ticks() {
        let a = monotonic_ns();
        let mut x = 0u64;
        for i in 0..2_000_000u64 {
            x = x.wrapping_add(i * i);
        }
        std::hint::black_box(x);
        assert!(monotonic_ns() > a);
        assert!(cpu_seconds() > 0.0);
        let lags = tick_lags(
            &[[1, 100], [2, 200], [3, 300]],
            &[[2, 250], [3, 390], [4, 1]],
        );
        assert_eq!(lags, vec![50, 90]);
    }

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
