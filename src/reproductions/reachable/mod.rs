//! `qdsega reproduce reachable`: the lower agents' rule (§4.3: a desired state the
//! actuators cannot hold is refused) checked independently ([`qdsega_robots::crosscheck`]), and
//! whether the handstand is possible at all under the paper's weak actuators (§6.1) — one
//! run set. (The name is the set of configurations reachable under the torque limit.)
//!
//! 1. Reduced arms (2 and 3 links by default): every configuration, its holdability and the
//!    graph of realisable stepping-motor moves; BFS gives the exact fewest moves from
//!    hanging to handstand. Every configuration is cross-checked by the LP.
//! 2. QDSEGA on the same reduced arms (goal: exactly the handstand configuration), scored
//!    by its acquired behaviour's move count divided by the BFS optimum, over seeds, each
//!    run diagnosed by the lens (where it lost the task).
//! 3. The 10-link handstand figure run: every configuration it visited, every move of its
//!    acquired behaviour and a seeded sample of its other visited moves are cross-checked
//!    by the LP (all samples of each move). A disagreement fails the run.
//! 4. The SOCP outer bound of the holdable tips of the 10-link arm; every holdable pose
//!    sampled and every pose of the acquired behaviour must lie inside it.
//! 5. The feasibility witness of the 10-link arm at the handstand's limit
//!    ([`qdsega_robots::handstand::planner`]): a realisable path merged into the fewest moves it
//!    allows, every sample re-checked by `check_move` and by the LP; bounds on the critical
//!    limit ([`qdsega_robots::handstand::critical`]).
//!
//! * [`config`] — the configuration;
//! * [`plan`] — the run set;
//! * [`rows`] — the rows of the records (`summary.ron` and what the figure draws);
//! * [`judge`] — the claims R1–R5, from `summary.ron` alone;
//! * [`write`](mod@write) — the files and the figure;
//! * [`error`] — why it cannot be configured or judged.
//!
//! Data goes one way: records → rows → the judge and the writers, which never call each
//! other.

pub mod config;
pub mod error;
pub mod judge;
pub mod plan;
pub mod rows;
pub mod write;

pub use config::{ReachableConfig, DEFAULT_CONFIG};
pub use plan::ReachablePlan;

use std::path::Path;

use crate::runs::arm_config::{shipped_handstand, HandstandConfig};
use error::ReachableError;
use qdsega_runset::claims::Claim;
use qdsega_runset::config::SeedRange;
use qdsega_runset::{Group, OnBase, Plan, Records, ReproError, Reproduction, RunOptions, Sink};

/// The reachable reproduction: its own config on the shipped handstand config (whose
/// figure run it checks).
pub struct ReachableReproduction;

impl Reproduction for ReachableReproduction {
    const NAME: &'static str = "reachable";
    const ABOUT: &'static str = "The Clarabel cross-check, reduced-arm optima and the feasibility witness.";
    const DEFAULT_CONFIG: &'static str = DEFAULT_CONFIG;
    type Input = ReachableConfig;
    type Config = OnBase<ReachableConfig, HandstandConfig>;
    type Plan = ReachablePlan;

    fn effective(mut cfg: ReachableConfig, opts: &RunOptions) -> Result<Self::Config, ReproError> {
        if opts.seed.is_some() {
            return Err(ReproError::domain(ReachableError::NoFigureSeed));
        }
        if let Some(r) = &opts.seeds {
            cfg.seeds = SeedRange::from_range(r);
        }
        Ok(OnBase {
            config: cfg,
            base: shipped_handstand()?,
        })
    }

    fn plan(cfg: Self::Config) -> Result<ReachablePlan, ReproError> {
        Ok(ReachablePlan::new(cfg.config, cfg.base))
    }
}

impl Plan for ReachablePlan {
    fn groups(&self) -> Vec<&dyn Group> {
        let mut v: Vec<&dyn Group> = vec![&self.bfs];
        v.extend(self.reduced.iter().map(|r| r as &dyn Group));
        v.extend([
            &self.cross_check as &dyn Group,
            &self.witness,
            &self.critical,
            &self.one_move,
        ]);
        v
    }

    /// A disagreement between the LP and the lower agents fails the run, after the files
    /// are written so that it can be read.
    fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
        let rows = rows::ReachableRows::of(self, records)?;
        let claims = judge::judge(&self.cfg, &rows.summary);
        write::write(&rows, out)?;
        let claims = out.claims(claims)?;
        let bad = rows.summary.lp_disagreements();
        if bad > 0 {
            return Err(ReproError::CrossCheck(format!(
                "the LP and the lower agents disagree on {bad} poses (see {})",
                out.path("summary.ron").display()
            )));
        }
        Ok(claims)
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        judge::rejudge(&self.cfg, dir)
    }
}
