//! `qdsega reproduce bodyimage`: the paper's title claim, measured. Conventional
//! reinforcement learning is said to fail on redundant robots because the exploration
//! space grows exponentially with the degrees of freedom, and a body image (lower agents
//! that realise desired states, so that actions are desired interior states and a closed
//! subset can be extracted, §3–§5) is said to remove that obstacle. The paper argues this;
//! here it is measured on the handstand arm as it grows from 2 to 10 links
//! (`spec/bodyimage.md`), with the learners of [`qdsega_robots::bodyimage`].
//!
//! * [`config`] — the pre-registered configuration;
//! * [`plan`] — the run set;
//! * [`rows`] — the rows of the records: what the judge and the writers read;
//! * [`judge`] — the claims BI1–BI3, from the written rows alone;
//! * [`write`](mod@write) — the CSV files and figures;
//! * [`round2`] — round 2, shaped alike: the snake runs, the arm variants, their claims;
//! * [`round3`] — round 3, shaped alike: the policy learners, QDSEGA and chance on the snake;
//! * [`snake`] — the shipped snake the round-2 snake runs start from;
//! * [`error`] — why the measurement cannot be planned.
//!
//! Data goes one way: records → rows → the judge and the writers, which never call each
//! other.

pub mod config;
pub mod error;
pub mod judge;
pub mod plan;
pub mod round2;
pub mod round3;
pub mod rows;
pub mod snake;
pub mod write;

pub use config::{BodyImageConfig, DEFAULT_CONFIG};
pub use plan::BodyImagePlan;

use std::path::Path;

use crate::runs::arm_config::{shipped_handstand, HandstandConfig};
use error::BodyImageError;
use qdsega_runset::claims::Claim;
use qdsega_runset::{Group, OnBase, Plan, Records, ReproError, Reproduction, RunOptions, Sink};

/// The body-image measurement: its config on the shipped handstand config whose learner,
/// reward and resolution it borrows.
pub struct BodyImageReproduction;

impl Reproduction for BodyImageReproduction {
    const NAME: &'static str = "bodyimage";
    const ABOUT: &'static str =
        "The paper's title claim measured: learning with and without a body image on 2–10 links (spec/bodyimage.md).";
    const DEFAULT_CONFIG: &'static str = DEFAULT_CONFIG;
    type Input = BodyImageConfig;
    type Config = OnBase<BodyImageConfig, HandstandConfig>;
    type Plan = BodyImagePlan;

    fn effective(cfg: BodyImageConfig, opts: &RunOptions) -> Result<Self::Config, ReproError> {
        opts.refuse_seeds("the bodyimage", "dev_seeds, heldout_seeds, stage")?;
        Ok(OnBase {
            config: cfg,
            base: shipped_handstand()?,
        })
    }

    fn plan(cfg: Self::Config) -> Result<BodyImagePlan, ReproError> {
        if cfg.base != shipped_handstand()? {
            return Err(ReproError::domain(BodyImageError::OtherHandstandConfig));
        }
        BodyImagePlan::with_base(cfg.config, cfg.base)
    }
}

impl Plan for BodyImagePlan {
    fn groups(&self) -> Vec<&dyn Group> {
        if let Some(r3) = &self.round3 {
            return r3.groups();
        }
        let mut groups: Vec<&dyn Group> = vec![&self.witness, &self.bfs, &self.runs];
        if let Some(r2) = &self.round2 {
            groups.extend(r2.groups());
        }
        groups
    }

    fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
        if let Some(r3) = &self.round3 {
            let rows = round3::rows::BodyImageRound3Rows::of(r3, records)?;
            round3::write::write(&r3.cfg, &rows, out)?;
            return out.claims(round3::judge::judge(&r3.cfg, &rows.snake, &rows.chance));
        }
        let rows = rows::BodyImageRows::of(self, records)?;
        write::write(&self.cfg, &rows, out)?;
        let Some(r2) = &self.round2 else {
            return out.claims(judge::claims(&self.cfg, &rows.learners));
        };
        let r2_rows = round2::rows::BodyImageRound2Rows::of(r2, records)?;
        round2::write::write(&r2.cfg, &r2_rows, out)?;
        out.claims(round2::judge::judge(
            &r2.cfg,
            &self.bi3(),
            &rows.learners,
            &r2_rows.snake,
        ))
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        if let Some(r3) = &self.round3 {
            return round3::judge::rejudge(&r3.cfg, dir);
        }
        match &self.round2 {
            Some(r2) => round2::judge::rejudge(&r2.cfg, &self.bi3(), dir),
            None => judge::rejudge(&self.cfg, dir),
        }
    }
}

impl BodyImagePlan {
    /// What round 2's claims take from this run set's config.
    fn bi3(&self) -> round2::judge::Bi3Setting<'_> {
        let c = &self.cfg.claims;
        round2::judge::Bi3Setting {
            seeds: self.cfg.stage.seeds_text(),
            task: &c.handstand_task,
            links: c.bi3_links,
            gap: c.bi3_gap,
        }
    }
}
