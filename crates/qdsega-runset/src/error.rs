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
    #[error("{lock}: a corrupt lock file (it holds `{text}`, not `PID HOST`); it is taken over once it is {} old (it is {age} old): remove it now if no run is writing into its directory", crate::lock::age_text(crate::lock::CORRUPT_LOCK_AGE))]
    LockCorrupt {
        /// The lock file.
        lock: PathBuf,
        /// What it holds (clipped).
        text: String,
        /// Its age, in words.
        age: String,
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
    Merge(Box<crate::merge::MergeError>),
    /// The runs cannot fit in memory.
    #[error("the work cannot fit in memory: about {} for {threads} run(s) at once, {} available; {}",
        crate::budget::gib(*.need_gib), crate::budget::gib(*.have_gib), crate::budget::memory_advice(.driver, *.fits, *.threads))]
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
        crate::budget::time_advice(.driver))]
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
    Record(#[from] crate::plan::RecordError),
    /// An output could not be written.
    #[error(transparent)]
    Sink(#[from] crate::sink::SinkError),
    /// A file of the run-set machinery (manifest, records file) could not be written or
    /// read.
    #[error(transparent)]
    File(#[from] crate::manifest::FileError),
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
impl From<crate::merge::MergeError> for RunError {
    fn from(e: crate::merge::MergeError) -> Self {
        Self::Merge(Box::new(e))
    }
}

into_repro!(
    crate::merge::MergeError,
    crate::plan::RecordError,
    crate::sink::SinkError,
    crate::manifest::FileError
);
