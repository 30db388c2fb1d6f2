//! The best wave cycle of a snake config's action set (`diagnosis::wave_search`), executed
//! rest-to-rest and continuously, without running the learner:
//!
//! ```text
//! cargo run --release --example snake_ceiling -- CONFIG.ron...
//! ```

use qdsega_harness::reproductions::snake::write::{best_waves, waves_best};
use qdsega_harness::reproductions::snake::SnakeConfig;
use qdsega_robots::snake::body::{Locomotion, MoveExecution};
use qdsega_robots::snake::diagnosis::wave_search;

fn main() -> anyhow::Result<()> {
    for path in std::env::args().skip(1) {
        let cfg: SnakeConfig = qdsega_runset::config::load(std::path::Path::new(&path))?;
        let task = Locomotion::new(&cfg.setup.goal);
        let horizon = cfg.setup.qdsega.learning.max_steps;
        let mut rest = cfg.setup.body_executing(MoveExecution::RestToRest)?;
        let cont = cfg.setup.body_executing(MoveExecution::Continuous)?;
        let waves = wave_search(&mut rest, &cont, &task, &cfg.diagnosis, horizon);
        let (r, c) = best_waves(&waves);
        let t = horizon as f64 * cfg.setup.lower.step_time;
        let describe = |w: Option<qdsega_robots::snake::diagnosis::WaveResult>| {
            w.map_or("none".to_owned(), |w| {
                format!(
                    "K {} A {}° δ {:.0}° s {}",
                    w.cycle.period,
                    f64::from(w.cycle.amplitude) * cfg.setup.levels.step_deg,
                    w.cycle.phase_deg,
                    w.cycle.direction
                )
            })
        };
        println!(
            "{path}: best wave rest-to-rest {r:.3} m ({:.4} m/s; {}), continuous {c:.3} m ({:.4} m/s; {})",
            r / t,
            describe(waves_best(&waves, false)),
            c / t,
            describe(waves_best(&waves, true)),
        );
    }
    Ok(())
}
