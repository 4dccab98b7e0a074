//! What the expert knows about a track: its racing line and the speed it can carry along it.
//! Computed once per track and shared by the expert, the simulated students and the agent.

pub mod racing_line;
pub mod speed_profile;
pub mod splits;

use crate::track::{Path, Track};
use crate::vehicle::VehicleParams;
pub use racing_line::{RacingLine, RacingLineParams};
pub use speed_profile::{SpeedProfile, SpeedProfileParams};

/// The racing line and its speed profile.
#[derive(Debug, Clone, PartialEq)]
pub struct RacePlan {
    pub line: RacingLine,
    pub profile: SpeedProfile,
}

impl RacePlan {
    pub fn compute(track: &Track, car: &VehicleParams) -> Self {
        Self::with_params(
            track,
            car,
            &RacingLineParams::default(),
            &SpeedProfileParams::default(),
        )
    }

    pub fn with_params(
        track: &Track,
        car: &VehicleParams,
        line: &RacingLineParams,
        speed: &SpeedProfileParams,
    ) -> Self {
        let line = RacingLine::compute(track, line);
        let profile = SpeedProfile::compute(&line.path, car, speed);
        Self { line, profile }
    }

    pub fn path(&self) -> &Path {
        &self.line.path
    }

    /// The planned speed at a station of the racing line.
    pub fn speed_at(&self, line_s: f64) -> f64 {
        self.profile.at(&self.line.path, line_s)
    }

    /// Lap time the plan predicts for a flying lap (s).
    pub fn predicted_lap_time(&self) -> f64 {
        let path = &self.line.path;
        let s = path.stations();
        let v = &self.profile.speed;
        let n = s.len();
        (0..n)
            .map(|i| {
                let j = (i + 1) % n;
                let ds = if j == 0 {
                    path.length() - s[i]
                } else {
                    s[j] - s[i]
                };
                2.0 * ds / (v[i] + v[j])
            })
            .sum()
    }
}

pub mod demonstrations;
