//! The study's round 2 (`spec/study.md`, *Round 2*): the strict claims H1r–H6r in the
//! paper's words (Fig. 7, §6.3, Fig. 6), screening arms on development seeds, a selection
//! rule fixed before screening, and the chosen arm beside `literal` and `first-reading` on
//! fresh held-out seeds. Its runs are lists of the study's run set, after every other run;
//! its claims follow the study's in `claims.csv`.
//!
//! * [`config`] — the protocol (the `round2` block of the study's config);
//! * [`plan`] — its runs;
//! * [`rows`] — the rows of their records;
//! * [`judge`] — the claims and every arm's ranked summary, from the rows alone;
//! * [`write`](mod@write) — its files.

pub mod config;
pub mod judge;
pub mod plan;
pub mod rows;
pub mod write;

pub use config::StudyRound2Config;
pub use plan::StudyRound2Plan;
