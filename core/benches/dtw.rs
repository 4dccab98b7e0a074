//! DTW of two 3,600-point 2-D trajectories (two 3-minute trials at 20 Hz), full and in a
//! 200-point Sakoe-Chiba band. `scripts/bench_dtw_python.py` times dtw-python and
//! dtaidistance on the same kind of data for the README.

use criterion::{Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use zcoach_core::analysis::dtw::dtw;
use zcoach_core::geom::Vec2;

fn walk(seed: u64, n: usize) -> Vec<Vec2> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p = Vec2::zeros();
    (0..n)
        .map(|_| {
            let dx: f64 = StandardNormal.sample(&mut rng);
            let dy: f64 = StandardNormal.sample(&mut rng);
            p += Vec2::new(dx, dy);
            p
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let a = walk(1, 3600);
    let b = walk(2, 3600);
    let mut g = c.benchmark_group("dtw_3600x3600");
    g.sample_size(10);
    g.bench_function("full", |bch| bch.iter(|| dtw(&a, &b, None)));
    g.bench_function("band_200", |bch| bch.iter(|| dtw(&a, &b, Some(200))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
