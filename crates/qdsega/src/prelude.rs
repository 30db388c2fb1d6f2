//! Everything a body of your own needs, in one import: `use qdsega::prelude::*;`.
//!
//! * the two roles you implement: [`Body`] (the lower agents) and [`Task`] (reward and
//!   goal), with [`Levels`], [`MoveResult`] and [`Reward`];
//! * the upper agent: [`Qdsega`] (new, run, resume; [`QdsegaError`] when a run cannot be
//!   made) and its parameters [`QdsegaParams`] = [`LearningParams`] (eqs. 1–6) +
//!   [`GaParams`], their option types, and [`Validate`], which checks every range and
//!   names the field that is out of it ([`RangeError`]);
//! * what a run produces: [`GenerationRecord`] (one per generation), [`GenerationOutcome`]
//!   (what observers see), [`Behaviour`] (the greedy rollout), [`Space`], [`QTable`] and
//!   the resumable [`RunState`];
//! * observers: the trait [`Observer`], [`ObserverError`], and the
//!   two the engine ships, [`Progress`] (a log line per generation) and [`Checkpoint`]
//!   (save after every generation, resume later; [`Saved`], [`CheckpointError`]);
//! * the seeded random streams ([`rng::stream`], [`Rng`]) for any draw of your own, and
//!   [`math`], the platform-independent elementary functions (`sin`, `hypot`, …) to use
//!   instead of `f64`'s methods so that a run gives the same bits on every machine.
//!
//! The crate guide (the module `guide`) shows them at work. Everything here is re-exported
//! from [`crate::engine`], [`crate::config`], [`crate::qtable`], [`crate::rng`] and
//! [`crate::math`]; the reproductions' own types (handstand, snake, …) are not part of it.

pub use crate::config::{RangeError, Validate};
pub use crate::engine::{
    Behaviour, Body, Checkpoint, CheckpointError, Exploration, GaParams, GenerationOutcome, GenerationRecord,
    InitialPopulation, LearningParams, Levels, MoveResult, Mutation, Observer, ObserverError, Progress, QInit, Qdsega,
    QdsegaError, QdsegaParams, Reward, RunState, Saved, Selection, Space, Task, WeightScheme,
};
pub use crate::math;
pub use crate::qtable::QTable;
pub use crate::rng::{self, Rng};
