//! The OpenDRIVE loader against the original study's Thunderhill file and the embedded circuit.

mod common;

use zcoach_core::track::{SurfaceKind, Track};

#[test]
fn thunderhill_is_one_closed_loop_of_4584_8_m() {
    let track = common::thunderhill();
    let info = track.summary();
    assert!(
        (info.length_m - 4584.8).abs() < 1.0,
        "length {}",
        info.length_m
    );
    assert_eq!(info.roads.len(), 24);
    assert_eq!(info.roads_reversed, 4);
    assert_eq!(info.roads_unused, 0);
    assert!((info.lane_width_min_m - 10.0).abs() < 1e-6, "{info:?}");
    assert!((info.lane_width_max_m - 10.0).abs() < 1e-6, "{info:?}");
    // Every road of the file is in the loop exactly once.
    let mut ids: Vec<_> = info
        .roads
        .iter()
        .map(|r| r.id.parse::<u32>().unwrap())
        .collect();
    ids.sort();
    assert_eq!(ids, (0..24).collect::<Vec<_>>());
}

#[test]
fn thunderhill_lane_centre_is_continuous() {
    let track = common::thunderhill();
    let pts = track.centre().points();
    let max_gap = pts
        .windows(2)
        .map(|w| (w[1] - w[0]).norm())
        .chain(std::iter::once((pts[0] - pts[pts.len() - 1]).norm()))
        .fold(0.0, f64::max);
    // Samples are 0.5 m apart on the reference line; on the outside of the tightest corner the
    // lane centre, 5 m further out, stretches that by (1 + 5 k).
    assert!(max_gap < 1.0, "largest step between samples {max_gap} m");
    // The lane centre is offset 5 m from the reference line, so its length differs from the
    // roads' by about 5 m times the loop's total turning (2 pi): tens of metres, not hundreds.
    let info = track.summary();
    assert!(
        (info.centre_line_length_m - info.length_m).abs() < 60.0,
        "{info:?}"
    );
}

#[test]
fn projection_round_trips_on_thunderhill() {
    let track = common::thunderhill();
    let mut hint = None;
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    let mut s = 0.0;
    while s < track.length() {
        // Inside a corner tighter than |d| the offset curve folds over itself and (s, d) no
        // longer names one point; the round trip is only defined where it does not.
        let k_max = (-10..=10)
            .map(|i| track.pose_at(s + i as f64 * 0.5).curvature.abs())
            .fold(0.0, f64::max);
        for d in [-4.9, -2.0, 0.0, 3.0, 4.9] {
            if d * d * k_max * k_max > 0.8 {
                continue;
            }
            checked += 1;
            let p = track.point_at(s, d);
            let proj = track.project(p, hint);
            hint = Some(proj.segment);
            let ds = track.centre().forward_distance(s, proj.s);
            let ds = ds.min(track.length() - ds);
            worst = worst.max(ds).max((proj.d - d).abs());
        }
        s += 3.7;
    }
    assert!(checked > 6000, "only {checked} points checked");
    assert!(worst < 1e-6, "worst round-trip error {worst}");
}

#[test]
fn embedded_default_circuit_is_a_3_to_5_km_loop() {
    let track = Track::default_circuit();
    let info = track.summary();
    assert!(info.length_m > 3000.0 && info.length_m < 5000.0, "{info:?}");
    assert_eq!(info.roads.len(), 3);
    assert_eq!(info.roads_reversed, 1);
    // The hairpin (R = 20 m at the reference line, the lane centre is on it).
    assert!((info.min_radius_m - 20.0).abs() < 0.5, "{info:?}");
    assert!((info.elevation_min_m + 6.0).abs() < 1e-6);
    // s = 0 is on the main straight, heading east.
    let start = track.pose_at(0.0);
    assert!(start.point.norm() < 1e-9 && start.heading.abs() < 1e-9);
}

#[test]
fn surface_is_lane_then_verge_then_grass() {
    let track = Track::default_circuit();
    assert_eq!(track.surface_at(100.0, 4.9), SurfaceKind::Lane);
    assert_eq!(track.surface_at(100.0, -5.5), SurfaceKind::Verge);
    assert_eq!(track.surface_at(100.0, 6.5), SurfaceKind::Grass);
}

#[test]
fn malformed_input_errors_name_the_element() {
    use zcoach_core::track::DEFAULT_TRACK_XODR as GOOD;
    let cases = [
        (
            GOOD.replacen("length=\"7.0000000000000000e+02\"", "length=\"seven\"", 1),
            "attribute \"length\" is not a number: \"seven\"",
        ),
        (
            GOOD.replacen("contactPoint=\"end\"", "contactPoint=\"middle\"", 1),
            "contactPoint must be \"start\" or \"end\"",
        ),
        (
            GOOD.replacen("<line/>", "<cubic/>", 1),
            "unknown geometry \"cubic\"",
        ),
        (
            GOOD.replacen("type=\"driving\"", "type=\"sidewalk\"", 1),
            "has 0 driving lanes",
        ),
        (
            GOOD.replacen("pRange", "x", 1)
                .replacen("<OpenDRIVE>", "<Other>", 1)
                .replacen("</OpenDRIVE>", "</Other>", 1),
            "root element must be <OpenDRIVE>",
        ),
        (
            GOOD.replacen(
                "elementId=\"2\" contactPoint=\"start\"",
                "elementId=\"0\" contactPoint=\"end\"",
                1,
            ),
            "contradict",
        ),
    ];
    for (text, expected) in cases {
        let e = Track::from_xodr("bad.xodr", &text).expect_err(expected);
        let msg = e.to_string();
        assert!(msg.starts_with("bad.xodr: "), "{msg}");
        assert!(msg.contains(expected), "expected {expected:?} in {msg}");
    }
}

