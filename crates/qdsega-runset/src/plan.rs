//! A reproduction as a run set: typed lists of runs, and the writers that turn their
//! records into files and claims.
//!
//! A *run kind* is a spec type that implements [`Run`]: everything one run needs (and
//! nothing else), with its own record type. A [`Plan`] holds its runs as typed lists
//! ([`Runs`]), one per role (the figure run, the seeds of the rates, the witnesses of a
//! sweep, …); [`Order`] gives every run its index in the run set as it is pushed, so the run
//! set's order interleaves the lists as the reproduction means. The runner sees every list
//! through [`Group`] (run one, store its record, load it back) and never the kinds; the
//! writers get each list's records back typed ([`Records::of`]), already grouped, in
//! run-set order, with no matching of variants.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

pub use super::error::RecordError;
use super::error::ReproError;
use super::manifest::{read_ron, record_path, ron_text, Stored};
use super::sink::Sink;
use crate::claims::Claim;
use qdsega::io::write_atomic;

/// One kind of run. The spec is the value itself: everything the run needs, so that it is
/// seeded from its own fields, never from a shard or a thread.
pub trait Run: Serialize + DeserializeOwned + Clone + PartialEq + std::fmt::Debug + Send + Sync {
    /// What the run returns.
    type Record: Serialize + DeserializeOwned + Send + Sync;

    /// Runs. A checkpointed run ([`Run::checkpointed`]) gets a `checkpoint` path: it saves
    /// its state there and continues from it when the file is there (the result must equal
    /// an uninterrupted run's).
    fn run(&self, checkpoint: Option<&Path>) -> Result<Self::Record, ReproError>;

    /// A rough cost on one core of this machine: for the time estimate printed before long
    /// work and the refusal of work whose memory cannot fit.
    fn cost(&self) -> RunCost;

    /// A short label for progress and errors (its list's name comes before it).
    fn label(&self) -> String;

    /// Whether the run saves checkpoints.
    fn checkpointed(&self) -> bool {
        false
    }
}

/// A part of a spec that many runs share: one copy in memory however many runs hold it (a
/// run set of a million runs stays small); serialised as the value itself, so every stored
/// record still names everything its run needed.
#[derive(Debug, PartialEq)]
pub struct Shared<T>(std::sync::Arc<T>);

impl<T> Shared<T> {
    /// Shares `value`.
    pub fn new(value: T) -> Self {
        Self(std::sync::Arc::new(value))
    }
}

impl<T> Clone for Shared<T> {
    fn clone(&self) -> Self {
        Self(self.0.clone())
    }
}

impl<T> std::ops::Deref for Shared<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

impl<T: Serialize> Serialize for Shared<T> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(serializer)
    }
}

impl<'de, T: serde::Deserialize<'de>> serde::Deserialize<'de> for Shared<T> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        T::deserialize(deserializer).map(Self::new)
    }
}

/// A run's rough cost ([`Run::cost`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunCost {
    /// Seconds on one core.
    pub seconds: f64,
    /// Peak memory, bytes.
    pub bytes: f64,
}

/// The run set's order: each run pushed onto a list takes the next index.
#[derive(Debug, Default)]
pub struct Order(usize);

impl Order {
    /// Runs ordered so far.
    pub fn len(&self) -> usize {
        self.0
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }
}

/// A typed list of runs of one kind, each with its index in the run set.
#[derive(Debug, Clone, PartialEq)]
pub struct Runs<R> {
    name: String,
    runs: Vec<(usize, R)>,
}

impl<R: Run> Runs<R> {
    /// An empty list called `name` (it prefixes its runs' labels).
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            runs: Vec::new(),
        }
    }

    /// Appends `run` at the next index of `order`.
    pub fn push(&mut self, order: &mut Order, run: R) {
        self.runs.push((order.0, run));
        order.0 += 1;
    }

    /// The runs with their indices, in order.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &R)> {
        self.runs.iter().map(|(i, r)| (*i, r))
    }

    /// The runs, in order.
    pub fn specs(&self) -> impl Iterator<Item = &R> {
        self.runs.iter().map(|(_, r)| r)
    }

    /// The `k`-th run.
    pub fn get(&self, k: usize) -> Option<&R> {
        self.runs.get(k).map(|(_, r)| r)
    }

    /// How many.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// The `k`-th run's failure `e`, named by its index and label.
    fn failed(&self, k: usize, e: ReproError) -> ReproError {
        RecordError::Failed {
            index: self.runs[k].0,
            label: Group::label(self, k),
            source: Box::new(e),
        }
        .into()
    }
}

