use zcoach_core::track::Track;
fn main() {
    let text = std::fs::read_to_string("../shared/tracks/ThunderHill.xodr").unwrap();
    let t = Track::from_xodr("th", &text).unwrap();
    let mut hint = None;
    let mut s = 0.0;
    while s < t.length() {
        for d in [-4.9, -2.0, 0.0, 3.0, 4.9] {
            let p = t.point_at(s, d);
            let proj = t.project(p, hint);
            hint = Some(proj.segment);
            let e = (proj.s - s).abs().max((proj.d - d).abs());
            if e > 1e-6 { println!("s {s:.2} d {d} -> {:.3} {:.3} k {:.3}", proj.s, proj.d, t.pose_at(s).curvature); }
        }
        s += 3.7;
    }
}
