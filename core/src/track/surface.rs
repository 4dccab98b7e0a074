//! The road surface as triangles, for a 3-D view: the driving lane and its paved verges as
//! two meshes that follow the track's elevation, and the grass embankments that join them to
//! the flat ground under the circuit. Pure geometry; the viewer only copies it.
//!
//! Without the embankments a hilly circuit's road hangs in the air over a ground laid at its
//! lowest point: the driver saw the verges and edges of the far side of Z-Park as floating
//! pink and red segments (issue 21, item 13).
//!
//! Each mesh is a strip of quads between cross-sections taken every `step` metres along the
//! loop (the last one joins the first, so the surface is closed); a cross-section's points lie
//! at the lane's edges and, for the verges, at the verges' outer edges, all at the centre
//! line's elevation at that station (OpenDRIVE's superelevation is not read by the track).

use super::Track;

/// Triangles over shared vertices (x, y, z in metres, the track's frame, z up).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Area of the triangles (m²).
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                let n = [
                    u[1] * v[2] - u[2] * v[1],
                    u[2] * v[0] - u[0] * v[2],
                    u[0] * v[1] - u[1] * v[0],
                ];
                0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
            })
            .sum()
    }

    /// A closed strip of quads between consecutive cross-sections of `width` points each:
    /// quad (k, k+1) between sections i and i+1 for every k < width - 1, skipping the quads
    /// `skip(k)` names (the lane between two verges).
    fn strip(sections: &[Vec<[f64; 3]>], skip: impl Fn(usize) -> bool) -> Mesh {
        let width = sections.first().map_or(0, Vec::len);
        let mut mesh = Mesh {
            vertices: sections.iter().flatten().copied().collect(),
            triangles: Vec::new(),
        };
        let n = sections.len();
        for i in 0..n {
            let j = (i + 1) % n;
            for k in 0..width.saturating_sub(1) {
                if skip(k) {
                    continue;
                }
                let a = (i * width + k) as u32;
                let b = (i * width + k + 1) as u32;
                let c = (j * width + k) as u32;
                let d = (j * width + k + 1) as u32;
                mesh.triangles.push([a, c, b]);
                mesh.triangles.push([b, c, d]);
            }
        }
        mesh
    }
}

/// How far the grass embankment reaches beyond each verge (m, in plan).
pub const EMBANKMENT_WIDTH: f64 = 30.0;

/// The lane, the verges and the embankments of a circuit.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadSurface {
    pub lane: Mesh,
    pub verges: Mesh,
    /// From each verge's outer edge (at the road's elevation) down to the ground's elevation
    /// `EMBANKMENT_WIDTH` further out.
    pub embankments: Mesh,
    /// The ground's elevation: just under the circuit's lowest point.
    pub ground: f64,
}