/// One finished run of a list: its index, its spec and its record.
#[derive(Debug)]
pub struct Finished<'a, R: Run> {
    /// Its index in the run set.
    pub index: usize,
    /// The spec.
    pub run: &'a R,
    /// What it returned.
    pub record: R::Record,
}

/// A list of runs as the runner sees it, whatever their kind (implemented by [`Runs`]).
pub trait Group: Sync {
    /// The list's name.
    fn name(&self) -> &str;
    /// The run-set index of each run.
    fn indices(&self) -> Vec<usize>;
    /// The `k`-th run's cost.
    fn cost(&self, k: usize) -> RunCost;
    /// The `k`-th run's label, its list's name first.
    fn label(&self, k: usize) -> String;
    /// Whether the `k`-th run saves checkpoints.
    fn checkpointed(&self, k: usize) -> bool;
    /// Runs the `k`-th run and stores its record in the work directory `work` (atomically),
    /// tied to the config hash `hash`.
    fn run_and_store(&self, k: usize, checkpoint: &Path, work: &Path, hash: &str) -> Result<(), ReproError>;
    /// Whether the `k`-th run's record is in `work`; an error if the record there belongs
    /// to another config or run.
    fn is_stored(&self, k: usize, work: &Path, hash: &str) -> Result<bool, ReproError>;
    /// The `k`-th run's record from `records`, as one line of compact RON (the line of the
    /// records file, [`super::RECORDS`]).
    fn record_line(&self, k: usize, records: &Records) -> Result<String, ReproError>;
    /// Runs the `k`-th run afresh (without a checkpoint) and returns its record as one line
    /// of compact RON (`qdsega verify --rerun`).
    fn rerun_line(&self, k: usize) -> Result<String, ReproError>;
}

/// A record as one line of compact RON (RON escapes line breaks inside strings).
fn line_of<T: Serialize>(record: &T) -> Result<String, ReproError> {
    Ok(ron::to_string(record).map_err(|e| RecordError::Ron(e.to_string()))?)
}

impl<R: Run> Group for Runs<R> {
    fn name(&self) -> &str {
        &self.name
    }

    fn indices(&self) -> Vec<usize> {
        self.runs.iter().map(|r| r.0).collect()
    }

    fn cost(&self, k: usize) -> RunCost {
        self.runs[k].1.cost()
    }

    fn label(&self, k: usize) -> String {
        format!("{}, {}", self.name, self.runs[k].1.label())
    }

    fn checkpointed(&self, k: usize) -> bool {
        self.runs[k].1.checkpointed()
    }

    fn run_and_store(&self, k: usize, checkpoint: &Path, work: &Path, hash: &str) -> Result<(), ReproError> {
        let (index, run) = &self.runs[k];
        let record = run
            .run(run.checkpointed().then_some(checkpoint))
            .map_err(|e| self.failed(k, e))?;
        let stored = Stored {
            config_sha256: hash.to_owned(),
            index: *index,
            spec: run,
            record,
        };
        write_atomic(&record_path(work, *index), ron_text(&stored)?.as_bytes())?;
        Ok(())
    }

    fn is_stored(&self, k: usize, work: &Path, hash: &str) -> Result<bool, ReproError> {
        let (index, run) = &self.runs[k];
        Ok(load::<R>(&record_path(work, *index), *index, run, hash)?.is_some())
    }

    fn record_line(&self, k: usize, records: &Records) -> Result<String, ReproError> {
        let (index, run) = &self.runs[k];
        line_of(&records.load::<R>(*index, run)?)
    }

    fn rerun_line(&self, k: usize) -> Result<String, ReproError> {
        let run = &self.runs[k].1;
        let record = run.run(None).map_err(|e| self.failed(k, e))?;
        line_of(&record)
    }
}

/// The stored record at `path`, if it is there and belongs to `hash`, `index` and `run`.
fn load<R: Run>(path: &Path, index: usize, run: &R, hash: &str) -> Result<Option<R::Record>, ReproError> {
    if !path.exists() {
        return Ok(None);
    }
    let stored: Stored<R, R::Record> = read_ron(path)?;
    if stored.config_sha256 != hash || stored.index != index || &stored.spec != run {
        return Err(RecordError::OtherRun {
            path: path.to_path_buf(),
        }
        .into());
    }
    Ok(Some(stored.record))
}

