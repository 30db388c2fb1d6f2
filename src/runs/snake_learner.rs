//! [`SnakeLearnerRun`]: one learner of round 2 of the body-image measurement
//! (spec/bodyimage.md, *Round 2*) on an `n`-link snake under the per-N rule: QDSEGA with
//! its PD lower agents, or a torque learner without any ([`qdsega_robots::bodyimage::snake`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use qdsega_robots::bodyimage::snake::{run_one, SnakeDevConfig, SnakeLearner, SnakeRunRow, TorqueSettings};
use qdsega_robots::snake::setup::SnakeSetup;
use qdsega_runset::{ReproError, Run, RunCost, Shared};

/// What every snake run of one config shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeLearnerSetup {
    /// The snake every N starts from (the shipped snake).
    pub base: SnakeSetup,
    /// The torque learners' settings (interval, step, bins, discount, evaluations).
    pub torque: TorqueSettings,
    /// Progress over the judged episode that counts as success \[m\].
    pub success_progress: f64,
    /// The torque learners' budget as a multiple of QDSEGA's.
    pub budget_factor: f64,
}

/// One run: the arm `arm` (its learner, and α and ε when they differ from QDSEGA's) with
/// `seed` on the `n_links`-link snake.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeLearnerRun {
    /// The config's shared part.
    pub setup: Shared<SnakeLearnerSetup>,
    /// The arm's name: the `learner` column of its row.
    pub arm: String,
    /// The learner.
    pub learner: SnakeLearner,
    /// α of the torque learners (`None`: QDSEGA's).
    pub alpha: Option<f64>,
    /// ε of the torque learners (`None`: QDSEGA's).
    pub epsilon: Option<f64>,
    /// Links.
    pub n_links: usize,
    /// The seed.
    pub seed: u64,
}

impl SnakeLearnerRun {
    /// The one-run configuration of [`run_one`].
    pub fn dev_config(&self) -> SnakeDevConfig {
        let s = &self.setup;
        SnakeDevConfig {
            links: vec![self.n_links],
            learners: vec![self.learner],
            seeds: vec![self.seed],
            base: Some(s.base.clone()),
            torque: TorqueSettings {
                alpha: self.alpha,
                epsilon: self.epsilon,
                ..s.torque.clone()
            },
            success_progress: s.success_progress,
            budget_factor: s.budget_factor,
        }
    }
}

impl Run for SnakeLearnerRun {
    type Record = SnakeRunRow;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<SnakeRunRow, ReproError> {
        let mut row = run_one(&self.dev_config(), self.n_links, self.learner, self.seed)
            .map_err(|e| ReproError::Other(format!("{}: {e}", self.label())))?;
        row.learner = self.arm.clone();
        // Wall time goes to the manifest, not the record: the record is deterministic.
        row.wall_s = 0.0;
        Ok(row)
    }

    fn cost(&self) -> RunCost {
        // Measured on the development runs (round2-dev/learn.csv): about 6 s per link for a
        // torque learner, 1 s per link for QDSEGA, on one loaded core.
        let per_link = match self.learner {
            SnakeLearner::Qdsega => 1.0,
            SnakeLearner::TorqueRandom => 0.01,
            _ => 6.0,
        };
        RunCost {
            seconds: per_link * self.n_links as f64,
            bytes: 2e8,
        }
    }

    fn label(&self) -> String {
        format!("{} on the {}-link snake, seed {}", self.arm, self.n_links, self.seed)
    }
}
