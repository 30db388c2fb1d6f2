//! Merging the shards of one run set into exactly the files of an unsharded run (module
//! docs of [`super`]); the merged manifest keeps where and when every shard ran.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::error::{fields_text, ReproError};
use super::execute::finish;
use super::lock::DirLock;
use super::manifest::{io_error, now_rfc3339, read_ron, record_path, sha256_hex, ShardManifest, SHARD_MANIFEST, WORK};
use super::plan::{order, Plan, RecordError, Records};
use super::sink::remove_previous_outputs;
use crate::claims::Claim;
use crate::ronfields::differing_fields;

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// No shard given.
    #[error("no shard of {name} given")]
    NoShard {
        /// The reproduction.
        name: String,
    },
    /// A directory that holds no shard manifest.
    #[error("no shard manifest ({SHARD_MANIFEST}) in the directories given")]
    NoShardManifest,
    /// Some directories given hold no shard of a reproduction the others hold.
    #[error("{} of the {given} directories given hold no shard of {name}: {}", .without.len(), .without.join(", "))]
    NotShards {
        /// The reproduction.
        name: String,
        /// Directories given.
        given: usize,
        /// Those without its shard.
        without: Vec<String>,
    },
    /// A shard of another reproduction, config or run set than the first one.
    #[error("{dir} belongs to another config than {first}{} (SHA-256 {theirs}…, expected {expected}…); merge the shards of one config: run every shard with the same --config, --seed and --seeds", fields_text(.fields))]
    OtherConfig {
        /// The shard.
        dir: PathBuf,
        /// The first shard given, whose config the others must have.
        first: PathBuf,
        /// The fields where their configs differ.
        fields: Vec<String>,
        /// Its config hash (short).
        theirs: String,
        /// The first shard's (short).
        expected: String,
    },
    /// A shard of another number of shards.
    #[error("{dir} is shard {shard}/{shards}, the others are of {n}")]
    OtherCount {
        /// The shard.
        dir: PathBuf,
        /// Its K.
        shard: usize,
        /// Its N.
        shards: usize,
        /// The others' N.
        n: usize,
    },
    /// A shard number outside `1..=N`.
    #[error("{dir}: shard {shard} out of 1..={n}")]
    OutOfRange {
        /// The shard.
        dir: PathBuf,
        /// Its K.
        shard: usize,
        /// N.
        n: usize,
    },
    /// One shard given twice.
    #[error("shard {shard}/{n} given twice: {first} and {second}")]
    Twice {
        /// K.
        shard: usize,
        /// N.
        n: usize,
        /// One directory.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// A shard missing.
    #[error("shard {shard}/{n} is missing")]
    Missing {
        /// K.
        shard: usize,
        /// N.
        n: usize,
    },
    /// A shard that does not list every run of its slice.
    #[error("{dir} does not hold every run of shard {shard}/{n}")]
    Incomplete {
        /// The shard.
        dir: PathBuf,
        /// K.
        shard: usize,
        /// N.
        n: usize,
    },
    /// A record file a shard lists that is not there.
    #[error("{path} is missing")]
    RecordMissing {
        /// The record file.
        path: PathBuf,
    },
    /// A record file changed after its shard finished.
    #[error("{path} was changed after its shard finished")]
    RecordChanged {
        /// The record file.
        path: PathBuf,
    },
    /// Shards run by binaries of different commits.
    #[error("the shards ran on different commits ({}); the shards of one run set must run one build: run them again from one commit", .commits.join(", "))]
    Commits {
        /// Each shard with its commit, in words.
        commits: Vec<String>,
    },
    /// `--out` into a shard's directory.
    #[error("--out {out}: {dir} holds a shard; merge into another directory (a merge there would remove the shard's manifest)")]
    IntoShard {
        /// The output root.
        out: PathBuf,
        /// The shard directory there.
        dir: PathBuf,
    },
}

/// Reads the shard manifests of `shards` for reproduction `name` (those that have one).
pub fn read_shards(name: &str, shards: &[PathBuf]) -> Result<Vec<(PathBuf, ShardManifest)>, ReproError> {
    let mut out = Vec::new();
    for s in shards {
        let p = s.join(name).join(SHARD_MANIFEST);
        if p.exists() {
            out.push((s.join(name), read_ron::<ShardManifest>(&p)?));
        }
    }
    Ok(out)
}

/// Whether `a` and `b` name one directory (compared canonically where they exist).
fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// A commit in messages: its first 12 characters, or that the build was outside git.
pub(crate) fn short_commit(commit: &Option<String>) -> String {
    commit
        .as_deref()
        .map_or("none (built outside a git checkout)".to_owned(), |c| {
            c.chars().take(12).collect()
        })
}

