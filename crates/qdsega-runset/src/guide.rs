//! A study of your own: seeds, shards and the manifest.
//!
//! A body of your own runs with the library alone (`qdsega`'s guide); this page is for a
//! study of it over many seeds, run in parallel or in shards, with a manifest and
//! `verify`.
//!
//! The reproductions run through this crate, and a study of your own can
//! too. You describe it as a [`Reproduction`]: a config (RON, checked by [`Validate`]),
//! and a plan of typed runs ([`Runs`] of a [`Run`] kind, each run seeded from its own
//! fields, never from a thread or a shard) with writers that turn the records into files
//! and claims through a [`Sink`], and a judge that recomputes the claims from the files
//! alone. [`Registered`] then gives you the runner the `qdsega` command uses
//! ([`Entry::reproduce`], [`Entry::merge`], [`Entry::verify`]): runs in parallel, one record
//! file per finished run (`--resume` continues from them), `--shard K/N` slices merged into
//! exactly the files of an unsharded run, and last a manifest `run.ron` with the effective
//! config, the git commit and the SHA-256 of every output, which `verify` checks before it
//! re-judges the claims. The runner and the manifest are described in
//! this crate. A long run can also save itself as it goes: a [`Run`] whose
//! `checkpointed()` is true is handed a checkpoint path, where a [`Checkpoint`] observer
//! saves it after every generation and from which `--resume` continues it. Your
//! `Cargo.toml` needs `serde` (feature `derive`) for the config and record types.
//!
//! ```
//! # use qdsega::prelude::*;
//! # struct PanTilt;
//! # impl Body for PanTilt {
//! #     type Physical = [u8; 2];
//! #     fn n_joints(&self) -> usize { 2 }
//! #     fn levels(&self) -> usize { 5 }
//! #     fn initial(&self) -> (Levels, [u8; 2]) { (vec![0, 0], [0, 0]) }
//! #     fn try_move(&mut self, _c: &[u8], now: &[u8; 2], d: &[u8]) -> MoveResult<[u8; 2]> {
//! #         if now.iter().zip(d).all(|(&a, &b)| a.abs_diff(b) <= 2) { MoveResult::Realised([d[0], d[1]]) } else { MoveResult::Penalty }
//! #     }
//! # }
//! # struct LookAt;
//! # impl Task<PanTilt> for LookAt {
//! #     fn reward(&self, _f: &[u8; 2], to: &[u8; 2], _l: &[u8]) -> Reward { Reward { task: if *to == [4, 4] { 1.0 } else { 0.0 }, shaping: 0.0 } }
//! #     fn is_goal(&self, _l: &[u8], now: &[u8; 2]) -> bool { *now == [4, 4] }
//! # }
//! # fn params(generations: usize) -> QdsegaParams {
//! #     QdsegaParams {
//! #         learning: LearningParams { episodes: 100, max_steps: 10, ..LearningParams::default() },
//! #         ga: GaParams {
//! #             population: 20, generations, initial: InitialPopulation::Uniform, keep_greedy: true, immigrants: 0.25,
//! #             ..GaParams::default()
//! #         },
//! #     }
//! # }
//! use std::path::Path;
//!
//! use qdsega_runset::claims::Claim;
//! use qdsega::config::at_least;
//! use qdsega_runset::config::SeedRange;
//! use qdsega_runset::{
//!     read_csv, read_shards, Entry, Group, Plan, Records, Registered, ReproError, Reproduction,
//!     Run, RunCost, RunOptions, Runs, Order, Sink, Verified,
//! };
//! use serde::{Deserialize, Serialize};
//!
//! /// The study's config: which seeds, how many generations.
//! #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
//! struct StudyConfig {
//!     seeds: SeedRange,
//!     generations: usize,
//! }
//!
//! impl Validate for StudyConfig {
//!     fn validate(&self) -> Result<(), RangeError> {
//!         self.seeds.validate().map_err(|e| e.within("seeds"))?;
//!         at_least("generations", self.generations, 1)
//!     }
//! }
//!
//! /// One run: QDSEGA on the camera head from one seed. The spec is all the run needs.
//! #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
//! struct SeedRun {
//!     seed: u64,
//!     generations: usize,
//! }
//!
//! /// A run that ran no generation (its config asked for none): the run kind's own error.
//! #[derive(Debug, thiserror::Error)]
//! #[error("no generation ran: give `generations` of at least 1")]
//! struct NoGeneration;
//!
//! /// Its record, and one row of `runs.csv`.
//! #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
//! struct Row {
//!     seed: u64,
//!     reached: bool,
//!     moves: usize,
//! }
//!
//! impl Run for SeedRun {
//!     type Record = Row;
//!     fn run(&self, _checkpoint: Option<&Path>) -> Result<Row, ReproError> {
//!         // The engine's own error (a parameter out of range, a body that breaks its
//!         // contract) is kept as the source.
//!         let mut q = Qdsega::new(PanTilt, LookAt, params(self.generations), self.seed).map_err(ReproError::domain)?;
//!         q.run(&mut [])?;
//!         let b = q.final_behaviour().ok_or_else(|| ReproError::domain(NoGeneration))?;
//!         Ok(Row { seed: self.seed, reached: b.reached_goal, moves: b.states.len() - 1 })
//!     }
//!     fn cost(&self) -> RunCost {
//!         RunCost { seconds: 0.01, bytes: 1e6 } // for the time estimate and the memory check
//!     }
//!     fn label(&self) -> String {
//!         format!("seed {}", self.seed)
//!     }
//! }
//!
//! /// The claim, judged from the rows alone (so that `verify` can re-judge the files).
//! fn judge(rows: &[Row]) -> Vec<Claim> {
//!     let n = rows.iter().filter(|r| r.reached).count();
//!     let measured = format!("{n} of {} seeds", rows.len());
//!     let ok = 2 * n >= rows.len();
//!     vec![Claim::new("PT1", "ours", "the head learns to look at the target", measured, "≥ half".into(), ok)]
//! }
//!
//! /// The run set: one list of runs, and its writers.
//! struct StudyPlan {
//!     seeds: Runs<SeedRun>,
//! }
//!
//! impl Plan for StudyPlan {
//!     fn groups(&self) -> Vec<&dyn Group> {
//!         vec![&self.seeds]
//!     }
//!     fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
//!         let rows: Vec<Row> = records.of(&self.seeds)?.into_iter().map(|f| f.record).collect();
//!         out.csv("runs.csv", &rows)?;
//!         out.claims(judge(&rows)) // writes claims.csv
//!     }
//!     fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
//!         Ok(judge(&read_csv::<Row>(&dir.join("runs.csv"))?))
//!     }
//! }
//!
//! struct PanTiltStudy;
//!
//! impl Reproduction for PanTiltStudy {
//!     const NAME: &'static str = "pan_tilt";
//!     const ABOUT: &'static str = "QDSEGA on a pan-tilt head, over seeds.";
//!     const DEFAULT_CONFIG: &'static str = "(seeds: (first: 100, count: 4), generations: 10)";
//!     type Input = StudyConfig;
//!     type Config = StudyConfig;
//!     type Plan = StudyPlan;
//!     fn effective(mut cfg: StudyConfig, opts: &RunOptions) -> Result<StudyConfig, ReproError> {
//!         if let Some(r) = &opts.seeds {
//!             cfg.seeds = SeedRange::from_range(r); // `--seeds A..B`
//!         }
//!         Ok(cfg)
//!     }
//!     fn plan(cfg: StudyConfig) -> Result<StudyPlan, ReproError> {
//!         let (mut order, mut seeds) = (Order::default(), Runs::new("seeds"));
//!         for seed in cfg.seeds.seeds() {
//!             seeds.push(&mut order, SeedRun { seed, generations: cfg.generations });
//!         }
//!         Ok(StudyPlan { seeds })
//!     }
//! }
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let study = Registered::<PanTiltStudy>::new();
//! let root = tempfile::tempdir()?;
//! let opts = |out: &str, shard| RunOptions {
//!     out: root.path().join(out),
//!     shard,
//!     quiet: true,
//!     ..RunOptions::default()
//! };
//!
//! // All four seeds at once: <out>/pan_tilt/{runs.csv, claims.csv, run.ron}.
//! study.reproduce(&opts("all", None))?;
//! // The same run set in two shards (e.g. two Slurm array tasks), then merged.
//! study.reproduce(&opts("shard1", Some((1, 2))))?;
//! study.reproduce(&opts("shard2", Some((2, 2))))?;
//! let shards = read_shards(PanTiltStudy::NAME, &[root.path().join("shard1"), root.path().join("shard2")])?;
//! study.merge(&shards, &root.path().join("merged"))?;
//!
//! let file = |out: &str, name: &str| std::fs::read(root.path().join(out).join("pan_tilt").join(name));
//! assert_eq!(file("merged", "runs.csv")?, file("all", "runs.csv")?); // byte for byte
//! // `verify`: the manifest's hashes hold and the claims follow from the written rows.
//! match study.verify(&root.path().join("merged")) {
//!     Verified::Claims(claims) => assert_eq!(claims.len(), 1),
//!     Verified::Broken(why) => panic!("{why}"),
//! }
//! # Ok(())
//! # }
//! ```
//!
//! [`Validate`]: qdsega::config::Validate
//! [`Checkpoint`]: qdsega::engine::Checkpoint
//! [`ReproError`]: crate::ReproError
//! [`Reproduction`]: crate::Reproduction
//! [`Registered`]: crate::Registered
//! [`Entry::reproduce`]: crate::Entry::reproduce
//! [`Entry::merge`]: crate::Entry::merge
//! [`Entry::verify`]: crate::Entry::verify
//! [`Runs`]: crate::Runs
//! [`Run`]: crate::Run
//! [`Sink`]: crate::Sink
