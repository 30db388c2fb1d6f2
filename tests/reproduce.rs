//! Reproductions end to end on small configs: determinism, parallel = serial, regeneration
//! of the committed handstand results (spec/config.md, DET.R*).

use std::path::Path;

use qdsega::handstand::repro::{self as hs, HandstandConfig};
use qdsega::repro::RunOptions;

const SMALL_HANDSTAND: &str = "(
    qdsega: (learning: (episodes: 20), ga: (population: 20, generations: 4)),
    seeds: (first: 1, count: 3),
    sweep: (references: [FirstKHorizontal(k: 3)], seeds: 1),
)";

const SMALL_SNAKE: &str = "(
    qdsega: (learning: (episodes: 4, max_steps: 4), ga: (population: 5, generations: 2)),
    seeds: (first: 1, count: 1),
    baseline: (amplitude: (min: 0.5, max: 0.5, points: 1), phase_offset: (min: 1.0, max: 1.0, points: 1),
               frequency: (min: 3.0, max: 3.0, points: 1)),
    baseline_duration: 2.0,
    baseline_transient: 1.0,
)";

fn run(name: &str, config: &str, out: &Path) {
    let cfg = out.join(format!("{name}.ron"));
    std::fs::create_dir_all(out).unwrap();
    std::fs::write(&cfg, config).unwrap();
    let opts = RunOptions {
        out: out.to_path_buf(),
        config: Some(cfg),
        quiet: true,
        ..Default::default()
    };
    qdsega::cli::reproduce_one(name, &opts).unwrap();
}

/// Every file in `dir` with its bytes, in name order (the checkpoint included).
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn handstand_outputs_are_byte_identical() {
    // DET.R2, HS.R7: two runs with the same seed and config write the same bytes, SVGs
    // included.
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
        "seeds.csv",
        "sweep.svg",
    ] {
        assert!(names.contains(&expected), "{expected} missing: {names:?}");
    }
    assert_eq!(fa, fb);
}

#[test]
fn snake_outputs_are_byte_identical() {
    // DET.R2, SNT.R5: the same for the snake.
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run("snake", SMALL_SNAKE, a.path());
    run("snake", SMALL_SNAKE, b.path());
    let (fa, fb) = (files(&a.path().join("snake")), files(&b.path().join("snake")));
    let names: Vec<&str> = fa.iter().map(|f| f.0.as_str()).collect();
    for expected in ["claims.csv", "fig9.svg", "fig10.svg", "generations.csv", "baseline.csv"] {
        assert!(names.contains(&expected), "{expected} missing: {names:?}");
    }
    assert_eq!(fa, fb);
}

#[test]
fn handstand_parallel_equals_serial() {
    // DET.R1, HS.R6: seeds run in parallel give, in seed order, exactly the serial results.
    let cfg: HandstandConfig = qdsega::config::parse("small", SMALL_HANDSTAND).unwrap();
    let seeds = [1u64, 2, 3];
    let parallel = hs::run_seeds(&cfg, &cfg.reference, &seeds).unwrap();
    let serial: Vec<_> = seeds
        .iter()
        .map(|&s| hs::run_seed(&cfg, &cfg.reference, s, &mut [], None).unwrap().0)
        .collect();
    assert_eq!(parallel, serial);
}

#[test]
fn committed_handstand_figure_run_regenerates_identically() {
    // DET.R3, HS.R8: the committed figure-seed results (generations.csv, behaviour.ron, fig6.svg,
    // fig7.svg) are what the built-in config produces now. If this fails after a deliberate
    // change, rerun `cargo run --release -- reproduce all`, commit the results and say why
    // in REPORT.md.
    let out = tempfile::tempdir().unwrap();
    let opts = RunOptions {
        out: out.path().to_path_buf(),
        quiet: true,
        ..Default::default()
    };
    let cfg = hs::config(&opts).unwrap();
    hs::figure(&cfg, &opts).unwrap();
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("reproductions/handstand");
    for f in ["generations.csv", "behaviour.ron", "fig6.svg", "fig7.svg"] {
        let now = std::fs::read(out.path().join("handstand").join(f)).unwrap();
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
    let cfg: HandstandConfig = qdsega::config::parse("small", SMALL_HANDSTAND).unwrap();
    let (result, _) = hs::run_seed(&cfg, &cfg.reference, 7, &mut [], None).unwrap();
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
