//! The tune's loop: plan a batch from the finished ones, run it as a run set, read its
//! rows back, tell, write `trials.csv`; until every trial is asked and none waits for its
//! next rung (spec/tune.md, TUNE.R7).
//!
//! A finished batch (`batch-NNN/run.ron`) is never run again: it is read back, after
//! checking that its recorded config is the one this space plans for it (else the tune is
//! refused: the directory holds another space's or another build's batches). The batch under
//! way is an ordinary run set: `--resume` continues it from its work directory, without
//! `--resume` it starts afresh. `--shard K/N` runs the K-th slice of the next batch into
//! `shards/K-of-N/batch-NNN/` and stops; `qdsega merge --out <tune dir> <the N shard
//! directories>` then makes the batch, and `qdsega tune` again continues (and removes the
//! merged shards). A shard run takes no lock of the tune's directory (the N shards run at
//! once) and writes nothing there but its shard.

use std::path::{Path, PathBuf};

use super::batch::{self, BatchConfig, BatchPlan};
use super::space::SearchSpace;
use super::trials::State;
use super::{objective, Family};
use qdsega_runset::config::config_text;
use qdsega_runset::{execute, DirLock, ExecuteOptions, Manifest, Outcome, ReproError, MANIFEST, SHARD_MANIFEST};

/// The tune's directory under `<out>/<NAME>/`.
pub const TUNE_DIR: &str = "tune";

/// The trials file.
pub const TRIALS: &str = "trials.csv";

/// How a tune is run (from the command line).
#[derive(Debug, Clone, PartialEq)]
pub struct TuneOptions {
    /// Output root: the tune goes to `<out>/<NAME>/tune/`.
    pub out: PathBuf,
    /// The space file.
    pub space: PathBuf,
    /// Continue the batch under way from its work directory.
    pub resume: bool,
    /// Run only the K-th of N slices of the next batch.
    pub shard: Option<(usize, usize)>,
    /// No progress output.
    pub quiet: bool,
    /// Run a batch whose estimate exceeds the limit of long work.
    pub allow_long: bool,
}

/// What a tune did.
#[derive(Debug, Clone, PartialEq)]
pub enum TuneOutcome {
    /// Every trial ran; `trials.csv` is written.
    Finished {
        /// Batches.
        batches: usize,
        /// Trials.
        trials: usize,
        /// Batches run by this call (the others were finished already).
        ran: usize,
    },
    /// A shard of batch `batch` is in; merge the shards, then tune again.
    Shard {
        /// The batch's index.
        batch: usize,
        /// Runs of this shard.
        runs: usize,
        /// The command that merges the batch's shards.
        merge: String,
    },
}

/// The shard directory of slice `k` of `n` (its batch directories are inside).
pub fn shard_dir(dir: &Path, (k, n): (usize, usize)) -> PathBuf {
    dir.join("shards").join(format!("{k}-of-{n}"))
}

/// The shard directories under `dir` that hold a shard of batch `name`.
fn shards_of(dir: &Path, name: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir.join("shards")) else {
        return Vec::new();
    };
    let mut out: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join(name).exists())
        .collect();
    out.sort();
    out
}

/// The manifest of the finished batch directory `bdir`, checked against the config `text`
/// this space plans for it.
pub fn finished_batch(bdir: &Path, text: &str) -> Result<Option<Manifest>, ReproError> {
    let mp = bdir.join(MANIFEST);
    if !mp.exists() {
        return Ok(None);
    }
    let m: Manifest = ron::from_str(&qdsega::io::read_text(&mp)?)
        .map_err(|e| ReproError::Other(format!("{}: corrupt manifest: {e}", mp.display())))?;
    if m.config != text {
        return Err(ReproError::Other(format!(
            "{}: this batch was planned from another space or build (its recorded config differs from what this space plans); tune into another --out, or remove {} to start over",
            bdir.display(),
            bdir.parent().map_or_else(String::new, |p| p.display().to_string())
        )));
    }
    Ok(Some(m))
}

/// The rows of finished batch `bdir` (manifest `m`), their file's hash checked.
pub fn batch_rows(bdir: &Path, m: &Manifest, claims: &[&str]) -> Result<Vec<super::trials::RunRow>, ReproError> {
    let p = bdir.join("runs.csv");
    let bytes = std::fs::read(&p).map_err(|e| ReproError::Io(qdsega::io::IoError::new(&p, e)))?;
    let listed = m.files.iter().find(|f| f.0 == "runs.csv").map(|f| f.1.as_str());
    if listed != Some(qdsega_runset::sha256_hex(&bytes).as_str()) {
        return Err(ReproError::Other(format!(
            "{}: changed after its batch finished (its hash is not the manifest's)",
            p.display()
        )));
    }
    batch::read_runs(&p, claims)
}

