//! A sampled planar path (the track's lane centre, a racing line, an expert lap) with the
//! queries every tick needs: project a point to (s, lateral offset) starting from a hint, and
//! evaluate the pose at any s. Between samples the position is linear and the left normal is
//! interpolated, which makes projection and evaluation exact inverses of each other.

use crate::geom::{Vec2, cross, lerp, wrap_angle};

/// How far (in segments) the hinted search may walk before it gives up on the hint and scans the
/// whole path. A car moves a few segments per tick, so this only triggers after a reset.
const MAX_WALK: usize = 512;

/// Where a point lies relative to a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Station along the path (m).
    pub s: f64,
    /// Signed lateral offset, positive to the left of the direction of travel (m).
    pub d: f64,
    /// Segment the point projects onto; pass it back as the hint for the next query.
    pub segment: usize,
}

/// Pose of the path at a station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPose {
    pub point: Vec2,
    pub heading: f64,
    pub curvature: f64,
    /// Unit normal pointing left.
    pub normal: Vec2,
}

/// A position between two samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Locus {
    pub i: usize,
    pub j: usize,
    pub u: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    s: Vec<f64>,
    points: Vec<Vec2>,
    heading: Vec<f64>,
    curvature: Vec<f64>,
    normals: Vec<Vec2>,
    length: f64,
    closed: bool,
}

impl Path {
    /// A path from samples that already carry exact headings and curvatures (e.g. evaluated from
    /// OpenDRIVE geometry). `s` must increase; for a closed path `length` is the station at which
    /// the path returns to its first sample.
    pub fn from_samples(
        s: Vec<f64>,
        points: Vec<Vec2>,
        heading: Vec<f64>,
        curvature: Vec<f64>,
        length: f64,
        closed: bool,
    ) -> Self {
        assert!(points.len() >= 2, "a path needs at least two samples");
        assert!(s.len() == points.len() && heading.len() == points.len());
        let normals = heading
            .iter()
            .map(|h| {
                let (sin, cos) = h.sin_cos();
                Vec2::new(-sin, cos)
            })
            .collect();
        Self {
            s,
            points,
            heading,
            curvature,
            normals,
            length,
            closed,
        }
    }

