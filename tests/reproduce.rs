//! Reproductions end to end on small configs: determinism, parallel = serial, regeneration
//! of the committed handstand results, shards and merge, resume (spec/config.md, DET.R*,
//! RUN.R*; the snake run set: spec/snake-task.md, SNT.R*).

mod common;

use std::path::{Path, PathBuf};

use common::{assert_same_files, files, options, reproduce, run, shards, verify};
use qdsega_harness::reproductions::handstand::{write::write_figure, HandstandConfig, HandstandReproduction};
use qdsega_harness::reproductions::snake::{SnakePlan, SnakeReproduction};
use qdsega_harness::runs::arm::{ArmRecord, ArmRun};
use qdsega_runset::{config_of, Outcome, ReproError, Run};
use rayon::prelude::*;

/// The run of `cfg` with `seed` under its own reference pose, checkpointed at `checkpoint`
/// if given.
fn run_one(cfg: &HandstandConfig, seed: u64, checkpoint: Option<&Path>) -> Result<ArmRecord, ReproError> {
    let run = ArmRun {
        setup: cfg.setup(),
        reference: cfg.reference.clone(),
        seed,
        checkpointed: checkpoint.is_some(),
    };
    run.run(checkpoint)
}

const SMALL_HANDSTAND: &str = "(
    qdsega: (learning: (episodes: 20), ga: (population: 20, generations: 4)),
    seeds: (first: 1, count: 3),
    sweep: (references: [FirstKHorizontal(k: 3)], seeds: 1),
    witness: (planner: (max_expansions: 200), joints: [2], margins: [1.0]),
)";

const SMALL_SNAKE: &str = "(
    qdsega: (learning: (episodes: 4, max_steps: 4), ga: (population: 5, generations: 2)),
    seeds: (first: 1, count: 1),
    baseline: (amplitude: (min: 0.5, max: 0.5, points: 1), phase_offset: (min: 1.0, max: 1.0, points: 1),
               frequency: (min: 3.0, max: 3.0, points: 1)),
    baseline_duration: 2.0,
    baseline_transient: 1.0,
    round2: Some((seeds: (first: 150, count: 1), rules: [Rest])),
)";

/// A small snake run set with every kind of run: the figure seed among the rated seeds, two
/// other seeds, the wave cycles, the beam over every wave shape and two baseline gaits.
const SMALL_SNAKE_SET: &str = "(
    seed: 2,
    qdsega: (learning: (episodes: 4, max_steps: 4), ga: (population: 5, generations: 3)),
    seeds: (first: 1, count: 3),
    baseline: (amplitude: (min: 0.5, max: 0.5, points: 1), phase_offset: (min: 1.0, max: 1.0, points: 1),
               frequency: (min: 2.0, max: 3.0, points: 2)),
    baseline_duration: 2.0,
    baseline_transient: 1.0,
    diagnosis: (max_period: 3, phase_steps: 3, continuous_top: 2, population_beam: 3,
                population_beam_continuous: 2, pool_beam_continuous: 1),
)";

#[test]
fn handstand_outputs_are_byte_identical() {
    // DET.R2, HS.R7: two runs with the same seed and config write the same bytes, SVGs
    // included; the manifest comes last and lists every output.
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run("handstand", SMALL_HANDSTAND, a.path());
    run("handstand", SMALL_HANDSTAND, b.path());
    let (fa, fb) = (files(&a.path().join("handstand")), files(&b.path().join("handstand")));
    let names: Vec<&str> = fa.iter().map(|f| f.0.as_str()).collect();
    for expected in [
        "claims.csv",
        "fig6.svg",
        "fig7.svg",
        "fig7_seeds.svg",
        "generations.csv",
        "runs.csv",
        "seeds.csv",
        "sweep.csv",
        "sweep.svg",
    ] {
        assert!(names.contains(&expected), "{expected} missing: {names:?}");
    }
    assert!(
        !names.iter().any(|n| n.starts_with("work")),
        "work directory left: {names:?}"
    );
    assert_eq!(fa, fb);
    let manifest: qdsega_runset::Manifest =
        ron::from_str(&std::fs::read_to_string(a.path().join("handstand/run.ron")).unwrap()).unwrap();
    let listed: Vec<&str> = manifest.files.iter().map(|(f, _)| f.as_str()).collect();
    let mut present: Vec<String> = fa.iter().map(|f| f.0.clone()).collect();
    present.sort();
    assert_eq!(listed, present, "the manifest lists exactly the outputs");
}

