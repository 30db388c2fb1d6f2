//! Run sets: a reproduction as an ordered list of independent runs, executed, resumed,
//! sharded and merged by one runner, then handed to writers that run once.
//!
//! A [`Plan`] is computed from a reproduction's effective config alone: its runs
//! ([`Plan::specs`], each seeded from its own spec, never from a shard or a thread), how to
//! run one ([`Plan::run`]), and the writers ([`Plan::write`]) that turn every record, in
//! run-set order, into the reproduction's files and claims. [`Plan::rejudge`] recomputes the
//! claims from the written files alone (`qdsega verify`).
//!
//! # Directory layout
//!
//! `<out>/<name>/` holds the outputs and, last, the manifest `run.ron` ([`Manifest`]: the
//! effective config, crate version, git commit when known, start and end time, wall time
//! and the SHA-256 of every output file). A directory without a manifest is an incomplete
//! run. While a run is under way:
//!
//! * `.lock` holds the owner's pid: a second run into the same directory is refused
//!   ([`RunError::Locked`]); a lock whose process is gone is taken over;
//! * `work/plan.ron` names the config (its SHA-256) the partial results belong to;
//! * `work/runs/NNNNN.ron` holds each finished run's record, written atomically as soon as
//!   the run ends, so a crash loses only the runs under way;
//! * `work/checkpoint-NNNNN.ron` is a run's own resumable state (the figure run's, saved
//!   after every generation).
//!
//! A fresh run (no `--resume`) first removes the manifest, the reproduction's previous
//! outputs and the work directory, so old and new results never mix. `--resume` keeps the
//! work directory, refuses it if it belongs to another config, skips the finished runs and
//! continues the unfinished ones from their checkpoints; resuming a finished run is a no-op
//! that says so. When every record is in, the writers run, the manifest is written and the
//! work directory is removed.
//!
//! # Shards
//!
//! `--shard K/N` runs the runs whose index `i` has `i mod N = K - 1`, keeps their records in
//! `<out>/<name>/work/` and writes `<out>/<name>/shard.ron` ([`ShardManifest`]) instead of
//! outputs. [`merge`] checks that shards `1..=N` of one config are all there, complete and
//! intact, and feeds their records to the same writers: a merge writes exactly the files of
//! an unsharded run.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime};

use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::claims::Claim;
use crate::io::{read_text, write_atomic, IoError};
use crate::repro::ReproError;

/// The manifest's file name.
pub const MANIFEST: &str = "run.ron";
/// The shard manifest's file name.
pub const SHARD_MANIFEST: &str = "shard.ron";
/// The lock file's name.
pub const LOCK: &str = ".lock";
/// The work directory's name.
pub const WORK: &str = "work";

/// A reproduction as a run set (module docs).
pub trait Plan: Sync {
    /// Everything one run needs.
    type Spec: Serialize + DeserializeOwned + Clone + PartialEq + std::fmt::Debug + Send + Sync;
    /// What one run returns.
    type Record: Serialize + DeserializeOwned + Send + Sync;

    /// The reproduction's name: its directory under the output root.
    fn name(&self) -> &'static str;

    /// The effective config as RON text: written into the manifest, hashed to tie partial
    /// results and shards to it.
    fn config_ron(&self) -> String;

    /// The runs, in run-set order.
    fn specs(&self) -> Vec<Self::Spec>;

    /// Runs one spec. A long run may save its own state to `checkpoint` and must continue
    /// from it when the file is there (the result must equal an uninterrupted run).
    fn run(&self, spec: &Self::Spec, checkpoint: &Path) -> Result<Self::Record, ReproError>;

    /// A rough cost of one run on one core of this machine: for the time estimate printed
    /// before long runs and the refusal of work whose memory cannot fit.
    fn cost(&self, _spec: &Self::Spec) -> RunCost {
        RunCost {
            seconds: 1.0,
            bytes: 0.0,
        }
    }

    /// Whether `spec` saves checkpoints (and so needs its checkpoint path kept).
    fn checkpointed(&self, _spec: &Self::Spec) -> bool {
        false
    }

    /// A short label of a run for progress and errors.
    fn label(&self, spec: &Self::Spec) -> String {
        format!("{spec:?}")
    }

