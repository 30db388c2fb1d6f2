//! How a reproduction is run: the command line's options, as the run-set machinery reads
//! them.

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use super::error::{ReproError, RunError};
use crate::config::{self, ConfigError, SeedRange};
use qdsega::config::Validate;

/// How a reproduction is run (from the command line).
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Output root; results go to `<out>/<name>/`.
    pub out: PathBuf,
    /// A config file replacing the embedded default.
    pub config: Option<PathBuf>,
    /// Overrides the config's figure seed.
    pub seed: Option<u64>,
    /// Overrides the config's multi-seed range.
    pub seeds: Option<Range<u64>>,
    /// Continue an interrupted run from its work directory.
    pub resume: bool,
    /// Run only the K-th of N slices of the run set (1-based K).
    pub shard: Option<(usize, usize)>,
    /// No progress output.
    pub quiet: bool,
    /// Run work whose estimate exceeds [`LONG_WORK_SECONDS`].
    pub allow_long: bool,
}

/// Work estimated longer than this (24 hours, on the threads it gets) is refused unless
/// `--allow-long`.
pub const LONG_WORK_SECONDS: f64 = 86_400.0;

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            out: PathBuf::from("reproductions"),
            config: None,
            seed: None,
            seeds: None,
            resume: false,
            shard: None,
            quiet: false,
            allow_long: false,
        }
    }
}

impl RunOptions {
    /// `<out>/<name>`.
    pub fn dir(&self, name: &str) -> PathBuf {
        self.out.join(name)
    }

    /// `--seed` and `--seeds` applied to a config's figure seed and seed range.
    pub fn apply_seeds(&self, seed: &mut u64, seeds: &mut SeedRange) {
        if let Some(s) = self.seed {
            *seed = s;
        }
        if let Some(r) = &self.seeds {
            *seeds = SeedRange::from_range(r);
        }
    }

    /// `--seed` and `--seeds` refused: `whose` seeds are pre-registered in the config's
    /// `fields`.
    pub fn refuse_seeds(&self, whose: &str, fields: &str) -> Result<(), ReproError> {
        if self.seed.is_some() || self.seeds.is_some() {
            return Err(RunError::SeedsPreRegistered {
                whose: whose.to_owned(),
                fields: fields.to_owned(),
            }
            .into());
        }
        Ok(())
    }

    /// How the run set is executed.
    pub fn execution(&self) -> ExecuteOptions {
        ExecuteOptions {
            resume: self.resume,
            shard: self.shard,
            quiet: self.quiet,
            allow_long: self.allow_long,
        }
    }
}

/// How a run set is executed (from the command line).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ExecuteOptions {
    /// Continue from the work directory.
    pub resume: bool,
    /// Only the K-th of N slices (1-based K).
    pub shard: Option<(usize, usize)>,
    /// No progress output.
    pub quiet: bool,
    /// Run work whose estimate exceeds [`LONG_WORK_SECONDS`].
    pub allow_long: bool,
}

/// Parses `K/N` (1 ≤ K ≤ N).
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let bad = || RunError::Shard(text.to_owned()).to_string();
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The config: `opts.config` merged onto the embedded `default_text` if given, else the
/// embedded text itself.
pub fn load_config<T: DeserializeOwned + Validate>(
    opts: &RunOptions,
    default_name: &str,
    default_text: &str,
) -> Result<T, ConfigError> {
    match &opts.config {
        Some(path) => config::load_onto(path, default_text),
        None => config::parse(default_name, default_text),
    }
}

/// Checks that the output root can be a directory (before any computing): it is one, or
/// it can be created. Nothing is left behind: directories created to find out are removed
/// again (the run creates what it needs when it starts).
pub fn check_out_dir(out: &Path) -> Result<(), ReproError> {
    if out.exists() {
        if !out.is_dir() {
            return Err(RunError::OutNotDir { out: out.to_path_buf() }.into());
        }
        return Ok(());
    }
    let top = first_missing(out);
    std::fs::create_dir_all(out).map_err(|source| RunError::OutUncreatable {
        out: out.to_path_buf(),
        source,
    })?;
    if let Some(top) = top {
        remove_empty_up_to(out, &top);
    }
    Ok(())
}

/// The outermost directory of `path` (itself or one of its parents) that does not exist,
/// if any: what creating `path` creates.
pub(crate) fn first_missing(path: &Path) -> Option<PathBuf> {
    path.ancestors()
        .take_while(|p| !p.as_os_str().is_empty() && !p.exists())
        .last()
        .map(Path::to_path_buf)
}

/// Removes `path` and its parents up to `top` (included) while they are empty directories.
pub(crate) fn remove_empty_up_to(path: &Path, top: &Path) {
    for p in path.ancestors() {
        if std::fs::remove_dir(p).is_err() || p == top {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // RUN.R5: K/N with 1 ≤ K ≤ N.
    #[test]
    fn shards_parse() {
        assert_eq!(parse_shard("3/8"), Ok((3, 8)));
        assert!(parse_shard("0/8").is_err());
        assert!(parse_shard("9/8").is_err());
        assert!(parse_shard("3").is_err());
    }
}
