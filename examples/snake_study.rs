//! Screening runs of the snake study (spec/snake-study.md) on development seeds.
//!
//! ```text
//! cargo run --release --example snake_study -- --seeds 100..110 --out dev.csv ARM.ron...
//! ```
//!
//! Each ARM.ron is a full snake config (`qdsega reproduce snake --config` runs it too). For
//! every arm and seed the example runs the reproduction's learner and judge (no figures)
//! and writes one CSV row; a summary per arm goes to stderr. It refuses any seed outside
//! the development range 100–199, so that no screening run touches the held-out seeds.

use std::path::PathBuf;
use std::time::Instant;

use qdsega_harness::reproductions::snake::judge::judge_row;
use qdsega_harness::reproductions::snake::rows::SnakeRunSummary;
use qdsega_harness::reproductions::snake::screening::check_screening_seeds;
use qdsega_harness::reproductions::snake::SnakeConfig;
use qdsega_harness::runs::snake::{baseline, run_seeds};
use qdsega_runset::claims::Verdict;

#[derive(serde::Serialize)]
struct Row {
    arm: String,
    seed: u64,
    moves_simulated: usize,
    speed_m_per_s: f64,
    fraction_of_best_undulation: f64,
    best_undulation_m_per_s: f64,
    fewest_sign_changes: usize,
    s1: bool,
    s2: bool,
    s3: bool,
    qdsega_rest_m: f64,
    population_beam_rest_m: f64,
    final_actions: usize,
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let (mut seeds, mut out, mut arms) = (None, None, Vec::new());
    while let Some(a) = args.next() {
        match a.as_str() {
            "--seeds" => {
                let text = args.next().ok_or_else(|| anyhow::anyhow!("--seeds needs A..B"))?;
                seeds = Some(qdsega_runset::config::parse_seed_range(&text).map_err(anyhow::Error::msg)?);
            }
            "--out" => {
                out = Some(PathBuf::from(
                    args.next().ok_or_else(|| anyhow::anyhow!("--out needs a path"))?,
                ))
            }
            _ => arms.push(PathBuf::from(a)),
        }
    }
    let seeds = seeds.ok_or_else(|| anyhow::anyhow!("give --seeds A..B within 100..200"))?;
    check_screening_seeds(&seeds).map_err(anyhow::Error::msg)?;
    let out = out.ok_or_else(|| anyhow::anyhow!("give --out FILE.csv"))?;
    let seeds: Vec<u64> = seeds.collect();
    let mut w = csv::Writer::from_path(&out)?;
    for arm in &arms {
        let t = Instant::now();
        let cfg: SnakeConfig = qdsega_runset::config::load(arm)?;
        let name = arm
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        let grid = baseline(&cfg.gait_setup(), &cfg.baseline)?;
        let best = grid
            .best_point()
            .ok_or_else(|| anyhow::anyhow!("{name}: no finite baseline"))?
            .speed;
        let results = run_seeds(&cfg.setup, cfg.diagnosis.population_beam, &seeds)?;
        let mut fractions = Vec::new();
        let mut s2 = 0;
        for r in &results {
            let claims = judge_row(&SnakeRunSummary::of(0, "seed", true, r), &cfg.claims);
            let pass = |i: usize| claims[i].verdict == Verdict::Pass;
            fractions.push(r.speed() / best);
            s2 += usize::from(pass(1));
            w.serialize(Row {
                arm: name.clone(),
                seed: r.seed,
                moves_simulated: r.distinct_moves,
                speed_m_per_s: r.speed(),
                fraction_of_best_undulation: r.speed() / best,
                best_undulation_m_per_s: best,
                fewest_sign_changes: r.replay.sign_changes.iter().copied().min().unwrap_or(0),
                s1: pass(0),
                s2: pass(1),
                s3: pass(2),
                qdsega_rest_m: r.rest.progress,
                population_beam_rest_m: r.population_beam.progress,
                final_actions: r.final_actions.len(),
            })?;
        }
        w.flush()?;
        let median = qdsega_runset::stats::quantile(&fractions, 0.5).unwrap_or(f64::NAN);
        eprintln!(
            "{name}: S2 {s2}/{n}, median speed {:.1}% of {best:.3} m/s, {:.0} s",
            100.0 * median,
            t.elapsed().as_secs_f64(),
            n = results.len()
        );
    }
    Ok(())
}