    /// File names (relative to `<out>/<name>/`) the writers produce; a fresh run removes
    /// them first.
    fn outputs(&self) -> Vec<String>;

    /// Writes every output from all records, in run-set order; returns the claims (written
    /// to `claims.csv` among the outputs).
    fn write(&self, specs: &[Self::Spec], records: &[Self::Record], dir: &Path) -> Result<Vec<Claim>, ReproError>;

    /// Recomputes the claims from the files in `dir` alone.
    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError>;
}

/// A run's rough cost ([`Plan::cost`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunCost {
    /// Seconds on one core.
    pub seconds: f64,
    /// Peak memory, bytes.
    pub bytes: f64,
}

/// Memory the machine can give (MemAvailable of `/proc/meminfo`), bytes, where it tells.
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Checks that `todo` runs fit in memory with `threads` at once, and prints the time
/// estimate of long work (over a minute).
fn check_budget<P: Plan>(plan: &P, specs: &[P::Spec], todo: &[usize], quiet: bool) -> Result<(), ReproError> {
    let threads = rayon::current_num_threads().max(1) as f64;
    let costs: Vec<RunCost> = todo.iter().map(|&i| plan.cost(&specs[i])).collect();
    let mut peak: Vec<f64> = costs.iter().map(|c| c.bytes).collect();
    peak.sort_by(|a, b| b.total_cmp(a));
    let need: f64 = peak.iter().take(threads as usize).sum();
    if let Some(have) = available_memory() {
        if !need.is_finite() || need > 0.8 * have {
            return Err(RunError::TooBig {
                need_gib: need / f64::from(1u32 << 30),
                have_gib: have / f64::from(1u32 << 30),
                threads: threads as usize,
            }
            .into());
        }
    }
    let seconds: f64 = costs.iter().map(|c| c.seconds).sum::<f64>() / threads;
    if !quiet && seconds > 60.0 {
        let (v, unit) = if seconds > 2.0 * 86_400.0 {
            (seconds / 86_400.0, "days")
        } else if seconds > 2.0 * 3600.0 {
            (seconds / 3600.0, "hours")
        } else {
            (seconds / 60.0, "minutes")
        };
        eprintln!(
            "{}: {} runs on {} threads: roughly {v:.1} {unit} (a coarse estimate; --shard K/N splits the work, --resume continues it)",
            plan.name(),
            todo.len(),
            threads
        );
    }
    Ok(())
}

/// Why a run set could not be run, merged or verified.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Another process holds the directory's lock.
    #[error("{dir} is being written by another run (pid {pid}); wait for it to finish, or remove {lock} if that process is gone")]
    Locked {
        /// The directory.
        dir: PathBuf,
        /// The owner's pid.
        pid: String,
        /// The lock file.
        lock: PathBuf,
    },
    /// Partial results of another config are in the way of `--resume`.
    #[error("{dir} holds partial results of another config (SHA-256 {theirs}, this run {ours}); resume with the same config and seeds, or run without --resume to start over")]
    ConfigMismatch {
        /// The work directory.
        dir: PathBuf,
        /// Its config hash.
        theirs: String,
        /// This run's config hash.
        ours: String,
    },
    /// A shard set that cannot be merged.
    #[error("cannot merge: {0}")]
    Merge(String),
    /// The runs cannot fit in memory.
    #[error("the work cannot fit: about {need_gib:.1} GiB for {threads} runs at once, {have_gib:.1} GiB available; make the population or the number of generations smaller, or run fewer threads (--jobs)")]
    TooBig {
        /// Estimated need, GiB.
        need_gib: f64,
        /// Available, GiB.
        have_gib: f64,
        /// Runs at once.
        threads: usize,
    },
    /// A `--shard` argument out of range.
    #[error("--shard {0}: write K/N with 1 <= K <= N, e.g. 3/8")]
    Shard(String),
}

/// How a run set is executed (from the command line).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Execution {
    /// Continue from the work directory.
    pub resume: bool,
    /// Only the K-th of N slices (1-based K).
    pub shard: Option<(usize, usize)>,
    /// No progress output.
    pub quiet: bool,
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

