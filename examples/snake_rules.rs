//! What caps the snake's gait under each realisation rule, without learning
//! (`snake::ceiling`; spec/snake.md §3, spec/snake-study.md round 2):
//!
//! ```text
//! cargo run --release --example snake_rules -- ceiling CONFIG.ron OUT.csv
//! cargo run --release --example snake_rules -- grid CONFIG.ron OUT.csv
//! ```
//!
//! `ceiling`: the config's lower agents under rule (a) rest and (b) converged (one
//! execution, two verdicts) and (c) streamed with via-point slopes σ 0, 0.5, 1, each judged
//! with tracking bounds 1°, 2°, 3°, 5°. `grid`: step times 0.25, 0.5, 0.75, 1, 1.5 s × ramps
//! 0.5, 0.8, 1 of the step (rules (a), (b)) or σ 0, 0.5, 1 (rule (c), bounds 1°–5°) ×
//! torque limits 0.5, 1, 2 N·m. One CSV row per rule and setting (`ceiling::CeilingRow`):
//! the best fully realised wave cycle of the action set over the learner's horizon, the
//! best undulation sampled as moves under the same rule, the best unconstrained undulation.
//! Every number is a function of the config (no seed).
//!
//! ```text
//! cargo run --release --example snake_rules -- beam CONFIG.ron OUT.csv
//! cargo run --release --example snake_rules -- markov CONFIG.ron OUT.csv
//! ```
//!
//! `beam`: the beam search (width 3) over every wave shape of the diagnosis family, executed
//! continuously under each of the three rules (the round-2 streamed rule σ 0.5, 1°).
//! `markov`: how much a move's verdict and reward depend on the history beyond the levels
//! (`rule::history_dependence`): 400 random walks of 20 moves over the 8 shapes of the
//! 4-move waves of 40° and 60° (δ 90°), under each rule, executed continuously and on the
//! reset model; the walks draw from ChaCha stream 0 of development seed 100.

use std::collections::BTreeMap;
use std::time::Instant;

use qdsega_harness::reproductions::snake::config::{baseline_params, SnakeConfig};
use qdsega_robots::snake::body::Locomotion;
use qdsega_robots::snake::ceiling::{ceiling_rows, CeilingInput, CeilingRow};
use qdsega_robots::snake::diagnosis::wave_cycles;
use qdsega_robots::snake::lower::{LowerAgentParams, Realisation};
use qdsega_robots::snake::rule::RuleBody;

const TRACKING_DEG: [f64; 4] = [1.0, 2.0, 3.0, 5.0];
const VIA_SLOPES: [f64; 3] = [0.0, 0.5, 1.0];

/// The execution laws of one timing and torque limit, each with the verdicts it serves.
fn laws(base: &LowerAgentParams) -> Vec<(LowerAgentParams, Vec<LowerAgentParams>)> {
    let with = |realisation| LowerAgentParams {
        realisation,
        ..base.clone()
    };
    let mut out = vec![(
        with(Realisation::Rest),
        vec![with(Realisation::Rest), with(Realisation::Converged)],
    )];
    for via_slope in VIA_SLOPES {
        let judges = TRACKING_DEG
            .iter()
            .map(|d| {
                with(Realisation::Streamed {
                    tracking_tolerance: d.to_radians(),
                    via_slope,
                })
            })
            .collect::<Vec<_>>();
        out.push((judges[0].clone(), judges));
    }
    out
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [mode, config, out] = &args[..] else {
        anyhow::bail!("usage: snake_rules (ceiling|grid) CONFIG.ron OUT.csv");
    };
    let cfg: SnakeConfig = qdsega_runset::config::load(std::path::Path::new(config))?;
    let model = qdsega_robots::snake::dynamics::SnakeModel::new(&cfg.setup.robot)?;
    let input = CeilingInput {
        body: RuleBody::new(
            model.clone(),
            cfg.setup.lower.clone(),
            cfg.setup.levels.clone(),
            qdsega_robots::snake::body::MoveExecution::Continuous,
        ),
        task: Locomotion::new(&cfg.setup.goal),
        horizon: cfg.setup.qdsega.learning.max_steps,
        cycles: wave_cycles(&cfg.setup.levels, model.n_joints(), &cfg.diagnosis),
        gait: baseline_params(&cfg),
        grid: cfg.baseline.clone(),
    };
    if mode == "beam" || mode == "markov" {
        return diagnose_rules(mode, &cfg, &input, out);
    }
    // Timings and torque limits: the config's alone, or the grid.
    let mut settings = Vec::new();
    match mode.as_str() {
        "ceiling" => settings.push(cfg.setup.lower.clone()),
        "grid" => {
            for step_time in [0.25, 0.5, 0.75, 1.0, 1.5] {
                for torque_limit in [0.5, 1.0, 2.0] {
                    for ramp_share in [0.5, 0.8, 1.0] {
                        settings.push(LowerAgentParams {
                            step_time,
                            ramp_time: ramp_share * step_time,
                            torque_limit,
                            ..cfg.setup.lower.clone()
                        });
                    }
                }
            }
        }
        other => anyhow::bail!("unknown mode `{other}`: ceiling or grid"),
    }
    // The unconstrained undulation depends only on the gains, torque limit and step.
    let mut free: BTreeMap<u64, f64> = BTreeMap::new();
    let mut w = csv::Writer::from_path(out)?;
    for s in &settings {
        let t = Instant::now();
        let key = s.torque_limit.to_bits();
        if let std::collections::btree_map::Entry::Vacant(e) = free.entry(key) {
            let g = qdsega_robots::snake::gait::grid_search(&model, s, &input.gait, &input.grid)?;
            e.insert(g.best_point().map_or(f64::NAN, |p| p.speed));
        }
        let free_speed = free[&key];
        let mut all = laws(s);
        // Rule (c) does not use the ramp: one ramp per timing is enough for it.
        if mode == "grid" && (s.ramp_time / s.step_time - 0.8).abs() > 1e-9 {
            all.truncate(1);
        }
        for (law, judges) in all {
            let rows: Vec<CeilingRow> = ceiling_rows(&input, &law, &judges, free_speed).map_err(anyhow::Error::msg)?;
            for r in rows {
                eprintln!(
                    "{} T_s {} T_r {:.2} σ {} u {} tol {}°: wave {:.4} m/s ({}), undulation under rule {:.4} ({}), free {:.4}",
                    r.rule,
                    r.step_time,
                    r.ramp_time,
                    r.via_slope,
                    r.torque_limit,
                    r.tolerance_deg,
                    r.best_wave_m_per_s,
                    r.best_wave,
                    r.undulation_rule_m_per_s,
                    r.undulation_rule,
                    r.undulation_free_m_per_s
                );
                w.serialize(r)?;
            }
            w.flush()?;
        }
        eprintln!("  ({:.0} s)", t.elapsed().as_secs_f64());
    }
    Ok(())
}

