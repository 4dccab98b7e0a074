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
    /// The record's own parameter here: the distance from its start for lines, arcs and
    /// spirals, `p` for paramPoly3. [`GeometrySampler::at`] starts from it.
    pub param: f64,
}

fn cubic(c: &[f64; 4], p: f64) -> (f64, f64, f64) {
    let value = c[0] + p * (c[1] + p * (c[2] + p * c[3]));
    let d1 = c[1] + p * (2.0 * c[2] + 3.0 * p * c[3]);
    let d2 = 2.0 * c[2] + 6.0 * p * c[3];
    (value, d1, d2)
}

/// Integral of `(cos h, sin h)` over `[from, to]` for a heading `h` quadratic in s, by
/// Gauss-Legendre: exact to rounding over a step of a metre or less.
fn clothoid_chord(heading: impl Fn(f64) -> f64, from: f64, to: f64) -> (f64, f64) {
    let step = to - from;
    let (mut cx, mut cy) = (0.0, 0.0);
    for (node, weight) in GAUSS5 {
        let h = heading(from + node * step);
        cx += weight * h.cos();
        cy += weight * h.sin();
    }
    (cx * step, cy * step)
}

impl PlanGeometry {
    /// A sampler of this record: uniform samples, and exact samples anywhere between them.
    pub fn sampler(&self) -> GeometrySampler<'_> {
        let arc_scale = match self.shape {
            Shape::ParamPoly3 { u, v, normalized } => {
                let p_end = if normalized { 1.0 } else { self.length };
                let n = ((self.length / 0.5).ceil() as usize).max(1);
                let dp = p_end / n as f64;
                let total: f64 = (0..n)
                    .map(|i| poly_arc(&u, &v, i as f64 * dp, (i + 1) as f64 * dp))
                    .sum();
                if total > 0.0 {
                    self.length / total
                } else {
                    0.0
                }
            }
            _ => 1.0,
        };
        GeometrySampler { g: self, arc_scale }
    }

    /// Appends samples from the start to the end of the record (both included), no further apart
    /// than `max_step` metres.
    pub fn sample_into(&self, max_step: f64, out: &mut Vec<RefSample>) {
        self.sampler().uniform_into(max_step, out);
    }

    /// Curvature at the start and end for the shapes whose curvature is linear in s.
    fn linear_curvature(&self) -> Option<(f64, f64)> {
        match self.shape {
            Shape::Line => Some((0.0, 0.0)),
            Shape::Arc { curvature } => Some((curvature, curvature)),
            Shape::Spiral {
                curv_start,
                curv_end,
            } => Some((curv_start, curv_end)),
            Shape::ParamPoly3 { .. } => None,
        }
    }
}

/// Arc length of a paramPoly3 between two parameters (one Gauss-Legendre piece).
fn poly_arc(u: &[f64; 4], v: &[f64; 4], from: f64, to: f64) -> f64 {
    let dp = to - from;
    dp * GAUSS5
        .iter()
        .map(|(t, w)| {
            let (_, du, _) = cubic(u, from + t * dp);
            let (_, dv, _) = cubic(v, from + t * dp);
            w * du.hypot(dv)
        })
        .sum::<f64>()
}

/// Evaluates one plan-view record: uniformly, and at any station from a sample before it, so
/// that the track can add samples where its lane is curved (see `track::reference_samples`).
#[derive(Debug, Clone, Copy)]
pub struct GeometrySampler<'g> {
    g: &'g PlanGeometry,
    /// paramPoly3: metres of declared length per metre of true arc length (the parameter is
    /// only close to arc length, and s must stay continuous with the next record).
    arc_scale: f64,
}

