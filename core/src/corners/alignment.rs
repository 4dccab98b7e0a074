//! How a segmentation's boundaries sit against the corners: for each boundary of a skills file
//! (a station where one skill segment ends and the next begins), the nearest edge of a corner's
//! stretch (its braking point, or where the expert is back at full throttle) and how far away it
//! is. A segmentation "at corner scale" puts its boundaries near those edges; the summary
//! compares the boundaries' median distance with what boundaries spread evenly at random would
//! get (the mean distance of a uniform station to the nearest edge, computed exactly).

use super::CornerMap;
use serde::Serialize;

/// Which edge of a corner's stretch a boundary is nearest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Edge {
    /// The corner's start: the expert's braking point (or its turn-in without braking).
    Entry,
    /// The corner's end: the expert back at full throttle (or the bend's exit).
    Exit,
}

impl Edge {
    pub fn name(self) -> &'static str {
        match self {
            Edge::Entry => "entry",
            Edge::Exit => "exit",
        }
    }
}

/// One boundary against its nearest corner edge.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundaryOffset {
    /// The boundary's station (m from the start line).
    pub station: f64,
    /// The nearest corner (`T3`) and which of its edges.
    pub corner: String,
    pub edge: Edge,
    /// Boundary minus edge (m, along the lap, the shorter way round): negative before it.
    pub offset: f64,
}

/// The whole segmentation against the corners.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alignment {
    pub boundaries: Vec<BoundaryOffset>,
    /// Median of |offset| over the boundaries (m).
    pub median_distance: f64,
    /// Mean distance of a station spread uniformly over the lap to its nearest edge (m): what
    /// boundaries placed at random would get.
    pub uniform_distance: f64,
    /// Corners with no boundary inside their stretch or within `NEAR` of it.
    pub corners_without_boundary: Vec<String>,
}

/// A boundary this close (m) to a corner's stretch counts as marking the corner.
pub const NEAR: f64 = 50.0;

/// Signed distance from `b` to `a` the shorter way round a lap of length `lap`.
fn wrapped(a: f64, b: f64, lap: f64) -> f64 {
    let d = (a - b).rem_euclid(lap);
    if d > lap / 2.0 { d - lap } else { d }
}

impl Alignment {
    /// `boundaries`: stations of the segment boundaries (m). An empty corner map gives no
    /// offsets and distances of `NaN`.
    pub fn of(boundaries: &[f64], map: &CornerMap) -> Self {
        let lap = map.lap_length;
        let mut edges: Vec<(f64, String, Edge)> = Vec::new();
        for c in &map.corners {
            edges.push((c.start, c.name(), Edge::Entry));
            edges.push((c.end, c.name(), Edge::Exit));
        }
        let offsets: Vec<BoundaryOffset> = boundaries
            .iter()
            .filter_map(|&b| {
                edges
                    .iter()
                    .map(|(at, name, edge)| (wrapped(b, *at, lap), name, *edge))
                    .min_by(|x, y| x.0.abs().total_cmp(&y.0.abs()))
                    .map(|(offset, name, edge)| BoundaryOffset {
                        station: b,
                        corner: name.clone(),
                        edge,
                        offset,
                    })
            })
            .collect();
        let mut distances: Vec<f64> = offsets.iter().map(|o| o.offset.abs()).collect();
        distances.sort_by(f64::total_cmp);
        let median_distance = median(&distances);
        let corners_without_boundary = map
            .corners
            .iter()
            .filter(|c| {
                !boundaries
                    .iter()
                    .any(|&b| wrapped(b, c.start, lap) >= -NEAR && wrapped(b, c.end, lap) <= NEAR)
            })
            .map(|c| c.name())
            .collect();
        Self {
            boundaries: offsets,
            median_distance,
            uniform_distance: uniform_distance(edges.iter().map(|e| e.0).collect(), lap),
            corners_without_boundary,
        }
    }
}

fn median(sorted: &[f64]) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// Mean distance to the nearest of `edges` of a station uniform on `[0, lap)`: each gap `g`
/// between neighbouring edges (round the lap) contributes `g^2 / 4`.
fn uniform_distance(mut edges: Vec<f64>, lap: f64) -> f64 {
    if edges.is_empty() || lap <= 0.0 {
        return f64::NAN;
    }
    edges.iter_mut().for_each(|e| *e = e.rem_euclid(lap));
    edges.sort_by(f64::total_cmp);
    let n = edges.len();
    let sum: f64 = (0..n)
        .map(|k| {
            let gap = if k + 1 < n {
                edges[k + 1] - edges[k]
            } else {
                edges[0] + lap - edges[k]
            };
            gap * gap / 4.0
        })
        .sum();
    sum / lap
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corners::{Corner, Turn};

    fn corner(number: u32, start: f64, end: f64) -> Corner {
        Corner {
            number,
            turn: Turn::Left,
            start,
            turn_in: start,
            apex: 0.5 * (start + end),
            exit: end,
            end,
            angle_deg: 90.0,
            min_radius: 50.0,
        }
    }

    fn map() -> CornerMap {
        CornerMap {
            lap_length: 1000.0,
            corners: vec![corner(1, 100.0, 200.0), corner(2, 500.0, 600.0)],
        }
    }

    #[test]
    fn each_boundary_is_measured_from_its_nearest_edge_the_shorter_way_round() {
        let a = Alignment::of(&[90.0, 610.0, 990.0], &map());
        let got: Vec<(&str, Edge, f64)> = a
            .boundaries
            .iter()
            .map(|o| (o.corner.as_str(), o.edge, (o.offset * 10.0).round() / 10.0))
            .collect();
        assert_eq!(
            got,
            vec![
                ("T1", Edge::Entry, -10.0),
                ("T2", Edge::Exit, 10.0),
                ("T1", Edge::Entry, -110.0)
            ]
        );
        assert_eq!(a.median_distance, 10.0);
        assert!(a.corners_without_boundary.is_empty());
    }

    #[test]
    fn a_corner_far_from_every_boundary_is_named() {
        let a = Alignment::of(&[150.0], &map());
        assert_eq!(a.corners_without_boundary, vec!["T2".to_string()]);
    }

    #[test]
    fn the_uniform_distance_is_the_exact_mean_over_the_lap() {
        // Edges at 100, 200, 500, 600: gaps 100, 300, 100, 500 -> (1e4 + 9e4 + 1e4 + 25e4) / 4 / 1000.
        let a = Alignment::of(&[], &map());
        assert!(
            (a.uniform_distance - 90.0).abs() < 1e-9,
            "{}",
            a.uniform_distance
        );
        // By sampling: the mean over a fine grid agrees.
        let grid: f64 = (0..100_000)
            .map(|k| {
                let s = k as f64 / 100.0;
                [100.0, 200.0, 500.0, 600.0]
                    .iter()
                    .map(|e| wrapped(s, *e, 1000.0).abs())
                    .fold(f64::INFINITY, f64::min)
            })
            .sum::<f64>()
            / 100_000.0;
        assert!((grid - a.uniform_distance).abs() < 0.01, "{grid}");
    }
}