/// The manifest of a finished reproduction (`run.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The reproduction.
    pub reproduction: String,
    /// Crate version that wrote it.
    pub version: String,
    /// Git commit of the working tree, when known.
    pub commit: Option<String>,
    /// SHA-256 of `config`.
    pub config_sha256: String,
    /// The effective config, as RON.
    pub config: String,
    /// Runs in the run set.
    pub runs: usize,
    /// Start of the run (RFC 3339, UTC).
    pub started: String,
    /// End of the run.
    pub finished: String,
    /// Wall time, seconds (of the run that wrote the outputs; a merge's own).
    pub wall_seconds: f64,
    /// Every output file (relative path) with its SHA-256, in name order.
    pub files: Vec<(String, String)>,
}

/// The manifest of one shard (`shard.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardManifest {
    /// The reproduction.
    pub reproduction: String,
    /// SHA-256 of `config`.
    pub config_sha256: String,
    /// The effective config, as RON.
    pub config: String,
    /// This shard, 1-based.
    pub shard: usize,
    /// Shards in all.
    pub shards: usize,
    /// Runs in the whole run set.
    pub runs: usize,
    /// The run indices of this shard with the SHA-256 of each record file.
    pub records: Vec<(usize, String)>,
}

/// What the work directory says it belongs to (`work/plan.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct WorkPlan {
    reproduction: String,
    config_sha256: String,
    runs: usize,
}

/// One stored record (`work/runs/NNNNN.ron`).
#[derive(Debug, Serialize, Deserialize)]
struct Stored<S, R> {
    config_sha256: String,
    index: usize,
    spec: S,
    record: R,
}

/// Hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    format!("{:x}", Sha256::digest(bytes))
}

fn now_rfc3339() -> String {
    humantime::format_rfc3339_seconds(SystemTime::now()).to_string()
}

/// The git commit of the current directory's checkout, if `git` answers.
pub fn git_commit() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_owned();
    if s.is_empty() {
        return None;
    }
    // Only the code and the built-in configs count: the results a run rewrites are tracked
    // files too, and would mark every regenerated manifest dirty.
    let dirty = std::process::Command::new("git")
        .args([
            "status",
            "--porcelain",
            "--untracked-files=no",
            "--",
            ":/src",
            ":/Cargo.toml",
            ":/Cargo.lock",
            ":/reproductions/*/config.ron",
        ])
        .stderr(std::process::Stdio::null())
        .output()
        .ok()
        .is_some_and(|o| !o.stdout.is_empty());
    Some(if dirty {
        format!("{s} (with uncommitted changes)")
    } else {
        s
    })
}

fn ron_text<T: Serialize>(value: &T) -> Result<String, ReproError> {
    ron::ser::to_string_pretty(value, ron::ser::PrettyConfig::default()).map_err(|e| ReproError::Other(e.to_string()))
}

fn read_ron<T: DeserializeOwned>(path: &Path) -> Result<T, ReproError> {
    let text = read_text(path)?;
    ron::from_str(&text).map_err(|e| ReproError::Other(format!("{}: unreadable: {e}", path.display())))
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ReproError + '_ {
    move |e| ReproError::Io(IoError::new(path, e))
}

/// Whether process `pid` is alive (where `/proc` tells; elsewhere assumed alive).
fn pid_alive(pid: &str) -> bool {
    let proc = Path::new("/proc");
    if !proc.is_dir() {
        return true;
    }
    pid.parse::<u32>().is_ok_and(|p| proc.join(p.to_string()).exists())
}

/// The exclusive right to write one output directory; released on drop.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
}

