//! One training step of the bare 3-pass LSTM encoder at the toy task's shape (batch 512,
//! hidden 64, 12 steps, 64-wide inputs): three forward and backward passes, f32. The issue's
//! probe timed the same on this machine at about 90 ms with PyTorch 2.15 on the CPU.

use criterion::{Criterion, criterion_group, criterion_main};
use zcoach_compile::lstm::Lstm;

fn bench(c: &mut Criterion) {
    let (input, hidden, batch, steps) = (64, 64, 512, 12);
    let mut s = 1u32;
    let mut rnd = move || {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) as f32 / (1 << 24) as f32 - 0.5
    };
    let l = Lstm::new(input, hidden, &mut rnd);
    let x: Vec<f32> = (0..steps * batch * input).map(|_| rnd()).collect();
    let dh: Vec<f32> = (0..steps * batch * hidden).map(|_| rnd()).collect();
    let mut g = c.benchmark_group("lstm_toy_shape");
    g.sample_size(20);
    g.bench_function("three_passes_forward_backward", |b| {
        b.iter(|| {
            for _ in 0..3 {
                let tr = l.forward(&x, steps, batch, None);
                std::hint::black_box(l.backward(&x, &tr, &dh));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
