//! Running a run set into its directory: fresh, resumed or one shard (module docs of
//! [`super`]).

use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

use super::error::{ReproError, RunError};
use super::lock::{remove_stale_temp_files, DirLock};
use super::manifest::{
    build_commit, build_dirty, checkpoint_path, gzip, host_name, io_error, now_rfc3339, read_ron, record_path,
    ron_text, sha256_hex, Manifest, ShardManifest, ShardRun, WorkPlan, MANIFEST, RECORDS, RECORDS_HEADER,
    SHARD_MANIFEST, WORK,
};
use super::options::{first_missing, remove_empty_up_to, ExecuteOptions};
use super::plan::{order, Group, Plan, RecordError, Records};
use super::sink::{remove_previous_outputs, Sink};
use crate::claims::Claim;
use crate::ronfields::differing_fields;
use qdsega::io::write_atomic;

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

/// The run-set indices a shard runs (all of them without `--shard`).
pub(crate) fn shard_of(n: usize, shard: Option<(usize, usize)>) -> Vec<usize> {
    (0..n).filter(|i| shard.is_none_or(|(k, m)| i % m == k - 1)).collect()
}

/// Runs `plan` of reproduction `name`, whose effective config is `config` (RON), into
/// `<out>/<name>/` as `exec` says (module docs of [`super`]).
///
/// Work refused before it starts (too long, too big, locked) leaves nothing behind: the
/// directories this call created (`<out>/<name>/`, and `<out>` itself and its parents if
/// they were missing) are removed again while they are empty.
pub fn execute(
    name: &str,
    config: &str,
    plan: &dyn Plan,
    out: &Path,
    exec: &ExecuteOptions,
) -> Result<Outcome, ReproError> {
    let dir = out.join(name);
    let created = first_missing(&dir);
    let result = execute_in(name, config, plan, &dir, exec);
    if let (Err(_), Some(top)) = (&result, created) {
        // Only empty directories go (a work directory with records stays, to resume).
        remove_empty_up_to(&dir, &top);
    }
    result
}

/// What a run of `plan` checks before it starts: the budget of the runs this shard runs
/// (for a fresh run; a resumed one checks what is left once it knows).
pub(crate) fn check_start(name: &str, plan: &dyn Plan, exec: &ExecuteOptions, print: bool) -> Result<(), ReproError> {
    if exec.resume {
        return Ok(());
    }
    let runs = order(plan)?;
    crate::budget::check(name, &runs, &shard_of(runs.len(), exec.shard), exec, print)
}

fn execute_in(
    name: &str,
    config: &str,
    plan: &dyn Plan,
    dir: &Path,
    exec: &ExecuteOptions,
) -> Result<Outcome, ReproError> {
    let started = (Instant::now(), now_rfc3339());
    let dir = dir.to_path_buf();
    let runs = order(plan)?;
    let mine = shard_of(runs.len(), exec.shard);
    // Refuse work that cannot fit before the directory is even locked.
    check_start(name, plan, exec, true)?;
    let lock = DirLock::acquire(&dir)?;
    remove_stale_temp_files(&dir);
    let hash = sha256_hex(config.as_bytes());
    let work = dir.join(WORK);
    let work_plan = WorkPlan {
        reproduction: name.to_owned(),
        config_sha256: hash.clone(),
        runs: runs.len(),
        config: config.to_owned(),
    };

    if let Some(finished) = prepare_work(&dir, &work, &work_plan, config, exec)? {
        return Ok(finished);
    }
    write_atomic(&work.join("plan.ron"), ron_text(&work_plan)?.as_bytes())?;

    let mut todo = Vec::new();
    for &i in &mine {
        let (g, k) = runs[i];
        if !g.is_stored(k, &work, &hash)? {
            todo.push(i);
        }
    }
    if exec.resume {
        crate::budget::check(name, &runs, &todo, exec, true)?;
    }
    if exec.resume && !exec.quiet && todo.len() < mine.len() {
        eprintln!(
            "{name}: resuming: {} of {} runs already finished",
            mine.len() - todo.len(),
            mine.len()
        );
    }
    run_all(name, &runs, &todo, &dir, &work, &hash, exec)?;

    if let Some((k, n)) = exec.shard {
        let mut records = Vec::new();
        for &i in &mine {
            let p = record_path(&work, i);
            let bytes = std::fs::read(&p).map_err(io_error(&p))?;
            records.push((i, sha256_hex(&bytes)));
        }
        let sm = ShardManifest {
            reproduction: name.to_owned(),
            config_sha256: hash,
            config: config.to_owned(),
            shard: k,
            shards: n,
            runs: runs.len(),
            records,
            ran: this_run(k, n, &started),
        };
        lock.ensure_held()?;
        write_atomic(&dir.join(SHARD_MANIFEST), ron_text(&sm)?.as_bytes())?;
        return Ok(Outcome::Shard { runs: mine.len() });
    }

    for (i, &(g, k)) in runs.iter().enumerate() {
        if !g.is_stored(k, &work, &hash)? {
            return Err(RecordError::Missing { index: i }.into());
        }
    }
    let records = Records::new(vec![work.clone(); runs.len()], &hash);
    lock.ensure_held()?;
    let claims = finish(name, config, plan, &records, &dir, runs.len(), started, None)?;
    std::fs::remove_dir_all(&work).map_err(io_error(&work))?;
    Ok(Outcome::Finished(claims))
}

