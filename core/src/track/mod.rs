//! The circuit: one closed loop built from an OpenDRIVE file, sampled densely along the centre
//! of its driving lane, with the queries the simulation needs every tick (projection with a
//! hint, pose at a station, lane edges, surface and grade).
//!
//! Station `s` is OpenDRIVE's own road coordinate, summed along the loop (so the Thunderhill
//! file has the 4584.8 m its roads declare); the lateral offset `d` is measured from the
//! centre of the driving lane, positive to the left of the direction of travel.

mod lane;
pub mod opendrive;
pub mod path;
mod sampling;
pub mod surface;
use sampling::LaneSample;

use crate::geom::Vec2;
pub use opendrive::TrackError;
use opendrive::chain::{LoopStep, closed_loop};
use opendrive::parse::{OpenDrive, Road};
pub use path::{Path, PathPose, Projection};
use serde::Serialize;

/// The circuit Z-COACH ships and uses when no track file is given: authored by this project
/// (see `scripts/make_default_track.py`), 3.7 km with a hairpin, fast sweepers, a 1.5 km
/// straight and a chicane.
pub const DEFAULT_TRACK_XODR: &str = include_str!("../../tracks/zpark.xodr");
/// The name the embedded default circuit reports as its source.
pub const DEFAULT_TRACK_NAME: &str = "zpark.xodr (embedded)";

/// Largest gap tolerated where one geometry or road ends and the next begins (m).
const JOIN_TOLERANCE: f64 = 0.5;
/// The shortest loop that makes a circuit (m): some samples of lane centre to drive along.
const MIN_LOOP_LENGTH: f64 = 10.0;

/// One road of the loop, as the summary reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoadInLoop {
    pub id: String,
    pub name: String,
    pub length: f64,
    pub reversed: bool,
    /// Station of the loop where this road begins.
    pub start_s: f64,
}

/// What `zcoach track info` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackSummary {
    pub source: String,
    pub name: String,
    pub length_m: f64,
    pub centre_line_length_m: f64,
    pub roads: Vec<RoadInLoop>,
    pub roads_reversed: usize,
    pub roads_unused: usize,
    pub lane_width_min_m: f64,
    pub lane_width_max_m: f64,
    pub min_radius_m: f64,
    pub elevation_min_m: f64,
    pub elevation_max_m: f64,
    pub samples: usize,
}

/// The surface under a point of the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SurfaceKind {
    /// Inside the driving lane.
    Lane,
    /// Paved verge beside the lane (shoulder): full grip, but a lane invasion.
    Verge,
    /// Beyond the paved area.
    Grass,
}

/// What identifies a circuit in files made from it (skills and feedback files): its name and
/// its length, so that a file made on another track is refused.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackId {
    pub name: String,
    pub length_m: f64,
}

impl TrackId {
    /// The same circuit: the same name and a length within 0.5 m.
    pub fn matches(&self, other: &TrackId) -> bool {
        self.name == other.name && (self.length_m - other.length_m).abs() < 0.5
    }
}

impl std::fmt::Display for TrackId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({:.1} m)", self.name, self.length_m)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    source: String,
    name: String,
    centre: Path,
    half_width: Vec<f64>,
    verge_left: Vec<f64>,
    verge_right: Vec<f64>,
    elevation: Vec<f64>,
    grade: Vec<f64>,
    roads: Vec<RoadInLoop>,
    roads_unused: usize,
}

/// Per-sample columns while building.
#[derive(Default)]
struct Columns {
    s: Vec<f64>,
    points: Vec<Vec2>,
    heading: Vec<f64>,
    curvature: Vec<f64>,
    half_width: Vec<f64>,
    verge_left: Vec<f64>,
    verge_right: Vec<f64>,
    elevation: Vec<f64>,
    grade: Vec<f64>,
}

impl Track {
    /// The embedded default circuit.
    pub fn default_circuit() -> Self {
        Self::from_xodr(DEFAULT_TRACK_NAME, DEFAULT_TRACK_XODR)
            .expect("the embedded default track is valid (checked by its test)")
    }

