//! The upper agent of QDSEGA, generic over the body it drives.
//!
//! * [`body`] — the roles: [`Body`] (the lower agents) and [`Task`] (reward and goal);
//! * [`params`] — Q-learning, fitness and GA parameters;
//! * [`ga`] — selection and reproduction (§4.10);
//! * [`lens`] — the per-generation diagnosis of the closed subset;
//! * [`state`] — what a state of the Q-table is (the levels reached, or the last two);
//! * [`executor`] — the generation loop of Fig. 3, its records, observers and resumable
//!   state.

pub mod body;
pub mod executor;
pub mod ga;
pub mod lens;
pub mod observers;
pub mod params;
pub mod state;

pub use body::{Body, Levels, MoveResult, Reward, Task};
pub use executor::{
    Behaviour, GenerationOutcome, GenerationRecord, Observer, ObserverError, Qdsega, QdsegaParams, RunState, Space,
};
pub use lens::{Lens, MoveOracle, RunDiagnosis, SubsetDiagnosis};
pub use params::{Exploration, GaParams, InitialPopulation, LearningParams, Mutation, QInit, Selection};
pub use state::QState;
