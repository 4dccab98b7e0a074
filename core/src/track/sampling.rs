//! The lane centre's samples along one road: the reference line evaluated every half metre at
//! most, and more densely where the lane curves, so that the track's straight pieces between
//! samples stay within a few millimetres of the lane centre and both lane edges (the old fixed
//! half-metre samples were 3 to 9 cm off where Thunderhill's geometry turns sharply).

use super::TrackError;
use super::lane::{LaneCut, lane_cut};
use super::opendrive::geometry::{GeometrySampler, RefSample};
use super::opendrive::parse::Road;
use crate::geom::Vec2;

/// Largest distance between two consecutive samples of the lane centre (m).
const SAMPLE_STEP: f64 = 0.5;
/// Largest gap tolerated where one geometry ends and the next begins (m).
const JOIN_TOLERANCE: f64 = super::JOIN_TOLERANCE;
/// A piece between two samples is split while the lane centre or an edge, evaluated exactly at
/// a quarter, half or three quarters of it, is farther than this from the straight piece (m).
/// Checked against the geometry every 5 cm to within 1 cm by the track's tests.
const PIECE_TOLERANCE: f64 = 0.003;
/// Most halvings of one half-metre piece (down to 0.5 mm).
const MAX_SPLITS: u32 = 10;

/// A sample of the reference line with the lane across it there.
#[derive(Debug, Clone, Copy)]
pub(super) struct LaneSample {
    pub reference: RefSample,
    pub cut: LaneCut,
    points: LanePoints,
}

impl LaneSample {
    fn at(source: &str, road: &Road, reference: RefSample) -> Result<Self, TrackError> {
        let cut = lane_cut(source, road, reference.s)?;
        Ok(LaneSample {
            reference,
            cut,
            points: lane_points(&reference, &cut),
        })
    }
}

/// The road's reference line from its plan view with the lane at every sample, checked for
/// continuity and coverage.
pub(super) fn lane_samples(source: &str, road: &Road) -> Result<Vec<LaneSample>, TrackError> {
    let mut out: Vec<LaneSample> = Vec::with_capacity((road.length / SAMPLE_STEP) as usize + 8);
    let mut covered = 0.0;
    let mut coarse = Vec::new();
    for g in &road.geometries {
        let start = out.len();
        let sampler = g.sampler();
        coarse.clear();
        sampler.uniform_into(SAMPLE_STEP, &mut coarse);
        let mut a = LaneSample::at(source, road, coarse[0])?;
        out.push(a);
        for &next in &coarse[1..] {
            let b = LaneSample::at(source, road, next)?;
            refine_into(source, road, &sampler, &a, &b, 0, &mut out)?;
            a = b;
        }
        if start > 0 {
            let (first, last) = (out[start].reference, out[start - 1].reference);
            let gap = ((first.x - last.x).hypot(first.y - last.y)).max((first.s - last.s).abs());
            if gap > JOIN_TOLERANCE {
                return Err(TrackError::new(
                    source,
                    road.location.clone(),
                    format!(
                        "geometry at s={} starts {gap:.2} m away from where the previous one ends",
                        g.s0
                    ),
                ));
            }
            out.remove(start);
        }
        covered = g.s0 + g.length;
    }
    if let Some(bad) = out.iter().map(|l| &l.reference).find(|r| {
        !(r.x.is_finite() && r.y.is_finite() && r.hdg.is_finite() && r.curvature.is_finite())
    }) {
        return Err(TrackError::new(
            source,
            road.location.clone(),
            format!(
                "plan view is degenerate near s={:.2} (no defined direction)",
                bad.s
            ),
        ));
    }
    if (covered - road.length).abs() > JOIN_TOLERANCE {
        return Err(TrackError::new(
            source,
            road.location.clone(),
            format!(
                "plan view covers {covered:.2} m but the road's length is {:.2} m",
                road.length
            ),
        ));
    }
    Ok(out)
}

