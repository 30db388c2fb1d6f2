//! `qdsega tune NAME --space FILE`: a recorded search of a config space, in batches that are
//! ordinary run sets (spec/tune.md).
//!
//! A *family* ([`Family`]) is what NAME names: a config type with its built-in base, the
//! run kind of one (config, seed), the development seeds every tune of it stays within, and
//! the objectives ([`Objective`]) its trials may be judged by. A *space* ([`space::SearchSpace`])
//! is what FILE states: the parameters, the base, the sampler's seed, the budget, the batch
//! size and the rungs. The tune asks the sampler ([`sampler`], TPE) for a batch of trials,
//! runs every new trial on the first rung's seeds and every promoted trial on its next
//! rung's new seeds ([`halving`]) as one run set ([`batch`]), reads back what each run
//! passed, tells the sampler, and writes `trials.csv` ([`trials`]); [`drive`] is that loop,
//! [`check`] its `verify`. [`toy`] is a family of a cheap function, for the machinery's
//! own tests and measurements.
//!
//! # Layout
//! `<out>/<NAME>/tune/`: `batch-NNN/` (each an ordinary run-set directory: `runs.csv`,
//! `claims.csv`, the records, `run.ron`), `trials.csv`, and while a batch runs in shards,
//! `shards/K-of-N/batch-NNN/`.

pub mod batch;
pub mod check;
pub mod drive;
pub mod halving;
pub mod handstand;
pub mod sampler;
pub mod select;
pub mod space;
pub mod toy;
pub mod trials;

use std::marker::PhantomData;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

use qdsega::config::Validate;
use qdsega_runset::{ReproError, Run, ShardManifest, Shared, VerifyOptions};

pub use drive::{TuneOptions, TuneOutcome};

/// `qdsega tune --help`'s text (above the options).
pub const LONG_ABOUT: &str = "\
Search a family's config space with TPE, in batches that are ordinary run sets, and keep \
every trial on record (spec/tune.md).

NAME is the family: a config with its built-in base, the run kind of one (config, seed), its \
development seeds and its objectives (the names are listed under NAME below). --space <FILE> \
is a RON file: `objective` (one of the family's), `base` (a partial config merged onto the \
built-in one), `seed` (the sampler's), `trials` (the budget), `batch` (trials asked together), \
`random_trials` (the first trials, drawn uniformly), `rungs` (successive halving: strictly \
increasing seed counts), `keep` (the fraction (p, q) of a rung's trials that go on), `seeds` \
(first, count: within the family's development seeds) and `parameters`, each (name: a \
dotted config field, kind: Float(low, high) | LogFloat(low, high) | Int(low, high) | \
Categorical([values]), why: one line).

Output: OUT/NAME/tune/batch-NNN/ (each a run-set directory: runs.csv with every run's \
verdicts, claims.csv, records, run.ron) and OUT/NAME/tune/trials.csv: one row per (trial, \
rung) finished, with the trial's values, the runs passing each claim, the objective, the mean \
measure and whether it was promoted. A finished batch is never run again; the same space \
gives the same bytes.

--resume continues the batch under way (after a crash or kill) from its work directory. \
--shard K/N runs the K-th slice of the next batch into OUT/NAME/tune/shards/K-of-N/; when all \
N are in, `qdsega merge --out OUT/NAME/tune <the N shard directories>` makes the batch, and \
`qdsega tune` again (or the next shards) goes on. `qdsega verify` checks every tune it finds.";

/// `qdsega merge` of tune shards: every batch that the shard directories `shards` hold and
/// `out` (a tune's directory) does not, merged into `out` by the family whose batch it is
/// (of `tunes`); a line per batch merged, or found merged already (it is not merged again).
pub fn merge(tunes: &[&dyn TuneEntry], out: &Path, shards: &[PathBuf]) -> Result<Vec<String>, ReproError> {
    let mut names: Vec<String> = Vec::new();
    for s in shards {
        let Ok(entries) = std::fs::read_dir(s) else { continue };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if e.path().join(qdsega_runset::SHARD_MANIFEST).exists() && !names.contains(&name) {
                names.push(name);
            }
        }
    }
    names.sort();
    let mut lines = Vec::new();
    for name in names {
        if out.join(&name).join(qdsega_runset::MANIFEST).exists() {
            lines.push(format!(
                "{name}: merged already, left as it is ({})",
                out.join(&name).display()
            ));
            continue;
        }
        let found = qdsega_runset::read_shards(&name, shards)?;
        if found.len() != shards.len() {
            let without = shards
                .iter()
                .filter(|d| !found.iter().any(|(f, _)| *f == d.join(&name)))
                .map(|d| d.display().to_string())
                .collect();
            return Err(qdsega_runset::MergeError::NotShards {
                name: name.clone(),
                given: shards.len(),
                without,
            }
            .into());
        }
        let family = qdsega_runset::ronmerge::field(&found[0].1.config, "tune")
            .ok()
            .flatten()
            .and_then(|t| ron::from_str::<String>(&t).ok())
            .ok_or_else(|| ReproError::Other(format!("{name}: its shards' config names no tune")))?;
        let entry = tunes
            .iter()
            .find(|t| t.name() == family)
            .ok_or_else(|| ReproError::Other(format!("{name}: no tune family `{family}`")))?;
        entry.merge_batch(&name, &found, out)?;
        lines.push(format!(
            "{family} tune: merged {} shards of {name} → {}",
            found.len(),
            out.join(&name).display()
        ));
    }
    Ok(lines)
}