#[test]
fn a_gap_between_roads_is_an_error() {
    // Move road 2's first geometry 3 m north.
    let good = zcoach_core::track::DEFAULT_TRACK_XODR;
    let start = good.find("<road name=\"Chicane").unwrap();
    let geo = start + good[start..].find("y=\"").unwrap() + 3;
    let end = geo + good[geo..].find('"').unwrap();
    let y: f64 = good[geo..end].parse().unwrap();
    let bad = format!("{}{:.16e}{}", &good[..geo], y + 3.0, &good[end..]);
    let msg = Track::from_xodr("gap.xodr", &bad).unwrap_err().to_string();
    assert!(
        msg.contains("away from where road")
            || msg.contains("not continuous")
            || msg.contains("away from where the previous"),
        "{msg}"
    );
}

#[test]
fn a_circuit_is_identified_by_its_name_or_file_and_its_length() {
    let zpark = Track::default_circuit().id();
    assert_eq!(zpark.name, "Z-Park");
    let text = zcoach_core::track::DEFAULT_TRACK_XODR.replace("name=\"Z-Park\"", "name=\"\"");
    let unnamed = Track::from_xodr("some/dir/Loop.xodr", &text).unwrap().id();
    assert_eq!(
        unnamed.name, "Loop",
        "the file's stem when the header names none"
    );
    assert!((unnamed.length_m - zpark.length_m).abs() < 1e-9);
    assert!(!unnamed.matches(&zpark));
    let shorter = zcoach_core::track::TrackId {
        length_m: zpark.length_m - 3.0,
        ..zpark.clone()
    };
    assert!(!shorter.matches(&zpark) && zpark.matches(&zpark));
}

/// The lane centre's own curvature at each sample (the track's curvature column is the
/// reference line's; the lane centre, 5 m to one side, turns tighter on the inside), from the
/// heading change over each chord.
fn lane_centre_curvature(track: &Track) -> Vec<f64> {
    let c = track.centre();
    let (s, p) = (c.stations(), c.points());
    let n = p.len();
    (0..n)
        .map(|i| {
            let j = (i + 1) % n;
            let h = |k: usize| track.pose_at(s[k]).heading;
            let dh = zcoach_core::geom::wrap_angle(h(j) - h(i));
            dh / (p[j] - p[i]).norm()
        })
        .collect()
}

/// Issue 21 item 9: 20 m off Thunderhill (a car on the grass) the station moved 1.0-1.4 m while
/// the car moved 0.3 m. Inside a corner of radius R a point d off the centre moves the station
/// R / (R - |d|) times as fast as itself (3.3 at R = 29 m, d = 20 m), which is what was seen;
/// what must hold is that wherever the offset curve does not fold, (s, d) names one point and the
/// hinted projection finds it exactly, walking along the trajectory as the car does. Where the
/// offset curve folds (a corner tighter than the offset) a point is as near the entry as the exit
/// and no projection onto a centre line can be continuous; those points are not checked.
#[test]
fn projection_stays_exact_twenty_metres_off_thunderhill() {
    let track = common::thunderhill();
    let k = lane_centre_curvature(&track);
    let c = track.centre();
    for d in [-20.0, -12.0, 12.0, 20.0] {
        let mut hint = None;
        let mut worst: f64 = 0.0;
        let mut at = 0.0;
        let mut checked = 0;
        let mut s: f64 = 0.0;
        while s < track.length() {
            let i = c.locate(s).i;
            let fold = (0..161)
                .map(|o| k[(i + k.len() + o - 80) % k.len()] * d)
                .fold(f64::NEG_INFINITY, f64::max);
            let p = track.point_at(s, d);
            let proj = track.project(p, hint);
            hint = Some(proj.segment);
            // Only where the offset curve is far from folding (k d < 0.8 everywhere near).
            if fold < 0.8 {
                checked += 1;
                let ds = c.forward_distance(s, proj.s);
                let err = ds.min(track.length() - ds).max((proj.d - d).abs());
                if err > worst {
                    (worst, at) = (err, s);
                }
            }
            s += 0.3;
        }
        assert!(checked > 10000, "d {d}: only {checked} points checked");
        assert!(
            worst < 1e-6,
            "d {d}: worst round-trip error {worst} m at s {at}"
        );
    }
}