impl RoadSurface {
    /// Cross-sections every `step` metres (at least 3 of them).
    pub fn new(track: &Track, step: f64) -> Self {
        let n = ((track.length() / step.max(0.1)).ceil() as usize).max(3);
        let station = |i: usize| track.length() * i as f64 / n as f64;
        let ground = (0..n)
            .map(|i| track.elevation_at(station(i)))
            .fold(f64::INFINITY, f64::min)
            - 0.05;
        // Per section, from left to right: outer left verge, left edge, right edge, outer
        // right verge.
        let sections: Vec<Vec<[f64; 3]>> = (0..n)
            .map(|i| {
                let s = station(i);
                let w = track.half_width_at(s);
                let (vl, vr) = track.verges_at(s);
                let z = track.elevation_at(s);
                [w + vl, w, -w, -w - vr]
                    .map(|d| {
                        let p = track.point_at(s, d);
                        [p.x, p.y, z]
                    })
                    .to_vec()
            })
            .collect();
        // Per section: the left embankment's foot, the outer left verge, the outer right
        // verge, the right embankment's foot.
        let banks: Vec<Vec<[f64; 3]>> = sections
            .iter()
            .enumerate()
            .map(|(i, section)| {
                let s = station(i);
                let w = track.half_width_at(s);
                let (vl, vr) = track.verges_at(s);
                let foot = |d: f64| {
                    let p = track.point_at(s, d);
                    [p.x, p.y, ground]
                };
                vec![
                    foot(w + vl + EMBANKMENT_WIDTH),
                    section[0],
                    section[3],
                    foot(-w - vr - EMBANKMENT_WIDTH),
                ]
            })
            .collect();
        RoadSurface {
            lane: Mesh::strip(&sections, |k| k != 1),
            verges: Mesh::strip(&sections, |k| k == 1),
            embankments: Mesh::strip(&banks, |k| k == 1),
            ground,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lane_covers_the_track_at_its_elevation() {
        let track = Track::default_circuit();
        let surface = RoadSurface::new(&track, 2.0);
        let lane = &surface.lane;
        let n = lane.vertices.len() / 4;
        assert_eq!(lane.triangles.len(), 2 * n, "two triangles per section");
        assert!(
            lane.triangles
                .iter()
                .flatten()
                .all(|&i| (i as usize) < lane.vertices.len())
        );
        // The lane's area is its length times its width, within the error of the chords and
        // of the width's change along the loop.
        let mean_width: f64 = (0..1000)
            .map(|i| 2.0 * track.half_width_at(track.length() * i as f64 / 1000.0))
            .sum::<f64>()
            / 1000.0;
        let expected = track.length() * mean_width;
        assert!(
            (lane.area() - expected).abs() < 0.02 * expected,
            "{} m² vs {expected} m²",
            lane.area()
        );
        // Every vertex stands at the centre line's elevation of its station.
        for (i, v) in lane.vertices.iter().enumerate().step_by(97) {
            let s = track.length() * (i / 4) as f64 / n as f64;
            assert!((v[2] - track.elevation_at(s)).abs() < 1e-9);
        }
    }

    #[test]
    fn the_verges_lie_outside_the_lane_and_are_as_wide_as_the_track_says() {
        let track = Track::default_circuit();
        let surface = RoadSurface::new(&track, 5.0);
        assert_eq!(
            surface.verges.triangles.len(),
            2 * surface.lane.triangles.len()
        );
        let n = surface.lane.vertices.len() / 4;
        let verge_area: f64 = (0..n)
            .map(|i| {
                let (l, r) = track.verges_at(track.length() * i as f64 / n as f64);
                l + r
            })
            .sum::<f64>()
            * track.length()
            / n as f64;
        let area = surface.verges.area();
        assert!(
            (area - verge_area).abs() <= 0.05 * verge_area.max(1.0),
            "{area} m² vs {verge_area} m²"
        );
    }

    #[test]
    fn the_surface_follows_the_elevation_of_a_hilly_track() {
        // Z-Park climbs and falls 6 m (the Thunderhill file's elevation records are all 0).
        let track = Track::default_circuit();
        let surface = RoadSurface::new(&track, 2.0);
        let z: Vec<f64> = surface.lane.vertices.iter().map(|v| v[2]).collect();
        let (lo, hi) = z
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &z| (a.min(z), b.max(z)));
        let summary = track.summary();
        assert!((lo - summary.elevation_min_m).abs() < 0.5, "{lo}");
        assert!((hi - summary.elevation_max_m).abs() < 0.5, "{hi}");
        assert!(hi - lo > 1.0, "Z-Park is hilly: {lo}..{hi} m");
    }

    #[test]
    fn embankments_join_every_verge_to_the_ground() {
        // Issue 21 item 13: the road of a hilly circuit floated over a ground at its lowest
        // point. Every verge's outer edge is the top of an embankment whose foot is on the
        // ground, so no part of the road is over empty space at its edge.
        let track = Track::default_circuit();
        let surface = RoadSurface::new(&track, 2.0);
        let n = surface.verges.vertices.len() / 4;
        let banks = &surface.embankments;
        assert_eq!(banks.vertices.len(), 4 * n);
        assert_eq!(banks.triangles.len(), 4 * n, "two quads per section");
        let summary = track.summary();
        assert!(surface.ground < summary.elevation_min_m);
        for i in 0..n {
            let (verge, bank) = (
                &surface.verges.vertices[4 * i..4 * i + 4],
                &banks.vertices[4 * i..4 * i + 4],
            );
            assert_eq!(
                bank[1], verge[0],
                "section {i}: left top is the verge's edge"
            );
            assert_eq!(
                bank[2], verge[3],
                "section {i}: right top is the verge's edge"
            );
            for (foot, top) in [(bank[0], bank[1]), (bank[3], bank[2])] {
                assert_eq!(foot[2], surface.ground);
                let plan = (foot[0] - top[0]).hypot(foot[1] - top[1]);
                assert!(
                    (plan - EMBANKMENT_WIDTH).abs() < 1e-6,
                    "section {i}: {plan} m"
                );
            }
        }
        // Z-Park's high ground is 6 m over its low ground: the embankments there are slopes.
        let highest = banks.vertices.iter().map(|v| v[2]).fold(f64::MIN, f64::max);
        assert!(
            highest - surface.ground > 5.0,
            "{highest} over {}",
            surface.ground
        );
    }
}
