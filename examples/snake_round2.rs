//! Screening runs of the snake study's round 2 (spec/snake-study.md, round 2) on
//! development seeds: QDSEGA under any realisation rule, watched by the winding lens.
//!
//! ```text
//! cargo run --release --example snake_round2 -- --seeds 110..120 --out runs.csv \
//!     [--generations gens.csv] [--beam W] [--beam-continuous W] ARM.ron...
//! ```
//!
//! Each ARM.ron is a full snake config. For every arm and seed the example runs
//! `reproductions::snake::rule_run::run_rule_seed` (lens on) and writes one row of `--out`: the claims
//! S1–S3 judged on the continuous re-simulation under the arm's rule, the speed against the
//! best undulation under the same rule (`snake::ceiling`, sampled as moves) and against the
//! unconstrained one, the behaviour re-simulated under each of the three rules, the
//! learner's own estimate, the beams over the final actions and the lens's verdict on
//! winding. `--generations` writes the lens's rows per generation. It refuses any seed
//! outside the development range 100–199. Rows are deterministic; the timing on stderr is
//! not.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use rayon::prelude::*;

use qdsega_harness::reproductions::snake::config::{baseline_params, SnakeConfig};
use qdsega_harness::reproductions::snake::rule_run::{rule_body, run_rule_seed, RuleRun, RuleRunOptions};
use qdsega_harness::runs::snake::baseline;
use qdsega_robots::snake::body::{Locomotion, MoveExecution};
use qdsega_robots::snake::ceiling::{best_sampled, sampled_grid};
use qdsega_robots::snake::diagnosis::beam_search;
use qdsega_robots::snake::lens::{lost_at, run_diagnosis};
use qdsega_robots::snake::lower::{LowerAgentParams, Realisation};
use qdsega_robots::snake::rule::rule_replay;
use qdsega_runset::claims::Verdict;

