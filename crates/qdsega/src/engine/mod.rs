//! The upper agent of QDSEGA, generic over the body it drives.
//!
//! The modules, in the order they build on each other (each imports only modules listed
//! before it):
//!
//! * [`body`] — the roles: [`Body`] (the lower agents) and [`Task`] (reward and goal);
//! * [`space`] — the exploration space of one generation and the greedy behaviour on it;
//! * [`state`] — what a state of the Q-table is (the levels reached, or the last two), and
//!   how a table inherits the previous generation's values;
//! * [`params`] — Q-learning, fitness and GA parameters ([`QdsegaParams`]);
//! * [`ga`] — selection and reproduction (§4.10);
//! * [`lens`] — the closed-subset check (§4.4): the per-generation diagnosis of the subset;
//! * [`record`] — what a run produces and keeps: records, outcomes, the resumable
//!   [`RunState`];
//! * [`contract`] — what a run checks before it starts, and [`QdsegaError`];
//! * [`explore`] — the exploring choice of the learning episodes (ε-greedy, Boltzmann);
//! * [`observers`] — the [`Observer`] trait and the observers the engine ships:
//!   [`Progress`] (a log line per generation) and [`Checkpoint`] (a run saved after every
//!   generation and resumed);
//! * [`executor`] — the generation loop of Fig. 3 ([`Qdsega`]).

pub mod body;
pub mod contract;
pub mod executor;
pub mod explore;
pub mod ga;
pub mod lens;
pub mod observers;
pub mod params;
pub mod record;
pub mod space;
pub mod state;

/// The weights w_j of eq. (4), a field of [`LearningParams`].
pub use crate::equations::eq4_fit_q::WeightScheme;
pub use body::{Body, Levels, MoveResult, Reward, Task};
pub use contract::QdsegaError;
pub use executor::Qdsega;
pub use lens::{Lens, MoveOracle, RunDiagnosis, SubsetDiagnosis};
pub use observers::{Checkpoint, CheckpointError, Observer, ObserverError, Progress, Saved};
pub use params::{
    Exploration, GaParams, Growth, InitialPopulation, LearningParams, Mutation, QInit, QdsegaParams, Selection,
};
pub use record::{GenerationOutcome, GenerationRecord, RunState};
pub use space::{Behaviour, Space};
pub use state::QState;
