//! Hostile track files (issue 12, item 10): each one ends in an error naming the element and
//! its line, quickly and in bounded memory: no panic, no abort, no runaway.

use zcoach_core::track::{DEFAULT_TRACK_XODR as GOOD, Track};

fn refused(text: &str, expected: &str) -> String {
    let e = Track::from_xodr("hostile.xodr", text).expect_err(expected);
    let msg = e.to_string();
    assert!(msg.starts_with("hostile.xodr: "), "{msg}");
    assert!(msg.contains(expected), "expected {expected:?} in {msg}");
    msg
}

#[test]
fn a_geometry_of_length_1e12_is_refused_before_it_is_sampled() {
    let text = GOOD.replacen("length=\"7.0000000000000000e+02\"", "length=\"1e12\"", 1);
    let msg = refused(&text, "lies outside the road's length");
    assert!(msg.contains("line 10: <geometry> of road \"0\""), "{msg}");
}

#[test]
fn a_road_of_length_1e12_is_refused() {
    let text = GOOD.replacen("length=\"1.0528318530717959e+03\"", "length=\"1e12\"", 1);
    let msg = refused(&text, "longer than any circuit");
    assert!(msg.contains("line 4: <road> of road \"0\""), "{msg}");
}

/// One road, a line out and back would not close; a tiny circle does: an arc of curvature
/// 2 pi / L and length L.
fn circle(length: f64) -> String {
    let k = std::f64::consts::TAU / length;
    format!(
        r#"<?xml version="1.0"?>
<OpenDRIVE>
  <header name="Tiny"/>
  <road id="0" length="{length}" junction="-1">
    <link><successor elementType="road" elementId="0" contactPoint="start"/></link>
    <planView>
      <geometry s="0" x="0" y="0" hdg="0" length="{length}"><arc curvature="{k}"/></geometry>
    </planView>
    <lanes>
      <laneSection s="0">
        <center><lane id="0" type="none"/></center>
        <right><lane id="-1" type="driving"><width sOffset="0" a="0.02" b="0" c="0" d="0"/></lane></right>
      </laneSection>
    </lanes>
  </road>
</OpenDRIVE>
"#
    )
}

#[test]
fn a_loop_shorter_than_half_a_metre_is_an_error_not_a_panic() {
    refused(&circle(0.3), "a circuit is between 10 and");
}

#[test]
fn duplicate_road_ids_are_refused_naming_both() {
    let second = GOOD.find("<road name=\"Chicane").expect("road 2");
    let id_at = second + GOOD[second..].find("id=\"2\"").expect("its id");
    let text = format!("{}id=\"1\"{}", &GOOD[..id_at], &GOOD[id_at + 6..]);
    let msg = refused(&text, "road id \"1\" is used twice (first at line");
    assert!(msg.contains("<road> of road \"1\""), "{msg}");
}

#[test]
fn truncated_xml_names_its_line() {
    let cut = &GOOD[..GOOD.len() / 2];
    let msg = refused(cut, "not a well-formed XML document");
    let line = msg
        .split("line ")
        .nth(1)
        .and_then(|r| r.split([',', ':']).next())
        .and_then(|n| n.parse::<usize>().ok())
        .expect("a line number");
    assert!(line > 10, "{msg}");
}

#[test]
fn line_numbers_of_errors_are_right_deep_in_a_large_file() {
    // The index that replaced roxmltree's per-call position count must give the same lines.
    let padding = "<!-- padding -->\n".repeat(5000);
    let text = GOOD
        .replacen("<OpenDRIVE>\n", &format!("<OpenDRIVE>\n{padding}"), 1)
        .replacen("<line/>", "<cubic/>", 1);
    let line = 1 + text[..text.find("<cubic/>").unwrap()].matches('\n').count();
    refused(&text, &format!("line {line}: <cubic> of road \"0\""));
}

/// Issue 21, item 8: a lane 1e100 m wide (took 4.9 s and 496 MB, then blamed the loop).
#[test]
fn a_lane_width_beyond_any_road_is_refused_at_its_width_element() {
    let text = GOOD.replacen(
        r#"<width sOffset="0" a="1.0000000000000000e+01""#,
        r#"<width sOffset="0" a="1e100""#,
        1,
    );
    let msg = refused(&text, "lane width reaches 1e100 m");
    assert!(msg.contains("line 42: <width> of road \"0\""), "{msg}");
    // A cubic term that grows past the bound inside its stretch, though a is sane.
    let text = GOOD.replacen(
        r#"<width sOffset="0" a="1.0000000000000000e+01" b="0" c="0" d="0""#,
        r#"<width sOffset="0" a="1.0000000000000000e+01" b="0" c="0" d="1e-3""#,
        1,
    );
    refused(&text, "lane width reaches");
}

/// Issue 21, item 8: an elevation of 1e300 (accepted, and the car could not move), and a
/// climb no car makes.
#[test]
fn an_elevation_beyond_any_circuit_is_refused() {
    let text = GOOD.replacen(
        r#"<elevation s="0" a="0.0000000000000000e+00""#,
        r#"<elevation s="0" a="1e300""#,
        1,
    );
    let msg = refused(&text, "elevation reaches 1e300 m");
    assert!(msg.contains("line 27: <elevation> of road \"0\""), "{msg}");
    let text = GOOD.replacen(
        r#"<elevation s="0" a="0.0000000000000000e+00" b="0""#,
        r#"<elevation s="0" a="0.0000000000000000e+00" b="3""#,
        1,
    );
    refused(&text, "elevation changes by 3e0 m per m");
}

/// Issue 21, item 8: a link to a missing road is an error even where the loop does not walk
/// it (a predecessor, on a loop driven forward).
#[test]
fn a_predecessor_link_to_a_missing_road_is_refused() {
    let text = GOOD.replacen(
        r#"<predecessor elementType="road" elementId="2" contactPoint="end"/>"#,
        r#"<predecessor elementType="road" elementId="77" contactPoint="end"/>"#,
        1,
    );
    let msg = refused(&text, "predecessor link points to road \"77\"");
    assert!(msg.contains("line 6: <predecessor> of road \"0\""), "{msg}");
}
