//! The body-image measurement's round 2 (spec/bodyimage.md, *Round 2*): the paper's
//! contrast on the snake — QDSEGA with its PD lower agents against torque learners without
//! any, on N = 3, 5, 7, 9 links — and the confounds of the arm learners removed (their
//! variants, [`qdsega_robots::bodyimage::confounds`]). Opt-in: the `round2` section of the
//! config (`reproductions/bodyimage/variants/round2.ron`); the shipped config has none, so
//! its run set and files hold nothing of it.
//!
//! A round is shaped like a reproduction, inside the body-image run set:
//!
//! * [`config`] — its protocol (the config's `round2` section);
//! * [`plan`] — its runs, after every other run of the set;
//! * [`rows`] — the rows of their records (`snake.csv`, `snake_summary.csv`; the variants'
//!   rows are rows of `bodyimage.csv`, labelled `learner/variant`);
//! * [`judge`] — its claims BI3-prior, BI3-uniform, BI4, BI4-tuned and BI5, from those two
//!   files alone;
//! * [`write`](mod@write) — its files and figures.

pub mod config;
pub mod judge;
pub mod plan;
pub mod rows;
pub mod write;

pub use config::BodyImageRound2Config;
pub use plan::BodyImageRound2Plan;
