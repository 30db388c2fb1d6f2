//! [`ArmRun`]: one QDSEGA run of the handstand arm (§6) under a torque limit, every
//! generation's closed subset diagnosed by the lens (§4.4), checkpointed if asked.

use std::path::Path;

use serde::{Deserialize, Serialize};

use qdsega::engine::observers::Checkpoint;
use qdsega::engine::{Behaviour, CheckpointError, GenerationRecord, Observer, ObserverError, Qdsega, QdsegaParams};
use qdsega_robots::handstand::arm::{Arm, ArmParams, MoveCheck, ReferencePose};
use qdsega_robots::handstand::body::{ArmBody, Handstand, TaskParams};
use qdsega_robots::handstand::lens::ArmLens;
use qdsega_robots::handstand::work;
use qdsega_runset::config::config_text;
use qdsega_runset::{sha256_hex, ReproError, Run, RunCost, Shared};

/// What every QDSEGA run of one handstand config shares: the arm, the path resolution, the
/// task and the upper agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmSetup {
    /// The arm.
    pub arm: ArmParams,
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// Goal and reward.
    pub task: TaskParams,
    /// The upper agent.
    pub qdsega: QdsegaParams,
}

impl ArmSetup {
    /// The arm, its torque limit, the body and the task for `reference`.
    pub fn parts(&self, reference: &ReferencePose) -> (ArmBody, Handstand, f64) {
        let arm = Arm::new(&self.arm);
        let limit = arm.torque_limit(reference);
        let body = ArmBody::new(arm.clone(), limit, self.max_step_deg);
        let task = Handstand::new(arm, self.task.clone(), self.qdsega.learning.gamma);
        (body, task, limit)
    }

    /// A rough cost of one run on one core: the Q-learning steps and the fitness and lens
    /// work on an N_s × N_a table per generation, calibrated on the study (1 113 runs of the
    /// paper-literal and best configs in about 250 CPU-seconds on this machine), and the
    /// memory of the table, the learner's memo and the lens's memo.
    pub fn cost(&self) -> RunCost {
        let ga = &self.qdsega.ga;
        let lp = &self.qdsega.learning;
        let (g, p) = (ga.generations as f64, ga.population as f64);
        let steps = g * lp.episodes as f64 * lp.max_steps as f64;
        let n = self.arm.n_links as f64;
        RunCost {
            seconds: steps * 0.5e-6 * n / 10.0 + g * p * p * 2e-7,
            bytes: 8.0 * (p + 1.0) * p * 3.0 + 80.0 * steps.min(1e9) + 40.0 * g * p * p,
        }
    }
}

/// Why an [`ArmRun`] could not run to its end.
#[derive(Debug, thiserror::Error)]
pub enum ArmRunError {
    /// Its checkpoint could not be read.
    #[error("loading the checkpoint: {0}")]
    LoadCheckpoint(#[source] CheckpointError),
    /// Its checkpoint could not be saved.
    #[error("saving the checkpoint: {0}")]
    SaveCheckpoint(#[source] ObserverError),
    /// The config runs no generation, so there is no behaviour.
    #[error("the run has no generation (generations: 0?)")]
    NoGeneration,
}

/// One QDSEGA run of the handstand arm with `seed` under the limit of `reference`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmRun {
    /// The config's shared part.
    pub setup: Shared<ArmSetup>,
    /// The pose whose joint-1 torque is every joint's limit.
    pub reference: ReferencePose,
    /// The seed.
    pub seed: u64,
    /// Saves its state after every generation (the figure run).
    pub checkpointed: bool,
}

/// What one handstand run returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmRecord {
    /// Per-generation records (with the lens's diagnosis).
    pub records: Vec<GenerationRecord>,
    /// The last generation's greedy behaviour.
    pub behaviour: Behaviour,
    /// Every move of the behaviour re-checked from scratch (not from the memo) is realised.
    pub moves_realisable: bool,
}

impl ArmRun {
    /// The torque limit, m g l.
    pub fn limit(&self) -> f64 {
        Arm::new(&self.setup.arm).torque_limit(&self.reference)
    }

    /// Runs to the end; also returns the body (its memo holds every move the run tried).
    /// With a `checkpoint` path the run saves its state there after every generation and
    /// continues from it when it is there.
    pub fn run_with_body(&self, checkpoint: Option<&Path>) -> Result<(ArmRecord, ArmBody), ReproError> {
        let (body, task, limit) = self.setup.parts(&self.reference);
        let s = &self.setup;
        let lens = ArmLens::new(body.arm.clone(), limit, s.max_step_deg, task.clone());
        // What a checkpoint belongs to: this run's spec.
        let tag = sha256_hex(config_text(self).as_bytes());
        let mut saver = checkpoint.map(|p| Checkpoint::new(p, &tag, usize::MAX, |_: &ArmBody| ()));
        let saved = match &saver {
            Some(c) => c
                .load::<()>()
                .map_err(|e| ReproError::domain(ArmRunError::LoadCheckpoint(e)))?,
            None => None,
        };
        let q = match saved {
            Some(saved) => Qdsega::resume(body, task, s.qdsega.clone(), saved.state),
            None => Qdsega::new(body, task, s.qdsega.clone(), self.seed),
        };
        let mut q = q.map_err(ReproError::domain)?.with_lens(Box::new(lens));
        let mut watchers: Vec<&mut dyn Observer<ArmBody>> = Vec::new();
        if let Some(c) = saver.as_mut() {
            watchers.push(c);
        }
        q.run(&mut watchers)
            .map_err(|e| ReproError::domain(ArmRunError::SaveCheckpoint(e)))?;
        let records = q.state().records.clone();
        let behaviour = q
            .final_behaviour()
            .ok_or_else(|| ReproError::domain(ArmRunError::NoGeneration))?;
        let moves_realisable = behaviour.penalised.is_none()
            && behaviour.states.windows(2).all(|w| {
                work::check_move(&q.body.arm, &w[0], &w[1], q.body.limit, q.body.max_step_deg) == MoveCheck::Realised
            });
        Ok((
            ArmRecord {
                records,
                behaviour,
                moves_realisable,
            },
            q.body,
        ))
    }
}

impl Run for ArmRun {
    type Record = ArmRecord;

    fn run(&self, checkpoint: Option<&Path>) -> Result<ArmRecord, ReproError> {
        Ok(self.run_with_body(checkpoint)?.0)
    }

    fn cost(&self) -> RunCost {
        self.setup.cost()
    }

    fn label(&self) -> String {
        format!("seed {}", self.seed)
    }

    fn checkpointed(&self) -> bool {
        self.checkpointed
    }
}

/// The first generation (1-based) in which an episode reached the goal.
pub fn first_success(records: &[GenerationRecord]) -> Option<usize> {
    records.iter().find(|r| r.goal_episodes > 0).map(|r| r.generation)
}

/// A generation's record with only the fields the claims read (tests of the judges).
#[cfg(test)]
pub(crate) fn test_generation(generation: usize, gain: f64, q_size: usize, goal_episodes: u64) -> GenerationRecord {
    GenerationRecord {
        generation,
        gain,
        greedy_gain: 0.0,
        greedy_goal: false,
        greedy_steps: 0,
        q_states: 0,
        q_actions: 0,
        q_size,
        steps: 100,
        penalties: 0,
        goal_episodes,
        best_fitness: 0.0,
        mean_fitness: 0.0,
        subset: None,
    }
}
