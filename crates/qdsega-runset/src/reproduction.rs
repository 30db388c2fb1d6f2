//! What a reproduction gives the runner, and the one way every reproduction is run,
//! merged and verified.
//!
//! A reproduction is a [`Reproduction`]: its name (the command line's and the output
//! directory's), its built-in config, how a `--config` file and the seed options make the
//! effective config, and the plan of an effective config. The effective config is what the
//! manifest records; configs that build on another one compose by type ([`OnBase`]), so
//! that `verify` and `merge` read both back typed. [`Entry`] is the same as an object, for
//! the registry of reproductions.

use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::error::ReproError;
use super::execute::{check_start, execute, shard_of, Outcome};
use super::manifest::ShardManifest;
use super::merge::{merge, MergeError};
use super::options::{load_config, RunOptions};
use super::plan::{order, Plan};
use super::verify::{verify_with, Verification, Verified, VerifyOptions};
use crate::budget::{refused, with_driver, Estimate};
use crate::claims::Claim;
use crate::config::{self, config_text};
use qdsega::config::{RangeError, Validate};

/// A reproduction (module docs).
pub trait Reproduction: 'static {
    /// Its name: the command line's and the output directory's.
    const NAME: &'static str;
    /// One line for `--help`.
    const ABOUT: &'static str;
    /// The built-in config (`reproductions/NAME/config.ron`).
    const DEFAULT_CONFIG: &'static str;
    /// What a config file gives (merged field by field onto the built-in one).
    type Input: DeserializeOwned + Validate;
    /// The effective config: what the manifest records and the plan is made of.
    type Config: Serialize + DeserializeOwned + Validate;
    /// The run set.
    type Plan: Plan;

    /// The effective config of `input` under the command line's seed options (refused
    /// where they do not apply).
    fn effective(input: Self::Input, opts: &RunOptions) -> Result<Self::Config, ReproError>;

    /// The plan of an effective config.
    fn plan(cfg: Self::Config) -> Result<Self::Plan, ReproError>;
}

/// A reproduction's own config with the config it builds on: the handstand's (reachable
/// checks its figure run, bodyimage borrows its learner) or the paper-literal one (every arm
/// of the study starts from it). The manifest records both, typed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnBase<C, B> {
    /// The reproduction's own config.
    pub config: C,
    /// The config it builds on.
    pub base: B,
}

impl<C: Validate, B: Validate> Validate for OnBase<C, B> {
    fn validate(&self) -> Result<(), RangeError> {
        self.config.validate().map_err(|e| e.within("config"))?;
        self.base.validate().map_err(|e| e.within("base"))
    }
}

/// The effective config `opts` asks for: its file merged onto the built-in config (or the
/// built-in one), then [`Reproduction::effective`].
pub fn config_of<R: Reproduction>(opts: &RunOptions) -> Result<R::Config, ReproError> {
    let builtin = format!("reproductions/{}/config.ron (built in)", R::NAME);
    let input: R::Input = load_config(opts, &builtin, R::DEFAULT_CONFIG)?;
    R::effective(input, opts)
}

/// The built-in config as its reproduction reads it (no file, no seed options).
pub fn builtin<R: Reproduction>() -> Result<R::Config, ReproError> {
    config_of::<R>(&RunOptions::default())
}

/// The plan of a recorded config text (a manifest's or a shard's).
pub fn recorded<R: Reproduction>(text: &str) -> Result<R::Plan, ReproError> {
    R::plan(config::parse(&format!("the recorded {} config", R::NAME), text)?)
}

