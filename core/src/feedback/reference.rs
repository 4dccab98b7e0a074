//! The expert as the coach keeps it in mind: speed, lateral offset and commands at every
//! station of the lap, from one recorded expert lap, on a regular station grid so a lookup is
//! one index.

use crate::runner::Trajectory;

/// Grid spacing (m).
pub const SPACING: f64 = 2.0;

/// What the expert does at a station.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExpertAt {
    pub speed: f64,
    pub d: f64,
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ExpertReference {
    length: f64,
    grid: Vec<ExpertAt>,
}

impl ExpertReference {
    /// From one expert lap (its applied commands) on a track `length` m long. Each grid cell
    /// averages the lap's samples in it; a cell no sample fell in takes its nearest filled
    /// neighbour along the lap.
    pub fn from_lap(lap: &Trajectory, length: f64) -> Self {
        assert!(length > 0.0, "a track with a length");
        let cells = (length / SPACING).ceil().max(1.0) as usize;
        let mut sum = vec![ExpertAt::default(); cells];
        let mut count = vec![0usize; cells];
        for i in 0..lap.len() {
            let k = Self::cell_of(lap.s[i], length, cells);
            let c = &mut sum[k];
            c.speed += lap.speed[i];
            c.d += lap.d[i];
            c.steer += lap.applied.steer[i];
            c.throttle += lap.applied.throttle[i];
            c.brake += lap.applied.brake[i];
            count[k] += 1;
        }
        let filled: Vec<usize> = (0..cells).filter(|&k| count[k] > 0).collect();
        assert!(!filled.is_empty(), "an expert lap with samples");
        let mut grid = vec![ExpertAt::default(); cells];
        for k in 0..cells {
            let src = if count[k] > 0 {
                k
            } else {
                *filled
                    .iter()
                    .min_by_key(|&&f| {
                        let d = f.abs_diff(k);
                        d.min(cells - d)
                    })
                    .expect("at least one filled cell")
            };
            let n = count[src] as f64;
            let c = sum[src];
            grid[k] = ExpertAt {
                speed: c.speed / n,
                d: c.d / n,
                steer: c.steer / n,
                throttle: c.throttle / n,
                brake: c.brake / n,
            };
        }
        Self { length, grid }
    }

    fn cell_of(s: f64, length: f64, cells: usize) -> usize {
        let w = s.rem_euclid(length);
        ((w / SPACING) as usize).min(cells - 1)
    }

    /// The expert at station `s` (wrapped onto the lap).
    pub fn at(&self, s: f64) -> ExpertAt {
        self.grid[Self::cell_of(s, self.length, self.grid.len())]
    }

    pub fn length(&self) -> f64 {
        self.length
    }
}
