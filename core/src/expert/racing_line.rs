//! The racing line: the minimum-curvature path inside the lane, found as the box-constrained
//! least-squares problem "minimise the summed squared second differences of the line's points,
//! each point sliding along the lane normal within the lane" and solved by projected
//! successive over-relaxation, coarse grid first.

use crate::geom::Vec2;
use crate::track::{Path, Track};

/// How the line is computed.
#[derive(Debug, Clone, PartialEq)]
pub struct RacingLineParams {
    /// Distance kept between the line and each lane edge (m): the car's half width plus a
    /// tracking margin.
    pub edge_margin: f64,
    /// Station spacing of the finest grid (m).
    pub spacing: f64,
    /// Grids, coarsest first, as multiples of `spacing`.
    pub levels: Vec<usize>,
    /// Sweeps per grid.
    pub sweeps: usize,
}

impl Default for RacingLineParams {
    fn default() -> Self {
        Self {
            edge_margin: 1.6,
            spacing: 2.0,
            levels: vec![8, 4, 2, 1],
            sweeps: 3000,
        }
    }
}

/// Lateral offsets (from the lane centre) at uniform stations `k * spacing`.
#[derive(Debug, Clone, PartialEq)]
pub struct RacingLine {
    pub spacing: f64,
    pub offsets: Vec<f64>,
    pub path: Path,
}

fn solve_grid(centre: &[Vec2], normal: &[Vec2], bound: &[f64], alpha: &mut [f64], sweeps: usize) {
    let n = centre.len();
    let p = |alpha: &[f64], i: usize| centre[i] + normal[i] * alpha[i];
    let omega = 1.6;
    for _ in 0..sweeps {
        let mut change: f64 = 0.0;
        for i in 0..n {
            let at = |k: isize| (i as isize + k).rem_euclid(n as isize) as usize;
            let (im2, im1, ip1, ip2) = (at(-2), at(-1), at(1), at(2));
            let pi = p(alpha, i);
            let d_prev = p(alpha, im2) - p(alpha, im1) * 2.0 + pi;
            let d_here = p(alpha, im1) - pi * 2.0 + p(alpha, ip1);
            let d_next = pi - p(alpha, ip1) * 2.0 + p(alpha, ip2);
            let ni = normal[i];
            // d/d(alpha_i) of the three squared terms, over their curvature (1 + 4 + 1).
            let grad = d_prev.dot(&ni) - 2.0 * d_here.dot(&ni) + d_next.dot(&ni);
            let target = alpha[i] - grad / 6.0;
            let next = (alpha[i] + omega * (target - alpha[i])).clamp(-bound[i], bound[i]);
            change = change.max((next - alpha[i]).abs());
            alpha[i] = next;
        }
        if change < 1e-7 {
            break;
        }
    }
}

impl RacingLine {
    pub fn compute(track: &Track, params: &RacingLineParams) -> Self {
        let length = track.length();
        let fine = (length / params.spacing).round() as usize;
        let spacing = length / fine as f64;
        let mut alpha: Vec<f64> = Vec::new();
        let mut prev_step = 0usize;
        for &level in &params.levels {
            let n = fine / level;
            let step = length / n as f64;
            let (mut centre, mut normal, mut bound) = (
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            );
            for k in 0..n {
                let s = k as f64 * step;
                let pose = track.pose_at(s);
                centre.push(pose.point);
                normal.push(pose.normal);
                bound.push((track.half_width_at(s) - params.edge_margin).max(0.0));
            }
            // Start from the coarser solution, interpolated.
            let mut next = vec![0.0; n];
            if prev_step > 0 {
                let coarse_n = alpha.len();
                let coarse_step = length / coarse_n as f64;
                for (k, a) in next.iter_mut().enumerate() {
                    let x = k as f64 * step / coarse_step;
                    let i = x.floor() as usize % coarse_n;
                    let u = x - x.floor();
                    *a = crate::geom::lerp(alpha[i], alpha[(i + 1) % coarse_n], u)
                        .clamp(-bound[k], bound[k]);
                }
            }
            solve_grid(&centre, &normal, &bound, &mut next, params.sweeps);
            alpha = next;
            prev_step = level;
        }
        let points = (0..alpha.len())
            .map(|k| track.point_at(k as f64 * spacing, alpha[k]))
            .collect();
        Self {
            spacing,
            offsets: alpha,
            path: Path::from_points(points, true),
        }
    }

    /// Lateral offset from the lane centre at a track station.
    pub fn offset_at(&self, s: f64) -> f64 {
        let n = self.offsets.len();
        let x = s.rem_euclid(self.spacing * n as f64) / self.spacing;
        let i = x.floor() as usize % n;
        crate::geom::lerp(self.offsets[i], self.offsets[(i + 1) % n], x - x.floor())
    }
}