/// The three rules every behaviour is also re-simulated under: the defaults of (a), (b)
/// and the round-2 streamed rule (σ 0.5, 1°).
fn standard_rules() -> [(&'static str, Realisation); 3] {
    [
        ("rest", Realisation::Rest),
        ("converged", Realisation::Converged),
        (
            "streamed",
            Realisation::Streamed {
                tracking_tolerance: 1f64.to_radians(),
                via_slope: 0.5,
            },
        ),
    ]
}

#[derive(serde::Serialize)]
struct Row {
    arm: String,
    rule: String,
    execution: String,
    q_state: String,
    seed: u64,
    moves_simulated: usize,
    progress_m: f64,
    speed_m_per_s: f64,
    undulation_rule_m_per_s: f64,
    fraction_of_rule_undulation: f64,
    undulation_free_m_per_s: f64,
    fraction_of_free_undulation: f64,
    fewest_sign_changes: usize,
    s1: bool,
    s2: bool,
    s3: bool,
    realised_moves: usize,
    max_end_error_deg: f64,
    replay_rest_m: f64,
    replay_rest_realised: usize,
    replay_converged_m: f64,
    replay_converged_realised: usize,
    replay_streamed_m: f64,
    replay_streamed_realised: usize,
    model_progress_m: f64,
    beam_model_m: f64,
    beam_continuous_m: f64,
    final_actions: usize,
    first_subset_winds: bool,
    final_subset_winds: bool,
    generations_subset_winds: usize,
    generations_greedy_winds: usize,
    winding_lost_at: Option<usize>,
    winding: String,
}

#[derive(serde::Serialize)]
struct GenRow {
    arm: String,
    seed: u64,
    generation: usize,
    gain: f64,
    q_states: usize,
    q_actions: usize,
    reachable: u32,
    both_sides: u32,
    winding_moves: Option<u32>,
    greedy_fewest_sign_changes: u32,
    greedy_steps: usize,
    lens_checks: u64,
}

/// The best undulation under `cfg`'s rule (sampled as moves) and unconstrained, m/s.
fn denominators(cfg: &SnakeConfig) -> anyhow::Result<(f64, f64)> {
    let model = qdsega_robots::snake::dynamics::SnakeModel::new(&cfg.setup.robot)?;
    let gaits = sampled_grid(&model, &cfg.setup.lower, &baseline_params(cfg), &cfg.baseline)?;
    let rule = best_sampled(&cfg.setup.lower, &gaits).map_or(f64::NAN, |b| b.1);
    let free = baseline(&cfg.gait_setup(), &cfg.baseline)?
        .best_point()
        .map_or(f64::NAN, |p| p.speed);
    Ok((rule, free))
}

/// The row of run `r` of arm `name`: its claims, its behaviour under every rule, the beam
/// over its final actions continuously (width `beam_cont`, 0: none), the winding lens, and
/// its speed against `und` (the best undulation under the arm's rule and unconstrained).
fn run_row(cfg: &SnakeConfig, name: &str, r: &RuleRun, und: (f64, f64), beam_cont: usize) -> anyhow::Result<Row> {
    let (und_rule, und_free) = und;
    let task = Locomotion::new(&cfg.setup.goal);
    let claims = r.claims(&cfg.claims);
    let pass = |i: usize| claims[i].verdict == Verdict::Pass;
    let mut replays = Vec::new();
    for (_, rule) in standard_rules() {
        let mut c = cfg.clone();
        c.setup.lower = LowerAgentParams {
            realisation: rule,
            ..cfg.setup.lower.clone()
        };
        let body = rule_body(&c)?;
        let p = rule_replay(&body, &task, &r.behaviour.states, None)?;
        replays.push((p.progress, p.realised.iter().filter(|x| **x).count()));
    }
    let beam_continuous_m = if beam_cont > 0 {
        let mut body = rule_body(cfg)?.with_execution(MoveExecution::Continuous);
        beam_search(&mut body, &task, &r.final_actions, beam_cont, cfg.horizon()).progress
    } else {
        f64::NAN
    };
    let winds: Vec<_> = r.lens.iter().copied().zip(r.greedy_winds.iter().copied()).collect();
    let row = r.row();
    let speed = r.replay.speed();
    Ok(Row {
        arm: name.to_owned(),
        rule: cfg.setup.lower.realisation.label().to_owned(),
        execution: format!("{:?}", cfg.setup.execution),
        q_state: format!("{:?}", cfg.setup.qdsega.learning.state),
        seed: r.seed,
        moves_simulated: r.simulated,
        progress_m: r.replay.progress,
        speed_m_per_s: speed,
        undulation_rule_m_per_s: und_rule,
        fraction_of_rule_undulation: speed / und_rule,
        undulation_free_m_per_s: und_free,
        fraction_of_free_undulation: speed / und_free,
        fewest_sign_changes: row.fewest_sign_changes,
        s1: pass(0),
        s2: pass(1),
        s3: pass(2),
        realised_moves: row.realised_moves,
        max_end_error_deg: row.max_end_error_deg,
        replay_rest_m: replays[0].0,
        replay_rest_realised: replays[0].1,
        replay_converged_m: replays[1].0,
        replay_converged_realised: replays[1].1,
        replay_streamed_m: replays[2].0,
        replay_streamed_realised: replays[2].1,
        model_progress_m: r.model_rollout.progress,
        beam_model_m: r.beam.as_ref().map_or(f64::NAN, |b| b.progress),
        beam_continuous_m,
        final_actions: r.final_actions.len(),
        first_subset_winds: r.lens.first().is_some_and(|d| d.subset_winds()),
        final_subset_winds: r.lens.last().is_some_and(|d| d.subset_winds()),
        generations_subset_winds: r.lens.iter().filter(|d| d.subset_winds()).count(),
        generations_greedy_winds: r.greedy_winds.iter().filter(|g| **g).count(),
        winding_lost_at: lost_at(&r.lens),
        winding: run_diagnosis(&winds).label().to_owned(),
    })
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let (mut seeds, mut out, mut gens_out, mut arms) = (None, None, None, Vec::new());
    let (mut beam, mut beam_cont) = (0usize, 0usize);
    while let Some(a) = args.next() {
        let mut value = |what: &str| args.next().ok_or_else(|| anyhow::anyhow!("{what} needs a value"));
        match a.as_str() {
            "--seeds" => {
                seeds = Some(qdsega_runset::config::parse_seed_range(&value("--seeds")?).map_err(anyhow::Error::msg)?)
            }
            "--out" => out = Some(PathBuf::from(value("--out")?)),
            "--generations" => gens_out = Some(PathBuf::from(value("--generations")?)),
            "--beam" => beam = value("--beam")?.parse()?,
            "--beam-continuous" => beam_cont = value("--beam-continuous")?.parse()?,
            _ => arms.push(PathBuf::from(a)),
        }
    }
    let seeds = seeds.ok_or_else(|| anyhow::anyhow!("give --seeds A..B within 100..200"))?;
    qdsega_harness::reproductions::snake::screening::check_screening_seeds(&seeds).map_err(anyhow::Error::msg)?;
    let out = out.ok_or_else(|| anyhow::anyhow!("give --out FILE.csv"))?;
    let seeds: Vec<u64> = seeds.collect();
    let mut w = csv::Writer::from_path(&out)?;
    let mut gw = gens_out.map(csv::Writer::from_path).transpose()?;
    let mut cache: BTreeMap<String, (f64, f64)> = BTreeMap::new();
    for arm in &arms {
        let t = Instant::now();
        let cfg: SnakeConfig = qdsega_runset::config::load(arm)?;
        let name = arm
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        // The denominators depend on the robot, lower agents, levels' range and grid only.
        let key = format!(
            "{:?}",
            (
                &cfg.setup.robot,
                &cfg.setup.lower,
                &cfg.setup.levels,
                &cfg.baseline,
                cfg.baseline_duration
            )
        );
        if let std::collections::btree_map::Entry::Vacant(e) = cache.entry(key.clone()) {
            e.insert(denominators(&cfg)?);
        }
        let (und_rule, und_free) = cache[&key];
        let opts = RuleRunOptions {
            lens: true,
            beam_width: beam,
        };
        let runs: Vec<RuleRun> = seeds
            .par_iter()
            .map(|&s| run_rule_seed(&cfg, s, &opts))
            .collect::<Result<_, _>>()?;
        let (mut s2, mut fractions) = (0, Vec::new());
        for r in &runs {
            let row = run_row(&cfg, &name, r, (und_rule, und_free), beam_cont)?;
            fractions.push(row.fraction_of_rule_undulation);
            s2 += usize::from(row.s2);
            w.serialize(row)?;
            if let Some(gw) = gw.as_mut() {
                for (rec, d) in r.records.iter().zip(&r.lens) {
                    gw.serialize(GenRow {
                        arm: name.clone(),
                        seed: r.seed,
                        generation: rec.generation,
                        gain: rec.gain,
                        q_states: rec.q_states,
                        q_actions: rec.q_actions,
                        reachable: d.reachable,
                        both_sides: d.both_sides,
                        winding_moves: d.winding_moves,
                        greedy_fewest_sign_changes: d.greedy_fewest_sign_changes,
                        greedy_steps: rec.greedy_steps,
                        lens_checks: d.lens_checks,
                    })?;
                }
            }
        }
        w.flush()?;
        if let Some(gw) = gw.as_mut() {
            gw.flush()?;
        }
        let median = qdsega_runset::stats::quantile(&fractions, 0.5).unwrap_or(f64::NAN);
        eprintln!(
            "{name}: S2 {s2}/{n}, median speed {:.1}% of the undulation under the rule ({und_rule:.4} m/s; \
             free {und_free:.4}), {:.0} s",
            100.0 * median,
            t.elapsed().as_secs_f64(),
            n = runs.len()
        );
    }
    Ok(())
}
