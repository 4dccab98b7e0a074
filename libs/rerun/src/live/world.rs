//! The driver's 3-D scene under `live/world` (z up, the track's own x and y, the OpenDRIVE
//! elevation as z): the lane and its paved verges as meshes, grass embankments from them down
//! to the flat grass under the circuit, the lane
//! edges, the expert's line (when the trial shows it), the car as a box moved every tick, and a
//! camera fixed behind and above the car that the driver's view looks through.

use crate::scenery::Scenery;
use crate::style;
use anyhow::Result;
use rerun::{Color, RecordingStream};
use zcoach_core::geom::Vec2;
use zcoach_core::track::Track;
use zcoach_core::track::surface::{Mesh, RoadSurface};

/// Cross-sections of the road mesh every this many metres.
const SURFACE_STEP: f64 = 2.0;
/// Lines float this far over the road so that they are not hidden in it (m).
const LINE_LIFT: f64 = 0.06;
/// The car's half-size (m): 4.6 m by 1.9 m by 1.4 m.
const CAR_HALF: [f32; 3] = [2.3, 0.95, 0.7];
/// The eye behind and above the car's centre, in the car's frame (x forward, z up), pitched
/// down so that the road ahead fills the view.
const EYE_OFFSET: [f32; 3] = [-9.0, 0.0, 3.6];
const EYE_PITCH_DEG: f32 = 9.0;
/// The camera's vertical field of view and picture shape.
const EYE_FOV_DEG: f32 = 60.0;
const EYE_ASPECT: f32 = 16.0 / 9.0;

const ASPHALT: Color = Color(rerun::datatypes::Rgba32::from_rgb(70, 72, 78));
const VERGE: Color = Color(rerun::datatypes::Rgba32::from_rgb(150, 60, 55));
const GRASS: Color = Color(rerun::datatypes::Rgba32::from_rgb(52, 92, 48));

pub const CAR: &str = "live/world/car";
pub const EXPERT_LINE: &str = "live/world/expert_line";

fn mesh(m: &Mesh, colour: Color) -> rerun::Mesh3D {
    let vertices: Vec<[f32; 3]> = m
        .vertices
        .iter()
        .map(|v| [v[0] as f32, v[1] as f32, v[2] as f32])
        .collect();
    let normals = vec![[0.0f32, 0.0, 1.0]; vertices.len()];
    rerun::Mesh3D::new(vertices)
        .with_triangle_indices(
            m.triangles
                .iter()
                .map(|t| rerun::datatypes::UVec3D::from(*t)),
        )
        .with_vertex_normals(normals)
        .with_albedo_factor(colour.0)
}

/// The 3-D scene of one track.
pub struct World {
    /// The track, for the elevation under the car.
    track: Track,
    expert_line: Vec<[f32; 3]>,
}

impl World {
    pub fn new(track: &Track, scenery: &Scenery) -> Self {
        // Each point of the line takes the elevation of the station it projects to (the
        // previous point's segment is the hint, so the projection stays local).
        let mut hint = None;
        let expert_line = scenery
            .expert_line
            .iter()
            .map(|p| {
                let at = track.project(Vec2::new(p[0] as f64, p[1] as f64), hint);
                hint = Some(at.segment);
                [p[0], p[1], (track.elevation_at(at.s) + LINE_LIFT) as f32]
            })
            .collect();
        World {
            track: track.clone(),
            expert_line,
        }
    }

    /// Everything that does not move (static).
    pub fn log_static(&self, rec: &RecordingStream, scenery: &Scenery) -> Result<()> {
        rec.log_static("live/world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let surface = RoadSurface::new(&self.track, SURFACE_STEP);
        rec.log_static("live/world/road/lane", &mesh(&surface.lane, ASPHALT))?;
        rec.log_static("live/world/road/verges", &mesh(&surface.verges, VERGE))?;
        let [x0, y0, x1, y1] = scenery.bounds().map(|v| v as f32);
        let margin = 400.0;
        // A hair under the embankments' feet, so that the two greens do not fight.
        let low = surface.ground - 0.02;
        let ground = Mesh {
            vertices: [
                [x0 - margin, y0 - margin],
                [x1 + margin, y0 - margin],
                [x1 + margin, y1 + margin],
                [x0 - margin, y1 + margin],
            ]
            .iter()
            .map(|p| [p[0] as f64, p[1] as f64, low])
            .collect(),
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        rec.log_static("live/world/ground", &mesh(&ground, GRASS))?;
        rec.log_static(
            "live/world/road/embankments",
            &mesh(&surface.embankments, GRASS),
        )?;
        // The scenery's edges are taken at evenly spaced stations, the first at 0 and the
        // last at the lap's end.
        let steps = scenery.left_edge.len().saturating_sub(1).max(1);
        let lift = |edge: &[[f32; 2]]| -> Vec<[f32; 3]> {
            edge.iter()
                .enumerate()
                .map(|(i, p)| {
                    let s = self.track.length() * i as f64 / steps as f64;
                    [p[0], p[1], (self.track.elevation_at(s) + LINE_LIFT) as f32]
                })
                .collect()
        };
        rec.log_static(
            "live/world/road/edges",
            &rerun::LineStrips3D::new([lift(&scenery.left_edge), lift(&scenery.right_edge)])
                .with_colors([style::EDGES])
                .with_radii([0.15]),
        )?;
        rec.log_static(
            CAR,
            &rerun::Boxes3D::from_centers_and_half_sizes([[0.0, 0.0, CAR_HALF[2]]], [CAR_HALF])
                .with_colors([style::CAR])
                .with_fill_mode(rerun::components::FillMode::Solid),
        )?;
        let pitch = rerun::RotationAxisAngle::new(
            [0.0, 1.0, 0.0],
            rerun::Angle::from_degrees(EYE_PITCH_DEG),
        );
        rec.log_static(
            format!("{CAR}/eye"),
            &rerun::Transform3D::from_translation_rotation(EYE_OFFSET, pitch),
        )?;
        rec.log_static(
            format!("{CAR}/eye"),
            &rerun::Pinhole::from_fov_and_aspect_ratio(EYE_FOV_DEG.to_radians(), EYE_ASPECT)
                .with_camera_xyz(rerun::components::ViewCoordinates::FLU)
                .with_image_plane_distance(0.5)
                // The frame of the picture the driver looks through is not drawn.
                .with_color(rerun::Color::from_unmultiplied_rgba(0, 0, 0, 0))
                .with_line_width(0.0),
        )?;
        Ok(())
    }

    /// The car at its pose (on `sim_time`, set by the caller).
    pub fn car(&self, rec: &RecordingStream, x: f64, y: f64, yaw: f64, s: f64) -> Result<()> {
        let z = self.track.elevation_at(s);
        let heading =
            rerun::RotationAxisAngle::new([0.0, 0.0, 1.0], rerun::Angle::from_radians(yaw as f32));
        rec.log(
            CAR,
            &rerun::Transform3D::from_translation_rotation([x as f32, y as f32, z as f32], heading),
        )?;
        Ok(())
    }

    /// The expert's line as the driver sees it.
    pub fn expert_strip(&self) -> rerun::LineStrips3D {
        rerun::LineStrips3D::new([self.expert_line.clone()])
            .with_colors([style::EXPERT])
            .with_radii([0.25])
    }
}