#[derive(serde::Serialize)]
struct BeamRow {
    rule: String,
    width: usize,
    pool: usize,
    progress_m: f64,
    speed_m_per_s: f64,
    sequence: String,
}

#[derive(serde::Serialize)]
struct MarkovRow {
    rule: String,
    execution: String,
    moves: usize,
    pair_groups: usize,
    pair_mixed_verdicts: usize,
    pair_reward_rms: f64,
    triple_groups: usize,
    triple_mixed_verdicts: usize,
    triple_reward_rms: f64,
    reward_rms: f64,
}

/// The `beam` and `markov` modes (module docs).
fn diagnose_rules(mode: &str, cfg: &SnakeConfig, input: &CeilingInput, out: &str) -> anyhow::Result<()> {
    use qdsega_robots::snake::body::MoveExecution;
    use qdsega_robots::snake::diagnosis::{beam_search, shape_pool, wave_cycle};
    let rules = [
        Realisation::Rest,
        Realisation::Converged,
        Realisation::Streamed {
            tracking_tolerance: 1f64.to_radians(),
            via_slope: 0.5,
        },
    ];
    let mut w = csv::Writer::from_path(out)?;
    for rule in rules {
        let lower = LowerAgentParams {
            realisation: rule,
            ..cfg.setup.lower.clone()
        };
        let t = Instant::now();
        if mode == "beam" {
            let pool = shape_pool(&input.cycles);
            let mut body = input
                .body
                .with_lower(lower.clone())
                .with_execution(MoveExecution::Continuous);
            let b = beam_search(&mut body, &input.task, &pool, 3, input.horizon);
            let row = BeamRow {
                rule: rule.label().to_owned(),
                width: 3,
                pool: pool.len(),
                progress_m: b.progress,
                speed_m_per_s: b.progress / (input.horizon as f64 * lower.step_time),
                sequence: format!("{:?}", b.sequence),
            };
            eprintln!(
                "{} beam: {:.3} m ({:.0} s)",
                row.rule,
                row.progress_m,
                t.elapsed().as_secs_f64()
            );
            w.serialize(row)?;
        } else {
            let phase = std::f64::consts::FRAC_PI_2;
            let mut pool: Vec<_> = [2u8, 3]
                .iter()
                .flat_map(|&a| wave_cycle(&cfg.setup.levels, input.body.model.n_joints(), 4, a, phase, 1))
                .collect();
            pool.sort();
            pool.dedup();
            for execution in [MoveExecution::Continuous, MoveExecution::RestToRest] {
                let mut body = input.body.with_lower(lower.clone()).with_execution(execution);
                let mut rng = qdsega::rng::stream(100, 0);
                let h =
                    qdsega_robots::snake::rule::history_dependence(&mut body, &input.task, &pool, 400, 20, &mut rng);
                eprintln!(
                    "{} {execution:?}: {h:?} ({:.0} s)",
                    rule.label(),
                    t.elapsed().as_secs_f64()
                );
                w.serialize(MarkovRow {
                    rule: rule.label().to_owned(),
                    execution: format!("{execution:?}"),
                    moves: h.moves,
                    pair_groups: h.pair_groups,
                    pair_mixed_verdicts: h.pair_mixed_verdicts,
                    pair_reward_rms: h.pair_reward_rms,
                    triple_groups: h.triple_groups,
                    triple_mixed_verdicts: h.triple_mixed_verdicts,
                    triple_reward_rms: h.triple_reward_rms,
                    reward_rms: h.reward_rms,
                })?;
            }
        }
        w.flush()?;
    }
    Ok(())
}