/// Where every record of a run set is: the work directory of a run, the shards' work
/// directories of a merge, or the lines of a finished run's records file (`verify`).
#[derive(Debug)]
pub struct Records {
    source: Source,
    hash: String,
}

#[derive(Debug)]
enum Source {
    /// The work directory holding run `i`'s record.
    Works(Vec<PathBuf>),
    /// Run `i`'s record as one line of RON.
    Lines(Vec<String>),
}

impl Records {
    /// The records of runs `0..works.len()`, run `i`'s in `works[i]`, of config `hash`.
    pub(crate) fn new(works: Vec<PathBuf>, hash: &str) -> Self {
        Self {
            source: Source::Works(works),
            hash: hash.to_owned(),
        }
    }

    /// The records of runs `0..lines.len()`, run `i`'s as the RON line `lines[i]`.
    pub(crate) fn from_lines(lines: Vec<String>) -> Self {
        Self {
            source: Source::Lines(lines),
            hash: String::new(),
        }
    }

    /// Run `index`'s record (its spec is `run`).
    fn load<R: Run>(&self, index: usize, run: &R) -> Result<R::Record, ReproError> {
        let missing = || RecordError::NotInRunSet { index };
        match &self.source {
            Source::Works(works) => {
                let work = works.get(index).ok_or_else(missing)?;
                load::<R>(&record_path(work, index), index, run, &self.hash)?
                    .ok_or_else(|| RecordError::Missing { index }.into())
            }
            Source::Lines(lines) => {
                let line = lines.get(index).ok_or_else(missing)?;
                ron::from_str(line).map_err(|e| {
                    RecordError::Unreadable {
                        index,
                        line: index + 2,
                        message: e.to_string(),
                    }
                    .into()
                })
            }
        }
    }

    /// Every record of `runs`, typed, in order.
    pub fn of<'a, R: Run>(&self, runs: &'a Runs<R>) -> Result<Vec<Finished<'a, R>>, ReproError> {
        runs.runs
            .iter()
            .map(|(index, run)| {
                Ok(Finished {
                    index: *index,
                    run,
                    record: self.load(*index, run)?,
                })
            })
            .collect()
    }

    /// The records of a list that holds exactly one run.
    pub fn one<'a, R: Run>(&self, runs: &'a Runs<R>) -> Result<Finished<'a, R>, ReproError> {
        let mut all = self.of(runs)?;
        match all.len() {
            1 => Ok(all.remove(0)),
            n => Err(RecordError::NotOne {
                runs: n,
                list: runs.name.clone(),
            }
            .into()),
        }
    }
}

/// A reproduction as a run set (module docs).
pub trait Plan: Sync {
    /// Every list of runs; their indices together are `0..n`.
    fn groups(&self) -> Vec<&dyn Group>;

    /// Writes every output from the records, through `out`; returns the claims (written to
    /// `claims.csv` among the outputs).
    fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError>;

    /// Recomputes the claims from the files in `dir` alone (`qdsega verify`).
    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError>;
}

/// Every run of `plan` in run-set order, as (its list, its position in the list); refused
/// unless the lists' indices are exactly `0..n`.
pub fn order(plan: &dyn Plan) -> Result<Vec<(&dyn Group, usize)>, ReproError> {
    let groups = plan.groups();
    let n: usize = groups.iter().map(|g| g.indices().len()).sum();
    let mut at: Vec<Option<(&dyn Group, usize)>> = vec![None; n];
    for g in groups {
        for (k, i) in g.indices().into_iter().enumerate() {
            match at.get_mut(i) {
                Some(slot @ None) => *slot = Some((g, k)),
                _ => {
                    return Err(RecordError::Numbering {
                        runs: n,
                        index: i,
                        list: g.name().to_owned(),
                    }
                    .into())
                }
            }
        }
    }
    Ok(at.into_iter().flatten().collect())
}

/// The labels of every run of `plan`, in run-set order.
pub fn labels(plan: &dyn Plan) -> Result<Vec<String>, ReproError> {
    Ok(order(plan)?.into_iter().map(|(g, k)| g.label(k)).collect())
}
