//! Why a reproduction could not run to the end, and why a run set could not be run,
//! merged or verified.

use std::path::PathBuf;

use crate::claims::ClaimsError;
use crate::config::ConfigError;
use qdsega::engine::ObserverError;
use qdsega::io::IoError;
use qdsega_plot::PlotError;

/// A reproduction that could not run to the end.
#[derive(Debug, thiserror::Error)]
pub enum ReproError {
    /// Bad configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// File I/O.
    #[error(transparent)]
    Io(#[from] IoError),
    /// An observer (writer, checkpoint) failed.
    #[error(transparent)]
    Observer(#[from] ObserverError),
    /// A figure could not be drawn.
    #[error("figure: {0}")]
    Plot(#[from] PlotError),
    /// Claims could not be written.
    #[error(transparent)]
    Claims(#[from] ClaimsError),
    /// A cross-check found the lower agents and the independent check in disagreement.
    #[error("cross-check failed: {0}")]
    CrossCheck(String),
    /// Running, resuming, sharding or merging the run set.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A run kind or a reproduction failed for a reason of its own: its typed error is the
    /// source (a crate above this one defines it and converts it with [`ReproError::domain`]).
    #[error(transparent)]
    Domain(Box<dyn std::error::Error + Send + Sync + 'static>),
    /// Anything else the run found wrong, in words.
    #[error("{0}")]
    Other(String),
}

impl ReproError {
    /// A typed error of a run kind or a reproduction, kept as the source.
    pub fn domain(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self::Domain(Box::new(e))
    }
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
    /// A process of another host holds the directory's lock (shared storage): never taken
    /// over, since its process cannot be seen from here.
    #[error("{dir} is being written by pid {pid} on host {host}; a lock of another host is never taken over: wait for that run, or remove {lock} if it is gone")]
    LockedElsewhere {
        /// The directory.
        dir: PathBuf,
        /// The owner's pid (on its host).
        pid: String,
        /// The owner's host.
        host: String,
        /// The lock file.
        lock: PathBuf,
    },
    /// The lock file does not say who holds it (`PID HOST`), and it is too young to be
    /// taken over ([`crate::lock`]).
    #[error("{lock}: a corrupt lock file (it holds `{text}`, not `PID HOST`); it is taken over once it is {after} old (it is {age} old): remove it now if no run is writing into its directory")]
    LockCorrupt {
        /// The lock file.
        lock: PathBuf,
        /// What it holds (clipped).
        text: String,
        /// Its age, in words.
        age: String,
        /// The age from which it is taken over, in words.
        after: String,
    },
    /// Writers kept replacing the lock while this one tried to take it.
    #[error("{lock}: the lock changed hands while this run tried to take it; try again")]
    LockContested {
        /// The lock file.
        lock: PathBuf,
    },
    /// The lock no longer names this run: another writer took the directory over.
    #[error("{lock} no longer names this run (another writer took the directory over); these results were not finished: run again when that writer is done")]
    LockLost {
        /// The lock file.
        lock: PathBuf,
    },
    /// Partial results of another config are in the way of `--resume`.
    #[error("{dir} holds partial results of another config{} (SHA-256 {theirs}, this run {ours}); resume with the same config and seeds, or run without --resume to start over", fields_text(.fields))]
    ConfigMismatch {
        /// The work directory.
        dir: PathBuf,
        /// Its config hash.
        theirs: String,
        /// This run's config hash.
        ours: String,
        /// The fields where the two configs differ (empty where the other config's text is
        /// not kept).
        fields: Vec<String>,
    },
    /// `--resume --shard` into a directory that holds finished results.
    #[error("{dir} holds finished results (run.ron); a shard does not resume into them: give the shard its own --out, or run without --resume to start over")]
    ShardOverFinished {
        /// The directory.
        dir: PathBuf,
    },
    /// A shard set that cannot be merged.
    #[error("cannot merge: {0}")]
    Merge(Box<MergeError>),
    /// The runs cannot fit in memory.
    #[error("the work cannot fit in memory: about {} for {threads} run(s) at once, {} available; {}",
        gib(*.need_gib), gib(*.have_gib), memory_advice(.driver, *.fits, *.threads))]
    TooBig {
        /// Estimated need, GiB.
        need_gib: f64,
        /// Available, GiB.
        have_gib: f64,
        /// Runs at once.
        threads: usize,
        /// The most runs at once that would fit (0: not even one).
        fits: usize,
        /// The config field that drives the estimate, in words ([`crate::budget`]).
        driver: Option<String>,
    },
    /// The work's estimate exceeds the limit of long work.
    #[error("the work would take roughly {estimate} ({runs} runs on {threads} threads), more than the 24-hour limit; {}",
        time_advice(.driver))]
    TooLong {
        /// The estimate, in words.
        estimate: String,
        /// Runs to do.
        runs: usize,
        /// Threads.
        threads: usize,
        /// The config field that drives the estimate, in words ([`crate::budget`]).
        driver: Option<String>,
    },
    /// A `--shard` argument out of range.
    #[error("--shard {0}: write K/N with 1 <= K <= N, e.g. 3/8")]
    Shard(String),
    /// `--seed` or `--seeds` given to a reproduction whose seeds its config fixes.
    #[error("{whose} seeds are pre-registered in its config ({fields}); --seed and --seeds do not apply")]
    SeedsPreRegistered {
        /// Whose seeds.
        whose: String,
        /// The config's fields that hold them.
        fields: String,
    },
    /// `--out` names something that is not a directory.
    #[error("--out {out}: exists and is not a directory; give a directory (it is created if missing)")]
    OutNotDir {
        /// The output root.
        out: PathBuf,
    },
    /// `--out` cannot be created.
    #[error("--out {out}: cannot be created ({source}); give a directory that exists or can be created")]
    OutUncreatable {
        /// The output root.
        out: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A run's record could not be run, stored or read back.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// An output could not be written.
    #[error(transparent)]
    Sink(#[from] SinkError),
    /// A file of the run-set machinery (manifest, records file) could not be written or
    /// read.
    #[error(transparent)]
    File(#[from] FileError),
}

/// `: they differ in `a`, `b``, or nothing.
pub(crate) fn fields_text(fields: &[String]) -> String {
    if fields.is_empty() {
        return String::new();
    }
    let shown: Vec<String> = fields.iter().take(4).map(|f| format!("`{f}`")).collect();
    let more = fields.len().saturating_sub(4);
    let more = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    format!(": they differ in {}{more}", shown.join(", "))
}

/// The error kinds of the run-set machinery, each a [`ReproError`] through [`RunError`].
macro_rules! into_repro {
    ($($t:ty),*) => {$(
        impl From<$t> for ReproError {
            fn from(e: $t) -> Self {
                Self::Run(e.into())
            }
        }
    )*};
}
impl From<MergeError> for RunError {
    fn from(e: MergeError) -> Self {
        Self::Merge(Box::new(e))
    }
}

into_repro!(MergeError, RecordError, SinkError, FileError);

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
    #[error("no shard manifest (shard.ron) in the directories given")]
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

/// Why a run's record could not be made, stored or read back, or a plan's runs are not a
/// run set.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The run failed.
    #[error("run {index} ({label}): {source}")]
    Failed {
        /// Its index in the run set.
        index: usize,
        /// Its label.
        label: String,
        /// Why.
        source: Box<ReproError>,
    },
    /// A record that RON cannot write.
    #[error("a record cannot be written as RON: {0}")]
    Ron(String),
    /// A stored record of another config or run.
    #[error("{path}: the record belongs to another config or run; run without --resume to start over")]
    OtherRun {
        /// The record file.
        path: PathBuf,
    },
    /// An index outside the run set.
    #[error("run {index} is not in the run set")]
    NotInRunSet {
        /// The index.
        index: usize,
    },
    /// A run without its record.
    #[error("run {index} has no record")]
    Missing {
        /// The index.
        index: usize,
    },
    /// A line of the records file that does not read as its run's record.
    #[error("records.txt.gz: line {line}: run {index}'s record is unreadable: {message}")]
    Unreadable {
        /// The run.
        index: usize,
        /// Its line in the records file.
        line: usize,
        /// The parser's message.
        message: String,
    },
    /// A list asked for as one run that holds another number of runs.
    #[error("the run set holds {runs} runs of `{list}`, not one")]
    NotOne {
        /// Runs in the list.
        runs: usize,
        /// The list.
        list: String,
    },
    /// A plan whose lists' indices are not `0..n`.
    #[error("the plan's runs are not numbered 0..{runs}: run {index} of `{list}`")]
    Numbering {
        /// Runs in the plan.
        runs: usize,
        /// The index out of place.
        index: usize,
        /// Its list.
        list: String,
    },
}

/// An output that could not be written or read back.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    /// A name that is not a plain file name.
    #[error("`{name}` is not an output name (a plain file name)")]
    NotAName {
        /// The name.
        name: String,
    },
    /// An output written twice.
    #[error("{path} is written twice")]
    Twice {
        /// The output.
        path: PathBuf,
    },
    /// A value that cannot be written as RON or CSV.
    #[error("{path}: {message}")]
    Serialize {
        /// The output.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A row of a CSV file that does not read back.
    #[error("{path}: row {row}: {message}")]
    Row {
        /// The file.
        path: PathBuf,
        /// The 1-based line of the row.
        row: usize,
        /// Why.
        message: String,
    },
}

/// A file of the run-set machinery that could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The records could not be compressed.
    #[error("records.txt.gz: cannot compress: {0}")]
    Compress(String),
    /// A file that should be gzip-compressed text is not.
    #[error("{path}: not a gzip-compressed text: {message}")]
    NotGzip {
        /// The file.
        path: PathBuf,
        /// The decoder's message.
        message: String,
    },
    /// A value RON cannot write.
    #[error("cannot write RON: {0}")]
    Ron(String),
    /// A RON file that does not read as what it should be.
    #[error("{path}: unreadable: {message} (written by another version of qdsega, or edited?)")]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
}

/// `x` GiB in short numbers.
pub(crate) fn gib(x: f64) -> String {
    if x >= 1e6 {
        format!("{x:.1e} GiB")
    } else {
        format!("{x:.1} GiB")
    }
}

/// What to do about work that cannot fit: make the field that drives it (or the runs)
/// smaller, or, where fewer runs at once would fit, run fewer at once.
pub(crate) fn memory_advice(driver: &Option<String>, fits: usize, threads: usize) -> String {
    let smaller = match driver {
        Some(d) => format!("{d}: make it smaller"),
        None => "make the runs smaller (the config's sizes)".to_owned(),
    };
    if fits >= 1 && fits < threads {
        format!("{smaller}, or run {fits} at once (--jobs {fits})")
    } else {
        smaller
    }
}

/// What to do about work that would take too long.
pub(crate) fn time_advice(driver: &Option<String>) -> String {
    let smaller = match driver {
        Some(d) => format!("{d}: make it smaller"),
        None => "make it smaller".to_owned(),
    };
    format!("{smaller}, split it with --shard K/N, or give --allow-long to run it anyway")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifest::{RECORDS, SHARD_MANIFEST};

    /// The messages name the run-set files as the manifest module names them (this module
    /// sits below it and spells them out).
    #[test]
    fn messages_name_the_files_as_the_manifest_does() {
        assert!(MergeError::NoShardManifest.to_string().contains(SHARD_MANIFEST));
        assert!(FileError::Compress(String::new()).to_string().starts_with(RECORDS));
        let e = RecordError::Unreadable {
            index: 0,
            line: 2,
            message: String::new(),
        };
        assert!(e.to_string().starts_with(RECORDS));
    }
}
