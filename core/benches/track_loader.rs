//! Loading an OpenDRIVE file (parse, chain, sample, lane centre) at 1, 8 and 50 MB: the cost
//! must grow linearly with the file (issue 12: it was quadratic, 13 min at 50 MB).
//!
//! The files are rings of arcs, generated here: a 20 km circle cut into roads of 40
//! geometries each, as many geometries as make the size. Throughput is reported in bytes, so
//! linear cost shows as the same MB/s at every size.
//!
//! Run: `cargo bench -p zcoach-core --bench track_loader`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::fmt::Write;
use std::hint::black_box;
use zcoach_core::track::Track;

const CIRCUMFERENCE: f64 = 20_000.0;
const GEOMETRIES_PER_ROAD: usize = 40;

/// A valid ring circuit of about `bytes` bytes of XML.
fn ring(bytes: usize) -> String {
    // About 190 bytes a geometry and 700 a road.
    let per_road = GEOMETRIES_PER_ROAD * 190 + 700;
    let roads = (bytes / per_road).max(3);
    let geometries = roads * GEOMETRIES_PER_ROAD;
    let radius = CIRCUMFERENCE / std::f64::consts::TAU;
    let k = 1.0 / radius;
    let g_len = CIRCUMFERENCE / geometries as f64;
    let road_len = g_len * GEOMETRIES_PER_ROAD as f64;
    let mut x = String::with_capacity(bytes + per_road);
    x.push_str("<?xml version=\"1.0\"?>\n<OpenDRIVE>\n  <header name=\"Ring\"/>\n");
    for r in 0..roads {
        let prev = (r + roads - 1) % roads;
        let next = (r + 1) % roads;
        writeln!(
            x,
            "  <road id=\"{r}\" length=\"{road_len:.17e}\" junction=\"-1\">\n    <link>\n      \
             <predecessor elementType=\"road\" elementId=\"{prev}\" contactPoint=\"end\"/>\n      \
             <successor elementType=\"road\" elementId=\"{next}\" contactPoint=\"start\"/>\n    \
             </link>\n    <planView>"
        )
        .unwrap();
        for g in 0..GEOMETRIES_PER_ROAD {
            let i = r * GEOMETRIES_PER_ROAD + g;
            let theta = i as f64 * g_len * k;
            writeln!(
                x,
                "      <geometry s=\"{:.17e}\" x=\"{:.17e}\" y=\"{:.17e}\" hdg=\"{theta:.17e}\" \
                 length=\"{g_len:.17e}\"><arc curvature=\"{k:.17e}\"/></geometry>",
                g as f64 * g_len,
                radius * theta.sin(),
                radius * (1.0 - theta.cos()),
            )
            .unwrap();
        }
        x.push_str(
            "    </planView>\n    <lanes>\n      <laneSection s=\"0\">\n        <center><lane \
             id=\"0\" type=\"none\"/></center>\n        <right><lane id=\"-1\" \
             type=\"driving\"><width sOffset=\"0\" a=\"10\" b=\"0\" c=\"0\" d=\"0\"/></lane>\
             </right>\n      </laneSection>\n    </lanes>\n  </road>\n",
        );
    }
    x.push_str("</OpenDRIVE>\n");
    x
}

fn load(c: &mut Criterion) {
    let mut group = c.benchmark_group("track_load");
    group.sample_size(10);
    for mb in [1usize, 8, 50] {
        let text = ring(mb << 20);
        // Built once outside the timing, so that a broken generator fails loudly.
        let track = Track::from_xodr("ring.xodr", &text).expect("the ring is a valid circuit");
        assert!((track.length() - CIRCUMFERENCE).abs() < 1.0);
        group.throughput(Throughput::Bytes(text.len() as u64));
        group.bench_function(format!("{mb} MB"), |b| {
            b.iter(|| Track::from_xodr("ring.xodr", black_box(&text)).expect("valid"))
        });
    }
    group.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
