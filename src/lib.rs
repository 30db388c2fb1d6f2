//! # qdsega-harness
//!
//! The reproduction of K. Ito and F. Matsuno, *Necessity of Body Image in Applying
//! Reinforcement Learning to Redundant Robots*, built on the workspace's crates: the
//! library [`qdsega`] (eqs. (1)–(6) and the upper agent), [`qdsega_robots`] (the paper's
//! robots and the learners QDSEGA is measured against), [`qdsega_runset`] (run sets,
//! records, claims, manifests, verify) and [`qdsega_plot`] (deterministic figures).
//!
//! # Layers
//!
//! A module imports only from its own layer or those below (and from the crates above),
//! and no two modules import each other.
//!
//! 1. **Run kinds** — [`runs`]: the typed runs every reproduction is made of (one QDSEGA
//!    run of the arm, a witness search, a snake seed, a baseline gait, …), each with its
//!    spec and its record; and what several reproductions share (the handstand config,
//!    the row of one run of the arm).
//! 2. **Reproductions** — [`reproductions`]: handstand, reachable, snake, study and
//!    bodyimage, each a folder of `config`, `plan`, `rows`, `judge` and `write` (a round of
//!    one, a folder of the same shape inside it).
//! 3. **Tunes** — [`tune`]: `qdsega tune`, a recorded search of a config's open choices in
//!    batches that are run sets of run kinds.
//! 4. **Registry and command line** — [`registry`] (the lists of reproductions and tunes),
//!    [`cli`].

// Every public item says what it is (CI denies warnings, so a missing doc comment fails it).
#![warn(missing_docs)]

pub mod cli;
pub mod registry;
pub mod reproductions;
pub mod runs;
pub mod tune;
