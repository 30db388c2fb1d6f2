//! The body-image run set: per arm, its witness (the planner's, above the proven lower
//! bound, with the straight swing-up's check and the shared reward's returns along it) and,
//! on small arms, its BFS fewest moves; then per task, per arm, per learner, per seed, one
//! learning run; then round 2's runs, with a `round2` section. Every run is seeded from its
//! own spec.

use super::config::BodyImageConfig;
use super::error::BodyImageError;
use super::round2::BodyImageRound2Plan;
use super::round3::BodyImageRound3Plan;
use crate::runs::arm_config::{shipped_handstand, HandstandConfig};
use crate::runs::learner::{LearnerRun, LearnerSetup};
use crate::runs::reduced::BfsRun;
use crate::runs::shaped_witness::ShapedWitnessRun;
use crate::runs::witness::WitnessRun;
use qdsega::engine::Exploration;
use qdsega_robots::bodyimage::confounds::ArmVariant;
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_robots::bodyimage::limit;
use qdsega_robots::handstand::arm::Arm;
use qdsega_robots::handstand::body::{Handstand, TaskParams};
use qdsega_runset::{Order, ReproError, Runs, Shared};

/// The run set of a config, with the shipped handstand config it borrows from.
pub struct BodyImagePlan {
    /// The effective config.
    pub cfg: BodyImageConfig,
    /// The shipped handstand config (QDSEGA's parameters, the reward, the path resolution).
    pub hs: HandstandConfig,
    /// Each arm's witness and the returns along it, in `links` order.
    pub witness: Runs<ShapedWitnessRun>,
    /// The BFS of each arm of at most `bfs_max_links` links, in `links` order.
    pub bfs: Runs<BfsRun>,
    /// The learning runs: per task, arm, learner and seed.
    pub runs: Runs<LearnerRun>,
    /// Round 2's runs (with a `round2` section).
    pub round2: Option<BodyImageRound2Plan>,
    /// Round 3's runs (with a `round3` section: then the only runs).
    pub round3: Option<BodyImageRound3Plan>,
}

impl BodyImagePlan {
    /// The plan of `cfg` on this build's shipped handstand config.
    pub fn new(cfg: BodyImageConfig) -> Result<Self, ReproError> {
        Self::with_base(cfg, shipped_handstand()?)
    }

    /// The plan of `cfg` on the handstand config `hs`.
    pub fn with_base(cfg: BodyImageConfig, hs: HandstandConfig) -> Result<Self, ReproError> {
        if !matches!(hs.qdsega.learning.exploration, Exploration::EpsilonGreedy { .. }) {
            return Err(ReproError::domain(BodyImageError::NotEpsilonGreedy));
        }
        let mut order = Order::default();
        if let Some(r3) = cfg.round3.clone() {
            let round3 = BodyImageRound3Plan::new(r3, &mut order)?;
            return Ok(Self {
                cfg,
                hs,
                witness: Runs::new("witness"),
                bfs: Runs::new("BFS"),
                runs: Runs::new("learning"),
                round2: None,
                round3: Some(round3),
            });
        }
        let mut witness = Runs::new("witness");
        let mut bfs = Runs::new("BFS");
        let task = cfg.task_index(&cfg.claims.handstand_task).unwrap_or(0);
        let lp = &hs.qdsega.learning;
        for &n in &cfg.links {
            let arm = limit::arm(n);
            let lim = limit::limit(&arm, cfg.limit_share);
            witness.push(
                &mut order,
                ShapedWitnessRun {
                    witness: WitnessRun {
                        arm: arm.params().clone(),
                        limit: lim,
                        max_step_deg: hs.max_step_deg,
                        params: cfg.witness.clone(),
                        lower_bound_tolerance: 1e-3,
                        recheck: false,
                    },
                    task: task_params(&cfg, &hs, task),
                    gamma: lp.gamma,
                    penalty: lp.penalty,
                },
            );
            if n <= cfg.bfs_max_links {
                bfs.push(
                    &mut order,
                    BfsRun {
                        n_links: n,
                        limit: lim,
                        max_step_deg: hs.max_step_deg,
                        full: false,
                    },
                );
            }
        }
        let mut plan = Self {
            cfg,
            hs,
            witness,
            bfs,
            runs: Runs::new("learning"),
            round2: None,
            round3: None,
        };
        let setup = plan.learner_setup();
        let seeds = plan.cfg.seeds();
        for task in 0..plan.cfg.tasks.len() {
            for &n in &plan.cfg.links {
                for &learner in &plan.cfg.learners {
                    for &seed in &seeds {
                        let run = plan.learner_run_on(&setup, task, n, learner, seed);
                        plan.runs.push(&mut order, run);
                    }
                }
            }
        }
        if let Some(r2) = plan.cfg.round2.clone() {
            let make = |task, n, learner, seed| plan.learner_run_on(&setup, task, n, learner, seed);
            let round2 = BodyImageRound2Plan::new(r2, plan.cfg.tasks.len(), &plan.cfg.links, &seeds, make, &mut order);
            plan.round2 = Some(round2);
        }
        Ok(plan)
    }

    /// The task `task` of the config: the handstand's reward with the task's goal height.
    pub fn task_params(&self, task: usize) -> TaskParams {
        task_params(&self.cfg, &self.hs, task)
    }

    /// The task `task` of the config on `arm`.
    pub fn task(&self, task: usize, arm: &Arm) -> Handstand {
        Handstand::new(arm.clone(), self.task_params(task), self.hs.qdsega.learning.gamma)
    }

    /// What every learning run of the config shares.
    fn learner_setup(&self) -> Shared<LearnerSetup> {
        let c = &self.cfg;
        Shared::new(LearnerSetup {
            limit_share: c.limit_share,
            max_step_deg: self.hs.max_step_deg,
            budget: c.budget,
            eval_every: c.eval_every,
            qdsega: self.hs.qdsega.clone(),
        })
    }

    /// The learning run of `learner` with `seed` on task `task` and `n` links.
    pub fn learner_run(&self, task: usize, n: usize, learner: LearnerKind, seed: u64) -> LearnerRun {
        self.learner_run_on(&self.learner_setup(), task, n, learner, seed)
    }

    fn learner_run_on(
        &self,
        setup: &Shared<LearnerSetup>,
        task: usize,
        n: usize,
        learner: LearnerKind,
        seed: u64,
    ) -> LearnerRun {
        let c = &self.cfg;
        let episode_steps = match learner {
            LearnerKind::BodyImage => c.body_image.episode_steps,
            LearnerKind::RawJoints => c.raw_joints.episode_steps,
            LearnerKind::Random => c.random.episode_steps,
            LearnerKind::Qdsega => 0,
        };
        LearnerRun {
            setup: setup.clone(),
            task: c.tasks[task].name.clone(),
            goal: self.task_params(task),
            n_links: n,
            learner,
            seed,
            episode_steps,
            variant: ArmVariant::Shipped,
        }
    }
}

/// Task `task` of `cfg`: the reward of `hs` with the task's goal height.
fn task_params(cfg: &BodyImageConfig, hs: &HandstandConfig, task: usize) -> TaskParams {
    TaskParams {
        goal_height: cfg.tasks[task].goal_height,
        goal_reward: hs.task.goal_reward,
        shaping: hs.task.shaping,
    }
}
