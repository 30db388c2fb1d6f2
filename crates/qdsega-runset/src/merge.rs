//! Merging the shards of one run set into exactly the files of an unsharded run (module
//! docs of [`super`]); the merged manifest keeps where and when every shard ran.

use std::path::{Path, PathBuf};
use std::time::Instant;

pub use super::error::MergeError;
use super::error::ReproError;
use super::execute::finish;
use super::lock::DirLock;
use super::manifest::{io_error, now_rfc3339, read_ron, record_path, sha256_hex, ShardManifest, SHARD_MANIFEST, WORK};
use super::plan::{order, Plan, RecordError, Records};
use super::sink::remove_previous_outputs;
use crate::claims::Claim;
use crate::ronfields::differing_fields;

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
