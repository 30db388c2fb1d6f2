//! The runs of the body-image measurement's round 2: the arm learners' variants (per task,
//! arm, (learner, variant) and seed, after every shipped learner's run), then the snake
//! runs (per snake arm, N and seed).

use super::super::snake::shipped_snake;
use super::config::BodyImageRound2Config;
use crate::runs::learner::LearnerRun;
use crate::runs::snake_learner::{SnakeLearnerRun, SnakeLearnerSetup};
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_runset::{Group, Order, Runs, Shared};

/// Round 2 as lists of runs of the body-image run set.
#[derive(Debug)]
pub struct BodyImageRound2Plan {
    /// The round's protocol.
    pub cfg: BodyImageRound2Config,
    /// The arm learners' variants: per task, arm, (learner, variant) and seed.
    pub variants: Runs<LearnerRun>,
    /// The snake runs: per snake arm, N and seed.
    pub snake: Runs<SnakeLearnerRun>,
}

impl BodyImageRound2Plan {
    /// The runs of `cfg` on `tasks` tasks, the arms of `links` links and `seeds`, numbered on
    /// from `order`; `learner_run(task, n, learner, seed)` is the shipped learner's run,
    /// which a variant's run changes only in its variant.
    pub fn new(
        cfg: BodyImageRound2Config,
        tasks: usize,
        links: &[usize],
        seeds: &[u64],
        learner_run: impl Fn(usize, usize, LearnerKind, u64) -> LearnerRun,
        order: &mut Order,
    ) -> Self {
        let mut variants = Runs::new("learning");
        for task in 0..tasks {
            for &n in links {
                for &(learner, variant) in &cfg.variants {
                    for &seed in seeds {
                        let mut run = learner_run(task, n, learner, seed);
                        run.variant = variant;
                        variants.push(order, run);
                    }
                }
            }
        }
        let shared = Shared::new(SnakeLearnerSetup {
            base: shipped_snake(),
            torque: cfg.torque.clone(),
            success_progress: cfg.success_progress,
            budget_factor: cfg.budget_factor,
        });
        let mut snake = Runs::new("snake");
        for arm in &cfg.snake_arms {
            for &n in &cfg.snake_links {
                for &seed in seeds {
                    snake.push(
                        order,
                        SnakeLearnerRun {
                            setup: shared.clone(),
                            arm: arm.name.clone(),
                            learner: arm.learner,
                            alpha: arm.alpha,
                            epsilon: arm.epsilon,
                            n_links: n,
                            seed,
                        },
                    );
                }
            }
        }
        Self { cfg, variants, snake }
    }

    /// Every list of runs, in run order.
    pub fn groups(&self) -> [&dyn Group; 2] {
        [&self.variants, &self.snake]
    }
}
