//! The study's run set: every arm on its stage's seeds (screening arms on the development
//! seeds, judged arms on the held-out seeds), the curve arm at every limit of the curve with
//! the planner's witness there, the planner's fewest moves and the bounds on the critical
//! limit at the paper-literal limit, and the reduced arm (its BFS optimum, then the
//! reduced study's learner on it); round 2's runs after all of them.

use super::bases::arm_config;
use super::config::StudyConfig;
use super::round2::StudyRound2Plan;
use crate::runs::arm::{ArmRun, ArmSetup};
use crate::runs::arm_config::HandstandConfig;
use crate::runs::reduced::{BfsRun, ReducedArmRun};
use crate::runs::witness::{CriticalLimitRun, WitnessRun};
use qdsega_robots::handstand::arm::{Arm, ArmParams, ReferencePose};
use qdsega_robots::handstand::critical::Bisect;
use qdsega_robots::handstand::graph::reduced_limit;
use qdsega_runset::{Order, ReproError, Runs, Shared};

/// The study as a run set.
pub struct StudyPlan {
    /// The effective config.
    pub cfg: StudyConfig,
    /// Each arm's handstand config, in arm order.
    pub arms: Vec<HandstandConfig>,
    /// Each arm's runs, in arm order.
    pub runs: Vec<Runs<ArmRun>>,
    /// The planner's witness at each limit of the curve.
    pub curve_witness: Runs<WitnessRun>,
    /// The curve arm's runs at each limit of the curve.
    pub curve: Vec<Runs<ArmRun>>,
    /// The planner's fewest moves at the paper-literal limit.
    pub witness: Runs<WitnessRun>,
    /// Bounds on the critical limit (for the curve's figure).
    pub bounds: Runs<CriticalLimitRun>,
    /// The reduced arm's BFS optimum.
    pub optimum: Runs<BfsRun>,
    /// The reduced arm under the reduced study's learner.
    pub reduced: Runs<ReducedArmRun>,
    /// The first-reading arm's torque limit, m g l (the witness's).
    pub literal_limit: f64,
    /// The reduced arm's torque limit, m g l.
    pub reduced_limit: f64,
    /// Round 2's runs (with a `round2` block).
    pub round2: Option<StudyRound2Plan>,
}

impl StudyPlan {
    /// The plan of a config (loads every arm's config).
    pub fn new(cfg: StudyConfig) -> Result<Self, ReproError> {
        let arms: Vec<HandstandConfig> = cfg
            .arms
            .iter()
            .map(|a| arm_config(&a.changes))
            .collect::<Result<_, _>>()?;
        let index = |name: &str| cfg.arms.iter().position(|a| a.name == name).unwrap_or(0);
        let mut order = Order::default();
        let setups: Vec<Shared<ArmSetup>> = arms.iter().map(HandstandConfig::setup).collect();
        let run = |a: usize, reference: ReferencePose, seed: u64| ArmRun {
            setup: setups[a].clone(),
            reference,
            seed,
            checkpointed: false,
        };
        let mut runs = Vec::new();
        for (k, (arm, a)) in cfg.arms.iter().zip(&arms).enumerate() {
            let seeds = arm.seeds(&cfg).seeds();
            let mut list = Runs::new(format!("arm {}", arm.name));
            for seed in seeds {
                list.push(&mut order, run(k, a.reference.clone(), seed));
            }
            runs.push(list);
        }
        let curve_index = index(&cfg.curve.arm);
        let curve_arm = &arms[curve_index];
        let mut curve_witness = Runs::new("curve witnesses");
        let mut curve = Vec::new();
        for &limit in &cfg.curve.limits {
            curve_witness.push(
                &mut order,
                WitnessRun {
                    arm: curve_arm.arm.clone(),
                    limit,
                    max_step_deg: curve_arm.max_step_deg,
                    params: cfg.witness.clone(),
                    lower_bound_tolerance: 1e-3,
                    recheck: false,
                },
            );
            let mut list = Runs::new(format!("curve at {limit}"));
            for seed in cfg.curve.seeds.seeds() {
                list.push(&mut order, run(curve_index, ReferencePose::Limit(limit), seed));
            }
            curve.push(list);
        }
        let literal = &arms[index(&cfg.literal)];
        let literal_limit = Arm::new(&literal.arm).torque_limit(&literal.reference);
        let mut witness = Runs::new("witness at the handstand's limit");
        witness.push(
            &mut order,
            WitnessRun {
                arm: literal.arm.clone(),
                limit: literal_limit,
                max_step_deg: literal.max_step_deg,
                params: cfg.witness.clone(),
                lower_bound_tolerance: 1e-3,
                recheck: false,
            },
        );
        let mut bounds = Runs::new("critical limit");
        bounds.push(
            &mut order,
            CriticalLimitRun {
                arm: literal.arm.clone(),
                limit: literal_limit,
                max_step_deg: literal.max_step_deg,
                lower_bound_tolerance: 1e-3,
                bisect: Bisect::default(),
            },
        );
        let r = &cfg.reduced;
        let learner = &arms[index(&r.arm)];
        let limit = r
            .limit
            .unwrap_or_else(|| reduced_limit(&Arm::new(&ArmParams::with_links(r.n_links))));
        let mut optimum = Runs::new("reduced arm");
        optimum.push(
            &mut order,
            BfsRun {
                n_links: r.n_links,
                limit,
                max_step_deg: learner.max_step_deg,
                full: false,
            },
        );
        let mut reduced = Runs::new("reduced arm");
        for seed in r.seeds.seeds() {
            reduced.push(
                &mut order,
                ReducedArmRun {
                    n_links: r.n_links,
                    limit,
                    max_step_deg: learner.max_step_deg,
                    task: learner.task.clone(),
                    qdsega: learner.qdsega.clone(),
                    seed,
                },
            );
        }
        let round2 = match &cfg.round2 {
            Some(r2) => Some(StudyRound2Plan::new(r2.clone(), &mut order)?),
            None => None,
        };
        Ok(Self {
            cfg,
            arms,
            runs,
            curve_witness,
            curve,
            witness,
            bounds,
            optimum,
            reduced,
            literal_limit,
            reduced_limit: limit,
            round2,
        })
    }

    /// The index of the arm called `name` (the first arm if none is: the config's validation
    /// refuses that).
    pub fn arm_index(&self, name: &str) -> usize {
        self.cfg.arms.iter().position(|a| a.name == name).unwrap_or(0)
    }
}