/// A budget refusal of reproduction `R`'s effective config `text` (under `opts`) with the
/// config field that drives it named ([`crate::budget`]); any other error as it is.
fn explained<R: Reproduction>(e: ReproError, text: &str, opts: &RunOptions) -> ReproError {
    let Some(limit) = refused(&e) else { return e };
    let Ok(preset) = builtin::<R>().map(|c| config_text(&c)) else {
        return e;
    };
    let exec = opts.execution();
    let threads = rayon::current_num_threads();
    let measure = |t: &str| -> Option<f64> {
        let plan = R::plan(config::parse::<R::Config>("", t).ok()?).ok()?;
        let runs = order(&plan).ok()?;
        Some(Estimate::of(&runs, &shard_of(runs.len(), exec.shard), threads).measure(limit))
    };
    let file = opts
        .config
        .as_ref()
        .map(|p| (p.display().to_string(), qdsega::io::read_text(p).unwrap_or_default()));
    with_driver(
        e,
        limit,
        text,
        &preset,
        file.as_ref().map(|(p, t)| (p.as_str(), t.as_str())),
        measure,
    )
}

/// A reproduction as an object, for the registry.
pub trait Entry: Sync {
    /// The name.
    fn name(&self) -> &'static str;
    /// One line for `--help`.
    fn about(&self) -> &'static str;
    /// Checks that `opts` make a valid config and plan whose work fits the budget (memory,
    /// and the limit of long work unless `--allow-long`), running nothing.
    fn check(&self, opts: &RunOptions) -> Result<(), ReproError>;
    /// Runs it as `opts` says.
    fn reproduce(&self, opts: &RunOptions) -> Result<Outcome, ReproError>;
    /// Its results under `root`, checked, re-judged and re-derived, whatever build made
    /// them ([`crate::verify_dir`]).
    fn verify(&self, root: &Path) -> Verified {
        let opts = VerifyOptions {
            allow_dirty: true,
            ..VerifyOptions::default()
        };
        self.verify_with(root, &opts).verified
    }
    /// [`Entry::verify`], with where they were made checked, and `opts.rerun` runs
    /// re-executed and compared with their records ([`crate::verify_with`]).
    fn verify_with(&self, root: &Path, opts: &VerifyOptions) -> Verification;
    /// Its shards merged into `out` (`shards`: each shard directory with its manifest).
    fn merge(&self, shards: &[(PathBuf, ShardManifest)], out: &Path) -> Result<Vec<Claim>, ReproError>;
}

/// The [`Entry`] of reproduction `R`.
pub struct Registered<R>(PhantomData<fn() -> R>);

impl<R> Registered<R> {
    /// The entry.
    pub const fn new() -> Self {
        Self(PhantomData)
    }
}

impl<R> Default for Registered<R> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: Reproduction> Entry for Registered<R> {
    fn name(&self) -> &'static str {
        R::NAME
    }

    fn about(&self) -> &'static str {
        R::ABOUT
    }

    fn check(&self, opts: &RunOptions) -> Result<(), ReproError> {
        let cfg = config_of::<R>(opts)?;
        let text = config_text(&cfg);
        let plan = R::plan(cfg)?;
        check_start(R::NAME, &plan, &opts.execution(), false).map_err(|e| explained::<R>(e, &text, opts))
    }

    fn reproduce(&self, opts: &RunOptions) -> Result<Outcome, ReproError> {
        let cfg = config_of::<R>(opts)?;
        let text = config_text(&cfg);
        let plan = R::plan(cfg)?;
        execute(R::NAME, &text, &plan, &opts.out, &opts.execution()).map_err(|e| explained::<R>(e, &text, opts))
    }

    fn verify_with(&self, root: &Path, opts: &VerifyOptions) -> Verification {
        verify_with(&root.join(R::NAME), R::NAME, recorded::<R>, opts)
    }

    fn merge(&self, shards: &[(PathBuf, ShardManifest)], out: &Path) -> Result<Vec<Claim>, ReproError> {
        let config = &shards
            .first()
            .ok_or_else(|| MergeError::NoShard {
                name: R::NAME.to_owned(),
            })?
            .1
            .config;
        merge(R::NAME, config, &recorded::<R>(config)?, shards, out)
    }
}
