//! What a run produces and keeps: a generation's record and outcome, and the resumable
//! state of the run.

use serde::{Deserialize, Serialize};

use super::body::Levels;
use super::lens::SubsetDiagnosis;
use super::space::{Behaviour, Space};
use crate::qtable::QTable;
use crate::rng::Rng;

/// What one generation measured (one row of the per-generation CSV).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    /// Generation number, from 1.
    pub generation: usize,
    /// The paper's gain (§6.3): task reward per step over this generation's learning
    /// episodes (shaping excluded).
    pub gain: f64,
    /// Task reward per step of the greedy rollout on the learned Q-table.
    pub greedy_gain: f64,
    /// Whether the greedy rollout reached the goal.
    pub greedy_goal: bool,
    /// Steps of the greedy rollout.
    pub greedy_steps: usize,
    /// N_s: states of the Q-table.
    pub q_states: usize,
    /// N_a: actions of the Q-table = distinct phenotypes of the population.
    pub q_actions: usize,
    /// N_s × N_a, the paper's "size of Q-table".
    pub q_size: usize,
    /// Learning steps taken.
    pub steps: u64,
    /// Penalties received (each ends its trial).
    pub penalties: u64,
    /// Episodes that reached the goal.
    pub goal_episodes: u64,
    /// Largest fitness of an action (eq. 6).
    pub best_fitness: f64,
    /// Mean fitness over the population's individuals.
    pub mean_fitness: f64,
    /// The lens's diagnosis of this generation's closed subset, when a lens watches the run
    /// ([`super::lens`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subset: Option<SubsetDiagnosis>,
}

/// Everything one generation produced, handed to observers.
#[derive(Debug, Clone)]
pub struct GenerationOutcome {
    /// The record.
    pub record: GenerationRecord,
    /// The Q-table's states and actions.
    pub space: Space,
    /// The learned Q-table.
    pub q: QTable,
    /// Fitness of each action of `space` (eq. 6).
    pub fitness: Vec<f64>,
    /// Usage counts N_u of each action.
    pub usage: Vec<u64>,
    /// The greedy behaviour on the learned table.
    pub behaviour: Behaviour,
}

/// The resumable state of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    /// Generations completed.
    pub generation: usize,
    /// The population the next generation will learn on.
    pub population: Vec<Levels>,
    /// GA stream.
    pub rng_ga: Rng,
    /// Learning (exploration) stream.
    pub rng_learning: Rng,
    /// Records of the completed generations.
    pub records: Vec<GenerationRecord>,
    /// The last generation's table, kept only with [`QInit::Inherit`](super::params::QInit::Inherit).
    #[serde(default)]
    pub carried: Option<(Space, QTable)>,
    /// The last generation's greedy behaviour (so a run resumed after its last generation
    /// still has its result).
    #[serde(default)]
    pub behaviour: Option<Behaviour>,
}
