//! The study's round-2 runs: every screening arm on the round's development seeds, then —
//! once an arm is chosen — the chosen arm, `literal` and `first-reading` on its fresh
//! held-out seeds. They follow every other run of the study in the run set.

use super::config::{R2Stage, StudyRound2Config};
use crate::runs::arm::ArmRun;
use crate::runs::arm_config::HandstandConfig;
use qdsega_runset::{Group, Order, ReproError, Runs};

/// Round 2 as lists of runs of the study's run set.
#[derive(Debug)]
pub struct StudyRound2Plan {
    /// The round's protocol.
    pub cfg: StudyRound2Config,
    /// Its arms (name, stage, config), in run order.
    pub arms: Vec<(String, R2Stage, HandstandConfig)>,
    /// The runs, one list per entry of `arms`.
    pub runs: Vec<Runs<ArmRun>>,
}

impl StudyRound2Plan {
    /// The runs of `cfg`, numbered on from `order`.
    pub fn new(cfg: StudyRound2Config, order: &mut Order) -> Result<Self, ReproError> {
        let arms = cfg.arms_to_run()?;
        let mut runs = Vec::new();
        for (name, stage, a) in &arms {
            let setup = a.setup();
            let mut list = Runs::new(format!("round 2 {name} ({stage:?})"));
            for seed in cfg.seeds(*stage).seeds() {
                list.push(
                    order,
                    ArmRun {
                        setup: setup.clone(),
                        reference: a.reference.clone(),
                        seed,
                        checkpointed: false,
                    },
                );
            }
            runs.push(list);
        }
        Ok(Self { cfg, arms, runs })
    }

    /// Every list of runs, in run order.
    pub fn groups(&self) -> impl Iterator<Item = &dyn Group> {
        self.runs.iter().map(|r| r as &dyn Group)
    }
}
