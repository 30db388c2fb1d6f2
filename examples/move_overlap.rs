//! How many of a handstand run's distinct moves an earlier run of the same arm already
//! checked: what a move cache shared by the runs of one process could save (issue of the
//! performance round; REPORT.md, *Process*).
//!
//! ```text
//! cargo run --release --example move_overlap -- [RUNS]
//! ```
//!
//! Runs the shipped handstand config's run (its reference pose) for seeds 1..=RUNS (default
//! 8) one after another and prints, per run, its distinct moves and how many of them an
//! earlier run had checked. Deterministic.

use std::collections::BTreeSet;

use anyhow::Context as _;
use qdsega_harness::runs::arm::ArmRun;
use qdsega_harness::runs::arm_config::shipped_handstand;

fn main() -> anyhow::Result<()> {
    let runs: u64 = match std::env::args().nth(1) {
        Some(a) => a
            .parse()
            .with_context(|| format!("RUNS must be a whole number, not {a:?}"))?,
        None => 8,
    };
    let config = shipped_handstand()?;
    let mut seen = BTreeSet::new();
    let (mut total, mut repeated) = (0usize, 0usize);
    println!("seed,distinct_moves,checked_by_an_earlier_run");
    for seed in 1..=runs {
        let run = ArmRun {
            setup: config.setup(),
            reference: config.reference.clone(),
            seed,
            checkpointed: false,
        };
        let (_, body) = run.run_with_body(None)?;
        let moves = body.visited();
        let before = moves.keys().filter(|m| seen.contains(*m)).count();
        println!("{seed},{},{before}", moves.len());
        total += moves.len();
        repeated += before;
        seen.extend(moves.into_keys());
    }
    println!(
        "# {repeated} of {total} distinct moves ({:.1}%) had been checked by an earlier run",
        100.0 * repeated as f64 / total.max(1) as f64
    );
    Ok(())
}
