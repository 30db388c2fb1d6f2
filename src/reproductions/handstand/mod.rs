//! `qdsega reproduce handstand`: the paper's §6 (Figs. 6–7), on one figure seed, on many
//! seeds, and over a sweep of the torque limit, as one run set.
//!
//! * [`config`] — the configuration (the handstand config every reproduction on the arm
//!   shares);
//! * [`plan`] — the run set: the figure seed, the seeds of the rates, then per sweep limit
//!   a feasibility witness and the sweep's seeds;
//! * [`rows`] — the rows of the records: what the judge and the writers read;
//! * [`judge`] — the claims H1–H6 and their rates, from `runs.csv`'s rows alone;
//! * [`write`](mod@write) — the files and figures;
//! * [`error`] — why the rows cannot be judged.
//!
//! Data goes one way: records → [`rows::HandstandRows`] → the judge and the writers, which
//! never call each other ([`Plan::write`] hands the judge's verdicts to the writers).

pub mod config;
pub mod error;
pub mod judge;
pub mod plan;
pub mod rows;
pub mod write;

pub use config::{HandstandConfig, DEFAULT_CONFIG};
pub use plan::HandstandPlan;

use std::path::Path;

use qdsega_runset::claims::Claim;
use qdsega_runset::{Group, Plan, Records, ReproError, Reproduction, RunOptions, Sink};

/// The handstand reproduction.
pub struct HandstandReproduction;

impl Reproduction for HandstandReproduction {
    const NAME: &'static str = "handstand";
    const ABOUT: &'static str = "§6, Figs. 6–7: the 10-link handstand.";
    const DEFAULT_CONFIG: &'static str = DEFAULT_CONFIG;
    type Input = HandstandConfig;
    type Config = HandstandConfig;
    type Plan = HandstandPlan;

    fn effective(mut cfg: HandstandConfig, opts: &RunOptions) -> Result<HandstandConfig, ReproError> {
        opts.apply_seeds(&mut cfg.seed, &mut cfg.seeds);
        Ok(cfg)
    }

    fn plan(cfg: HandstandConfig) -> Result<HandstandPlan, ReproError> {
        Ok(HandstandPlan::new(cfg))
    }
}

impl Plan for HandstandPlan {
    fn groups(&self) -> Vec<&dyn Group> {
        let mut v: Vec<&dyn Group> = vec![&self.figure, &self.seeds, &self.witnesses];
        v.extend(self.sweep.iter().map(|r| r as &dyn Group));
        v
    }

    fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
        let rows = rows::HandstandRows::of(self, records)?;
        let judged = judge::judge(&self.cfg.claims, &rows.runs)?;
        write::write(self, &rows, &judged.seed_verdicts, out)?;
        let mut claims = judged.claims;
        if let Some(f) = &self.cfg.f7 {
            claims.push(judge::f7_claim(f, &rows.f7));
        }
        out.claims(claims)
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        judge::rejudge(&self.cfg.claims, self.cfg.f7.as_ref(), dir)
    }
}
