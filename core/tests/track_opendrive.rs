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
