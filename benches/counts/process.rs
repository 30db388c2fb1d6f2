//! Instruction counts (iai-callgrind) of one small whole reproduction: the release `qdsega`
//! process running `reproduce handstand` on `handstand.ron` (this folder) with one job, in
//! a fresh sandbox directory. `run.sh` builds the binary and names it in `QDSEGA_BIN`
//! (default: the workspace's `target/release/qdsega`).

use iai_callgrind::{binary_benchmark, binary_benchmark_group, main, BinaryBenchmarkConfig, Sandbox};

#[binary_benchmark]
#[bench::handstand_small()]
fn reproduce() -> iai_callgrind::Command {
    let bin = std::env::var("QDSEGA_BIN")
        .unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/../../target/release/qdsega").to_string());
    iai_callgrind::Command::new(bin)
        .args([
            "reproduce",
            "handstand",
            "--config",
            "handstand.ron",
            "--jobs",
            "1",
            "-q",
            "--out",
            "out",
        ])
        .build()
}

binary_benchmark_group!(
    name = whole;
    config = BinaryBenchmarkConfig::default()
        .sandbox(Sandbox::new(true).fixtures(["benches/counts/handstand.ron"]));
    benchmarks = reproduce
);

main!(binary_benchmark_groups = whole);
