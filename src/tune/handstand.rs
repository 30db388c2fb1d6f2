//! `qdsega tune handstand`: the handstand arm (§6) as a family (spec/tune.md). A trial's
//! config is a [`HandstandConfig`] on the shipped one (`reproductions/handstand/config.ron`,
//! the study's chosen arm); one run is an [`ArmRun`] of its arm, task and upper agent under
//! its reference pose's torque limit, not checkpointed.
//!
//! Its objectives are the study's, registered in spec/study.md before any of their trials:
//! **F7**, Fig. 7's whole shape in one run ([`f7`], *Round 3*), and **F7g**, the same with
//! the number of its items passed as the measure ([`f7g`], *Round 3b*).

use std::ops::Range;

use super::{Family, Objective, RunVerdict};
use crate::reproductions::handstand::{HandstandConfig, DEFAULT_CONFIG};
use crate::reproductions::study::DEVELOPMENT_END;
use crate::runs::arm::{ArmRecord, ArmRun};
pub use crate::runs::f7::{f7_items, F7_CLAIMS};
use qdsega_runset::Shared;

/// F7g of one run (spec/study.md, *Round 3b*): F7's claims, the measure the number of F7's
/// six items the run passes.
pub fn f7g(run: &ArmRun, record: &ArmRecord) -> RunVerdict {
    let row = crate::runs::f7::F7Row::of(run.seed, record);
    let passes = row.passes();
    RunVerdict {
        measure: passes[1..].iter().filter(|&&x| x).count() as f64,
        passes: passes.to_vec(),
    }
}

/// F7 of one run: all six items; the measure is minus the run's learning steps (fewer
/// break ties).
pub fn f7(run: &ArmRun, record: &ArmRecord) -> RunVerdict {
    let row = crate::runs::f7::F7Row::of(run.seed, record);
    RunVerdict {
        passes: row.passes().to_vec(),
        measure: -(row.learning_steps as f64),
    }
}

/// The handstand family (module docs).
pub struct HandstandFamily;

impl Family for HandstandFamily {
    const NAME: &'static str = "handstand";
    const ABOUT: &'static str =
        "The handstand arm on the shipped config; objective F7 (Fig. 7's whole shape in one run, spec/study.md Round 3).";
    const BASE: &'static str = DEFAULT_CONFIG;
    const DEV_SEEDS: Range<u64> = 100..DEVELOPMENT_END;
    type Config = HandstandConfig;
    type Run = ArmRun;
    const OBJECTIVES: &'static [Objective<ArmRun>] = &[
        Objective {
            name: "F7",
            claims: F7_CLAIMS,
            judge: f7,
        },
        Objective {
            name: "F7g",
            claims: F7_CLAIMS,
            judge: f7g,
        },
    ];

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
    use qdsega::engine::Behaviour;

    /// A run whose generations have these (table size, gain, goal episodes).
    fn run_of(gens: &[(usize, f64, u64)], reached: bool) -> ArmRecord {
        let records = gens
            .iter()
            .enumerate()
            .map(|(i, &(q_size, gain, goal_episodes))| {
                crate::runs::arm::test_generation(i + 1, gain, q_size, goal_episodes)
            })
            .collect();
        ArmRecord {
            records,
            behaviour: Behaviour {
                states: vec![vec![0], vec![1]],
                rewards: vec![1.0],
                reached_goal: reached,
                penalised: None,
            },
            moves_realisable: true,
        }
    }

    #[test]
    fn f7_is_figure_7s_whole_shape_in_one_run() {
        // TUNE.R11: F7 passes when all six registered items hold: gain 0 and no goal in
        // generation 1; generation 2's table ≥ 1.2 × generation 1's; the first goal episode
        // in generation 2; from generation 3 the last table ≤ 0.7 × the largest and the mean
        // gain ≥ 0.5 × the largest gain; the largest table from generation 2 in
        // [8 000, 12 000]; the final greedy behaviour realised. Each item fails alone. F7g
        // (TUNE.R14) has the same claims and counts the items passed as its measure.
        let shape = [
            (6000, 0.0, 0),
            (9000, 0.2, 5),
            (9500, 0.3, 9),
            (8000, 0.3, 9),
            (5000, 0.25, 8),
        ];
        let ok = run_of(&shape, true);
        assert_eq!(f7_items(&ok), [true; 6]);
        let v = f7(&dummy_run(), &ok);
        assert_eq!(v.passes, vec![true; 7]);
        assert_eq!(v.measure, -500.0);
        // F7g: the same claims; the measure counts the items passed.
        assert_eq!(
            f7g(&dummy_run(), &ok),
            RunVerdict {
                passes: vec![true; 7],
                measure: 6.0
            }
        );
        let mut g = shape;
        g[1].0 = 7000;
        let two_short = run_of(&g, false);
        let v = f7g(&dummy_run(), &two_short);
        assert_eq!((v.passes[0], v.measure), (false, 4.0));
        let broken = |i: usize, gens: &[(usize, f64, u64)], reached: bool| {
            let items = f7_items(&run_of(gens, reached));
            assert!(!items[i], "item {} should fail: {items:?}", i + 1);
            assert_eq!(
                items.iter().filter(|&&x| !x).count(),
                1,
                "only item {}: {items:?}",
                i + 1
            );
        };
        let mut g = shape;
        g[0].1 = 0.01;
        broken(0, &g, true);
        let mut g = shape;
        g[1].0 = 7000; // 7000 < 1.2 × 6000
        broken(1, &g, true);
        let mut g = shape;
        g[1].2 = 0;
        g[1].1 = 0.0; // first goal in generation 3
        broken(2, &g, true);
        let mut g = shape;
        g[4].0 = 7000; // 7000 > 0.7 × 9500
        broken(3, &g, true);
        let mut g = shape;
        for x in &mut g[1..] {
            x.0 = (x.0 as f64 * 1.3) as usize; // peak 12 350
        }
        g[0].0 = 6000;
        broken(4, &g, true);
        broken(5, &shape, false);
        // A uniform first population's largest table in generation 1 does not count.
        let mut g = shape;
        g[0].0 = 10_100;
        g[1].0 = 3000;
        g[2].0 = 4000;
        g[3].0 = 3500;
        g[4].0 = 2000;
        let items = f7_items(&run_of(&g, true));
        assert!(!items[1] && !items[4], "{items:?}");
    }

    fn dummy_run() -> ArmRun {
        let cfg: HandstandConfig = qdsega_runset::config::parse("shipped", DEFAULT_CONFIG).unwrap();
        HandstandFamily::run(&Shared::new(cfg), 100)
    }
    use crate::tune::space::{Kind, Parameter, SearchSpace};
    use qdsega_runset::config::SeedRange;
    use qdsega_runset::ronmerge;

    #[test]
    fn a_trial_is_the_shipped_config_with_its_values_run_as_an_arm_run() {
        // TUNE.R10: the base is the shipped handstand config; a trial's value changes its
        // field alone; one run is an ArmRun of that config's setup and reference on the
        // seed, not checkpointed; the development seeds end where the study's held-out
        // seeds begin; its one objective is F7. Nothing is run.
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
        let names: Vec<&str> = HandstandFamily::OBJECTIVES.iter().map(|o| o.name).collect();
        assert_eq!(names, ["F7", "F7g"]);
        assert!(HandstandFamily::OBJECTIVES.iter().all(|o| o.claims == F7_CLAIMS));
    }
}
