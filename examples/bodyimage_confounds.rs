//! Development runs of the arm learners' confounds (spec/bodyimage.md, *Round 2*): every arm learner
//! as shipped beside its variants — (b) exploring with QDSEGA's first-population
//! distribution, QDSEGA with a uniform first population, and every terminal transition
//! shaped alike — on the body-image arms, development seeds only (100–199).
//!
//! ```text
//! cargo run --release --example bodyimage_confounds -- CONFIG.ron OUT.csv
//! ```
//!
//! Every column but `wall_s` is deterministic.

use std::path::Path;
use std::time::Instant;

use anyhow::bail;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use qdsega_harness::reproductions::bodyimage::config::SeedStage;
use qdsega_harness::reproductions::bodyimage::{BodyImageConfig, BodyImagePlan, DEFAULT_CONFIG};
use qdsega_robots::bodyimage::confounds::ArmVariant;
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_runset::Run;

/// What to run.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Config {
    /// Task names of the body-image config (`handstand`, `lift`).
    tasks: Vec<String>,
    /// Arms.
    links: Vec<usize>,
    /// Seeds (100–199 only).
    seeds: Vec<u64>,
    /// (learner, variant) pairs.
    arms: Vec<(LearnerKind, ArmVariant)>,
}

#[derive(Serialize)]
struct Row {
    variant: String,
    task: String,
    n_links: usize,
    learner: String,
    seed: u64,
    success: bool,
    steps_to_success: Option<u64>,
    greedy_success: bool,
    steps_to_greedy: Option<u64>,
    greedy_moves: Option<usize>,
    steps: u64,
    episodes: u64,
    penalties: u64,
    entries: u64,
    move_checks: u64,
    generations: Option<usize>,
    eval_end: Option<String>,
    eval_untried: Option<usize>,
    best_tip: f64,
    wall_s: f64,
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [config, out] = args.as_slice() else {
        bail!("usage: bodyimage_confounds CONFIG.ron OUT.csv");
    };
    let text = std::fs::read_to_string(config)?;
    let cfg: Config = ron::from_str(&text).map_err(|e| anyhow::anyhow!("{config}: {e}"))?;
    if let Some(s) = cfg.seeds.iter().find(|s| !(100..200).contains(*s)) {
        bail!("{config}: seed {s} is outside the development seeds 100-199");
    }
    let mut base: BodyImageConfig = qdsega_runset::config::parse("built in", DEFAULT_CONFIG)?;
    base.stage = SeedStage::Development;
    let plan = BodyImagePlan::new(base)?;
    let mut runs = Vec::new();
    for name in &cfg.tasks {
        let Some(task) = plan.cfg.tasks.iter().position(|t| &t.name == name) else {
            bail!("{config}: no task {name}");
        };
        for &n in &cfg.links {
            for &(learner, variant) in &cfg.arms {
                if !variant.applies_to(learner) {
                    bail!("{config}: {variant:?} does not apply to {learner:?}");
                }
                for &seed in &cfg.seeds {
                    runs.push((task, n, learner, variant, seed));
                }
            }
        }
    }
    let t = Instant::now();
    let rows: Vec<Row> = runs
        .par_iter()
        .map(|&(task, n, learner, variant, seed)| {
            let t = Instant::now();
            let mut run = plan.learner_run(task, n, learner, seed);
            run.variant = variant;
            let r = run.run(None).expect("an arm learning run cannot fail");
            Row {
                variant: variant.label().into(),
                task: r.task,
                n_links: n,
                learner: r.learner,
                seed,
                success: r.success,
                steps_to_success: r.steps_to_success,
                greedy_success: r.greedy_success,
                steps_to_greedy: r.steps_to_greedy,
                greedy_moves: r.greedy_moves,
                steps: r.steps,
                episodes: r.episodes,
                penalties: r.penalties,
                entries: r.entries,
                move_checks: r.move_checks,
                generations: r.generations,
                eval_end: r.eval_end,
                eval_untried: r.eval_untried,
                best_tip: r.best_tip,
                wall_s: t.elapsed().as_secs_f64(),
            }
        })
        .collect();
    eprintln!("{} runs in {:.0} s", rows.len(), t.elapsed().as_secs_f64());
    let mut w = csv::Writer::from_path(Path::new(out))?;
    for r in &rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}