/// The config of batch `b` planned from `state`, or `None` when the tune is done.
pub fn plan_config<F: Family>(state: &State, space: &SearchSpace) -> Result<Option<BatchConfig>, ReproError> {
    Ok(state.next_batch()?.map(|trials| BatchConfig {
        tune: F::NAME.to_owned(),
        batch: state.batches,
        space: space.clone(),
        trials,
    }))
}

/// Runs or continues the tune `opts` says (module docs).
pub fn tune<F: Family>(opts: &TuneOptions) -> Result<TuneOutcome, ReproError> {
    let space = SearchSpace::load::<F>(&opts.space)?;
    let claims = objective::<F>(&space.objective)?.claims;
    qdsega_runset::check_out_dir(&opts.out)?;
    let dir = opts.out.join(F::NAME).join(TUNE_DIR);
    std::fs::create_dir_all(&dir).map_err(|e| ReproError::Io(qdsega::io::IoError::new(&dir, e)))?;
    let _lock = match opts.shard {
        Some(_) => None,
        None => Some(DirLock::acquire(&dir)?),
    };
    let exec = ExecuteOptions {
        resume: opts.resume,
        shard: opts.shard,
        quiet: opts.quiet,
        allow_long: opts.allow_long,
    };
    let mut state = State::new(space.clone(), claims);
    let mut ran = 0;
    while let Some(cfg) = plan_config::<F>(&state, &space)? {
        let name = batch::name(cfg.batch);
        let bdir = dir.join(&name);
        let text = config_text(&cfg);
        let manifest = match finished_batch(&bdir, &text)? {
            Some(m) => m,
            None => {
                let plan = BatchPlan::<F>::new(&cfg)?;
                let label = format!("{} tune, {name}", F::NAME);
                if !opts.quiet {
                    let promoted = cfg.trials.iter().filter(|t| t.rung > 0).count();
                    eprintln!(
                        "{label}: {} new trials, {promoted} promoted",
                        cfg.trials.len() - promoted
                    );
                }
                if let Some(shard) = opts.shard {
                    let sdir = shard_dir(&dir, shard);
                    let runs = match execute(&name, &text, &plan, &sdir, &exec)? {
                        Outcome::Shard { runs } => runs,
                        other => return Err(ReproError::Other(format!("{label}: a shard ended as {other:?}"))),
                    };
                    let all: Vec<String> = (1..=shard.1)
                        .map(|k| shard_dir(&dir, (k, shard.1)).display().to_string())
                        .collect();
                    return Ok(TuneOutcome::Shard {
                        batch: cfg.batch,
                        runs,
                        merge: format!("qdsega merge --out {} {}", dir.display(), all.join(" ")),
                    });
                }
                let waiting = shards_of(&dir, &name);
                if !waiting.is_empty() {
                    return Err(ReproError::Other(format!(
                        "{label}: shards of this batch are waiting in {}: merge them with `qdsega merge --out {} <all N shard directories>` (or remove them) before tuning on",
                        waiting.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "),
                        dir.display()
                    )));
                }
                execute(&name, &text, &plan, &dir, &exec)?;
                ran += 1;
                finished_batch(&bdir, &text)?
                    .ok_or_else(|| ReproError::Other(format!("{label}: finished without its manifest")))?
            }
        };
        let rows = batch_rows(&bdir, &manifest, claims)?;
        state.apply(&cfg.trials, rows)?;
        // A finished batch's shards are no longer needed; a shard run removes only its own
        // slot's (the other slots may be running).
        let slots = match opts.shard {
            Some(shard) => vec![shard_dir(&dir, shard)],
            None => shards_of(&dir, &name),
        };
        for s in slots {
            let p = s.join(&name);
            if p.join(SHARD_MANIFEST).exists() {
                std::fs::remove_dir_all(&p).map_err(|e| ReproError::Io(qdsega::io::IoError::new(&p, e)))?;
            }
            let _ = std::fs::remove_dir(&s);
        }
        if opts.shard.is_none() {
            let _ = std::fs::remove_dir(dir.join("shards"));
            qdsega::io::write_atomic(&dir.join(TRIALS), state.csv()?.as_bytes())?;
        }
    }
    if opts.shard.is_some() {
        return Err(ReproError::Other(format!(
            "{} tune: every batch is finished; there is no batch left to shard",
            F::NAME
        )));
    }
    Ok(TuneOutcome::Finished {
        batches: state.batches,
        trials: state.trials.len(),
        ran,
    })
}
