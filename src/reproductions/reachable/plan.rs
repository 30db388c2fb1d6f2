//! The reachable run set: per reduced arm its BFS (every configuration, every move, the LP
//! on each configuration) and QDSEGA's seeds on it; then the handstand config's figure run
//! cross-checked, the 10-link witness re-checked, the bounds on the critical limit and the
//! one-move stepping stones.

use super::config::ReachableConfig;
use crate::runs::arm::ArmRun;
use crate::runs::arm_config::HandstandConfig;
use crate::runs::crosscheck::{CrossCheckRun, OneMoveRun};
use crate::runs::reduced::{BfsRun, ReducedArmRun};
use crate::runs::witness::{CriticalLimitRun, WitnessRun};
use qdsega_robots::handstand::arm::{Arm, ArmParams};
use qdsega_robots::handstand::graph::reduced_limit;
use qdsega_runset::{Order, Runs};

/// The reachable reproduction as a run set.
pub struct ReachablePlan {
    /// The effective config.
    pub cfg: ReachableConfig,
    /// The handstand config whose 10-link arm, limit and figure run are checked.
    pub handstand: HandstandConfig,
    /// Each reduced arm's BFS, in config order.
    pub bfs: Runs<BfsRun>,
    /// QDSEGA's seeds on each reduced arm, in config order.
    pub reduced: Vec<Runs<ReducedArmRun>>,
    /// The handstand's figure run cross-checked (LP, SOCP bound).
    pub cross_check: Runs<CrossCheckRun>,
    /// The 10-link witness at the handstand's limit, re-checked.
    pub witness: Runs<WitnessRun>,
    /// The bounds on the critical limit.
    pub critical: Runs<CriticalLimitRun>,
    /// One-move stepping stones.
    pub one_move: Runs<OneMoveRun>,
}

impl ReachablePlan {
    /// The run set of `cfg`, checking `handstand`.
    pub fn new(cfg: ReachableConfig, handstand: HandstandConfig) -> Self {
        let h = cfg.max_step_deg;
        let mut order = Order::default();
        let mut bfs = Runs::new("reduced-arm BFS");
        let mut reduced = Vec::new();
        for r in &cfg.reduced {
            let arm = Arm::new(&ArmParams::with_links(r.n_links));
            let limit = r.limit.unwrap_or_else(|| reduced_limit(&arm));
            bfs.push(
                &mut order,
                BfsRun {
                    n_links: r.n_links,
                    limit,
                    max_step_deg: h,
                    full: true,
                },
            );
            let mut seeds = Runs::new(format!("QDSEGA on the {}-link arm", r.n_links));
            for seed in cfg.seeds.seeds() {
                seeds.push(
                    &mut order,
                    ReducedArmRun {
                        n_links: r.n_links,
                        limit,
                        max_step_deg: h,
                        task: cfg.task.clone(),
                        qdsega: cfg.qdsega.clone(),
                        seed,
                    },
                );
            }
            reduced.push(seeds);
        }
        let arm = handstand.arm.clone();
        let limit = Arm::new(&arm).torque_limit(&handstand.reference);
        let mut cross_check = Runs::new("10-link cross-check");
        cross_check.push(
            &mut order,
            CrossCheckRun {
                run: ArmRun {
                    setup: handstand.setup(),
                    reference: handstand.reference.clone(),
                    seed: handstand.seed,
                    checkpointed: false,
                },
                max_step_deg: h,
                move_sample: cfg.move_sample,
                directions: cfg.directions,
                tip_samples: cfg.tip_samples,
                sample_seed: cfg.sample_seed,
            },
        );
        let mut witness = Runs::new("10-link witness");
        witness.push(
            &mut order,
            WitnessRun {
                arm: arm.clone(),
                limit,
                max_step_deg: h,
                params: cfg.witness.clone(),
                lower_bound_tolerance: cfg.lower_bound_tolerance,
                recheck: true,
            },
        );
        let mut critical = Runs::new("critical limit");
        critical.push(
            &mut order,
            CriticalLimitRun {
                arm: arm.clone(),
                limit,
                max_step_deg: h,
                lower_bound_tolerance: cfg.lower_bound_tolerance,
                bisect: cfg.bisect.clone(),
            },
        );
        let mut one_move = Runs::new("one-move stepping stones");
        one_move.push(
            &mut order,
            OneMoveRun {
                arm,
                limit,
                max_step_deg: h,
                task: handstand.task.clone(),
                gamma: handstand.qdsega.learning.gamma,
                samples: cfg.one_move_samples,
                sample_seed: cfg.sample_seed,
            },
        );
        Self {
            cfg,
            handstand,
            bfs,
            reduced,
            cross_check,
            witness,
            critical,
            one_move,
        }
    }
}
