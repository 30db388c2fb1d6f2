//! [`PolicyLearnerRun`]: one run of a round-3 policy learner of the body-image measurement
//! (spec/bodyimage.md, *Round 3*): ARS or CMA-ES on the round-2 snake of N links
//! ([`qdsega_robots::bodyimage::policy_arm`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::snake_learner::SnakeLearnerSetup;
use qdsega_robots::bodyimage::policy_arm::{run_policy, PolicyArm, PolicyRunRow};
use qdsega_robots::bodyimage::snake::SnakeDevConfig;
use qdsega_runset::{ReproError, Run, RunCost, Shared};

/// One run: `arm` with `seed` on the `n_links`-link snake.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyLearnerRun {
    /// What every snake run of the config shares (the snake, the torque settings, the
    /// success threshold).
    pub setup: Shared<SnakeLearnerSetup>,
    /// The arm: its learner, parameters, inputs and budget factor.
    pub arm: PolicyArm,
    /// Links.
    pub n_links: usize,
    /// The seed.
    pub seed: u64,
}

impl PolicyLearnerRun {
    fn dev_config(&self) -> SnakeDevConfig {
        let s = &self.setup;
        SnakeDevConfig {
            links: vec![self.n_links],
            seeds: vec![self.seed],
            base: Some(s.base.clone()),
            torque: s.torque.clone(),
            success_progress: s.success_progress,
            budget_factor: 1.0,
            ..SnakeDevConfig::default()
        }
    }
}

impl Run for PolicyLearnerRun {
    type Record = PolicyRunRow;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<PolicyRunRow, ReproError> {
        run_policy(&self.dev_config(), self.n_links, &self.arm, self.seed)
            .map_err(|e| ReproError::Other(format!("{}: {e}", self.label())))
    }

    fn cost(&self) -> RunCost {
        // Measured on the development runs (round3-dev/arms_timing.csv): about 2 s of one core
        // per link at the base budget.
        RunCost {
            seconds: 2.0 * self.n_links as f64 * self.arm.budget_factor,
            bytes: 5e7,
        }
    }

    fn label(&self) -> String {
        format!(
            "{} on the {}-link snake, seed {}",
            self.arm.name, self.n_links, self.seed
        )
    }
}
