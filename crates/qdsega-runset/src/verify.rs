//! `qdsega verify` of one reproduction's directory: the manifest, every file's hash, every
//! claim re-judged from the written records, every output re-derived from the records file
//! and compared byte for byte, where the results were made ([`crate::provenance`]), and
//! (`--rerun K`) K runs re-executed and their records compared byte for byte with the
//! records file's.
//!
//! `verify` judges the outputs the manifest lists, which must be exactly the files the
//! writers write; any other file in the directory (a user's notes, the config) is not an
//! output: it is ignored, and said to be.
//!
//! What each check catches: the hashes, any edit of a file the manifest was not rewritten
//! for; re-judging, a `claims.csv` that does not follow from the tables; re-deriving, a
//! table or figure (`generations.csv`, `seeds.csv`, an SVG, …) that does not follow from
//! the records, however carefully its hash was recomputed; rerunning, records that the
//! code does not produce. The figure run is always among the reruns, so forged figure data
//! cannot hide behind records forged to match it. The other reruns are drawn from a seed of
//! the operating system's entropy (printed, so that `--rerun-seed S` repeats the draw), never
//! from the files, which a forger writes; `--rerun all` re-executes every run.

use std::path::Path;

use rayon::prelude::*;

use super::error::ReproError;
use super::execute::records_text;
use super::manifest::{
    gunzip, gzip, read_ron, sha256_hex, Manifest, MANIFEST, RECORDS, RECORDS_HEADER, SHARD_MANIFEST, WORK,
};
use super::plan::{order, Group, Plan, Records};
use super::provenance::Provenance;
use super::sink::Sink;
use crate::claims::Claim;

/// `qdsega verify --rerun K`: how many runs to re-execute, and the seed of their draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rerun {
    /// Runs to re-execute; the figure run (or run 0 where there is none) is always one of
    /// them. 0: none; [`Rerun::ALL`]: every run.
    pub count: usize,
    /// Seed of the draw (a seeded ChaCha stream, [`rerun_picks`]).
    pub seed: u64,
}

impl Rerun {
    /// `count` that reruns every run (`--rerun all`).
    pub const ALL: usize = usize::MAX;

    /// `count` runs drawn with a seed from the operating system's entropy
    /// ([`entropy_seed`]).
    pub fn drawn(count: usize) -> Self {
        Self {
            count,
            seed: entropy_seed(),
        }
    }
}

/// A seed nobody chose: 8 bytes of the operating system's entropy (`/dev/urandom`; where
/// there is none, the randomly keyed hasher the standard library seeds from it).
pub fn entropy_seed() -> u64 {
    use std::io::Read;
    let mut bytes = [0u8; 8];
    let read = std::fs::File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut bytes));
    match read {
        Ok(()) => u64::from_le_bytes(bytes),
        Err(_) => {
            use std::hash::{BuildHasher, Hasher};
            let mut h = std::collections::hash_map::RandomState::new().build_hasher();
            h.write_u128(
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.as_nanos()),
            );
            h.finish()
        }
    }
}

/// What `verify` is asked to do beyond checking the files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VerifyOptions {
    /// Runs to re-execute.
    pub rerun: Rerun,
    /// Let results made by a dirty build through (`--allow-dirty`).
    pub allow_dirty: bool,
}

/// What [`verify_with`] found and did.
#[derive(Debug)]
pub struct Verification {
    /// The verdict.
    pub verified: Verified,
    /// The labels of the runs re-executed (their records identical).
    pub reran: Vec<String>,
    /// Where the results were made and are checked (where the manifest could be read).
    pub provenance: Option<Provenance>,
    /// What was not judged, and why (files the manifest does not list; unknown shard
    /// provenance).
    pub notes: Vec<String>,
}

/// The runs `--rerun` re-executes, in run-set order: the figure runs (checkpointed; run 0
/// where none is), then a seeded draw without replacement from the others, `count` in all
/// (or every run, if there are fewer).
pub fn rerun_picks(runs: &[(&dyn Group, usize)], count: usize, seed: u64) -> Vec<usize> {
    if count == 0 || runs.is_empty() {
        return Vec::new();
    }
    let mut picks: Vec<usize> = (0..runs.len()).filter(|&i| runs[i].0.checkpointed(runs[i].1)).collect();
    if picks.is_empty() {
        picks.push(0);
    }
    let rest: Vec<usize> = (0..runs.len()).filter(|i| !picks.contains(i)).collect();
    let more = count.saturating_sub(picks.len()).min(rest.len());
    let mut rng = qdsega::rng::stream(seed, 0);
    picks.extend(
        rand::seq::index::sample(&mut rng, rest.len(), more)
            .into_iter()
            .map(|j| rest[j]),
    );
    picks.sort_unstable();
    picks
}

