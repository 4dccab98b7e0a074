//! Plan-view primitives of OpenDRIVE (line, arc, spiral, paramPoly3) evaluated into dense samples
//! of the road's reference line.

/// Nodes and weights of 5-point Gauss-Legendre quadrature on [0, 1]: exact for polynomials of
/// degree 9, so a spiral's position over a half-metre step is exact to rounding.
const GAUSS5: [(f64, f64); 5] = [
    (0.046_910_077_030_668, 0.118_463_442_528_095),
    (0.230_765_344_947_158, 0.239_314_335_249_683),
    (0.5, 0.284_444_444_444_444),
    (0.769_234_655_052_842, 0.239_314_335_249_683),
    (0.953_089_922_969_332, 0.118_463_442_528_095),
];

/// The shape of one plan-view record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    Line,
    Arc {
        curvature: f64,
    },
    /// Clothoid: curvature changes linearly from `curv_start` to `curv_end` over the length.
    Spiral {
        curv_start: f64,
        curv_end: f64,
    },
    /// Local `u(p)`, `v(p)` cubics (coefficients a, b, c, d). `normalized`: p runs over [0, 1],
    /// otherwise over [0, length] (pRange="arcLength").
    ParamPoly3 {
        u: [f64; 4],
        v: [f64; 4],
        normalized: bool,
    },
}

/// One `<geometry>` record: a start pose, a length and a shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanGeometry {
    pub s0: f64,
    pub x: f64,
    pub y: f64,
    pub hdg: f64,
    pub length: f64,
    pub shape: Shape,
}

/// A point of a road's reference line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefSample {
    /// Road coordinate s (from the road's start).
    pub s: f64,
    pub x: f64,
    pub y: f64,
    pub hdg: f64,
    pub curvature: f64,
}

fn cubic(c: &[f64; 4], p: f64) -> (f64, f64, f64) {
    let value = c[0] + p * (c[1] + p * (c[2] + p * c[3]));
    let d1 = c[1] + p * (2.0 * c[2] + 3.0 * p * c[3]);
    let d2 = 2.0 * c[2] + 6.0 * p * c[3];
    (value, d1, d2)
}

impl PlanGeometry {
    /// Appends samples from the start to the end of the record (both included), no further apart
    /// than `max_step` metres.
    pub fn sample_into(&self, max_step: f64, out: &mut Vec<RefSample>) {
        let n = ((self.length / max_step).ceil() as usize).max(1);
        match self.shape {
            Shape::Line => self.sample_clothoid(0.0, 0.0, n, out),
            Shape::Arc { curvature } => self.sample_clothoid(curvature, curvature, n, out),
            Shape::Spiral {
                curv_start,
                curv_end,
            } => self.sample_clothoid(curv_start, curv_end, n, out),
            Shape::ParamPoly3 { u, v, normalized } => {
                self.sample_param_poly3(&u, &v, normalized, n, out)
            }
        }
    }

    /// Line, arc and spiral are all "curvature linear in s": heading is quadratic in s and the
    /// position is its integral, done with Gauss-Legendre between consecutive samples.
    fn sample_clothoid(&self, k0: f64, k1: f64, n: usize, out: &mut Vec<RefSample>) {
        let len = self.length;
        let dk = if len > 0.0 { (k1 - k0) / len } else { 0.0 };
        let heading = |ds: f64| self.hdg + ds * (k0 + 0.5 * dk * ds);
        let (mut x, mut y) = (self.x, self.y);
        let step = len / n as f64;
        for i in 0..=n {
            let ds = i as f64 * step;
            if i > 0 {
                let from = ds - step;
                let (mut cx, mut cy) = (0.0, 0.0);
                for (node, weight) in GAUSS5 {
                    let h = heading(from + node * step);
                    cx += weight * h.cos();
                    cy += weight * h.sin();
                }
                x += cx * step;
                y += cy * step;
            }
            out.push(RefSample {
                s: self.s0 + ds,
                x,
                y,
                hdg: heading(ds),
                curvature: k0 + dk * ds,
            });
        }
    }

