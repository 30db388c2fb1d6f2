//! The snake (§7) run by run, every run of one config sharing its [`SnakeSetup`]:
//!
//! * [`SnakeSeedRun`] ([`seed`]) — one QDSEGA seed: learning, the continuous re-simulation
//!   of the acquired behaviour (with its trace, for the figure run), where its gait stands
//!   on the learner's model, and the behaviour executed under other realisation rules;
//! * [`WaveCycleRun`] and [`PoolBeamRun`] ([`diagnosis`]) — the best the action set allows,
//!   whatever a learner does; [`RuleDiagnosisRun`] — the best wave cycle and the best
//!   undulation under one realisation rule;
//! * [`GaitRun`] ([`gait`]) — one lateral undulation of the baseline grid.
//!
//! [`run_seeds`] and [`baseline`] run many seeds or a whole grid at once, outside a run set
//! (the study's examples); [`cost`] says what each run costs.

pub mod cost;
pub mod diagnosis;
pub mod gait;
pub mod seed;

pub use diagnosis::{PoolBeamRun, RuleDiagnosis, RuleDiagnosisRun, WaveCycleRun};
pub use gait::{baseline, GaitRun, GaitSetup};
pub use seed::{replay, run_seeds, Replay, ReplayTrace, RuleExecution, SeedResult, SnakeSeedRecord, SnakeSeedRun};

use qdsega::config::RangeError;
use qdsega::engine::CheckpointError;
use qdsega_robots::snake::body::{MoveExecution, SnakeBody};
use qdsega_robots::snake::gait::GaitError;
use qdsega_robots::snake::lower::LowerError;
use qdsega_robots::snake::setup::SnakeSetup;
use qdsega_runset::ReproError;

/// Why a snake run could not run to the end.
#[derive(Debug, thiserror::Error)]
pub enum SnakeRunError {
    /// The robot's parameters are out of range.
    #[error("robot: {0}")]
    Robot(#[source] RangeError),
    /// The lower agents refused a move of the re-simulation.
    #[error("replay: {0}")]
    Replay(#[source] LowerError),
    /// A gait of the baseline grid could not be simulated.
    #[error("baseline: {0}")]
    Baseline(#[source] GaitError),
    /// The undulations could not be sampled as moves under a rule.
    #[error("undulation under the rule: {0}")]
    Undulation(#[source] LowerError),
    /// The checkpoint to resume from cannot be read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The run had no generation left to run (its checkpoint is of its last one).
    #[error("the run had no generation left to run")]
    NoGeneration,
    /// The engine refused the body, its parameters or the saved state.
    #[error("engine: {0}")]
    Engine(#[from] qdsega::engine::QdsegaError),
    /// The checkpoint observer failed to save.
    #[error("saving the checkpoint: {0}")]
    Observer(#[from] qdsega::engine::ObserverError),
}

impl From<SnakeRunError> for ReproError {
    fn from(e: SnakeRunError) -> Self {
        ReproError::domain(e)
    }
}

/// The body of `setup`, executing as `execution` says.
fn body(setup: &SnakeSetup, execution: MoveExecution) -> Result<SnakeBody, SnakeRunError> {
    setup.body_executing(execution).map_err(SnakeRunError::Robot)
}