#[test]
fn snake_outputs_are_byte_identical() {
    // DET.R2, SNT.R5: the same for the snake.
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run("snake", SMALL_SNAKE, a.path());
    run("snake", SMALL_SNAKE, b.path());
    let (fa, fb) = (files(&a.path().join("snake")), files(&b.path().join("snake")));
    let names: Vec<&str> = fa.iter().map(|f| f.0.as_str()).collect();
    for expected in [
        "claims.csv",
        "fig9.svg",
        "fig10.svg",
        "generations.csv",
        "baseline.csv",
        "runs.csv",
        "seeds.csv",
        "diagnosis.csv",
    ] {
        assert!(names.contains(&expected), "{expected} missing: {names:?}");
    }
    assert!(
        !names.iter().any(|n| n.starts_with("work")),
        "work directory left: {names:?}"
    );
    assert_eq!(fa, fb);
    assert!(a.path().join("snake/run.ron").exists());
}

#[test]
fn handstand_parallel_equals_serial() {
    // DET.R1, HS.R6: seeds run in parallel give, in seed order, exactly the serial results.
    let cfg: HandstandConfig = qdsega_runset::config::parse("small", SMALL_HANDSTAND).unwrap();
    let seeds = [1u64, 2, 3];
    let one = |s: u64| run_one(&cfg, s, None).unwrap();
    let parallel: Vec<_> = seeds.par_iter().map(|&s| one(s)).collect();
    let serial: Vec<_> = seeds.iter().map(|&s| one(s)).collect();
    assert_eq!(parallel, serial);
}

#[test]
fn committed_handstand_figure_run_regenerates_identically() {
    // DET.R3, HS.R8: the committed figure-seed results (generations.csv, behaviour.ron, fig6.svg,
    // fig7.svg) are what the built-in config produces now. If this fails after a deliberate
    // change, rerun `cargo run --release -- reproduce all`, commit the results and say why
    // in REPORT.md.
    let out = tempfile::tempdir().unwrap();
    let cfg = qdsega_runset::builtin::<HandstandReproduction>().unwrap();
    let record = run_one(&cfg, cfg.seed, None).unwrap();
    let arm = qdsega_robots::handstand::arm::Arm::new(&cfg.arm);
    write_figure(&arm, &record, &mut qdsega_runset::Sink::new(out.path())).unwrap();
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("reproductions/handstand");
    for f in ["generations.csv", "behaviour.ron", "fig6.svg", "fig7.svg"] {
        let now = std::fs::read(out.path().join(f)).unwrap();
        let then = std::fs::read(committed.join(f)).unwrap_or_default();
        assert!(
            now == then,
            "reproductions/handstand/{f} does not regenerate identically"
        );
    }
}

#[test]
fn short_handstand_run_records_snapshot() {
    // HS.R9: a golden snapshot of a short fixed-seed run's per-generation records, rounded
    // to 1e-9 so the snapshot is about the algorithm, not the last bit of a sum. A change
    // here means the learning or the GA draws changed: re-mint only for a deliberate
    // change (`INSTA_UPDATE=always cargo test --test reproduce`) and say why in REPORT.md.
    let cfg: HandstandConfig = qdsega_runset::config::parse("small", SMALL_HANDSTAND).unwrap();
    let result = run_one(&cfg, 7, None).unwrap();
    let round = |x: f64| (x * 1e9).round() / 1e9;
    let rows: Vec<_> = result
        .records
        .iter()
        .map(|r| {
            (
                r.generation,
                round(r.gain),
                r.q_states,
                r.q_actions,
                r.q_size,
                r.steps,
                r.penalties,
                r.goal_episodes,
                round(r.best_fitness),
            )
        })
        .collect();
    insta::assert_ron_snapshot!("short_handstand_run", rows);
}

#[test]
fn merged_shards_equal_the_unsharded_run() {
    // RUN.R1: three shards merged write exactly the files of one unsharded run.
    let root = tempfile::tempdir().unwrap();
    run("handstand", SMALL_HANDSTAND, &root.path().join("whole"));
    let shards = shards("handstand", root.path(), 3, SMALL_HANDSTAND);
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &shards).unwrap();
    assert_eq!(
        files(&merged.join("handstand")),
        files(&root.path().join("whole/handstand"))
    );
    assert!(merged.join("handstand/run.ron").exists());
}