/// The first line where `a` and `b` differ (1-based), its column (1-based, in characters)
/// and an excerpt of each line around it.
fn first_difference(a: &str, b: &str) -> Option<(usize, usize, String, String)> {
    let (la, lb): (Vec<&str>, Vec<&str>) = (a.split('\n').collect(), b.split('\n').collect());
    let n = la.len().max(lb.len());
    (0..n).find_map(|i| {
        let (x, y) = (la.get(i).copied().unwrap_or(""), lb.get(i).copied().unwrap_or(""));
        if x == y && i < la.len() && i < lb.len() {
            return None;
        }
        let col = x.chars().zip(y.chars()).take_while(|(p, q)| p == q).count();
        Some((
            i + 1,
            col + 1,
            excerpt(x, col, i < la.len()),
            excerpt(y, col, i < lb.len()),
        ))
    })
}

/// Up to 60 characters of `line` from a little before character `col`, quoted (or `no
/// such line`).
fn excerpt(line: &str, col: usize, exists: bool) -> String {
    if !exists {
        return "no such line".to_owned();
    }
    let start = col.saturating_sub(20);
    let total = line.chars().count();
    let text: String = line.chars().skip(start).take(60).collect();
    let pre = if start > 0 { "…" } else { "" };
    let post = if start + 60 < total { "…" } else { "" };
    format!("`{pre}{text}{post}`")
}

/// "`path`: line L, column C: the file has X, <what> gives Y".
fn difference(path: &Path, file: &str, derived: &str, what: &str) -> String {
    match first_difference(file, derived) {
        Some((line, col, a, b)) => format!(
            "{}: line {line}, column {col}: the file has {a}, {what} gives {b}",
            path.display()
        ),
        None => format!("{}: differs from what {what} gives", path.display()),
    }
}

/// The files of `dir` the manifest does not list, in name order: every file but the
/// manifest, the reproduction's own `config.ron` and hidden files (the lock, temporary
/// files); subdirectories (`variants/`, `study/`) are other results, not files of these.
fn unlisted_files(dir: &Path, m: &Manifest) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .filter(|e| e.path().is_file())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n != MANIFEST && n != "config.ron" && !n.starts_with('.'))
                .filter(|n| !m.files.iter().any(|f| &f.0 == n))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// "`path`: …" for an output that differs from what the records re-derive; a gzip file is
/// compared as its text.
fn output_difference(path: &Path, on_disk: &[u8], derived: &[u8]) -> String {
    let what = "re-deriving it from the records";
    if path.extension().is_some_and(|e| e == "gz") {
        if let (Ok(a), Ok(b)) = (gunzip(on_disk, path), gunzip(derived, path)) {
            if a == b {
                return format!(
                    "{}: the same text as {what} gives, compressed otherwise (not written by this writer)",
                    path.display()
                );
            }
            return difference(path, &a, &b, what);
        }
    }
    difference(
        path,
        &String::from_utf8_lossy(on_disk),
        &String::from_utf8_lossy(derived),
        what,
    )
}

/// What [`verify_dir`] found.
#[derive(Debug)]
pub enum Verified {
    /// The claims, re-judged and equal to `claims.csv`.
    Claims(Vec<Claim>),
    /// Missing, incomplete, corrupt or tampered results, in words.
    Broken(String),
}

/// Checks `<dir>`, the results of reproduction `name`: a complete manifest, every file's
/// hash, claims re-judged from the records equal to `claims.csv`, and every output
/// re-derived from the records file equal to the file (module docs), whatever build made
/// them. `plan_of` builds the plan from the manifest's config.
pub fn verify_dir<P: Plan>(dir: &Path, name: &str, plan_of: impl Fn(&str) -> Result<P, ReproError>) -> Verified {
    let opts = VerifyOptions {
        allow_dirty: true,
        ..VerifyOptions::default()
    };
    verify_with(dir, name, plan_of, &opts).verified
}

