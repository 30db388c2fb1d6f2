//! # qdsega
//!
//! A reference reproduction of QDSEGA — *Q-learning with dynamic structuring of exploration
//! space based on genetic algorithm* — from K. Ito and F. Matsuno, *Necessity of Body Image
//! in Applying Reinforcement Learning to Redundant Robots*.
//!
//! # Layers
//!
//! The crate is built in layers; a module imports only from its own layer or those below,
//! and no two modules import each other.
//!
//! 1. **Foundation** — [`math`] (the pure-Rust elementary functions every result uses),
//!    [`rng`], [`io`], [`stats`], [`config`] (loading and checking RON configs),
//!    [`ronmerge`], [`claims`], [`plot`] (deterministic SVG figures), [`qtable`].
//! 2. **Equations** — [`equations`]: the paper's eqs. (1)–(6), one module each.
//! 3. **Engine** — [`engine`]: the upper agent, the generation loop of the paper's Fig. 3
//!    over any [`engine::Body`] (the lower agents) and [`engine::Task`], its observers and
//!    checkpoints, and the lens (the §4.4 closed-subset check).
//! 4. **Bodies and their checks** — [`handstand`] (the 10-link manipulator of §6, its lower
//!    agents, the feasibility witness and the critical limit), [`crosscheck`] (the
//!    independent LP and SOCP check of its torque rule), [`snake`] (the 5-link snake robot
//!    of §7), [`bodyimage`] (the learners QDSEGA is measured against).
//! 5. **Run-set machinery** — [`runset`]: a reproduction as typed lists of independent runs,
//!    run fresh, resumed or in shards, merged, written through a sink into files and a
//!    manifest, and verified by re-judging.
//! 6. **Run kinds** — [`runs`]: the typed runs every reproduction is made of (one QDSEGA run
//!    of the arm, a witness search, a snake seed, a baseline gait, …), each with its spec
//!    and its record.
//! 7. **Reproductions** — [`reproductions`]: handstand, reachable, snake, study and
//!    bodyimage, each a folder of `config`, `plan`, `judge` and `write`.
//! 8. **Registry and command line** — [`registry`] (the list of reproductions), [`cli`].

pub mod bodyimage;
pub mod claims;
pub mod cli;
pub mod config;
pub mod crosscheck;
pub mod engine;
pub mod equations;
pub mod handstand;
pub mod io;
pub mod math;
pub mod plot;
pub mod qtable;
pub mod registry;
pub mod reproductions;
pub mod rng;
pub mod ronmerge;
pub mod runs;
pub mod runset;
pub mod snake;
pub mod stats;