impl DirLock {
    /// Takes the lock of `dir` (creating it), or says who holds it. The lock file appears
    /// with its pid already in it (written to a temporary file, then hard-linked into place),
    /// so no other process can read it empty. The output directory must be on a file system
    /// with hard links (any local Unix one); elsewhere this is an I/O error naming the lock.
    pub fn acquire(dir: &Path) -> Result<Self, ReproError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let path = dir.join(LOCK);
        // Unique per call, so that two writers in one process never share a temporary file.
        static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        // (`.NAME.tmp-PID`, the form `remove_stale_temp_files` reads.)
        let tmp = dir.join(format!(".lock-{call}.tmp-{}", std::process::id()));
        std::fs::write(&tmp, std::process::id().to_string()).map_err(io(&tmp))?;
        let result = (|| {
            for _ in 0..2 {
                match std::fs::hard_link(&tmp, &path) {
                    Ok(()) => return Ok(Self { path: path.clone() }),
                    Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                        let pid = std::fs::read_to_string(&path).unwrap_or_default().trim().to_owned();
                        // Our own pid counts too: two writers in one process are still two.
                        if pid_alive(&pid) {
                            return Err(RunError::Locked {
                                dir: dir.to_path_buf(),
                                pid,
                                lock: path.clone(),
                            }
                            .into());
                        }
                        // The owner is gone (killed): the lock is stale.
                        std::fs::remove_file(&path).map_err(io(&path))?;
                    }
                    Err(e) => return Err(io(&path)(e)),
                }
            }
            Err(ReproError::Other(format!("{}: cannot take the lock", path.display())))
        })();
        let _ = std::fs::remove_file(&tmp);
        result
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Removes temporary files (`.NAME.tmp-PID`) of processes that are gone, in `dir` and its
/// subdirectories.
pub fn remove_stale_temp_files(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            remove_stale_temp_files(&p);
            continue;
        }
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some((_, pid)) = name.rsplit_once(".tmp-") {
            if name.starts_with('.') && !pid_alive(pid) {
                let _ = std::fs::remove_file(&p);
            }
        }
    }
}

fn record_path(work: &Path, index: usize) -> PathBuf {
    work.join("runs").join(format!("{index:05}.ron"))
}

/// Path of run `index`'s checkpoint in the work directory of `dir`.
pub fn checkpoint_path(dir: &Path, index: usize) -> PathBuf {
    dir.join(WORK).join(format!("checkpoint-{index:05}.ron"))
}

/// Loads the stored record of run `index`, if it is there and belongs to `hash` and `spec`.
fn load_record<P: Plan>(
    work: &Path,
    index: usize,
    hash: &str,
    spec: &P::Spec,
) -> Result<Option<P::Record>, ReproError> {
    let path = record_path(work, index);
    if !path.exists() {
        return Ok(None);
    }
    let stored: Stored<P::Spec, P::Record> = read_ron(&path)?;
    if stored.config_sha256 != hash || stored.index != index || &stored.spec != spec {
        return Err(ReproError::Other(format!(
            "{}: the record belongs to another config or run; run without --resume to start over",
            path.display()
        )));
    }
    Ok(Some(stored.record))
}

/// A progress bar over runs, shown only on a terminal and without `quiet`.
fn bar(len: usize, label: &str, quiet: bool) -> Option<indicatif::ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() || len == 0 {
        return None;
    }
    let b = indicatif::ProgressBar::new(len as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs, {elapsed} (eta {eta}) {msg}")
    {
        b.set_style(style);
    }
    b.set_prefix(label.to_owned());
    Some(b)
}

/// What [`execute`] did.
#[derive(Debug)]
pub enum Outcome {
    /// Every output was written; the claims.
    Finished(Vec<Claim>),
    /// A shard's records are in; nothing else was written.
    Shard {
        /// Runs of this shard.
        runs: usize,
    },
    /// `--resume` of a finished run: nothing to do; its claims as written.
    AlreadyFinished(Vec<Claim>),
}