/// [`verify_dir`], with where the results were made checked (shards of one commit; a
/// dirty build's results refused unless `opts.allow_dirty`), then `opts.rerun` runs
/// re-executed and their records compared byte for byte with the records file's.
pub fn verify_with<P: Plan>(
    dir: &Path,
    name: &str,
    plan_of: impl Fn(&str) -> Result<P, ReproError>,
    opts: &VerifyOptions,
) -> Verification {
    let mut provenance = None;
    let mut notes = Vec::new();
    let verified = check(dir, name, plan_of, opts, &mut provenance, &mut notes);
    let (verified, reran) = match verified {
        Ok((claims, reran)) => (Verified::Claims(claims), reran),
        Err(why) => (Verified::Broken(why), Vec::new()),
    };
    Verification {
        verified,
        reran,
        provenance,
        notes,
    }
}

/// The checks of [`verify_with`]: the claims and the labels of the runs reran, or what is
/// broken.
fn check<P: Plan>(
    dir: &Path,
    name: &str,
    plan_of: impl Fn(&str) -> Result<P, ReproError>,
    opts: &VerifyOptions,
    provenance: &mut Option<Provenance>,
    notes: &mut Vec<String>,
) -> Result<(Vec<Claim>, Vec<String>), String> {
    let mp = dir.join(MANIFEST);
    let m = read_manifest(dir, &mp)?;
    let p = Provenance::of(&m);
    notes.extend(p.note());
    *provenance = Some(p.clone());
    if let Some(commits) = p.mixed_commits() {
        return Err(format!(
            "{}: its shards ran on different commits ({commits}); the shards of one run set must run one build: run them again from one commit and merge them",
            mp.display()
        ));
    }
    check_hashes(dir, &mp, &m)?;
    let plan = plan_of(&m.config).map_err(|e| format!("{}: the manifest's config does not load: {e}", mp.display()))?;
    let order = order(&plan).map_err(|e| format!("{}: {e}", mp.display()))?;
    let runs = order.len();
    if m.reproduction != name || m.runs != runs {
        return Err(format!(
            "{}: the manifest does not describe this reproduction's run set (its name or number of runs differ)",
            mp.display()
        ));
    }
    let unlisted = unlisted_files(dir, &m);
    if !unlisted.is_empty() {
        notes.push(format!(
            "ignored {} file(s) the manifest does not list (not outputs): {}",
            unlisted.len(),
            unlisted.join(", ")
        ));
    }
    let claims = rejudged_claims(dir, &plan)?;
    let lines = read_records(dir, &mp, &m, runs)?;
    check_outputs(dir, &mp, &m, &plan, &lines)?;
    if p.dirty() && !opts.allow_dirty {
        return Err(format!(
            "{}: made by a dirty build ({}): no commit holds the code that made these results; regenerate them from a clean checkout, or give --allow-dirty to check them anyway",
            mp.display(),
            p.made.describe()
        ));
    }
    let labels = rerun_runs(dir, &order, &lines, opts)?;
    Ok((claims, labels))
}

/// The manifest `mp` of `dir`, or why there is none to check.
fn read_manifest(dir: &Path, mp: &Path) -> Result<Manifest, String> {
    if !mp.exists() {
        return Err(if dir.join(WORK).exists() || dir.join(SHARD_MANIFEST).exists() {
            format!(
                "{}: incomplete run (no manifest; a run or shard did not finish)",
                dir.display()
            )
        } else {
            format!("{}: no results (missing {MANIFEST})", dir.display())
        });
    }
    read_ron(mp).map_err(|e| format!("corrupt manifest: {e}"))
}

/// Every file the manifest lists has the hash it records, and so has its config.
fn check_hashes(dir: &Path, mp: &Path, m: &Manifest) -> Result<(), String> {
    if sha256_hex(m.config.as_bytes()) != m.config_sha256 {
        return Err(format!("{}: the config was changed after the run", mp.display()));
    }
    for (name, sha) in &m.files {
        match std::fs::read(dir.join(name)) {
            Ok(bytes) if &sha256_hex(&bytes) == sha => {}
            Ok(_) => {
                return Err(format!(
                    "{}: changed after the run (hash differs)",
                    dir.join(name).display()
                ))
            }
            Err(_) => return Err(format!("{}: missing", dir.join(name).display())),
        }
    }
    Ok(())
}