    /// A path through points, with station as arc length, heading from central differences and
    /// curvature from the circle through each point and its neighbours.
    pub fn from_points(points: Vec<Vec2>, closed: bool) -> Self {
        let n = points.len();
        assert!(n >= 3, "a path through points needs at least three");
        let at = |i: isize| -> Vec2 {
            if closed {
                points[i.rem_euclid(n as isize) as usize]
            } else {
                points[i.clamp(0, n as isize - 1) as usize]
            }
        };
        let mut s = Vec::with_capacity(n);
        let mut acc = 0.0;
        for i in 0..n {
            if i > 0 {
                acc += (points[i] - points[i - 1]).norm();
            }
            s.push(acc);
        }
        let length = if closed {
            acc + (points[0] - points[n - 1]).norm()
        } else {
            acc
        };
        let mut heading = Vec::with_capacity(n);
        let mut curvature = Vec::with_capacity(n);
        for i in 0..n as isize {
            let (a, b, c) = (at(i - 1), at(i), at(i + 1));
            let chord = c - a;
            let mut h = chord.y.atan2(chord.x);
            if let Some(&prev) = heading.last() {
                h = prev + wrap_angle(h - prev);
            }
            heading.push(h);
            let denom = (b - a).norm() * (c - b).norm() * (c - a).norm();
            curvature.push(if denom > 0.0 {
                2.0 * cross(b - a, c - b) / denom
            } else {
                0.0
            });
        }
        Self::from_samples(s, points, heading, curvature, length, closed)
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Total station length (for a closed path, one lap).
    pub fn length(&self) -> f64 {
        self.length
    }

    pub fn is_closed(&self) -> bool {
        self.closed
    }

    pub fn stations(&self) -> &[f64] {
        &self.s
    }

    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    pub fn curvatures(&self) -> &[f64] {
        &self.curvature
    }

    fn segments(&self) -> usize {
        if self.closed {
            self.points.len()
        } else {
            self.points.len() - 1
        }
    }

    fn next(&self, i: usize) -> usize {
        if i + 1 < self.points.len() { i + 1 } else { 0 }
    }

    fn segment_s(&self, i: usize) -> (f64, f64) {
        let j = i + 1;
        let end = if j < self.s.len() {
            self.s[j]
        } else {
            self.length
        };
        (self.s[i], end)
    }

    /// Folds a station into [0, length) on a closed path, clamps it on an open one.
    pub fn wrap_s(&self, s: f64) -> f64 {
        if self.closed {
            s.rem_euclid(self.length)
        } else {
            s.clamp(0.0, self.length)
        }
    }

    /// Forward distance from station `a` to station `b` (through the lap end on a closed path).
    pub fn forward_distance(&self, a: f64, b: f64) -> f64 {
        if self.closed {
            (b - a).rem_euclid(self.length)
        } else {
            b - a
        }
    }

    /// The samples around a station and the fraction between them.
    pub fn locate(&self, s: f64) -> Locus {
        let s = self.wrap_s(s);
        let i = self
            .s
            .partition_point(|&v| v <= s)
            .saturating_sub(1)
            .min(self.segments() - 1);
        let (s0, s1) = self.segment_s(i);
        let u = if s1 > s0 {
            ((s - s0) / (s1 - s0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        Locus {
            i,
            j: self.next(i),
            u,
        }
    }

    /// Interpolates a per-sample column (same length as the path) at a station.
    pub fn interpolate(&self, column: &[f64], s: f64) -> f64 {
        let l = self.locate(s);
        lerp(column[l.i], column[l.j], l.u)
    }

    fn normal_at(&self, l: Locus) -> Vec2 {
        let n = self.normals[l.i] * (1.0 - l.u) + self.normals[l.j] * l.u;
        n / n.norm()
    }

    pub fn pose_at(&self, s: f64) -> PathPose {
        let l = self.locate(s);
        let (a, b) = (self.points[l.i], self.points[l.j]);
        let dh = wrap_angle(self.heading[l.j] - self.heading[l.i]);
        PathPose {
            point: a + (b - a) * l.u,
            heading: wrap_angle(self.heading[l.i] + dh * l.u),
            curvature: lerp(self.curvature[l.i], self.curvature[l.j], l.u),
            normal: self.normal_at(l),
        }
    }

    /// The world point at station `s` and lateral offset `d` (positive left).
    pub fn point_at(&self, s: f64, d: f64) -> Vec2 {
        let l = self.locate(s);
        let (a, b) = (self.points[l.i], self.points[l.j]);
        a + (b - a) * l.u + self.normal_at(l) * d
    }

    fn distance2_to_segment(&self, i: usize, p: Vec2) -> f64 {
        let a = self.points[i];
        let ab = self.points[self.next(i)] - a;
        let len2 = ab.norm_squared();
        let t = if len2 > 0.0 {
            ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + ab * t - p).norm_squared()
    }

    fn nearest_segment_global(&self, p: Vec2) -> usize {
        (0..self.segments())
            .map(|i| (i, self.distance2_to_segment(i, p)))
            .fold(
                (0, f64::INFINITY),
                |best, c| if c.1 < best.1 { c } else { best },
            )
            .0
    }

    fn step_back(&self, i: usize) -> Option<usize> {
        match i {
            0 if self.closed => Some(self.segments() - 1),
            0 => None,
            _ => Some(i - 1),
        }
    }

    fn step_forward(&self, i: usize) -> Option<usize> {
        if i + 1 < self.segments() {
            Some(i + 1)
        } else if self.closed {
            Some(0)
        } else {
            None
        }
    }

    /// Walks downhill in distance from the hinted segment; `None` when the walk is too long.
    fn nearest_segment_from(&self, p: Vec2, hint: usize) -> Option<usize> {
        let mut i = hint.min(self.segments() - 1);
        let mut best = self.distance2_to_segment(i, p);
        for _ in 0..MAX_WALK {
            let forward = self
                .step_forward(i)
                .map(|j| (j, self.distance2_to_segment(j, p)));
            let back = self
                .step_back(i)
                .map(|j| (j, self.distance2_to_segment(j, p)));
            let candidate = match (forward, back) {
                (Some(f), Some(b)) => {
                    if f.1 <= b.1 {
                        f
                    } else {
                        b
                    }
                }
                (Some(f), None) => f,
                (None, Some(b)) => b,
                (None, None) => return Some(i),
            };
            if candidate.1 < best {
                (i, best) = candidate;
            } else {
                return Some(i);
            }
        }
        None
    }

    /// Solves `p = P(u) + d N(u)` on segment `i` (P linear, N the interpolated normal): the
    /// condition `cross(p - P(u), N(u)) = 0` is a quadratic in u.
    fn solve_on_segment(&self, i: usize, p: Vec2) -> (f64, f64) {
        let j = self.next(i);
        let a = self.points[i];
        let dseg = self.points[j] - a;
        let n0 = self.normals[i];
        let e = self.normals[j] - n0;
        let w = p - a;
        let qa = -cross(dseg, e);
        let qb = cross(w, e) - cross(dseg, n0);
        let qc = cross(w, n0);
        let u = if qa.abs() < 1e-12 * qb.abs().max(1e-300) {
            -qc / qb
        } else {
            let disc = (qb * qb - 4.0 * qa * qc).max(0.0).sqrt();
            // The numerically stable pair of roots; take the one nearest the segment.
            let q = -0.5 * (qb + qb.signum() * disc);
            let r1 = q / qa;
            let r2 = if q != 0.0 { qc / q } else { r1 };
            let dist = |r: f64| (r - r.clamp(0.0, 1.0)).abs();
            if dist(r1) <= dist(r2) { r1 } else { r2 }
        };
        let l = Locus { i, j, u };
        let d = (p - (a + dseg * u)).dot(&self.normal_at(Locus {
            u: u.clamp(-1.0, 2.0),
            ..l
        }));
        (u, d)
    }

    /// Projects a world point onto the path. With a hint (the segment of the previous query) the
    /// cost is a short walk; without one, or if the point jumped far, it is one full scan.
    pub fn project(&self, p: Vec2, hint: Option<usize>) -> Projection {
        let mut i = match hint.and_then(|h| self.nearest_segment_from(p, h)) {
            Some(i) => i,
            None => self.nearest_segment_global(p),
        };
        let (mut u, mut d) = self.solve_on_segment(i, p);
        // Near a sample the exact solution may lie on the neighbouring segment.
        for _ in 0..4 {
            let next = if u < 0.0 {
                self.step_back(i)
            } else if u > 1.0 {
                self.step_forward(i)
            } else {
                break;
            };
            let Some(next) = next else { break };
            let (nu, nd) = self.solve_on_segment(next, p);
            // Stop if the neighbour points back (the point sits in a gap between normals).
            if (u < 0.0 && nu > 1.0) || (u > 1.0 && nu < 0.0) {
                break;
            }
            (i, u, d) = (next, nu, nd);
        }
        let u = u.clamp(0.0, 1.0);
        let (s0, s1) = self.segment_s(i);
        Projection {
            s: self.wrap_s(lerp(s0, s1, u)),
            d,
            segment: i,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(radius: f64, n: usize) -> Path {
        let points = (0..n)
            .map(|k| {
                let a = k as f64 / n as f64 * std::f64::consts::TAU;
                Vec2::new(radius * a.cos(), radius * a.sin())
            })
            .collect();
        Path::from_points(points, true)
    }

    #[test]
    fn circle_has_its_curvature_and_length() {
        let p = circle(50.0, 720);
        assert!((p.length() - std::f64::consts::TAU * 50.0).abs() < 0.01);
        for k in p.curvatures() {
            assert!((k - 0.02).abs() < 1e-4);
        }
    }

    #[test]
    fn projection_inverts_point_at_on_both_sides() {
        let p = circle(50.0, 360);
        let mut hint = None;
        for k in 0..200 {
            let s = k as f64 * 1.55;
            for d in [-4.5, -1.0, 0.0, 2.0, 4.9] {
                let q = p.point_at(s, d);
                let proj = p.project(q, hint);
                hint = Some(proj.segment);
                assert!((proj.s - p.wrap_s(s)).abs() < 1e-9, "s {s} d {d}: {proj:?}");
                assert!((proj.d - d).abs() < 1e-9, "s {s} d {d}: {proj:?}");
            }
        }
    }

    #[test]
    fn hinted_and_global_projection_agree() {
        let p = circle(30.0, 200);
        let q = Vec2::new(10.0, 29.0);
        let global = p.project(q, None);
        let hinted = p.project(q, Some((global.segment + 20) % 200));
        assert!((global.s - hinted.s).abs() < 1e-9 && (global.d - hinted.d).abs() < 1e-9);
    }

    #[test]
    fn open_path_clamps_at_its_ends() {
        let p = Path::from_points(
            vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(2.0, 0.0),
            ],
            false,
        );
        let beyond = p.project(Vec2::new(5.0, 1.0), None);
        assert_eq!(beyond.s, 2.0);
        assert_eq!(p.wrap_s(-1.0), 0.0);
    }
}
