//! One CompILE training step on the reference toy task (batch 512, the authors' settings,
//! f32): forward, gradient and Adam, on one thread and on all cores; and the forward pass
//! alone. `scripts/bench_compile_toy.sh` compares the whole run with the authors' PyTorch.

use criterion::{Criterion, criterion_group, criterion_main};
use zcoach_compile::denormals::flushed;
use zcoach_compile::model::{Batch, CompIle, Config, Mode};
use zcoach_compile::toy::ToyBatch;
use zcoach_compile::train::Trainer;

fn bench(c: &mut Criterion) {
    let batch = Batch::from_toy(&ToyBatch::generate(512, 7));
    let model = CompIle::<f32>::new(Config::toy(), 1);
    let mut g = c.benchmark_group("compile_toy_batch_512");
    g.sample_size(10);
    g.bench_function("forward_eval", |b| {
        b.iter(|| std::hint::black_box(flushed(|| model.forward(&batch, Mode::Eval))))
    });
    for threads in [1, 2] {
        let mut trainer = Trainer::new(model.clone(), 1e-2, 3).with_threads(threads);
        g.bench_function(format!("train_step_{threads}_threads"), |b| {
            b.iter(|| std::hint::black_box(trainer.step(&batch)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
