//! The friction-limited speed profile along a path: the cornering limit from curvature, then a
//! forward pass (engine and friction limited acceleration) and a backward pass (braking),
//! each taking the friction circle into account, repeated around the closed loop until it
//! is periodic.

use crate::track::Path;
use crate::vehicle::{G, VehicleParams};

#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfileParams {
    /// Fraction of the tyres' friction used in corners.
    pub grip_use: f64,
    /// Fraction of the tyres' friction used for accelerating. Kept low: the car is front-wheel
    /// driven, and a profile it cannot accelerate to has the pilot on full throttle with the
    /// front tyres saturated, running wide on corner exits.
    pub longitudinal_grip_use: f64,
    /// Fraction of the tyres' friction used for braking in a straight line; in corners it
    /// gives way to the lateral demand by `1 - (lat / lat_max)^2`. 0.55: the expert and the
    /// five varied demonstrations lap both tracks cleanly up to 0.6 (`zcoach expert sweep`,
    /// the demonstration test), and one of them leaves the lane at 0.65.
    pub braking_grip_use: f64,
    /// Curvature is averaged over this many neighbouring samples on each side, to keep
    /// sample-to-sample noise of the line from creating false braking points.
    pub curvature_smoothing: usize,
}

impl Default for SpeedProfileParams {
    fn default() -> Self {
        Self {
            grip_use: 0.85,
            longitudinal_grip_use: 0.4,
            braking_grip_use: 0.55,
            curvature_smoothing: 2,
        }
    }
}

/// Speeds (m/s) at the path's samples.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    pub speed: Vec<f64>,
}

impl SpeedProfile {
    pub fn compute(path: &Path, car: &VehicleParams, params: &SpeedProfileParams) -> Self {
        let n = path.len();
        let raw = path.curvatures();
        let w = params.curvature_smoothing as isize;
        let kappa: Vec<f64> = (0..n as isize)
            .map(|i| {
                (-w..=w)
                    .map(|k| raw[(i + k).rem_euclid(n as isize) as usize].abs())
                    .sum::<f64>()
                    / (2 * w + 1) as f64
            })
            .collect();
        let a_max = params.grip_use * car.mu_asphalt * G;
        let v_top = 0.98
            * (0..car.gear_ratios.len())
                .map(|g| {
                    car.max_rpm / 60.0 * std::f64::consts::TAU * car.wheel_radius
                        / (car.gear_ratios[g] * car.final_ratio)
                })
                .fold(0.0, f64::max);
        let mut v: Vec<f64> = kappa
            .iter()
            .map(|k| {
                if *k > 1e-6 {
                    (a_max / k).sqrt().min(v_top)
                } else {
                    v_top
                }
            })
            .collect();
        let s = path.stations();
        let ds = |i: usize| {
            let j = (i + 1) % n;
            if j == 0 {
                path.length() - s[i]
            } else {
                s[j] - s[i]
            }
        };
        // Longitudinal acceleration left by the friction circle at speed `v` on curvature `k`.
        let a_accel = params.longitudinal_grip_use * car.mu_asphalt * G;
        let a_brake = params.braking_grip_use * car.mu_asphalt * G;
        let remaining = |a_long: f64, speed: f64, k: f64| {
            let lat = speed * speed * k;
            a_long * (1.0 - (lat / a_max).powi(2)).max(0.0).sqrt()
        };
        for _ in 0..3 {
            for i in 0..n {
                let j = (i + 1) % n;
                let vi = v[i];
                let drive = car.best_drive_force(vi) / car.mass
                    - (car.drag(vi) / car.mass + car.rolling_resistance * G);
                let acc = drive.min(remaining(a_accel, vi, kappa[i])).max(0.0);
                v[j] = v[j].min((vi * vi + 2.0 * acc * ds(i)).sqrt());
            }
            for i in (0..n).rev() {
                let j = (i + 1) % n;
                let vj = v[j];
                // Braking gives way to cornering more steeply than the friction ellipse (no
                // square root), so the pilot does not trail-brake to the limit mid-corner.
                let lat = vj * vj * kappa[j];
                let dec =
                    a_brake * (1.0 - (lat / a_max).powi(2)).max(0.0) + car.drag(vj) / car.mass;
                v[i] = v[i].min((vj * vj + 2.0 * dec * ds(i)).sqrt());
            }
        }
        Self { speed: v }
    }

    /// Speed at a station of the path.
    pub fn at(&self, path: &Path, s: f64) -> f64 {
        path.interpolate(&self.speed, s)
    }
}
