//! # qdsega
//!
//! A reference reproduction of QDSEGA — *Q-learning with dynamic structuring of exploration
//! space based on genetic algorithm* — from K. Ito and F. Matsuno, *Necessity of Body Image
//! in Applying Reinforcement Learning to Redundant Robots*.
//!
//! QDSEGA learns on a redundant robot by splitting it in two: lower agents, one per joint,
//! realise the desired interior state the upper agent asks for, or refuse it with a
//! penalty; the upper agent learns with Q-learning on a small set of desired states that a
//! genetic algorithm restructures every generation (the paper's Fig. 3), scored by
//! eqs. (1)–(6):
//!
//! $$ Q(s, a) \leftarrow (1 - \alpha)\thinspace Q(s, a) + \alpha \left\lbrace r + \gamma \max_{a^\prime} Q(s^\prime, a^\prime) \right\rbrace, \qquad \mathit{fit}(a_i) = \mathit{fit}\_Q(a_i) + k_f\thinspace\mathit{fit}\_u(a_i). $$
//!
//! **To use QDSEGA on a robot of your own, read the [`guide`]**: the loop mapped onto the
//! types, every equation, a complete body that runs as a test, observers (logging, early
//! stopping, checkpoints), and the run-set machinery for a study of your own. Everything a
//! body needs is in [`prelude`]: `use qdsega::prelude::*;`. A longer example is
//! `examples/custom_body.rs` (`cargo run --release --example custom_body`).
//!
//! # The library and the reproductions
//!
//! The **library** — the part meant for other bodies, kept small and documented as such —
//! is [`prelude`] (the stable surface), [`engine`] (the upper agent, its parameters,
//! observers, checkpoints and lens), [`equations`] (eqs. (1)–(6)), [`qtable`], [`rng`],
//! [`math`], [`config`] (RON configs and their range checks), [`io`] (atomic writes) and
//! [`runset`] with [`claims`] (run sets: seeds, shards, merge, manifest, verify).
//! [`stats`] and [`plot`] are helpers the reproductions share (intervals, SVG figures);
//! usable, but shaped by the reproductions' needs.
//!
//! The **reproductions of the paper** are not part of that surface and change as the
//! studies do: [`handstand`], [`crosscheck`], [`snake`], [`bodyimage`], [`runs`],
//! [`reproductions`], [`registry`], [`cli`] and [`ronmerge`]. They are public so that the
//! tests, benchmarks and the `qdsega` binary can reach them, and they show the engine at
//! work on the paper's two robots.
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
//!    checkpoints, and the lens (the §4.4 closed-subset check). [`prelude`] re-exports what
//!    a body of one's own needs from layers 1–3; [`guide`] is documentation only.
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

// Every public item says what it is (CI denies warnings, so a missing doc comment fails it).
#![warn(missing_docs)]

pub mod bodyimage;
pub mod claims;
pub mod cli;
pub mod config;
pub mod crosscheck;
pub mod engine;
pub mod equations;
pub mod guide;
pub mod handstand;
pub mod io;
pub mod math;
pub mod plot;
pub mod prelude;
pub mod qtable;
pub mod registry;
pub mod reproductions;
pub mod rng;
pub mod ronmerge;
pub mod runs;
pub mod runset;
pub mod snake;
pub mod stats;