/// Appends the samples after `a` up to and including `b`, splitting the piece while it is
/// farther than [`PIECE_TOLERANCE`] from the lane. Each probe is evaluated once: the middle
/// one becomes the split point.
fn refine_into(
    source: &str,
    road: &Road,
    sampler: &GeometrySampler<'_>,
    a: &LaneSample,
    b: &LaneSample,
    splits: u32,
    out: &mut Vec<LaneSample>,
) -> Result<(), TrackError> {
    if splits < MAX_SPLITS {
        let (s0, s1) = (a.reference.s, b.reference.s);
        let probe =
            |u: f64| LaneSample::at(source, road, sampler.at(&a.reference, s0 + u * (s1 - s0)));
        let mid = probe(0.5)?;
        let mut worst = piece_error(&a.points, &b.points, 0.5, &mid.points);
        for u in [0.25, 0.75] {
            if worst > PIECE_TOLERANCE {
                break;
            }
            worst = worst.max(piece_error(&a.points, &b.points, u, &probe(u)?.points));
        }
        if worst > PIECE_TOLERANCE {
            refine_into(source, road, sampler, a, &mid, splits + 1, out)?;
            return refine_into(source, road, sampler, &mid, b, splits + 1, out);
        }
    }
    out.push(*b);
    Ok(())
}

/// The lane centre, its left normal and the half width at a sample.
#[derive(Debug, Clone, Copy)]
struct LanePoints {
    centre: Vec2,
    normal: Vec2,
    half_width: f64,
    lo: Vec2,
    hi: Vec2,
}

fn lane_points(r: &RefSample, cut: &LaneCut) -> LanePoints {
    let (sin_h, cos_h) = r.hdg.sin_cos();
    let normal = Vec2::new(-sin_h, cos_h);
    let reference = Vec2::new(r.x, r.y);
    let t_centre = 0.5 * (cut.t_lo + cut.t_hi);
    LanePoints {
        centre: reference + normal * t_centre,
        normal,
        half_width: 0.5 * (cut.t_hi - cut.t_lo),
        lo: reference + normal * cut.t_lo,
        hi: reference + normal * cut.t_hi,
    }
}

