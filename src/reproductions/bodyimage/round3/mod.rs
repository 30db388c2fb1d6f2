//! The body-image measurement's round 3 (spec/bodyimage.md, *Round 3*): §5's contrast
//! against learners without a body image that are known to learn swimming from torques (ARS
//! and CMA-ES), every claim with a chance control. Opt-in: the `round3` section of the config
//! (`reproductions/bodyimage/variants/round3.ron`). A run set with it runs only round 3:
//! none of the arm measurement's runs.
//!
//! * [`config`] — its protocol (the config's `round3` section);
//! * [`plan`] — its runs: the best gaits v*(N), the chance runs on development seeds, the
//!   snake learners and the policy learners on the held-out seeds, the ×10 arm;
//! * [`rows`] — the rows of their records (`snake.csv`, `chance.csv`, `best_gait.csv`,
//!   `snake_summary.csv`);
//! * [`judge`] — BI6 and BI7 from those files alone;
//! * [`write`](mod@write) — the files and figures.

pub mod config;
pub mod judge;
pub mod plan;
pub mod rows;
pub mod write;

pub use config::BodyImageRound3Config;
pub use plan::BodyImageRound3Plan;