    /// Builds the circuit from the text of an `.xodr` file; `source` names it in errors.
    pub fn from_xodr(source: &str, text: &str) -> Result<Self, TrackError> {
        let doc = opendrive::parse::parse(source, text)?;
        let steps = closed_loop(source, &doc)?;
        let total: f64 = steps.iter().map(|s| doc.roads[s.road].length).sum();
        if !(MIN_LOOP_LENGTH..=opendrive::parse::MAX_LENGTH).contains(&total) {
            return Err(TrackError::new(
                source,
                doc.roads[0].location.clone(),
                format!(
                    "the loop of {} roads is {total} m long; a circuit is between \
                     {MIN_LOOP_LENGTH} and {} m",
                    steps.len(),
                    opendrive::parse::MAX_LENGTH
                ),
            ));
        }
        Self::build(source, &doc, &steps)
    }

    fn build(source: &str, doc: &OpenDrive, steps: &[LoopStep]) -> Result<Self, TrackError> {
        let mut cols = Columns::default();
        let mut roads = Vec::with_capacity(steps.len());
        let mut base = 0.0;
        let mut previous: Option<&Road> = None;
        for step in steps {
            let road = &doc.roads[step.road];
            let mut samples = sampling::lane_samples(source, road)?;
            if step.reversed {
                samples.reverse();
            }
            // Where two roads meet, their end samples are the same point: keep the new road's.
            let previous_end = previous.and_then(|_| cols.pop());
            let first_new = cols.points.len();
            for sample in &samples {
                push_sample(road, sample, step.reversed, base, &mut cols);
            }
            if let (Some(prev), Some(end)) = (previous, previous_end) {
                let gap = (cols.points[first_new] - end).norm();
                if gap > JOIN_TOLERANCE {
                    return Err(TrackError::new(
                        source,
                        road.location.clone(),
                        format!(
                            "starts {gap:.2} m away from where road \"{}\" ends; the loop is not continuous",
                            prev.id
                        ),
                    ));
                }
            }
            roads.push(RoadInLoop {
                id: road.id.clone(),
                name: road.name.clone(),
                length: road.length,
                reversed: step.reversed,
                start_s: base,
            });
            base += road.length;
            previous = Some(road);
        }
        let last = cols.points.len() - 1;
        let gap = (cols.points[last] - cols.points[0]).norm();
        if gap > JOIN_TOLERANCE {
            let road = previous.expect("at least one road");
            return Err(TrackError::new(
                source,
                road.location.clone(),
                format!(
                    "ends {gap:.2} m away from the start of the first road; the loop is not closed"
                ),
            ));
        }
        cols.pop();
        let centre = Path::from_samples(
            cols.s,
            cols.points,
            cols.heading,
            cols.curvature,
            base,
            true,
        );
        Ok(Self {
            source: source.to_owned(),
            name: doc.name.clone(),
            centre,
            half_width: cols.half_width,
            verge_left: cols.verge_left,
            verge_right: cols.verge_right,
            elevation: cols.elevation,
            grade: cols.grade,
            roads_unused: doc.roads.len() - steps.len(),
            roads,
        })
    }

    /// One lap (m).
    pub fn length(&self) -> f64 {
        self.centre.length()
    }

    /// The centre of the driving lane.
    pub fn centre(&self) -> &Path {
        &self.centre
    }

    /// The circuit's name (the file's stem when its header names none) and length.
    pub fn id(&self) -> TrackId {
        let name = if self.name.trim().is_empty() {
            std::path::Path::new(&self.source)
                .file_stem()
                .map_or_else(|| self.source.clone(), |s| s.to_string_lossy().into_owned())
        } else {
            self.name.clone()
        };
        TrackId {
            name,
            length_m: self.length(),
        }
    }

    pub fn source(&self) -> &str {
        &self.source
    }

    /// Where a world point lies on the track; pass the previous result's `segment` as the hint.
    pub fn project(&self, p: Vec2, hint: Option<usize>) -> Projection {
        self.centre.project(p, hint)
    }

    pub fn pose_at(&self, s: f64) -> PathPose {
        self.centre.pose_at(s)
    }

    pub fn point_at(&self, s: f64, d: f64) -> Vec2 {
        self.centre.point_at(s, d)
    }

    /// Half the driving lane's width at a station (m).
    pub fn half_width_at(&self, s: f64) -> f64 {
        self.centre.interpolate(&self.half_width, s)
    }

    /// Left and right edges of the driving lane at a station.
    pub fn edges_at(&self, s: f64) -> (Vec2, Vec2) {
        let w = self.half_width_at(s);
        (self.point_at(s, w), self.point_at(s, -w))
    }

