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

use std::collections::BTreeMap;
use std::time::Instant;

use qdsega::snake::body::Locomotion;
use qdsega::snake::ceiling::{ceiling_rows, CeilingInput, CeilingRow};
use qdsega::snake::diagnosis::wave_cycles;
use qdsega::snake::lower::{LowerAgentParams, Realisation};
use qdsega::snake::repro::{baseline_params, SnakeConfig};
use qdsega::snake::rule::RuleBody;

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
    let cfg: SnakeConfig = qdsega::config::load(std::path::Path::new(config))?;
    let model = qdsega::snake::dynamics::SnakeModel::new(&cfg.robot)?;
    let input = CeilingInput {
        body: RuleBody::new(
            model.clone(),
            cfg.lower.clone(),
            cfg.levels.clone(),
            qdsega::snake::body::Execution::Continuous,
        ),
        task: Locomotion::new(&cfg.goal),
        horizon: cfg.qdsega.learning.max_steps,
        cycles: wave_cycles(&cfg.levels, model.n_joints(), &cfg.diagnosis),
        gait: baseline_params(&cfg),
        grid: cfg.baseline.clone(),
    };
    // Timings and torque limits: the config's alone, or the grid.
    let mut settings = Vec::new();
    match mode.as_str() {
        "ceiling" => settings.push(cfg.lower.clone()),
        "grid" => {
            for step_time in [0.25, 0.5, 0.75, 1.0, 1.5] {
                for torque_limit in [0.5, 1.0, 2.0] {
                    for ramp_share in [0.5, 0.8, 1.0] {
                        settings.push(LowerAgentParams {
                            step_time,
                            ramp_time: ramp_share * step_time,
                            torque_limit,
                            ..cfg.lower.clone()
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
            let g = qdsega::snake::gait::grid_search(&model, s, &input.gait, &input.grid)?;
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