impl GeometrySampler<'_> {
    /// Appends samples from the start to the end of the record (both included), no further
    /// apart than `max_step` metres.
    pub fn uniform_into(&self, max_step: f64, out: &mut Vec<RefSample>) {
        let g = self.g;
        let n = ((g.length / max_step).ceil() as usize).max(1);
        match g.shape {
            Shape::ParamPoly3 { u, v, normalized } => {
                self.uniform_param_poly3(&u, &v, normalized, n, out)
            }
            _ => self.uniform_clothoid(n, out),
        }
    }

    /// The exact sample at road station `s`, from a sample `from` of this record at or before
    /// it (at most a metre or so before: one quadrature piece).
    pub fn at(&self, from: &RefSample, s: f64) -> RefSample {
        let g = self.g;
        match g.shape {
            Shape::ParamPoly3 { u, v, .. } => {
                // Newton on the parameter whose scaled arc length from `from` is s - from.s.
                let target = s - from.s;
                let speed = |p: f64| {
                    let (_, du, _) = cubic(&u, p);
                    let (_, dv, _) = cubic(&v, p);
                    du.hypot(dv) * self.arc_scale
                };
                let mut p = from.param + target / speed(from.param).max(1e-9);
                for _ in 0..8 {
                    let f = poly_arc(&u, &v, from.param, p) * self.arc_scale - target;
                    let step = f / speed(p).max(1e-9);
                    p -= step;
                    if step.abs() < 1e-13 {
                        break;
                    }
                }
                self.poly_sample(&u, &v, p, s)
            }
            _ => {
                let ds = s - g.s0;
                let heading = self.clothoid_heading();
                let (cx, cy) = clothoid_chord(&heading, from.param, ds);
                let (k0, dk) = self.clothoid_curvature();
                RefSample {
                    s,
                    x: from.x + cx,
                    y: from.y + cy,
                    hdg: heading(ds),
                    curvature: k0 + dk * ds,
                    param: ds,
                }
            }
        }
    }

    /// Curvature at the start and its rate of change along s (lines, arcs and spirals).
    fn clothoid_curvature(&self) -> (f64, f64) {
        let g = self.g;
        let (k0, k1) = g.linear_curvature().unwrap_or((0.0, 0.0));
        let dk = if g.length > 0.0 {
            (k1 - k0) / g.length
        } else {
            0.0
        };
        (k0, dk)
    }

    fn clothoid_heading(&self) -> impl Fn(f64) -> f64 + use<> {
        let (k0, dk) = self.clothoid_curvature();
        let hdg = self.g.hdg;
        move |ds: f64| hdg + ds * (k0 + 0.5 * dk * ds)
    }

    /// Line, arc and spiral are all "curvature linear in s": heading is quadratic in s and the
    /// position is its integral, done with Gauss-Legendre between consecutive samples.
    fn uniform_clothoid(&self, n: usize, out: &mut Vec<RefSample>) {
        let g = self.g;
        let first = RefSample {
            s: g.s0,
            x: g.x,
            y: g.y,
            hdg: g.hdg,
            curvature: self.clothoid_curvature().0,
            param: 0.0,
        };
        out.push(first);
        let step = g.length / n as f64;
        let mut last = first;
        for i in 1..=n {
            last = self.at(&last, g.s0 + i as f64 * step);
            out.push(last);
        }
    }

    fn poly_sample(&self, u: &[f64; 4], v: &[f64; 4], p: f64, s: f64) -> RefSample {
        let g = self.g;
        let (sin_h, cos_h) = g.hdg.sin_cos();
        let (pu, du, ddu) = cubic(u, p);
        let (pv, dv, ddv) = cubic(v, p);
        let norm = du.hypot(dv);
        RefSample {
            s,
            x: g.x + pu * cos_h - pv * sin_h,
            y: g.y + pu * sin_h + pv * cos_h,
            hdg: g.hdg + dv.atan2(du),
            curvature: (du * ddv - dv * ddu) / (norm * norm * norm),
            param: p,
        }
    }

    /// paramPoly3 is sampled uniformly in its parameter; each sample's s is its true arc length
    /// rescaled so the record ends exactly at its declared length.
    fn uniform_param_poly3(
        &self,
        u: &[f64; 4],
        v: &[f64; 4],
        normalized: bool,
        n: usize,
        out: &mut Vec<RefSample>,
    ) {
        let g = self.g;
        let p_end = if normalized { 1.0 } else { g.length };
        let dp = p_end / n as f64;
        let mut arc = 0.0;
        for i in 0..=n {
            let p = i as f64 * dp;
            if i > 0 {
                arc += poly_arc(u, v, p - dp, p);
            }
            out.push(self.poly_sample(u, v, p, g.s0 + arc * self.arc_scale));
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
