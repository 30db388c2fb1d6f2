//! The runs of the body-image measurement's round 3, in run-set order: the baseline grid's
//! gaits at each N (v*(N)); the chance reference on the development seeds (its speed-share
//! rate); the snake learners, then the policy learners, per arm, N and held-out seed; then
//! the ×10 arm.

use super::super::snake::{best_gait_grid, shipped_snake};
use super::config::BodyImageRound3Config;
use crate::runs::policy_learner::PolicyLearnerRun;
use crate::runs::snake::gait::GaitRun;
use crate::runs::snake_learner::{SnakeLearnerRun, SnakeLearnerSetup};
use qdsega_runset::{Group, Order, ReproError, Runs, Shared};

/// Round 3 as lists of runs.
#[derive(Debug)]
pub struct BodyImageRound3Plan {
    /// The round's protocol.
    pub cfg: BodyImageRound3Config,
    /// Per N (in `snake_links` order): the baseline grid's gaits.
    pub gaits: Vec<(usize, Runs<GaitRun>)>,
    /// The chance reference on the development seeds, per N and seed.
    pub chance: Runs<SnakeLearnerRun>,
    /// The snake learners on the held-out seeds, per arm, N and seed.
    pub snake: Runs<SnakeLearnerRun>,
    /// The policy learners on the held-out seeds, per arm, N and seed; then the ×10 arm's.
    pub policy: Runs<PolicyLearnerRun>,
}

impl BodyImageRound3Plan {
    /// The runs of `cfg`, numbered on from `order`.
    ///
    /// # Errors
    /// When the best-gait grid cannot be set up at some N.
    pub fn new(cfg: BodyImageRound3Config, order: &mut Order) -> Result<Self, ReproError> {
        let mut gaits = Vec::new();
        for &n in &cfg.snake_links {
            let (setup, grid) = best_gait_grid(n)?;
            let setup = Shared::new(setup);
            let mut runs = Runs::new(format!("gait N={n}"));
            for undulation in grid.gaits() {
                runs.push(
                    order,
                    GaitRun {
                        setup: setup.clone(),
                        undulation,
                    },
                );
            }
            gaits.push((n, runs));
        }
        let shared = Shared::new(SnakeLearnerSetup {
            base: shipped_snake(),
            torque: cfg.torque.clone(),
            success_progress: cfg.success_progress,
            budget_factor: cfg.budget_factor,
        });
        let snake_run = |arm: &super::super::round2::config::SnakeArm, n, seed| SnakeLearnerRun {
            setup: shared.clone(),
            arm: arm.name.clone(),
            learner: arm.learner,
            alpha: arm.alpha,
            epsilon: arm.epsilon,
            n_links: n,
            seed,
        };
        let random = cfg
            .snake_arms
            .iter()
            .find(|a| a.name == cfg.claims.random)
            .expect("validated: the chance reference is a snake arm");
        let mut chance = Runs::new("chance");
        for &n in &cfg.snake_links {
            for seed in cfg.chance_seeds.seeds() {
                chance.push(order, snake_run(random, n, seed));
            }
        }
        let mut snake = Runs::new("snake");
        for arm in &cfg.snake_arms {
            for &n in &cfg.snake_links {
                for seed in cfg.seeds.seeds() {
                    snake.push(order, snake_run(arm, n, seed));
                }
            }
        }
        let mut policy = Runs::new("policy");
        let mut push = |arm: &qdsega_robots::bodyimage::policy_arm::PolicyArm, n, seed| {
            policy.push(
                order,
                PolicyLearnerRun {
                    setup: shared.clone(),
                    arm: arm.clone(),
                    n_links: n,
                    seed,
                },
            )
        };
        for arm in &cfg.policy_arms {
            for &n in &cfg.snake_links {
                for seed in cfg.seeds.seeds() {
                    push(arm, n, seed);
                }
            }
        }
        if let Some(x) = &cfg.extra {
            for arm in &x.arms {
                for &n in &x.links {
                    for seed in x.seeds.seeds() {
                        push(arm, n, seed);
                    }
                }
            }
        }
        Ok(Self {
            cfg,
            gaits,
            chance,
            snake,
            policy,
        })
    }

    /// Every list of runs, in run order.
    pub fn groups(&self) -> Vec<&dyn Group> {
        let mut g: Vec<&dyn Group> = self.gaits.iter().map(|(_, r)| r as &dyn Group).collect();
        g.extend([&self.chance as &dyn Group, &self.snake, &self.policy]);
        g
    }
}