/// What one run of a trial passed, as an objective judges it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunVerdict {
    /// Whether the run passes each of the objective's claims, in [`Objective::claims`] order.
    pub passes: Vec<bool>,
    /// A measure of the run (larger is better); a trial's mean breaks ties of the objective.
    pub measure: f64,
}

/// An objective: per-run claims, judged from one run's spec and record. A trial's objective
/// at a rung is the rate of the *first* claim over the rung's runs (larger is better); the
/// other claims' counts are recorded beside it, and the mean measure breaks ties.
#[derive(Debug)]
pub struct Objective<R: Run> {
    /// Its name, as a space names it.
    pub name: &'static str,
    /// The claims' names (columns of `runs.csv` and `trials.csv`); the first is the one whose
    /// rate is the objective.
    pub claims: &'static [&'static str],
    /// Judges one run.
    pub judge: fn(&R, &R::Record) -> RunVerdict,
}

/// What `qdsega tune NAME` tunes (module docs).
pub trait Family: 'static {
    /// The command line's name; results go to `<out>/NAME/tune/`.
    const NAME: &'static str;
    /// One line for `--help`.
    const ABOUT: &'static str;
    /// The built-in config a space's `base` is merged onto (RON).
    const BASE: &'static str;
    /// The development seeds: a space whose seeds leave them is refused.
    const DEV_SEEDS: Range<u64>;
    /// The config a trial sets.
    type Config: Serialize + DeserializeOwned + Validate + Send + Sync + 'static;
    /// The run of one config on one seed.
    type Run: Run;
    /// The objectives a space may name.
    const OBJECTIVES: &'static [Objective<Self::Run>];

    /// The run of `config` with `seed`.
    fn run(config: &Shared<Self::Config>, seed: u64) -> Self::Run;
}

/// The objective called `name` of family `F`.
pub fn objective<F: Family>(name: &str) -> Result<&'static Objective<F::Run>, ReproError> {
    F::OBJECTIVES
        .iter()
        .find(|o| o.name == name)
        .ok_or_else(|| ReproError::Other(format!("{} has no objective `{name}`", F::NAME)))
}

/// What `qdsega verify` found of a tune.
#[derive(Debug)]
pub enum TuneVerified {
    /// No tune of this family under the root.
    Absent,
    /// Every batch verified and re-planned, and `trials.csv` re-derived.
    Ok {
        /// Batches.
        batches: usize,
        /// Trials.
        trials: usize,
        /// The runs re-executed (`--rerun`), by batch and label.
        reran: Vec<String>,
    },
    /// Missing, incomplete, corrupt or tampered, in words.
    Broken(String),
}

/// A family as an object, for the registry of tunes.
pub trait TuneEntry: Sync {
    /// The name.
    fn name(&self) -> &'static str;
    /// One line for `--help`.
    fn about(&self) -> &'static str;
    /// Runs (or continues) the tune `opts` says.
    fn tune(&self, opts: &TuneOptions) -> Result<TuneOutcome, ReproError>;
    /// Checks the tune under `root` (`<root>/NAME/tune/`).
    fn verify(&self, root: &Path, opts: &VerifyOptions) -> TuneVerified;
    /// Merges the shards of batch `name` (each shard directory with its manifest) into `out`
    /// (the tune's directory).
    fn merge_batch(&self, name: &str, shards: &[(PathBuf, ShardManifest)], out: &Path) -> Result<(), ReproError>;
}

/// The [`TuneEntry`] of family `F`.
pub struct Tuned<F>(PhantomData<fn() -> F>);

impl<F> Tuned<F> {
    /// The entry.
    pub const fn new() -> Self {
        Self(PhantomData)
    }
}

impl<F> Default for Tuned<F> {
    fn default() -> Self {
        Self::new()
    }
}

impl<F: Family> TuneEntry for Tuned<F> {
    fn name(&self) -> &'static str {
        F::NAME
    }

    fn about(&self) -> &'static str {
        F::ABOUT
    }

    fn tune(&self, opts: &TuneOptions) -> Result<TuneOutcome, ReproError> {
        drive::tune::<F>(opts)
    }

    fn verify(&self, root: &Path, opts: &VerifyOptions) -> TuneVerified {
        check::verify::<F>(&root.join(F::NAME).join(drive::TUNE_DIR), opts)
    }

    fn merge_batch(&self, name: &str, shards: &[(PathBuf, ShardManifest)], out: &Path) -> Result<(), ReproError> {
        batch::merge::<F>(name, shards, out)
    }
}
