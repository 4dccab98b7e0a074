//! Colours and line widths shared by every view, so that a channel, a role or a trial has
//! the same colour wherever it appears.

use rerun::Color;

/// The channels' colours: steer, throttle, brake (alphas, zpd bars, skill segments).
pub const CHANNEL: [(u8, u8, u8); 3] = [(80, 140, 255), (60, 200, 90), (240, 80, 60)];

/// The channel names, in the schemas' order.
pub const CHANNEL_NAMES: [&str; 3] = ["steer", "throttle", "brake"];

/// Who commands a channel: the student, the agent, and what the blend applied.
pub const ROLES: [&str; 3] = ["student", "agent", "applied"];

/// A channel's colour for a role: the student lighter, the agent darker, the applied
/// command the channel's own colour.
pub fn role_colour(channel: usize, role: usize) -> Color {
    let (r, g, b) = CHANNEL[channel];
    let mix = |c: u8, towards: u8, f: f32| (c as f32 + (towards as f32 - c as f32) * f) as u8;
    match role {
        0 => Color::from_rgb(mix(r, 255, 0.55), mix(g, 255, 0.55), mix(b, 255, 0.55)),
        1 => Color::from_rgb(mix(r, 0, 0.45), mix(g, 0, 0.45), mix(b, 0, 0.45)),
        _ => Color::from_rgb(r, g, b),
    }
}

pub fn channel_colour(channel: usize) -> Color {
    let (r, g, b) = CHANNEL[channel];
    Color::from_rgb(r, g, b)
}

/// A colour in a constant.
const fn rgb(r: u8, g: u8, b: u8) -> Color {
    Color(rerun::datatypes::Rgba32::from_rgb(r, g, b))
}

/// The expert's line and spectrum.
pub const EXPERT: Color = rgb(60, 200, 90);
/// The expert's lap where a trial is drawn over it in the channels' colours (by distance).
pub const REFERENCE: Color = rgb(170, 170, 170);
/// The lane edges in 3-D, labels and marks.
pub const EDGES: Color = rgb(200, 200, 200);
/// The lane's edges on the maps: darker and thinner than the paths over them, so that a path
/// is not taken for an edge (issue 21, item 14).
pub const LANE_EDGES: Color = rgb(105, 105, 105);
/// Lane invasions.
pub const INVASION: Color = rgb(255, 40, 40);
/// Where the car left the track.
pub const OFF_TRACK: Color = rgb(255, 150, 0);
/// What the coach said.
pub const FEEDBACK: Color = rgb(255, 230, 80);
/// The car.
pub const CAR: Color = rgb(255, 255, 255);

/// A colour per trial or latent skill (cycled): distinct hues on a dark background.
pub const PALETTE: [(u8, u8, u8); 8] = [
    (230, 25, 75),
    (60, 180, 75),
    (255, 225, 25),
    (0, 130, 200),
    (245, 130, 48),
    (145, 30, 180),
    (70, 240, 240),
    (240, 50, 230),
];

pub fn palette(k: usize) -> Color {
    let (r, g, b) = PALETTE[k % PALETTE.len()];
    Color::from_rgb(r, g, b)
}

/// The speed ramp from slow (blue) to fast (red); `f` is the share of the scale's top.
pub fn speed_colour(f: f64) -> Color {
    let f = f.clamp(0.0, 1.0);
    Color::from_rgb(
        (255.0 * f) as u8,
        (80.0 + 80.0 * (1.0 - f)) as u8,
        (255.0 * (1.0 - f)) as u8,
    )
}

/// Lines drawn in UI points stay visible however far the view is zoomed out.
pub fn ui_width(points: f32) -> rerun::components::Radius {
    rerun::components::Radius::new_ui_points(points)
}
