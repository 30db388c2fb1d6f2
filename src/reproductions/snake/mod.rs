//! `qdsega reproduce snake`: the paper's §7 (Figs. 9–10) in simulation, as one run set.
//!
//! * [`config`] — the configuration;
//! * [`plan`] — the run set: the figure seed, the seeds of the rates, the diagnosis of the
//!   action set, the baseline gaits, the held-out seeds of `round2` and the diagnosis under
//!   each of its rules;
//! * [`rows`] — the rows of the files, which the writer writes and the judge reads;
//! * [`write`](mod@write) — the files and figures, formatted from the records;
//! * [`judge`] — the claims S1–S4, from the written rows alone;
//! * [`error`] — what the reproduction refuses or cannot write;
//! * [`screening`] — the seed split of the pre-registered snake study (spec/snake-study.md);
//! * [`round2`] — the seed split of the study's `round2` (stages 1–2 and the held-out seeds
//!   2000–2019);
//! * [`rule_run`] — one seed under any realisation rule, watched by the winding lens.

pub mod config;
pub mod error;
pub mod judge;
pub mod plan;
pub mod round2;
pub mod rows;
pub mod rule_run;
pub mod screening;
pub mod write;

pub use config::{SnakeConfig, DEFAULT_CONFIG};
pub use error::SnakeError;
pub use plan::SnakePlan;

use std::path::Path;

use qdsega_runset::claims::Claim;
use qdsega_runset::{Group, Plan, Records, ReproError, Reproduction, RunOptions, Sink};

/// The snake reproduction.
pub struct SnakeReproduction;

impl Reproduction for SnakeReproduction {
    const NAME: &'static str = "snake";
    const ABOUT: &'static str = "§7, Figs. 9–10: the 5-link snake.";
    const DEFAULT_CONFIG: &'static str = DEFAULT_CONFIG;
    type Input = SnakeConfig;
    type Config = SnakeConfig;
    type Plan = SnakePlan;

    fn effective(mut cfg: SnakeConfig, opts: &RunOptions) -> Result<SnakeConfig, ReproError> {
        opts.apply_seeds(&mut cfg.seed, &mut cfg.seeds);
        // The reproduction's learner and judged re-simulation are rule (a)'s (`runs::snake`);
        // rules (b) and (c) are measured by its diagnosis (`round2.rules`) and learned by
        // `examples/snake_round2.rs` (`rule_run`).
        let own = cfg.setup.lower.realisation;
        if !own.is_rest() {
            return Err(SnakeError::RuleNotRun {
                rule: own.label().to_owned(),
            }
            .into());
        }
        if let Some(r2) = &cfg.round2 {
            if !r2.rules.contains(&own) {
                return Err(SnakeError::RulesLackOwnRule.into());
            }
        }
        Ok(cfg)
    }

    fn plan(cfg: SnakeConfig) -> Result<SnakePlan, ReproError> {
        Ok(SnakePlan::new(cfg))
    }
}

impl Plan for SnakePlan {
    fn groups(&self) -> Vec<&dyn Group> {
        vec![
            &self.figure,
            &self.seeds,
            &self.waves,
            &self.pool,
            &self.baseline,
            &self.round2,
            &self.rules,
        ]
    }

    fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
        write::write(self, records, out)
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        judge::rejudge(&self.cfg, dir)
    }
}
