//! Ticks per second of the headless runner: the expert's full lap (driver, track projection,
//! vehicle with substeps, lap events), single-threaded. Target: 50,000 ticks/s.
//!
//! Run: `cargo bench -p zcoach-core --bench headless_runner`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::expert::RacePlan;
use zcoach_core::runner::{TrialConfig, run_trial};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

fn expert_lap(c: &mut Criterion) {
    let track = Track::default_circuit();
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(&track, &car));
    let lap = || {
        let mut pilot = Pilot::expert(plan.clone(), car.clone());
        run_trial(
            &track,
            &car,
            &mut pilot,
            None,
            &TrialConfig::default(),
            |_| {},
        )
    };
    let ticks = lap().summary.ticks;
    let mut group = c.benchmark_group("headless_runner");
    group.throughput(Throughput::Elements(ticks as u64));
    group.sample_size(20);
    group.bench_function("expert_lap_zpark", |b| b.iter(|| black_box(lap())));
    group.finish();
}

criterion_group!(benches, expert_lap);
criterion_main!(benches);
