//! What the snake's run set records and refuses (spec/snake-task.md, spec/config.md): a
//! config without `round2` reads back as the config that ran; the work bound counts the
//! learning steps; `verify --rerun` re-executes the held-out seeds' executions under the
//! other rules.

mod common;

use common::{options, reproduce, run, shards, verify};
use qdsega_harness::reproductions::snake::{SnakePlan, SnakeReproduction};
use qdsega_runset::{Outcome, ReproError, Rerun, RunError, Verified, VerifyOptions};

/// A small snake run set without `round2`.
const WITHOUT_ROUND2: &str = "(
    qdsega: (learning: (episodes: 4, max_steps: 4), ga: (population: 5, generations: 2)),
    seeds: (first: 1000, count: 2),
    baseline: (amplitude: (min: 0.5, max: 0.5, points: 1), phase_offset: (min: 1.0, max: 1.0, points: 1),
               frequency: (min: 3.0, max: 3.0, points: 1)),
    baseline_duration: 2.0,
    baseline_transient: 1.0,
    diagnosis: (max_period: 3, phase_steps: 3, continuous_top: 2, population_beam: 3,
                population_beam_continuous: 2, pool_beam_continuous: 0),
    round2: None,
)";

#[test]
fn a_config_without_round2_verifies_and_merges() {
    // CFG.R15: a config with `round2: None` runs, and its manifest's config reads back as
    // the config that ran: `verify` re-judges it (not "the manifest does not describe this
    // reproduction's run set"), and two shards of it merge into the files of the unsharded
    // run, which verify.
    let root = tempfile::tempdir().unwrap();
    let whole = root.path().join("whole");
    run("snake", WITHOUT_ROUND2, &whole);
    let text = std::fs::read_to_string(whole.join("snake/run.ron")).unwrap();
    assert!(text.contains("round2: None"), "{text}");
    assert!(
        matches!(verify("snake", &whole), Verified::Claims(_)),
        "{:?}",
        verify("snake", &whole)
    );
    let parts = shards("snake", root.path(), 2, WITHOUT_ROUND2);
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &parts).unwrap();
    common::assert_same_files(&merged.join("snake"), &whole.join("snake"));
    assert!(matches!(verify("snake", &merged), Verified::Claims(_)));
}

#[test]
fn learning_steps_count_against_the_work_bound() {
    // BAD.R11: a billion episodes a generation is estimated at its learning steps (weeks),
    // not at the moves the memo caps, and refused by the 24-hour bound before anything
    // runs; the shipped run set is estimated at minutes (between 1 and 30 on one core).
    let root = tempfile::tempdir().unwrap();
    let opts = options("(qdsega: (learning: (episodes: 1000000000)))", root.path());
    match reproduce("snake", &opts) {
        Err(ReproError::Run(RunError::TooLong { estimate, .. })) => {
            assert!(estimate.contains("days") || estimate.contains("years"), "{estimate}")
        }
        Err(e) => panic!("refused for another reason: {e}"),
        Ok(o) => panic!("ran: {o:?}"),
    }
    assert!(!root.path().join("snake/run.ron").exists());
    let plan = SnakePlan::new(qdsega_runset::builtin::<SnakeReproduction>().unwrap());
    let seconds: f64 = qdsega_runset::order(&plan)
        .unwrap()
        .iter()
        .map(|(g, k)| g.cost(*k).seconds)
        .sum();
    assert!((60.0..1800.0).contains(&seconds), "{seconds} s");
}

/// A small snake run set whose held-out seeds are also executed under rule (b).
const HELD_OUT: &str = "(
    qdsega: (learning: (episodes: 4, max_steps: 4), ga: (population: 5, generations: 2)),
    seeds: (first: 1, count: 1),
    baseline: (amplitude: (min: 0.5, max: 0.5, points: 1), phase_offset: (min: 1.0, max: 1.0, points: 1),
               frequency: (min: 3.0, max: 3.0, points: 1)),
    baseline_duration: 2.0,
    baseline_transient: 1.0,
    diagnosis: (max_period: 3, phase_steps: 3, continuous_top: 2, population_beam: 3,
                population_beam_continuous: 0, pool_beam_continuous: 0),
    round2: Some((seeds: (first: 150, count: 1), rules: [Rest, Converged])),
)";

#[test]
fn a_forged_execution_under_another_rule_is_caught_by_rerun() {
    // SNT.R16: the held-out seed's execution under rule (b) is in its record, and
    // `diagnosis.csv` shows it as recorded: a forged value (every output and hash
    // consistent with it) passes the re-derivation, and `--rerun` of every run catches it,
    // naming the held-out seed's run.
    let root = tempfile::tempdir().unwrap();
    let mut opts = options(HELD_OUT, &root.path().join("shard"));
    opts.shard = Some((1, 1));
    assert!(matches!(reproduce("snake", &opts).unwrap(), Outcome::Shard { .. }));
    let sdir = root.path().join("shard/snake");
    let cfg: qdsega_harness::reproductions::snake::SnakeConfig = qdsega_runset::config::parse("t", HELD_OUT).unwrap();
    let plan = SnakePlan::new(cfg);
    let (index, _) = plan.round2.iter().next().unwrap();
    let rec = sdir.join(format!("work/runs/{index:05}.ron"));
    let text = std::fs::read_to_string(&rec).unwrap();
    let at = text
        .find("under_rules")
        .expect("the record holds the executions under the other rules");
    let from = at + text[at..].find("progress: ").unwrap() + "progress: ".len();
    let to = from + text[from..].find(',').unwrap();
    let forged = format!("{}9.875{}", &text[..from], &text[to..]);
    std::fs::write(&rec, &forged).unwrap();
    let sm_path = sdir.join("shard.ron");
    let mut sm: qdsega_runset::ShardManifest = ron::from_str(&std::fs::read_to_string(&sm_path).unwrap()).unwrap();
    let slot = sm.records.iter_mut().find(|r| r.0 == index).unwrap();
    slot.1 = qdsega_runset::sha256_hex(forged.as_bytes());
    std::fs::write(&sm_path, ron::to_string(&sm).unwrap()).unwrap();
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &[root.path().join("shard")]).unwrap();
    let diagnosis = std::fs::read_to_string(merged.join("snake/diagnosis.csv")).unwrap();
    assert!(
        diagnosis.lines().any(|l| l.starts_with("2,converged,150,9.875,")),
        "{diagnosis}"
    );
    assert!(matches!(verify("snake", &merged), Verified::Claims(_)));
    let entry = qdsega_harness::registry::find("snake").unwrap();
    let all = VerifyOptions {
        rerun: Rerun {
            count: Rerun::ALL,
            seed: 1,
        },
        allow_dirty: true,
    };
    match entry.verify_with(&merged, &all).verified {
        Verified::Broken(w) => assert!(w.contains("round 2 held-out seeds, seed 150"), "{w}"),
        Verified::Claims(_) => panic!("a forged execution under rule (b) survived the rerun"),
    }
}
