//! `qdsega reproduce study`: the pre-registered study of the choices the paper leaves open
//! for the handstand (§6; `spec/study.md`), as one run set.
//!
//! Every arm is the paper-literal handstand config (`reproductions/handstand/variants/
//! paper_literal.ron`: what the paper states, our readings where it is silent) with the
//! changes the arm names merged onto it ([`crate::ronmerge`]). Screening arms run on the
//! development seeds, judged arms on the held-out seeds; the claims come only from the
//! judged arms. Besides the arms: the best arm's success rate against the torque limit
//! (with the planner's witness at each limit), the 3-link reduced arm under the best arm's
//! learner (R4-3), and the planner's fewest moves at the handstand's limit.
//!
//! * [`config`] — the pre-registered configuration;
//! * [`plan`] — the run set;
//! * [`judge`] — the claims, from the written rows alone;
//! * [`write`](mod@write) — the files and figures.

pub mod config;
pub mod judge;
pub mod plan;
pub mod write;

pub use config::{arm_config, StudyConfig, DEFAULT_CONFIG, PAPER_LITERAL};
pub use plan::StudyPlan;

use std::path::Path;

use crate::claims::Claim;
use crate::reproductions::handstand::config::HandstandConfig;
use crate::runset::{Group, OnBase, Plan, Records, ReproError, Reproduction, RunOptions, Sink};

/// The paper-literal base of every arm, as this build has it.
pub fn paper_literal() -> Result<HandstandConfig, ReproError> {
    Ok(crate::config::parse("paper_literal.ron", PAPER_LITERAL)?)
}

/// The study: its config on the paper-literal handstand config every arm starts from.
pub struct StudyReproduction;

impl Reproduction for StudyReproduction {
    const NAME: &'static str = "study";
    const ABOUT: &'static str = "The pre-registered study of the paper's open choices (spec/study.md).";
    const DEFAULT_CONFIG: &'static str = DEFAULT_CONFIG;
    type Input = StudyConfig;
    type Config = OnBase<StudyConfig, HandstandConfig>;
    type Plan = StudyPlan;

    fn effective(cfg: StudyConfig, opts: &RunOptions) -> Result<Self::Config, ReproError> {
        opts.refuse_seeds("the study's", "dev_seeds, heldout_seeds")?;
        Ok(OnBase {
            config: cfg,
            base: paper_literal()?,
        })
    }

    fn plan(cfg: Self::Config) -> Result<StudyPlan, ReproError> {
        if cfg.base != paper_literal()? {
            return Err(ReproError::Other(
                "the recorded study ran on another paper-literal base than this build's".into(),
            ));
        }
        StudyPlan::new(cfg.config)
    }
}

impl Plan for StudyPlan {
    fn groups(&self) -> Vec<&dyn Group> {
        let mut v: Vec<&dyn Group> = self.runs.iter().map(|r| r as &dyn Group).collect();
        v.push(&self.curve_witness);
        v.extend(self.curve.iter().map(|r| r as &dyn Group));
        v.extend([&self.witness as &dyn Group, &self.bounds, &self.optimum, &self.reduced]);
        v
    }

    fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
        write::write(self, records, out)
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        self.rejudge_files(dir)
    }
}