    /// Widths of the paved verges (shoulder, border, curb) left and right of the lane (m).
    pub fn verges_at(&self, s: f64) -> (f64, f64) {
        let c = &self.centre;
        (
            c.interpolate(&self.verge_left, s),
            c.interpolate(&self.verge_right, s),
        )
    }

    pub fn elevation_at(&self, s: f64) -> f64 {
        self.centre.interpolate(&self.elevation, s)
    }

    /// Road grade along the direction of travel (dz/ds, positive uphill).
    pub fn grade_at(&self, s: f64) -> f64 {
        self.centre.interpolate(&self.grade, s)
    }

    /// The surface at station `s`, lateral offset `d`.
    pub fn surface_at(&self, s: f64, d: f64) -> SurfaceKind {
        let l = self.centre.locate(s);
        let lerp = |c: &[f64]| crate::geom::lerp(c[l.i], c[l.j], l.u);
        let w = lerp(&self.half_width);
        let verge = if d >= 0.0 {
            lerp(&self.verge_left)
        } else {
            lerp(&self.verge_right)
        };
        if d.abs() <= w {
            SurfaceKind::Lane
        } else if d.abs() <= w + verge {
            SurfaceKind::Verge
        } else {
            SurfaceKind::Grass
        }
    }

    pub fn summary(&self) -> TrackSummary {
        let widths = self.half_width.iter().map(|w| 2.0 * w);
        let min_w = widths.clone().fold(f64::INFINITY, f64::min);
        let max_w = widths.fold(0.0, f64::max);
        let max_k = self
            .centre
            .curvatures()
            .iter()
            .fold(0.0f64, |m, k| m.max(k.abs()));
        let pts = self.centre.points();
        let centre_len: f64 = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>()
            + (pts[0] - pts[pts.len() - 1]).norm();
        TrackSummary {
            source: self.source.clone(),
            name: self.name.clone(),
            length_m: self.length(),
            centre_line_length_m: centre_len,
            roads_reversed: self.roads.iter().filter(|r| r.reversed).count(),
            roads: self.roads.clone(),
            roads_unused: self.roads_unused,
            lane_width_min_m: min_w,
            lane_width_max_m: max_w,
            min_radius_m: if max_k > 0.0 {
                1.0 / max_k
            } else {
                f64::INFINITY
            },
            elevation_min_m: self.elevation.iter().copied().fold(f64::INFINITY, f64::min),
            elevation_max_m: self
                .elevation
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
            samples: pts.len(),
        }
    }
}

impl Columns {
    /// Drops the last sample; returns its point.
    fn pop(&mut self) -> Option<Vec2> {
        self.s.pop();
        self.heading.pop();
        self.curvature.pop();
        self.half_width.pop();
        self.verge_left.pop();
        self.verge_right.pop();
        self.elevation.pop();
        self.grade.pop();
        self.points.pop()
    }
}

fn push_sample(road: &Road, sample: &LaneSample, reversed: bool, base: f64, cols: &mut Columns) {
    let (rs, cut) = (&sample.reference, &sample.cut);
    let t_centre = 0.5 * (cut.t_lo + cut.t_hi);
    let (sin_h, cos_h) = rs.hdg.sin_cos();
    let point = Vec2::new(rs.x - t_centre * sin_h, rs.y + t_centre * cos_h);
    let sign = if reversed { -1.0 } else { 1.0 };
    // In the direction of travel: curvature and left offset of the lane centre.
    let kappa = sign * rs.curvature;
    let d_centre = sign * t_centre;
    let (verge_left, verge_right) = if reversed {
        (cut.verge_lo, cut.verge_hi)
    } else {
        (cut.verge_hi, cut.verge_lo)
    };
    cols.s
        .push(base + if reversed { road.length - rs.s } else { rs.s });
    cols.points.push(point);
    cols.heading
        .push(rs.hdg + if reversed { std::f64::consts::PI } else { 0.0 });
    cols.curvature.push(kappa / (1.0 - d_centre * kappa));
    cols.half_width.push(0.5 * (cut.t_hi - cut.t_lo));
    cols.verge_left.push(verge_left);
    cols.verge_right.push(verge_right);
    cols.elevation.push(road.elevation.value(rs.s));
    cols.grade.push(sign * road.elevation.slope(rs.s));
}
