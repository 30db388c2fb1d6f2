//! The handstand's run set: the figure seed (checkpointed after every generation), the
//! seeds of the rates, then per sweep limit its feasibility witness and its seeds; and what
//! the config itself says of each sweep limit.

use super::config::{reference_label, HandstandConfig};
use crate::runs::arm::ArmRun;
use crate::runs::witness::WitnessRun;
use qdsega_robots::handstand::arm::{Arm, MoveCheck, ReferencePose};
use qdsega_robots::handstand::work;
use qdsega_runset::{Order, Runs};

/// A sweep limit as the config gives it: statics of the arm alone (one move check, no
/// search), known before any run.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepLimit {
    /// The reference pose's label.
    pub reference: String,
    /// Its torque limit, m g l.
    pub limit: f64,
    /// The straight swing-up (hanging → handstand in one move) is realised under it.
    pub straight_swing_possible: bool,
}

/// The handstand reproduction as a run set.
pub struct HandstandPlan {
    /// The effective config.
    pub cfg: HandstandConfig,
    /// The figure run (Figs. 6–7).
    pub figure: Runs<ArmRun>,
    /// The seeds of the rates.
    pub seeds: Runs<ArmRun>,
    /// The witness at each sweep limit, in sweep order.
    pub witnesses: Runs<WitnessRun>,
    /// The seeds at each sweep limit, in sweep order.
    pub sweep: Vec<Runs<ArmRun>>,
    /// Each sweep limit, in sweep order.
    pub limits: Vec<SweepLimit>,
}

impl HandstandPlan {
    /// The run set of `cfg`.
    pub fn new(cfg: HandstandConfig) -> Self {
        let setup = cfg.setup();
        let arm = |reference: &ReferencePose, seed: u64, checkpointed: bool| ArmRun {
            setup: setup.clone(),
            reference: reference.clone(),
            seed,
            checkpointed,
        };
        let mut order = Order::default();
        let mut figure = Runs::new("figure");
        figure.push(&mut order, arm(&cfg.reference, cfg.seed, true));
        let mut seeds = Runs::new("seeds of the rates");
        let all = cfg.seeds.seeds();
        for &seed in &all {
            seeds.push(&mut order, arm(&cfg.reference, seed, false));
        }
        let mut witnesses = Runs::new("sweep witnesses");
        let mut sweep = Vec::new();
        let mut limits = Vec::new();
        let statics = Arm::new(&cfg.arm);
        for (k, reference) in cfg.sweep.references.iter().enumerate() {
            let limit = statics.torque_limit(reference);
            let (hanging, handstand) = (statics.hanging(), statics.handstand());
            limits.push(SweepLimit {
                reference: reference_label(reference),
                limit,
                straight_swing_possible: work::check_move(&statics, &hanging, &handstand, limit, cfg.max_step_deg)
                    == MoveCheck::Realised,
            });
            witnesses.push(
                &mut order,
                WitnessRun {
                    arm: cfg.arm.clone(),
                    limit,
                    max_step_deg: cfg.max_step_deg,
                    params: cfg.witness.clone(),
                    lower_bound_tolerance: 1e-3,
                    recheck: false,
                },
            );
            let mut runs = Runs::new(format!("sweep {k} ({})", reference_label(reference)));
            for &seed in all.iter().take(cfg.sweep.seeds) {
                runs.push(&mut order, arm(reference, seed, false));
            }
            sweep.push(runs);
        }
        Self {
            cfg,
            figure,
            seeds,
            witnesses,
            sweep,
            limits,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use qdsega_runset::Group;

    #[test]
    fn the_plan_lists_figure_seeds_witnesses_and_sweep() {
        // HS.R12: run-set order: figure, the seeds of the rates, then per sweep limit its
        // witness and its seeds; every run of a list is of its kind, with its own seed and
        // limit; each sweep limit's label, limit and straight swing-up come with the plan.
        let cfg: HandstandConfig = qdsega_runset::config::parse(
            "t",
            "(seeds: (first: 5, count: 2), sweep: (references: [FirstKHorizontal(k: 2)], seeds: 1))",
        )
        .unwrap();
        let plan = HandstandPlan::new(cfg);
        assert_eq!(
            qdsega_runset::labels(&plan).unwrap(),
            [
                "figure, seed 1000",
                "seeds of the rates, seed 5",
                "seeds of the rates, seed 6",
                "sweep witnesses, witness of the 10-link arm at 18 m g l",
                "sweep 0 (first 2 horizontal), seed 5",
            ]
        );
        let indices = |g: &dyn Group| g.indices();
        assert_eq!(
            (indices(&plan.figure), indices(&plan.seeds), indices(&plan.witnesses)),
            (vec![0], vec![1, 2], vec![3])
        );
        assert_eq!(indices(&plan.sweep[0]), vec![4]);
        assert!(plan.figure.get(0).unwrap().checkpointed && !plan.seeds.get(0).unwrap().checkpointed);
        let sweep = plan.sweep[0].get(0).unwrap();
        assert_eq!((sweep.seed, sweep.limit()), (5, 18.0));
        assert_eq!(plan.witnesses.get(0).unwrap().limit, 18.0);
        let at = &plan.limits[0];
        assert_eq!((at.reference.as_str(), at.limit), ("first 2 horizontal", 18.0));
        assert!(!at.straight_swing_possible, "the straight swing-up needs 50 m g l");
    }
}
