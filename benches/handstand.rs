//! Criterion: the handstand's kernels — one stepping-motor move check of the 10-link arm and
//! one whole QDSEGA generation (population 100, 200 episodes) from a fresh run.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use qdsega::engine::Qdsega;
use qdsega::handstand::repro::{setup, HandstandConfig};

fn bench(c: &mut Criterion) {
    let cfg = HandstandConfig::default();
    let (body, _, limit) = setup(&cfg, &cfg.reference);
    let (from, mut to) = (body.arm.hanging(), body.arm.hanging());
    to[1] = 18;
    to[2] = 18;
    let mut g = c.benchmark_group("handstand");
    g.bench_function("check_move/10_links/90deg", |b| {
        b.iter(|| body.arm.check_move(&from, &to, limit, 1.0))
    });
    g.sample_size(10);
    g.bench_function("generation/pop100_episodes200", |b| {
        b.iter_batched(
            || {
                let (body, task, _) = setup(&cfg, &cfg.reference);
                Qdsega::new(body, task, cfg.qdsega.clone(), 1)
            },
            |mut q| q.generation(),
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
