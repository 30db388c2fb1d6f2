//! The writers only write: re-deriving a reproduction's outputs from its records simulates
//! nothing (the robots count every simulation they run, `qdsega_robots::work`).

mod common;

use common::{run, verify};
use qdsega_runset::Verified;

/// Runs `f`; its result and the snake units simulated meanwhile by any thread (this file
/// holds one test, so nothing else counts beside it).
fn simulations_of<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let before = qdsega_robots::work::done();
    let value = f();
    (value, qdsega_robots::work::done().since(&before).snake_units)
}

/// A small snake run set with every kind of run and a held-out seed executed under a rule
/// other than the config's.
const SNAKE: &str = "(
    qdsega: (learning: (episodes: 4, max_steps: 4), ga: (population: 5, generations: 2)),
    seeds: (first: 1, count: 2),
    baseline: (amplitude: (min: 0.5, max: 0.5, points: 1), phase_offset: (min: 1.0, max: 1.0, points: 1),
               frequency: (min: 3.0, max: 3.0, points: 1)),
    baseline_duration: 2.0,
    baseline_transient: 1.0,
    diagnosis: (max_period: 3, phase_steps: 3, continuous_top: 2, population_beam: 3,
                population_beam_continuous: 2, pool_beam_continuous: 1),
    round2: Some((seeds: (first: 150, count: 2), rules: [Rest, Converged])),
)";

#[test]
fn the_snake_writer_runs_no_simulation() {
    // SNT.R15: `verify` re-derives every output of a small snake run set (Figs. 9–10, the
    // diagnosis of the held-out seeds under another rule, the claims) from its records with
    // no simulation counted, while the run itself simulated.
    let root = tempfile::tempdir().unwrap();
    let (_, ran) = simulations_of(|| run("snake", SNAKE, root.path()));
    assert!(ran > 0, "the run set simulated nothing");
    let (verified, simulated) = simulations_of(|| verify("snake", root.path()));
    assert!(matches!(verified, Verified::Claims(_)), "{verified:?}");
    assert_eq!(
        simulated, 0,
        "the writers simulated {simulated} moves, gaits or intervals"
    );
}