/// Runs `plan` into `<out>/<name>/` as `exec` says (module docs).
pub fn execute<P: Plan>(plan: &P, out: &Path, exec: &Execution) -> Result<Outcome, ReproError> {
    let started = (Instant::now(), now_rfc3339());
    let dir = out.join(plan.name());
    let _lock = DirLock::acquire(&dir)?;
    remove_stale_temp_files(&dir);
    let config = plan.config_ron();
    let hash = sha256_hex(config.as_bytes());
    let specs = plan.specs();
    let work = dir.join(WORK);
    let work_plan = WorkPlan {
        reproduction: plan.name().to_owned(),
        config_sha256: hash.clone(),
        runs: specs.len(),
    };

    if exec.resume {
        let wp = work.join("plan.ron");
        if wp.exists() {
            let theirs: WorkPlan = read_ron(&wp)?;
            if theirs != work_plan {
                return Err(RunError::ConfigMismatch {
                    dir: work,
                    theirs: theirs.config_sha256,
                    ours: hash,
                }
                .into());
            }
        } else if exec.shard.is_none() && dir.join(MANIFEST).exists() {
            let m: Manifest = read_ron(&dir.join(MANIFEST))?;
            if m.config_sha256 != hash {
                return Err(RunError::ConfigMismatch {
                    dir: dir.clone(),
                    theirs: m.config_sha256,
                    ours: hash,
                }
                .into());
            }
            return Ok(Outcome::AlreadyFinished(crate::claims::read(&dir.join("claims.csv"))?));
        }
    } else {
        // Refuse work that cannot fit before anything of the earlier run is removed.
        let all: Vec<usize> = (0..specs.len())
            .filter(|i| exec.shard.is_none_or(|(k, n)| i % n == k - 1))
            .collect();
        check_budget(plan, &specs, &all, exec.quiet)?;
        // A fresh start: nothing of an earlier run may survive into this one.
        for f in [MANIFEST, SHARD_MANIFEST]
            .into_iter()
            .map(String::from)
            .chain(plan.outputs())
        {
            let p = dir.join(&f);
            if p.is_file() {
                std::fs::remove_file(&p).map_err(io(&p))?;
            }
        }
        if work.exists() {
            std::fs::remove_dir_all(&work).map_err(io(&work))?;
        }
    }
    write_atomic(&work.join("plan.ron"), ron_text(&work_plan)?.as_bytes())?;

    let mine: Vec<usize> = (0..specs.len())
        .filter(|i| exec.shard.is_none_or(|(k, n)| i % n == k - 1))
        .collect();
    let mut todo = Vec::new();
    for &i in &mine {
        if load_record::<P>(&work, i, &hash, &specs[i])?.is_none() {
            todo.push(i);
        }
    }
    if exec.resume {
        check_budget(plan, &specs, &todo, exec.quiet)?;
    }
    if exec.resume && !exec.quiet && todo.len() < mine.len() {
        eprintln!(
            "{}: resuming: {} of {} runs already finished",
            plan.name(),
            mine.len() - todo.len(),
            mine.len()
        );
    }
    let progress = bar(todo.len(), plan.name(), exec.quiet);
    todo.par_iter().try_for_each(|&i| -> Result<(), ReproError> {
        let cp = checkpoint_path(&dir, i);
        let t = Instant::now();
        let record = plan
            .run(&specs[i], &cp)
            .map_err(|e| ReproError::Other(format!("run {i} ({}): {e}", plan.label(&specs[i]))))?;
        // The figure run's own wall time (the runs beside it share the cores).
        if plan.checkpointed(&specs[i]) && !exec.quiet {
            let line = format!(
                "{}: {} in {:.2} s",
                plan.name(),
                plan.label(&specs[i]),
                t.elapsed().as_secs_f64()
            );
            match &progress {
                Some(b) => b.println(line),
                None => eprintln!("{line}"),
            }
        }
        let stored = Stored {
            config_sha256: hash.clone(),
            index: i,
            spec: specs[i].clone(),
            record,
        };
        write_atomic(&record_path(&work, i), ron_text(&stored)?.as_bytes())?;
        if cp.exists() {
            std::fs::remove_file(&cp).map_err(io(&cp))?;
        }
        if let Some(b) = &progress {
            b.inc(1);
        }
        Ok(())
    })?;
    if let Some(b) = progress {
        b.finish_and_clear();
    }

    if let Some((k, n)) = exec.shard {
        let mut records = Vec::new();
        for &i in &mine {
            let bytes = std::fs::read(record_path(&work, i)).map_err(io(&record_path(&work, i)))?;
            records.push((i, sha256_hex(&bytes)));
        }
        let sm = ShardManifest {
            reproduction: plan.name().to_owned(),
            config_sha256: hash,
            config,
            shard: k,
            shards: n,
            runs: specs.len(),
            records,
        };
        write_atomic(&dir.join(SHARD_MANIFEST), ron_text(&sm)?.as_bytes())?;
        return Ok(Outcome::Shard { runs: mine.len() });
    }

    let mut records = Vec::with_capacity(specs.len());
    for (i, spec) in specs.iter().enumerate() {
        match load_record::<P>(&work, i, &hash, spec)? {
            Some(r) => records.push(r),
            None => return Err(ReproError::Other(format!("run {i} has no record after running"))),
        }
    }
    let claims = finish(plan, &specs, &records, &dir, &config, &hash, started)?;
    std::fs::remove_dir_all(&work).map_err(io(&work))?;
    Ok(Outcome::Finished(claims))
}