/// How far the track's interpolation between two samples (position linear, normal and half
/// width interpolated, as `Path::point_at`) is from the true centre and edges at fraction `u`.
fn piece_error(a: &LanePoints, b: &LanePoints, u: f64, truth: &LanePoints) -> f64 {
    let centre = a.centre + (b.centre - a.centre) * u;
    let n = a.normal * (1.0 - u) + b.normal * u;
    let n = n / n.norm();
    let w = a.half_width + (b.half_width - a.half_width) * u;
    let errors = [
        (centre - truth.centre).norm(),
        (centre - n * w - truth.lo).norm(),
        (centre + n * w - truth.hi).norm(),
    ];
    errors.into_iter().fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::Track;
    use crate::track::opendrive::chain::closed_loop;
    use crate::track::opendrive::geometry::{PlanGeometry, Shape};
    use crate::track::opendrive::parse::parse;

    /// Every 5 cm of a record, the reference line's pose, integrated independently of the
    /// sampler: the midpoint rule at 1 mm (for paramPoly3, along the parameter, with the arc
    /// length rescaled to the declared length as the sampler does).
    fn every_5_cm(g: &PlanGeometry) -> Vec<(f64, Vec2, f64)> {
        const FINE: f64 = 0.001;
        let mut out = Vec::new();
        let mut next = 0.0;
        match g.shape {
            Shape::ParamPoly3 { u, v, normalized } => {
                let p_end = if normalized { 1.0 } else { g.length };
                let n = (g.length / FINE).ceil() as usize;
                let dp = p_end / n as f64;
                let cubic = |c: &[f64; 4], p: f64| {
                    (
                        c[0] + p * (c[1] + p * (c[2] + p * c[3])),
                        c[1] + p * (2.0 * c[2] + 3.0 * p * c[3]),
                    )
                };
                let speed = |p: f64| cubic(&u, p).1.hypot(cubic(&v, p).1);
                let total: f64 = (0..n).map(|i| speed((i as f64 + 0.5) * dp) * dp).sum();
                let scale = g.length / total;
                let (sin_h, cos_h) = g.hdg.sin_cos();
                let mut arc = 0.0;
                for i in 0..n {
                    let p = i as f64 * dp;
                    let step = speed(p + 0.5 * dp) * dp * scale;
                    while next <= arc + step && next <= g.length {
                        let q = p + dp * (next - arc) / step;
                        let ((pu, du), (pv, dv)) = (cubic(&u, q), cubic(&v, q));
                        let point =
                            Vec2::new(g.x + pu * cos_h - pv * sin_h, g.y + pu * sin_h + pv * cos_h);
                        out.push((g.s0 + next, point, g.hdg + dv.atan2(du)));
                        next += 0.05;
                    }
                    arc += step;
                }
            }
            shape => {
                let (k0, k1) = match shape {
                    Shape::Arc { curvature } => (curvature, curvature),
                    Shape::Spiral {
                        curv_start,
                        curv_end,
                    } => (curv_start, curv_end),
                    _ => (0.0, 0.0),
                };
                let dk = (k1 - k0) / g.length;
                let heading = |ds: f64| g.hdg + ds * (k0 + 0.5 * dk * ds);
                let n = (g.length / FINE).ceil() as usize;
                let h = g.length / n as f64;
                let mut p = Vec2::new(g.x, g.y);
                for i in 0..=n {
                    let ds = i as f64 * h;
                    while next <= ds + 0.5 * h && next <= g.length {
                        // Within half a fine step of `ds`: move along the heading there.
                        let t = heading(ds);
                        let q = p + Vec2::new(t.cos(), t.sin()) * (next - ds);
                        out.push((g.s0 + next, q, heading(next)));
                        next += 0.05;
                    }
                    let mid = heading(ds + 0.5 * h);
                    p += Vec2::new(mid.cos(), mid.sin()) * h;
                }
            }
        }
        out
    }

    /// The largest distance, over every 5 cm of every road, between the track's lane centre
    /// and edges and the same points of the OpenDRIVE geometry at the same station.
    fn worst_lane_error(source: &str, text: &str) -> (f64, String) {
        let track = Track::from_xodr(source, text).unwrap();
        let doc = parse(source, text).unwrap();
        let steps = closed_loop(source, &doc).unwrap();
        let mut worst = (0.0, String::new());
        let mut base = 0.0;
        for step in &steps {
            let road = &doc.roads[step.road];
            for g in &road.geometries {
                for (s, reference, hdg) in every_5_cm(g) {
                    let cut = lane_cut(source, road, s).unwrap();
                    let sample = RefSample {
                        s,
                        x: reference.x,
                        y: reference.y,
                        hdg,
                        curvature: 0.0,
                        param: 0.0,
                    };
                    let truth = lane_points(&sample, &cut);
                    let at = base + if step.reversed { road.length - s } else { s };
                    let (left, right) = track.edges_at(at);
                    let (left_truth, right_truth) = if step.reversed {
                        (truth.lo, truth.hi)
                    } else {
                        (truth.hi, truth.lo)
                    };
                    let e = (track.point_at(at, 0.0) - truth.centre)
                        .norm()
                        .max((left - left_truth).norm())
                        .max((right - right_truth).norm());
                    if e > worst.0 {
                        worst = (e, format!("road {} at local s {s:.2}", road.id));
                    }
                }
            }
            base += road.length;
        }
        worst
    }

    #[test]
    fn the_lane_centre_and_edges_are_within_1_cm_of_the_geometry_everywhere() {
        let thunderhill = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shared/tracks/ThunderHill.xodr"
        );
        let text = std::fs::read_to_string(thunderhill)
            .unwrap_or_else(|e| panic!("reference track {thunderhill}: {e}"));
        for (source, text) in [
            ("ThunderHill.xodr", text.as_str()),
            ("zpark.xodr", crate::track::DEFAULT_TRACK_XODR),
        ] {
            let (error, place) = worst_lane_error(source, text);
            println!("{source}: worst {:.2} mm at {place}", error * 1000.0);
            assert!(
                error < 0.01,
                "{source}: {:.1} cm off at {place}",
                error * 100.0
            );
        }
    }
}