/// Merges the shard directories of reproduction `name` into `<out>/<name>/` (module docs of
/// [`super`]). `plan` must be the plan of `config`, the config the shards name (see
/// [`ShardManifest::config`]).
pub fn merge(
    name: &str,
    config: &str,
    plan: &dyn Plan,
    shards: &[(PathBuf, ShardManifest)],
    out: &Path,
) -> Result<Vec<Claim>, ReproError> {
    let started = (Instant::now(), now_rfc3339());
    let hash = sha256_hex(config.as_bytes());
    let runs = order(plan)?;
    let Some((first_dir, first)) = shards.first() else {
        return Err(MergeError::NoShard { name: name.to_owned() }.into());
    };
    let n = first.shards;
    let mut seen: Vec<Option<PathBuf>> = vec![None; n];
    for (dir, m) in shards {
        if m.reproduction != name || m.config_sha256 != hash || m.runs != runs.len() {
            return Err(MergeError::OtherConfig {
                dir: dir.clone(),
                first: first_dir.clone(),
                fields: differing_fields(&m.config, config).unwrap_or_default(),
                theirs: m.config_sha256.chars().take(12).collect(),
                expected: hash.chars().take(12).collect(),
            }
            .into());
        }
        if m.shards != n {
            return Err(MergeError::OtherCount {
                dir: dir.clone(),
                shard: m.shard,
                shards: m.shards,
                n,
            }
            .into());
        }
        if m.shard == 0 || m.shard > n {
            return Err(MergeError::OutOfRange {
                dir: dir.clone(),
                shard: m.shard,
                n,
            }
            .into());
        }
        if let Some(other) = &seen[m.shard - 1] {
            return Err(MergeError::Twice {
                shard: m.shard,
                n,
                first: other.clone(),
                second: dir.clone(),
            }
            .into());
        }
        seen[m.shard - 1] = Some(dir.clone());
    }
    if let Some(k) = seen.iter().position(Option::is_none) {
        return Err(MergeError::Missing { shard: k + 1, n }.into());
    }
    let mut ran: Vec<_> = shards.iter().map(|(_, m)| m.ran.clone()).collect();
    ran.sort_by_key(|r| r.shard);
    if ran.iter().any(|r| r.commit != ran[0].commit) {
        return Err(MergeError::Commits {
            commits: ran
                .iter()
                .map(|r| format!("shard {}/{}: {}", r.shard, r.shards, short_commit(&r.commit)))
                .collect(),
        }
        .into());
    }
    let mut works: Vec<Option<PathBuf>> = vec![None; runs.len()];
    for (dir, m) in shards {
        let expected: Vec<usize> = (0..runs.len()).filter(|i| i % n == m.shard - 1).collect();
        let listed: Vec<usize> = m.records.iter().map(|r| r.0).collect();
        if listed != expected {
            return Err(MergeError::Incomplete {
                dir: dir.clone(),
                shard: m.shard,
                n,
            }
            .into());
        }
        for (i, sha) in &m.records {
            let p = record_path(&dir.join(WORK), *i);
            let missing = || MergeError::RecordMissing { path: p.clone() };
            let bytes = std::fs::read(&p).map_err(|_| missing())?;
            if &sha256_hex(&bytes) != sha {
                return Err(MergeError::RecordChanged { path: p }.into());
            }
            let (g, k) = runs[*i];
            if !g.is_stored(k, &dir.join(WORK), &hash)? {
                return Err(missing().into());
            }
            works[*i] = Some(dir.join(WORK));
        }
    }
    let works: Vec<PathBuf> = works
        .into_iter()
        .enumerate()
        .map(|(i, w)| w.ok_or(RecordError::Missing { index: i }))
        .collect::<Result<_, _>>()?;
    let records = Records::new(works, &hash);
    let dir = out.join(name);
    if dir.join(SHARD_MANIFEST).exists() || shards.iter().any(|(d, _)| same_dir(d, &dir)) {
        return Err(MergeError::IntoShard {
            out: out.to_path_buf(),
            dir,
        }
        .into());
    }
    let lock = DirLock::acquire(&dir)?;
    remove_previous_outputs(&dir)?;
    let work = dir.join(WORK);
    std::fs::create_dir_all(&work).map_err(io_error(&work))?;
    lock.ensure_held()?;
    let claims = finish(name, config, plan, &records, &dir, runs.len(), started, Some(ran))?;
    // The merge's own journal; an earlier run's work, if any, is left as it was.
    let _ = std::fs::remove_file(work.join(super::sink::JOURNAL));
    let _ = std::fs::remove_dir(&work);
    Ok(claims)
}
