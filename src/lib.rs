//! # qdsega
//!
//! A reference reproduction of QDSEGA — *Q-learning with dynamic structuring of exploration
//! space based on genetic algorithm* — from K. Ito and F. Matsuno, *Necessity of Body Image
//! in Applying Reinforcement Learning to Redundant Robots*.
//!
//! The crate follows the paper's structure:
//!
//! * [`equations`] — the paper's equations (1)–(6), one module each;
//! * [`qtable`] — the dense Q-table those equations act on;
//! * [`engine`] — the upper agent: the generation loop of the paper's Fig. 3 over any
//!   [`engine::Body`] (the lower agents);
//! * [`handstand`] — the 10-link manipulator of §6 (Figs. 6–7);
//! * [`reachable`] — the Clarabel cross-check of the handstand's static-torque limits;
//! * [`snake`] — the 5-link snake robot of §7 (Figs. 9–10);
//! * [`bodyimage`] — the paper's title claim measured: learning with and without a body
//!   image as the arm grows from 2 to 10 links;
//! * [`study`] — the pre-registered study of the paper's open choices for the handstand;
//! * [`runset`] — reproductions as sets of independent runs: shards, merge, resume,
//!   manifests and the re-judging verify;
//! * [`claims`], [`config`], [`ronmerge`], [`io`], [`plot`], [`rng`], [`stats`] — the
//!   reproduction machinery.

pub mod bodyimage;
pub mod claims;
pub mod cli;
pub mod config;
pub mod engine;
pub mod equations;
pub mod handstand;
pub mod io;
pub mod math;
pub mod plot;
pub mod qtable;
pub mod reachable;
pub mod repro;
pub mod rng;
pub mod ronmerge;
pub mod runset;
pub mod snake;
pub mod stats;
pub mod study;
