//! # qdsega-runset
//!
//! Run sets: a reproduction as an ordered list of independent runs, executed, resumed,
//! sharded and merged by one runner, then handed to writers that run once.
//!
//! A [`Plan`] is computed from a reproduction's effective config alone: its runs, as typed
//! lists of run kinds ([`Plan::groups`]; each run a [`Run`] seeded from its own spec, never
//! from a shard or a thread), and the writers ([`Plan::write`]) that turn every record, in
//! run-set order, into the reproduction's files and claims, through a [`Sink`] that records
//! every file it writes. [`Plan::rejudge`] recomputes the claims from the written files
//! alone (`qdsega verify`).
//!
//! * [`plan`] — run kinds ([`Run`]), typed lists of runs ([`Runs`]) and the [`Plan`];
//! * [`reproduction`] — what a reproduction gives the runner ([`Reproduction`]);
//! * [`execute`](mod@execute) — a run set run fresh, resumed or as one shard;
//! * [`budget`] — the work's memory and time checked before it starts, and the field that
//!   drives a refused estimate;
//! * [`merge`](mod@merge) — shards merged into the files of an unsharded run;
//! * [`verify`](mod@verify) — a directory checked and its claims re-judged;
//! * [`provenance`] — where results were made, against where they are checked;
//! * [`sink`] — the writers' only way to an output file;
//! * [`tables`] — a report's tables generated from the results' CSV files;
//! * [`summary`] — per-run CSV files summarised (medians, largest values, counts) before
//!   a report shows them;
//! * [`reportcsv`] — a committed CSV file as the report's generators read it;
//! * [`front`] — a report's front page: a row per result of the paper, its status from the
//!   verdicts;
//! * [`manifest`] — the manifests and the work directory's files;
//! * [`lock`] — one writer per directory;
//! * [`options`] — the command line's options as the runner reads them;
//! * [`ronfields`] — fields of a RON text (at a position, where two differ), for messages;
//! * [`error`] — what can go wrong.
//!
//! # Directory layout
//!
//! `<out>/<name>/` holds the outputs and, last, the manifest `run.ron` ([`Manifest`]: the
//! effective config, crate version, the commit and dirty flag the binary was built from (or
//! that it was built outside a git checkout), the host, start and end time, wall time,
//! the SHA-256 of every output file, and where and when each shard ran). A directory
//! without a manifest is an incomplete run. While a run is under way:
//!
//! * `.lock` holds the owner's pid and host: a second run into the same directory is
//!   refused ([`RunError::Locked`]); a lock whose process is gone is taken over, atomically
//!   ([`lock`]);
//! * `work/plan.ron` names the config (its SHA-256) the partial results belong to;
//! * `work/runs/NNNNN.ron` holds each finished run's record, written atomically as soon as
//!   the run ends, so a crash loses only the runs under way;
//! * `work/checkpoint-NNNNN.ron` is a run's own resumable state (the figure run's, saved
//!   after every generation).
//!
//! A fresh run (no `--resume`) first removes the manifest, the reproduction's previous
//! outputs (those its manifest lists, or the sink's journal `work/outputs.ron` names when the
//! earlier run died before its manifest) and the work directory, so old and new results
//! never mix. `--resume` keeps the work directory, refuses it if it belongs to another
//! config, skips the finished runs and continues the unfinished ones from their
//! checkpoints; resuming a finished run is a no-op that says so. When every record is in, the writers run, the manifest is written and the
//! work directory is removed.
//!
//! # Shards
//!
//! `--shard K/N` runs the runs whose index `i` has `i mod N = K - 1`, keeps their records in
//! `<out>/<name>/work/` and writes `<out>/<name>/shard.ron` ([`ShardManifest`]) instead of
//! outputs. [`merge()`] checks that shards `1..=N` of one config are all there, complete and
//! intact, and that they ran on one commit, and feeds their records to the same writers: a
//! merge writes exactly the files of an unsharded run, and its manifest lists where and
//! when each shard ran.

// Every public item says what it is (CI denies warnings, so a missing doc comment fails it).
#![warn(missing_docs)]

pub mod budget;
pub mod claims;
pub mod config;
pub mod error;
pub mod execute;
pub mod front;
pub mod guide;
pub mod lock;
pub mod manifest;
pub mod merge;
pub mod options;
pub mod plan;
pub mod provenance;
pub mod reportcsv;
pub mod reproduction;
pub mod ronfields;
pub mod ronmerge;
pub mod sink;
pub mod stats;
pub mod summary;
pub mod tables;
pub mod verify;

pub use budget::available_memory;
pub use error::{ReproError, RunError};
pub use execute::{execute, Outcome};
pub use lock::{remove_stale_temp_files, DirLock, LOCK};
pub use manifest::{
    build_commit, build_description, build_dirty, checkpoint_path, host_name, sha256_hex, FileError, Manifest,
    ShardManifest, ShardRun, MANIFEST, RECORDS, SHARD_MANIFEST, WORK,
};
pub use merge::{merge, read_shards, MergeError};
pub use options::{check_out_dir, load_config, parse_shard, ExecuteOptions, RunOptions};
pub use plan::{labels, order, Finished, Group, Order, Plan, RecordError, Records, Run, RunCost, Runs, Shared};
pub use provenance::{Build, Provenance};
pub use reproduction::{builtin, config_of, recorded, Entry, OnBase, Registered, Reproduction};
pub use sink::{read_csv, Sink, SinkError};
pub use verify::{entropy_seed, rerun_picks, verify_dir, verify_with, Rerun, Verification, Verified, VerifyOptions};