/// Writers, then the manifest (last).
fn finish<P: Plan>(
    plan: &P,
    specs: &[P::Spec],
    records: &[P::Record],
    dir: &Path,
    config: &str,
    hash: &str,
    started: (Instant, String),
) -> Result<Vec<Claim>, ReproError> {
    let claims = plan.write(specs, records, dir)?;
    let mut files = Vec::new();
    let mut names = plan.outputs();
    names.sort();
    for name in names {
        let p = dir.join(&name);
        let bytes = std::fs::read(&p).map_err(io(&p))?;
        files.push((name, sha256_hex(&bytes)));
    }
    let manifest = Manifest {
        reproduction: plan.name().to_owned(),
        version: env!("CARGO_PKG_VERSION").to_owned(),
        commit: git_commit(),
        config_sha256: hash.to_owned(),
        config: config.to_owned(),
        runs: specs.len(),
        started: started.1,
        finished: now_rfc3339(),
        wall_seconds: (started.0.elapsed().as_secs_f64() * 1000.0).round() / 1000.0,
        files,
    };
    write_atomic(&dir.join(MANIFEST), ron_text(&manifest)?.as_bytes())?;
    Ok(claims)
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

/// Merges shard directories into `<out>/<name>/` (module docs). `plan` must be the plan of
/// the config the shards name (see [`ShardManifest::config`]).
pub fn merge<P: Plan>(plan: &P, shards: &[(PathBuf, ShardManifest)], out: &Path) -> Result<Vec<Claim>, ReproError> {
    let started = (Instant::now(), now_rfc3339());
    let config = plan.config_ron();
    let hash = sha256_hex(config.as_bytes());
    let specs = plan.specs();
    let bad = |m: String| -> ReproError { RunError::Merge(m).into() };
    let Some((_, first)) = shards.first() else {
        return Err(bad(format!("no shard of {} given", plan.name())));
    };
    let n = first.shards;
    let mut seen: Vec<Option<PathBuf>> = vec![None; n];
    for (dir, m) in shards {
        if m.reproduction != plan.name() || m.config_sha256 != hash || m.runs != specs.len() {
            return Err(bad(format!(
                "{} belongs to another config (SHA-256 {}, expected {hash})",
                dir.display(),
                m.config_sha256
            )));
        }
        if m.shards != n {
            return Err(bad(format!(
                "{} is shard {}/{}, the others are of {n}",
                dir.display(),
                m.shard,
                m.shards
            )));
        }
        if m.shard == 0 || m.shard > n {
            return Err(bad(format!("{}: shard {} out of 1..={n}", dir.display(), m.shard)));
        }
        if let Some(other) = &seen[m.shard - 1] {
            return Err(bad(format!(
                "shard {}/{n} given twice: {} and {}",
                m.shard,
                other.display(),
                dir.display()
            )));
        }
        seen[m.shard - 1] = Some(dir.clone());
    }
    if let Some(k) = seen.iter().position(Option::is_none) {
        return Err(bad(format!("shard {}/{n} is missing", k + 1)));
    }
    let mut records: Vec<Option<P::Record>> = (0..specs.len()).map(|_| None).collect();
    for (dir, m) in shards {
        let expected: Vec<usize> = (0..specs.len()).filter(|i| i % n == m.shard - 1).collect();
        let listed: Vec<usize> = m.records.iter().map(|r| r.0).collect();
        if listed != expected {
            return Err(bad(format!(
                "{} does not hold every run of shard {}/{n}",
                dir.display(),
                m.shard
            )));
        }
        for (i, sha) in &m.records {
            let p = record_path(&dir.join(WORK), *i);
            let bytes = std::fs::read(&p).map_err(|_| bad(format!("{} is missing", p.display())))?;
            if &sha256_hex(&bytes) != sha {
                return Err(bad(format!("{} was changed after its shard finished", p.display())));
            }
            records[*i] = load_record::<P>(&dir.join(WORK), *i, &hash, &specs[*i])?;
        }
    }
    let records: Vec<P::Record> = records
        .into_iter()
        .enumerate()
        .map(|(i, r)| r.ok_or_else(|| bad(format!("run {i} has no record"))))
        .collect::<Result<_, _>>()?;
    let dir = out.join(plan.name());
    let _lock = DirLock::acquire(&dir)?;
    for f in [MANIFEST.to_owned()].into_iter().chain(plan.outputs()) {
        let p = dir.join(&f);
        if p.is_file() {
            std::fs::remove_file(&p).map_err(io(&p))?;
        }
    }
    finish(plan, &specs, &records, &dir, &config, &hash, started)
}

/// What [`verify_dir`] found.
#[derive(Debug)]
pub enum Verified {
    /// The claims, re-judged and equal to `claims.csv`.
    Claims(Vec<Claim>),
    /// Missing, incomplete, corrupt or tampered results, in words.
    Broken(String),
}

/// Checks `<dir>`: a complete manifest, every file's hash, and claims re-judged from the
/// records equal to `claims.csv`. `plan_of` builds the plan from the manifest's config.
pub fn verify_dir<P: Plan>(dir: &Path, plan_of: impl Fn(&str) -> Result<P, ReproError>) -> Verified {
    let broken = |m: String| Verified::Broken(m);
    let mp = dir.join(MANIFEST);
    if !mp.exists() {
        return broken(if dir.join(WORK).exists() || dir.join(SHARD_MANIFEST).exists() {
            format!(
                "{}: incomplete run (no manifest; a run or shard did not finish)",
                dir.display()
            )
        } else {
            format!("{}: no results (missing {MANIFEST})", dir.display())
        });
    }
    let m: Manifest = match read_ron(&mp) {
        Ok(m) => m,
        Err(e) => return broken(format!("corrupt manifest: {e}")),
    };
    if sha256_hex(m.config.as_bytes()) != m.config_sha256 {
        return broken(format!("{}: the config was changed after the run", mp.display()));
    }
    for (name, sha) in &m.files {
        match std::fs::read(dir.join(name)) {
            Ok(bytes) if &sha256_hex(&bytes) == sha => {}
            Ok(_) => {
                return broken(format!(
                    "{}: changed after the run (hash differs)",
                    dir.join(name).display()
                ))
            }
            Err(_) => return broken(format!("{}: missing", dir.join(name).display())),
        }
    }
    let plan = match plan_of(&m.config) {
        Ok(p) => p,
        Err(e) => return broken(format!("{}: the manifest's config does not load: {e}", mp.display())),
    };
    let mut expected = plan.outputs();
    expected.sort();
    let listed: Vec<String> = m.files.iter().map(|f| f.0.clone()).collect();
    if m.reproduction != plan.name() || m.runs != plan.specs().len() || listed != expected {
        return broken(format!(
            "{}: the manifest does not describe this reproduction's run set (name, number of runs or output files differ)",
            mp.display()
        ));
    }
    let written = match crate::claims::read(&dir.join("claims.csv")) {
        Ok(c) => c,
        Err(e) => return broken(e.to_string()),
    };
    match plan.rejudge(dir) {
        Ok(rejudged) if rejudged == written => Verified::Claims(rejudged),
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
            broken(format!(
                "{}: claims.csv does not follow from the records: {diff}",
                dir.display()
            ))
        }
        Err(e) => broken(format!("{}: cannot re-judge: {e}", dir.display())),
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

    #[test]
    fn a_live_lock_refuses_and_a_dead_one_is_taken_over() {
        // RUN.R6: a second writer is refused, also from this process; pid 1 is always alive;
        // a pid that cannot exist is stale and its lock is taken over.
        let dir = tempfile::tempdir().unwrap();
        let a = DirLock::acquire(dir.path()).unwrap();
        let locked = |r: Result<DirLock, ReproError>| matches!(r, Err(ReproError::Run(RunError::Locked { .. })));
        assert!(locked(DirLock::acquire(dir.path())));
        std::fs::write(dir.path().join(LOCK), "1").unwrap();
        assert!(locked(DirLock::acquire(dir.path())));
        std::fs::write(dir.path().join(LOCK), "4000000000").unwrap();
        let b = DirLock::acquire(dir.path()).unwrap();
        drop(b);
        assert!(!dir.path().join(LOCK).exists());
        drop(a);
    }
}