#[test]
fn merging_incomplete_or_mismatched_shards_is_refused() {
    // RUN.R2: a missing shard, a shard given twice, a shard of another config and a shard
    // whose record was changed are each refused with a message saying so.
    let root = tempfile::tempdir().unwrap();
    let parts = shards("handstand", root.path(), 2, SMALL_HANDSTAND);
    let out = root.path().join("m");
    let err = |dirs: &[PathBuf]| qdsega_harness::cli::merge(&out, dirs).unwrap_err().to_string();
    assert!(
        err(&parts[..1]).contains("shard 2/2 is missing"),
        "{}",
        err(&parts[..1])
    );
    let twice = [parts[0].clone(), parts[0].clone()];
    assert!(err(&twice).contains("given twice"), "{}", err(&twice));
    let other = shards(
        "handstand",
        &root.path().join("o"),
        2,
        &SMALL_HANDSTAND.replace("count: 3", "count: 2"),
    );
    let mixed = [parts[0].clone(), other[1].clone()];
    assert!(err(&mixed).contains("another config"), "{}", err(&mixed));
    let rec = parts[1].join("handstand/work/runs/00001.ron");
    let text = std::fs::read_to_string(&rec).unwrap();
    std::fs::write(&rec, text.replacen("generation: 1", "generation: 1 ", 1)).unwrap();
    assert!(
        err(&parts).contains("changed after its shard finished"),
        "{}",
        err(&parts)
    );
    assert!(!out.join("handstand/run.ron").exists());
}

const LONGER: &str = "(
    qdsega: (learning: (episodes: 40), ga: (population: 30, generations: 30)),
    seeds: (first: 1, count: 6),
    sweep: (references: [FirstKHorizontal(k: 3)], seeds: 2),
    witness: (planner: (max_expansions: 200), joints: [2], margins: [1.0]),
)";

#[test]
fn an_interrupted_run_resumes_to_the_uninterrupted_result() {
    // RUN.R3: a run killed (SIGKILL) while its figure run is part-way, resumed, writes exactly
    // what an uninterrupted run writes; it removes the work directory and the checkpoint;
    // resuming a finished run is a no-op that says so.
    let root = tempfile::tempdir().unwrap();
    run("handstand", LONGER, &root.path().join("whole"));
    let part = root.path().join("part");
    let opts = options(LONGER, &part);
    let cfg_file = opts.config.clone().unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_qdsega"))
        .args(["reproduce", "handstand", "-q", "--jobs", "1", "--out"])
        .arg(&part)
        .arg("--config")
        .arg(&cfg_file)
        .spawn()
        .unwrap();
    let cp = qdsega_runset::checkpoint_path(&part.join("handstand"), 0);
    let t = std::time::Instant::now();
    while !cp.exists() && t.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    let _ = child.wait();
    assert!(
        cp.exists() || part.join("handstand/work/runs/00000.ron").exists(),
        "killed before the figure run began"
    );
    assert!(
        !part.join("handstand/run.ron").exists(),
        "the run finished before it was killed"
    );
    let mut opts = options(LONGER, &part);
    opts.resume = true;
    assert!(matches!(reproduce("handstand", &opts).unwrap(), Outcome::Finished(_)));
    assert_eq!(
        files(&part.join("handstand")),
        files(&root.path().join("whole/handstand"))
    );
    assert!(!cp.exists() && !part.join("handstand/work").exists());
    assert!(matches!(
        reproduce("handstand", &opts).unwrap(),
        Outcome::AlreadyFinished(_)
    ));
}

#[test]
fn a_checkpoint_of_another_config_or_seed_is_refused() {
    // RUN.R11: a checkpoint records the config and seed it belongs to; resuming it under
    // another is refused with a clear error.
    let dir = tempfile::tempdir().unwrap();
    let cp = dir.path().join("cp.ron");
    let cfg: HandstandConfig = qdsega_runset::config::parse("small", SMALL_HANDSTAND).unwrap();
    run_one(&cfg, 3, Some(&cp)).unwrap();
    let e = run_one(&cfg, 4, Some(&cp)).unwrap_err().to_string();
    assert!(e.contains("another config or seed"), "{e}");
    let mut other = cfg.clone();
    other.qdsega.ga.population = 21;
    let e = run_one(&other, 3, Some(&cp)).unwrap_err().to_string();
    assert!(e.contains("another config or seed"), "{e}");
    // The same config and seed resume (here: a finished run, nothing left to do).
    assert!(run_one(&cfg, 3, Some(&cp)).is_ok());

    // The snake's checkpoint (state and the learner's memo) is tagged the same way.
    let cp = dir.path().join("snake-cp.ron");
    let opts = options(SMALL_SNAKE_SET, &dir.path().join("snake"));
    let cfg = config_of::<SnakeReproduction>(&opts).unwrap();
    let seed = |cfg: &qdsega_harness::reproductions::snake::SnakeConfig, seed: u64| {
        qdsega_harness::reproductions::snake::plan::seed_run(cfg, seed).run_seed(Some(&cp))
    };
    seed(&cfg, 7).unwrap();
    assert!(cp.exists());
    let e = seed(&cfg, 8).unwrap_err().to_string();
    assert!(e.contains("another config or seed"), "{e}");
    let mut other = cfg.clone();
    other.setup.qdsega.ga.population += 1;
    let e = seed(&other, 7).unwrap_err().to_string();
    assert!(e.contains("another config or seed"), "{e}");
    // Its own config and seed continue from it (the last generation again).
    assert!(seed(&cfg, 7).is_ok());
}

