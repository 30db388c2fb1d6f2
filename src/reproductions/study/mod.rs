//! `qdsega reproduce study`: the pre-registered study of the choices the paper leaves open
//! for the handstand (§6; `spec/study.md`), as one run set.
//!
//! Every arm is the first-reading handstand config (`reproductions/handstand/variants/
//! first-reading.ron`: what the paper states, our readings where it is silent) with the
//! changes the arm names merged onto it ([`qdsega_runset::ronmerge`]). Screening arms run on the
//! development seeds, judged arms on the held-out seeds; the claims come only from the
//! judged arms. Besides the arms: the best arm's success rate against the torque limit
//! (with the planner's witness at each limit), the 3-link reduced arm under the best arm's
//! learner (R4-3), and the planner's fewest moves at the handstand's limit. Round 2
//! ([`round2`]) is a round of its own in the same run set.
//!
//! * [`bases`] — the handstand configs the arms start from;
//! * [`config`] — the pre-registered configuration;
//! * [`plan`] — the run set;
//! * [`rows`] — the rows of the records: what the judge and the writers read;
//! * [`judge`] — the claims, from the written rows alone;
//! * [`write`](mod@write) — the files and figures;
//! * [`round2`] — round 2's protocol, runs, rows, judge and files;
//! * [`error`] — why the study cannot be planned or judged.
//!
//! Data goes one way: records → rows → the judge and the writers, which never call each
//! other ([`Plan::write`] hands the judge's verdicts to the writers).

pub mod bases;
pub mod config;
pub mod error;
pub mod judge;
pub mod plan;
pub mod round2;
pub mod rows;
pub mod write;

pub use bases::{arm_config, first_reading, DEVELOPMENT_END, FIRST_READING, LITERAL};
pub use config::{StudyConfig, DEFAULT_CONFIG};
pub use plan::StudyPlan;

use std::path::Path;

use crate::runs::arm_config::HandstandConfig;
use error::StudyError;
use qdsega_runset::claims::Claim;
use qdsega_runset::{Group, OnBase, Plan, Records, ReproError, Reproduction, RunOptions, Sink};

/// The study: its config on the first-reading handstand config every arm starts from.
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
            base: first_reading()?,
        })
    }

    fn plan(cfg: Self::Config) -> Result<StudyPlan, ReproError> {
        if cfg.base != first_reading()? {
            return Err(ReproError::domain(StudyError::OtherBase));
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
        // Round 2's runs come last, so every other run keeps its index.
        v.extend(self.round2.iter().flat_map(|r2| r2.groups()));
        v
    }

    fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
        let rows = rows::StudyRows::of(self, records)?;
        let judged = judge::judge(self, &rows);
        write::write(self, &rows, &judged.arm_verdicts, out)?;
        let mut claims = judged.claims;
        if let Some(r2) = &self.round2 {
            let r2_rows = round2::rows::Round2Rows::of(r2, records)?;
            let r2_judged = round2::judge::judge(&r2.cfg, &r2_rows.runs);
            round2::write::write(&r2_rows, &r2_judged.summaries, out)?;
            claims.extend(r2_judged.claims);
        }
        out.claims(claims)
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        let mut claims = judge::rejudge(self, dir)?;
        if let Some(r2) = &self.round2 {
            claims.extend(round2::judge::rejudge(&r2.cfg, dir)?);
        }
        Ok(claims)
    }
}