/// The claims re-judged from the records, if `claims.csv` holds exactly them.
fn rejudged_claims<P: Plan>(dir: &Path, plan: &P) -> Result<Vec<Claim>, String> {
    let written = crate::claims::read(&dir.join("claims.csv")).map_err(|e| e.to_string())?;
    match plan.rejudge(dir) {
        Ok(rejudged) if rejudged == written => Ok(rejudged),
        Ok(rejudged) => {
            let diff = rejudged
                .iter()
                .zip(&written)
                .find(|(a, b)| a != b)
                .map(|(a, b)| {
                    format!(
                        "{}: records say `{}` ({}), claims.csv says `{}` ({})",
                        a.id, a.measured, a.verdict, b.measured, b.verdict
                    )
                })
                .unwrap_or_else(|| format!("{} claims re-judged, {} in claims.csv", rejudged.len(), written.len()));
            Err(format!(
                "{}: claims.csv does not follow from the records: {diff}",
                dir.display()
            ))
        }
        Err(e) => Err(format!("{}: cannot re-judge: {e}", dir.display())),
    }
}

/// The record lines of `dir`'s records file, one per run of the run set.
fn read_records(dir: &Path, mp: &Path, m: &Manifest, runs: usize) -> Result<Vec<String>, String> {
    let rp = dir.join(RECORDS);
    if !m.files.iter().any(|f| f.0 == RECORDS) {
        return Err(format!(
            "{}: the manifest lists no {RECORDS}, so no output can be re-derived (results written before records were kept: regenerate them)",
            mp.display()
        ));
    }
    let bytes = std::fs::read(&rp).map_err(|e| format!("{}: {e}", rp.display()))?;
    let text = gunzip(&bytes, &rp).map_err(|e| e.to_string())?;
    let mut lines = text.lines();
    if lines.next() != Some(RECORDS_HEADER) {
        return Err(format!("{}: line 1: not a records file (wrong header)", rp.display()));
    }
    let lines: Vec<String> = lines.map(str::to_owned).collect();
    if lines.len() != runs {
        return Err(format!(
            "{}: {} records for a run set of {runs} runs",
            rp.display(),
            lines.len()
        ));
    }
    Ok(lines)
}

/// Every output re-derived from the records and compared byte for byte with its file; the
/// writers write exactly the files the manifest lists.
fn check_outputs<P: Plan>(dir: &Path, mp: &Path, m: &Manifest, plan: &P, lines: &[String]) -> Result<(), String> {
    let records = Records::from_lines(lines.to_vec());
    let mut sink = Sink::in_memory(dir);
    let derived = records_text(plan, &records)
        .and_then(|t| gzip(&t))
        .and_then(|z| sink.bytes(RECORDS, &z))
        .and_then(|()| plan.write(&records, &mut sink));
    if let Err(e) = derived {
        return Err(format!(
            "{}: the outputs cannot be re-derived from the records: {e}",
            dir.display()
        ));
    }
    if let Some((file, _)) = sink.contents().find(|(n, _)| !m.files.iter().any(|f| f.0 == *n)) {
        return Err(format!(
            "{}: the manifest does not describe this reproduction's outputs: the writers write {}, which it does not list",
            mp.display(),
            dir.join(file).display()
        ));
    }
    for (file, bytes) in sink.contents() {
        let path = dir.join(file);
        let on_disk = std::fs::read(&path).unwrap_or_default();
        if on_disk != bytes {
            return Err(output_difference(&path, &on_disk, bytes));
        }
    }
    if let Some((file, _)) = m.files.iter().find(|f| !sink.contents().any(|(n, _)| n == f.0)) {
        return Err(format!(
            "{}: listed in the manifest, but the writers do not write it",
            dir.join(file).display()
        ));
    }
    Ok(())
}

/// The runs `opts.rerun` draws, re-executed and compared with their record lines; the
/// labels of those that agree.
fn rerun_runs(
    dir: &Path,
    order: &[(&dyn Group, usize)],
    lines: &[String],
    opts: &VerifyOptions,
) -> Result<Vec<String>, String> {
    let rp = dir.join(RECORDS);
    let picks = rerun_picks(order, opts.rerun.count, opts.rerun.seed);
    let reran: Vec<(usize, Result<String, ReproError>)> = picks
        .par_iter()
        .map(|&i| (i, order[i].0.rerun_line(order[i].1)))
        .collect();
    let mut labels = Vec::new();
    for (i, line) in reran {
        let (g, k) = order[i];
        let label = format!("run {i} ({})", g.label(k));
        match line {
            Ok(line) if line == lines[i] => labels.push(label),
            Ok(line) => {
                let (_, col, a, b) = first_difference(&lines[i], &line).unwrap_or_default();
                return Err(format!(
                    "{}: line {}, column {col}: the file has {a}, rerunning {label} gives {b}",
                    rp.display(),
                    i + 2
                ));
            }
            Err(e) => return Err(format!("{label} cannot be rerun: {e}")),
        }
    }
    Ok(labels)
}