#[test]
fn resume_refuses_another_config_or_seed() {
    // RUN.R4: partial results of one config or seed are never continued with another.
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("r");
    let mut opts = options(SMALL_HANDSTAND, &dir);
    opts.shard = Some((1, 2));
    reproduce("handstand", &opts).unwrap();
    let mut opts = options(SMALL_HANDSTAND, &dir);
    opts.resume = true;
    opts.seed = Some(3);
    let e = reproduce("handstand", &opts).unwrap_err().to_string();
    assert!(e.contains("another config"), "{e}");
    let mut opts = options(&SMALL_HANDSTAND.replace("generations: 4", "generations: 3"), &dir);
    opts.resume = true;
    let e = reproduce("handstand", &opts).unwrap_err().to_string();
    assert!(e.contains("another config"), "{e}");
}

#[test]
fn merged_snake_shards_equal_the_unsharded_run() {
    // SNT.R8: the snake run set (figure seed among the rated seeds, other seeds, wave
    // cycles, the beam over the wave shapes, baseline gaits) in three shards, merged, writes
    // exactly the files of one unsharded run, and the merge verifies.
    let root = tempfile::tempdir().unwrap();
    let whole = root.path().join("whole");
    run("snake", SMALL_SNAKE_SET, &whole);
    let shards = shards("snake", root.path(), 3, SMALL_SNAKE_SET);
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &shards).unwrap();
    assert_same_files(&merged.join("snake"), &whole.join("snake"));
    assert!(merged.join("snake/run.ron").exists());
    assert!(matches!(verify("snake", &merged), qdsega_runset::Verified::Claims(_)));
}

#[test]
fn an_interrupted_snake_run_resumes_to_the_uninterrupted_result() {
    // SNT.R9: half the snake runs finished and the figure run checkpointed after its second
    // generation of three (run state and the learner's memo): `--resume` writes exactly what
    // an uninterrupted run writes — moves simulated included — and leaves no work behind.
    let root = tempfile::tempdir().unwrap();
    run("snake", SMALL_SNAKE_SET, &root.path().join("whole"));
    let part = root.path().join("part");
    let mut opts = options(SMALL_SNAKE_SET, &part);
    opts.shard = Some((2, 2));
    reproduce("snake", &opts).unwrap();
    std::fs::remove_file(part.join("snake/shard.ron")).unwrap();
    // The figure run (index 0) was "killed" during its last generation: a run of its own
    // config leaves the checkpoint saved after generation 2 of 3 (the last generation is
    // never saved). The run is the plan's own figure run (of the small file merged onto the
    // shipped preset), so that the checkpoint's tag is the one the resumed run expects.
    let cfg = config_of::<SnakeReproduction>(&options(SMALL_SNAKE_SET, &part)).unwrap();
    assert_eq!(cfg.setup.qdsega.ga.generations, 3);
    let plan = SnakePlan::new(cfg);
    let figure = plan.figure.get(0).unwrap();
    let cp = qdsega_runset::checkpoint_path(&part.join("snake"), 0);
    figure.run_seed(Some(&cp)).unwrap();
    assert!(cp.exists());
    let mut opts = options(SMALL_SNAKE_SET, &part);
    opts.resume = true;
    assert!(matches!(reproduce("snake", &opts).unwrap(), Outcome::Finished(_)));
    assert_same_files(&part.join("snake"), &root.path().join("whole/snake"));
    assert!(!part.join("snake/work").exists());
}
