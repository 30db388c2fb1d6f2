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
use crate::reproductions::study::DEVELOPMENT_END;
use crate::runs::arm::ArmRun;
use qdsega_runset::Shared;

/// The handstand family (module docs).
pub struct HandstandFamily;

impl Family for HandstandFamily {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tune::space::{Kind, Parameter, SearchSpace};
    use qdsega_runset::config::SeedRange;
    use qdsega_runset::ronmerge;

    #[test]
    fn a_trial_is_the_shipped_config_with_its_values_run_as_an_arm_run() {
        // TUNE.R10: the base is the shipped handstand config; a trial's value changes its
        // field alone; one run is an ArmRun of that config's setup and reference on the
        // seed, not checkpointed; the development seeds end where the study's held-out
        // seeds begin; no objective is registered. Nothing is run.
        let space = SearchSpace {
            objective: "none".into(),
            base: "()".into(),
            seed: 1,
            trials: 1,
            batch: 1,
            random_trials: 1,
            rungs: vec![1],
            keep: (1, 2),
            seeds: SeedRange { first: 100, count: 1 },
            parameters: vec![Parameter {
                name: "qdsega.ga.population".into(),
                kind: Kind::Int { low: 20, high: 200 },
                why: "a test".into(),
            }],
        };
        let base = space.base_text::<HandstandFamily>("base").unwrap();
        let shipped: HandstandConfig = qdsega_runset::config::parse("shipped", DEFAULT_CONFIG).unwrap();
        assert_eq!(base, qdsega_runset::config::config_text(&shipped));
        assert_eq!(
            ronmerge::field(&base, "qdsega.ga.population").unwrap().as_deref(),
            Some("100")
        );
        let cfg = space
            .trial_config::<HandstandFamily>(&base, &["40".into()], "trial 0")
            .unwrap();
        let mut expected = shipped.clone();
        expected.qdsega.ga.population = 40;
        assert_eq!(cfg, expected);
        let run = HandstandFamily::run(&Shared::new(cfg.clone()), 123);
        assert_eq!(*run.setup, *cfg.setup());
        assert_eq!((run.reference, run.seed, run.checkpointed), (cfg.reference, 123, false));
        assert_eq!(HandstandFamily::DEV_SEEDS, 100..1000);
        assert!(HandstandFamily::OBJECTIVES.is_empty());
    }
}
