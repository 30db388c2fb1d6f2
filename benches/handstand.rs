//! Criterion: the handstand's kernels — stepping-motor move checks of the 10-link arm and
//! one whole QDSEGA generation (population 100, 200 episodes) from a fresh run.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use qdsega::engine::Qdsega;
use qdsega_harness::reproductions::handstand::{HandstandConfig, DEFAULT_CONFIG};
use qdsega_harness::runs::arm::ArmRun;
use qdsega_runset::Run;

fn bench(c: &mut Criterion) {
    let cfg = HandstandConfig::default();
    let (body, _, limit) = cfg.setup().parts(&cfg.reference);
    let (from, mut to) = (body.arm.hanging(), body.arm.hanging());
    to[1] = 18;
    to[2] = 18;
    let mut g = c.benchmark_group("handstand");
    g.bench_function("check_move/10_links/90deg", |b| {
        b.iter(|| body.arm.check_move(black_box(&from), black_box(&to), limit, 1.0))
    });
    // Joint 1 up to 0 deg while joint 2 goes to -90 deg: link 1 swings to the horizontal,
    // links 2-10 keep hanging (peak tau_1 = 9.5 < 25.5), so all 91 samples are checked.
    let mut realised = body.arm.hanging();
    realised[0] = 9;
    realised[1] = 0;
    assert_eq!(body.arm.move_sample_count(&from, &realised, 1.0), 91);
    assert!(body.arm.check_move(&from, &realised, limit, 1.0).is_realised());
    g.bench_function("check_move/10_links/91_samples_realised", |b| {
        b.iter(|| body.arm.check_move(black_box(&from), black_box(&realised), limit, 1.0))
    });
    g.sample_size(10);
    g.bench_function("generation/pop100_episodes200", |b| {
        b.iter_batched(
            || {
                let (body, task, _) = cfg.setup().parts(&cfg.reference);
                Qdsega::new(body, task, cfg.qdsega.clone(), 1).expect("the shipped config is valid")
            },
            |mut q| q.generation(),
            BatchSize::LargeInput,
        )
    });
    // The lens's cost: the shipped config's figure-seed run (60 generations) with and
    // without the per-generation diagnosis of the closed subset.
    let shipped: HandstandConfig =
        qdsega_runset::config::parse("config.ron", DEFAULT_CONFIG).expect("the shipped config");
    g.bench_function("run/shipped_60_generations/without_lens", |b| {
        b.iter(|| {
            let (body, task, _) = shipped.setup().parts(&shipped.reference);
            let mut q =
                Qdsega::new(body, task, shipped.qdsega.clone(), shipped.seed).expect("the shipped config is valid");
            q.run(&mut []).map(|o| o.map(|o| o.record.q_size))
        })
    });
    g.bench_function("run/shipped_60_generations/with_lens", |b| {
        let run = ArmRun {
            setup: shipped.setup(),
            reference: shipped.reference.clone(),
            seed: shipped.seed,
            checkpointed: false,
        };
        b.iter(|| run.run(None).map(|r| r.records.len()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
