//! The learners' common role: learn on an [`Env`] within its budget, and say what was
//! learned.
//!
//! | kind | learner | actions | structuring |
//! |---|---|---|---|
//! | (a) [`LearnerKind::Qdsega`] | QDSEGA as shipped ([`super::qdsega`]) | desired states of the GA's subset | GA |
//! | (b) [`LearnerKind::BodyImage`] | tabular Q-learning ([`super::tabular`]) | all $19^n$ desired states | none |
//! | (c) [`LearnerKind::RawJoints`] | tabular Q-learning ([`super::tabular`]) | $3^n$ unit joint steps | none, no body image |
//! | (d) [`LearnerKind::Random`] | random search ([`super::random`]) | random desired states | none, no learning |
//!
//! Every run's randomness comes from [`qdsega::rng::stream`] of the run's seed, one stream
//! per learner ([`LearnerKind::stream`]; QDSEGA's engine uses streams 0 and 1).

use serde::{Deserialize, Serialize};

use super::env::Env;
use qdsega::engine::{Body, Task};

/// Which learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum LearnerKind {
    /// (a) QDSEGA as shipped.
    Qdsega,
    /// (b) Body image, no structuring: tabular Q-learning over all desired states.
    BodyImage,
    /// (c) No body image: tabular Q-learning over unit joint steps.
    RawJoints,
    /// (d) Random desired states.
    Random,
}

impl LearnerKind {
    /// Every learner, in the order of the tables.
    pub const ALL: [LearnerKind; 4] = [Self::Qdsega, Self::BodyImage, Self::RawJoints, Self::Random];

    /// The label of the CSV files and figures.
    pub fn label(self) -> &'static str {
        match self {
            Self::Qdsega => "qdsega",
            Self::BodyImage => "body-image",
            Self::RawJoints => "raw-joints",
            Self::Random => "random",
        }
    }

    /// The learner of a label.
    pub fn of_label(label: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.label() == label)
    }

    /// The random stream of the run's seed this learner draws from.
    pub fn stream(self) -> u64 {
        match self {
            Self::Qdsega => 0,
            Self::BodyImage => 2,
            Self::RawJoints => 3,
            Self::Random => 4,
        }
    }
}

/// How the last evaluation of the greedy policy ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EvalEnd {
    /// It reached the goal.
    Goal,
    /// A move was penalised.
    Penalty,
    /// It used up its moves without reaching the goal.
    Horizon,
}

impl EvalEnd {
    /// The label of the CSV files.
    pub fn label(self) -> &'static str {
        match self {
            Self::Goal => "goal",
            Self::Penalty => "penalty",
            Self::Horizon => "horizon",
        }
    }
}

/// The last evaluation of a greedy policy: how it ended, its moves, and how many of them
/// were actions never tried in their state (worth 0, preferred when every tried one is
/// worth less).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// How it ended.
    pub end: EvalEnd,
    /// Its moves.
    pub moves: usize,
    /// Moves whose action had never been tried in its state.
    pub untried: usize,
}

/// What a learner reports at the end of a run (the environment's tally says the rest:
/// steps, the first goal, evaluation moves, progress).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LearnerOutcome {
    /// The step count at the first evaluation whose greedy policy reached the goal.
    pub greedy_success_at: Option<u64>,
    /// Moves of that greedy policy.
    pub greedy_moves: Option<usize>,
    /// Q-table entries stored: the sparse tables' visited entries at the end; QDSEGA's
    /// largest N_s × N_a; 0 for random search.
    pub entries: u64,
    /// Learning episodes started.
    pub episodes: u64,
    /// Learning episodes ended by a penalty.
    pub penalties: u64,
    /// Generations run (QDSEGA only).
    pub generations: Option<usize>,
    /// The last evaluation of the greedy policy ((b) and (c)).
    pub last_eval: Option<Evaluation>,
}

/// A learner: learns on `env` within `env.budget` steps, stopping early once its greedy
/// policy reaches the goal.
pub trait Learner {
    /// Runs with `seed`; the environment's tally holds the steps taken.
    fn learn<B: Body, T: Task<B>>(&self, env: &mut Env<B, T>, seed: u64) -> LearnerOutcome;
}

/// The Q-learning parameters (b) and (c) share with QDSEGA's learning dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QParams {
    /// α of eq. (1).
    pub alpha: f64,
    /// γ of eq. (1).
    pub gamma: f64,
    /// ε of ε-greedy exploration.
    pub epsilon: f64,
    /// Reward of a penalty (the trial ends).
    pub penalty: f64,
}
