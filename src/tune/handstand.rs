//! `qdsega tune handstand`: the handstand arm (§6) as a family (spec/tune.md). A trial's
//! config is a [`HandstandConfig`] on the shipped one (`reproductions/handstand/config.ron`,
//! the study's chosen arm); one run is an [`ArmRun`] of its arm, task and upper agent under
//! its reference pose's torque limit, not checkpointed.
//!
//! Its objectives are a study's: they are registered in spec/study.md before any trial is
//! run, and the family has none until then, so every space of it is refused.

use std::ops::Range;

use super::{Family, Objective};
use crate::reproductions::handstand::{HandstandConfig, DEFAULT_CONFIG};
use crate::reproductions::study::config::DEVELOPMENT_END;
use crate::runs::arm::ArmRun;
use qdsega_runset::Shared;

/// The handstand family (module docs).
pub struct Handstand;

impl Family for Handstand {
    const NAME: &'static str = "handstand";
    const ABOUT: &'static str =
        "The handstand arm on the shipped config; its objectives are registered by a study (none yet).";
    const BASE: &'static str = DEFAULT_CONFIG;
    const DEV_SEEDS: Range<u64> = 100..DEVELOPMENT_END;
    type Config = HandstandConfig;
    type Run = ArmRun;
    const OBJECTIVES: &'static [Objective<ArmRun>] = &[];

    fn run(config: &Shared<HandstandConfig>, seed: u64) -> ArmRun {
        ArmRun {
            setup: config.setup(),
            reference: config.reference.clone(),
            seed,
            checkpointed: false,
        }
    }
}