/// Checks `dir` against an earlier run (a resume continues only the same config; a fresh
/// start removes what an earlier run left): `Some` when the run set has finished already.
fn prepare_work(
    dir: &Path,
    work: &Path,
    work_plan: &WorkPlan,
    config: &str,
    exec: &ExecuteOptions,
) -> Result<Option<Outcome>, ReproError> {
    if exec.resume {
        let wp = work.join("plan.ron");
        if wp.exists() {
            let theirs: WorkPlan = read_ron(&wp)?;
            if (&theirs.reproduction, &theirs.config_sha256, theirs.runs)
                != (&work_plan.reproduction, &work_plan.config_sha256, work_plan.runs)
            {
                return Err(RunError::ConfigMismatch {
                    dir: work.to_path_buf(),
                    theirs: theirs.config_sha256.clone(),
                    ours: work_plan.config_sha256.clone(),
                    fields: differing_fields(&theirs.config, config).unwrap_or_default(),
                }
                .into());
            }
        } else if exec.shard.is_some() && dir.join(MANIFEST).exists() {
            // A shard beside finished results would mix them with its work and shard.ron.
            return Err(RunError::ShardOverFinished { dir: dir.to_path_buf() }.into());
        } else if dir.join(MANIFEST).exists() {
            let m: Manifest = read_ron(&dir.join(MANIFEST))?;
            if m.config_sha256 != work_plan.config_sha256 {
                return Err(RunError::ConfigMismatch {
                    dir: dir.to_path_buf(),
                    theirs: m.config_sha256,
                    ours: work_plan.config_sha256.clone(),
                    fields: differing_fields(&m.config, config).unwrap_or_default(),
                }
                .into());
            }
            return Ok(Some(Outcome::AlreadyFinished(crate::claims::read(
                &dir.join("claims.csv"),
            )?)));
        }
    } else {
        // A fresh start: nothing of an earlier run may survive into this one.
        remove_previous_outputs(dir)?;
        if work.exists() {
            std::fs::remove_dir_all(work).map_err(io_error(work))?;
        }
    }
    Ok(None)
}

/// Runs `todo` (indices into `runs`) on the thread pool, each stored in `work` as it
/// finishes, with a progress bar unless quiet.
fn run_all(
    name: &str,
    runs: &[(&dyn Group, usize)],
    todo: &[usize],
    dir: &Path,
    work: &Path,
    hash: &str,
    exec: &ExecuteOptions,
) -> Result<(), ReproError> {
    let progress = bar(todo.len(), name, exec.quiet);
    todo.par_iter().try_for_each(|&i| -> Result<(), ReproError> {
        let (g, k) = runs[i];
        let cp = checkpoint_path(dir, i);
        let t = Instant::now();
        g.run_and_store(k, &cp, work, hash)?;
        // The figure run's own wall time (the runs beside it share the cores).
        if g.checkpointed(k) && !exec.quiet {
            let line = format!("{name}: {} in {:.2} s", g.label(k), t.elapsed().as_secs_f64());
            match &progress {
                Some(b) => b.println(line),
                None => eprintln!("{line}"),
            }
        }
        if cp.exists() {
            std::fs::remove_file(&cp).map_err(io_error(&cp))?;
        }
        if let Some(b) = &progress {
            b.inc(1);
        }
        Ok(())
    })?;
    if let Some(b) = progress {
        b.finish_and_clear();
    }

    Ok(())
}

/// Where and when this process ran shard `k` of `n`, started at `started`, until now.
pub(crate) fn this_run(k: usize, n: usize, started: &(Instant, String)) -> ShardRun {
    ShardRun {
        shard: k,
        shards: n,
        commit: build_commit().map(str::to_owned),
        dirty: build_dirty(),
        host: host_name(),
        started: started.1.clone(),
        finished: now_rfc3339(),
        wall_seconds: (started.0.elapsed().as_secs_f64() * 1000.0).round() / 1000.0,
    }
}

/// Writers (through a journaled sink in `dir`, whose work directory exists), then the
/// manifest (last), listing what the sink wrote and where the shards ran (`shards`; `None`:
/// this process ran the whole run set).
#[allow(clippy::too_many_arguments)]
pub(crate) fn finish(
    name: &str,
    config: &str,
    plan: &dyn Plan,
    records: &Records,
    dir: &Path,
    runs: usize,
    started: (Instant, String),
    shards: Option<Vec<ShardRun>>,
) -> Result<Vec<Claim>, ReproError> {
    let mut sink = Sink::journaled(dir);
    sink.bytes(RECORDS, &gzip(&records_text(plan, records)?)?)?;
    let claims = plan.write(records, &mut sink)?;
    let me = this_run(1, 1, &started);
    let manifest = Manifest {
        reproduction: name.to_owned(),
        version: env!("CARGO_PKG_VERSION").to_owned(),
        commit: me.commit.clone(),
        dirty: me.dirty,
        host: me.host.clone(),
        config_sha256: sha256_hex(config.as_bytes()),
        config: config.to_owned(),
        runs,
        started: me.started.clone(),
        finished: me.finished.clone(),
        wall_seconds: me.wall_seconds,
        files: sink.files(),
        shards: shards.unwrap_or_else(|| vec![me]),
    };
    write_atomic(&dir.join(MANIFEST), ron_text(&manifest)?.as_bytes())?;
    Ok(claims)
}

/// The records file ([`RECORDS`]): the header, then every run's record as one line.
pub(crate) fn records_text(plan: &dyn Plan, records: &Records) -> Result<String, ReproError> {
    let mut text = String::from(RECORDS_HEADER);
    text.push('\n');
    for (g, k) in order(plan)? {
        text.push_str(&g.record_line(k, records)?);
        text.push('\n');
    }
    Ok(text)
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