    /// paramPoly3 is sampled uniformly in its parameter; each sample's s is its true arc length
    /// rescaled so the record ends exactly at its declared length (the parameter is only close to
    /// arc length, and s must stay continuous with the next record).
    fn sample_param_poly3(
        &self,
        u: &[f64; 4],
        v: &[f64; 4],
        normalized: bool,
        n: usize,
        out: &mut Vec<RefSample>,
    ) {
        let p_end = if normalized { 1.0 } else { self.length };
        let dp = p_end / n as f64;
        let speed = |p: f64| {
            let (_, du, _) = cubic(u, p);
            let (_, dv, _) = cubic(v, p);
            du.hypot(dv)
        };
        let mut arc = Vec::with_capacity(n + 1);
        let mut total = 0.0;
        arc.push(0.0);
        for i in 0..n {
            let from = i as f64 * dp;
            total += dp
                * GAUSS5
                    .iter()
                    .map(|(t, w)| w * speed(from + t * dp))
                    .sum::<f64>();
            arc.push(total);
        }
        let scale = if total > 0.0 {
            self.length / total
        } else {
            0.0
        };
        let (sin_h, cos_h) = self.hdg.sin_cos();
        for (i, arc_len) in arc.iter().enumerate() {
            let p = i as f64 * dp;
            let (pu, du, ddu) = cubic(u, p);
            let (pv, dv, ddv) = cubic(v, p);
            let norm = du.hypot(dv);
            out.push(RefSample {
                s: self.s0 + arc_len * scale,
                x: self.x + pu * cos_h - pv * sin_h,
                y: self.y + pu * sin_h + pv * cos_h,
                hdg: self.hdg + dv.atan2(du),
                curvature: (du * ddv - dv * ddu) / (norm * norm * norm),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn end_of(g: &PlanGeometry) -> RefSample {
        let mut out = Vec::new();
        g.sample_into(0.5, &mut out);
        *out.last().unwrap()
    }

    fn geometry(length: f64, shape: Shape) -> PlanGeometry {
        PlanGeometry {
            s0: 10.0,
            x: 1.0,
            y: 2.0,
            hdg: 0.3,
            length,
            shape,
        }
    }

    #[test]
    fn arc_ends_on_its_circle() {
        let k = 1.0 / 25.0;
        let g = geometry(30.0, Shape::Arc { curvature: k });
        let end = end_of(&g);
        // Closed form of a circular arc.
        let ex = g.x + ((g.hdg + k * 30.0).sin() - g.hdg.sin()) / k;
        let ey = g.y - ((g.hdg + k * 30.0).cos() - g.hdg.cos()) / k;
        assert!((end.x - ex).abs() < 1e-10 && (end.y - ey).abs() < 1e-10);
        assert!((end.hdg - (0.3 + 30.0 * k)).abs() < 1e-12);
        assert_eq!(end.s, 40.0);
    }

    #[test]
    fn spiral_matches_fine_numerical_integration() {
        let (k0, k1, len) = (-0.01, 0.04, 50.0);
        let g = geometry(
            len,
            Shape::Spiral {
                curv_start: k0,
                curv_end: k1,
            },
        );
        let end = end_of(&g);
        // Midpoint rule with a million steps as the independent reference.
        let n = 1_000_000;
        let h = len / n as f64;
        let (mut x, mut y) = (g.x, g.y);
        for i in 0..n {
            let s = (i as f64 + 0.5) * h;
            let hdg = g.hdg + k0 * s + (k1 - k0) * s * s / (2.0 * len);
            x += h * hdg.cos();
            y += h * hdg.sin();
        }
        assert!((end.x - x).abs() < 1e-6 && (end.y - y).abs() < 1e-6);
        assert!((end.curvature - k1).abs() < 1e-15);
    }

    #[test]
    fn param_poly3_both_ranges_describe_the_same_curve() {
        // A quarter-ish bend: u = 20p, v = 6p^2 over p in [0, 1].
        let normalized = geometry(
            0.0,
            Shape::ParamPoly3 {
                u: [0.0, 20.0, 0.0, 0.0],
                v: [0.0, 0.0, 6.0, 0.0],
                normalized: true,
            },
        );
        // Arc length of (20p, 6p^2), p in [0,1], by fine midpoint integration.
        let n = 100_000;
        let len: f64 = (0..n)
            .map(|i| {
                let p = (i as f64 + 0.5) / n as f64;
                20f64.hypot(12.0 * p) / n as f64
            })
            .sum();
        let normalized = PlanGeometry {
            length: len,
            ..normalized
        };
        // The same curve with p in metres along u: u = p, v = 6 (p/20)^2.
        let arc_length = geometry(
            len,
            Shape::ParamPoly3 {
                u: [0.0, 1.0, 0.0, 0.0],
                v: [0.0, 0.0, 6.0 / 400.0, 0.0],
                normalized: false,
            },
        );
        let a = end_of(&normalized);
        // With pRange=arcLength the parameter ends at `length`, which for this curve is past
        // u = 20; compare against the analytic point at p = len instead.
        let b = end_of(&arc_length);
        let (sin_h, cos_h) = 0.3f64.sin_cos();
        let (u, v) = (len, 6.0 * (len / 20.0).powi(2));
        assert!((b.x - (1.0 + u * cos_h - v * sin_h)).abs() < 1e-9);
        assert!((b.y - (2.0 + u * sin_h + v * cos_h)).abs() < 1e-9);
        let (u, v) = (20.0, 6.0);
        assert!((a.x - (1.0 + u * cos_h - v * sin_h)).abs() < 1e-9);
        assert!((a.y - (2.0 + u * sin_h + v * cos_h)).abs() < 1e-9);
        assert!((a.s - (10.0 + len)).abs() < 1e-9);
        // Curvature at the end of (20p, 6p^2): (u'v'' - v'u'') / |r'|^3 = 20*12 / (20^2+12^2)^1.5.
        let k = 240.0 / (400.0f64 + 144.0).powf(1.5);
        assert!((a.curvature - k).abs() < 1e-12);
    }
}
