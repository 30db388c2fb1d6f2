//! What a run set leaves on disk besides its outputs: the manifest `run.ron` of a finished
//! reproduction, the shard manifest `shard.ron`, and the work directory's plan and records.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

pub use super::error::FileError;
use super::error::ReproError;
use qdsega::io::{read_text, IoError};

/// The manifest's file name.
pub const MANIFEST: &str = "run.ron";
/// The shard manifest's file name.
pub const SHARD_MANIFEST: &str = "shard.ron";
/// The records file among a finished run's outputs: every run's record, one line of RON
/// each after a header line, in run-set order (what `verify` re-derives every output from
/// and compares reruns with), gzip-compressed ([`gzip`]): the per-generation records of a
/// thousand learning runs are tens of megabytes as text, a seventh of that compressed.
pub const RECORDS: &str = "records.txt.gz";
/// The records file's first line.
pub(crate) const RECORDS_HEADER: &str = "# qdsega run records: line i + 2 holds run i's record (RON), in run-set order";
/// The work directory's name.
pub const WORK: &str = "work";

/// The manifest of a finished reproduction (`run.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The reproduction.
    pub reproduction: String,
    /// Crate version that wrote it.
    pub version: String,
    /// The git commit the binary that wrote it was built from ([`build_commit`]); `None`
    /// for a binary built outside a git checkout.
    pub commit: Option<String>,
    /// Whether that binary's code had uncommitted changes ([`build_dirty`]).
    #[serde(default)]
    pub dirty: bool,
    /// The machine it ran on ([`host_name`]).
    #[serde(default)]
    pub host: String,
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
    /// Every output file (relative path) with its SHA-256, in name order: what the writers
    /// wrote ([`super::Sink`]).
    pub files: Vec<(String, String)>,
    /// Where and when each shard of the run set ran, in shard order: the shards a merge
    /// merged, or the run itself as shard 1 of 1. Empty in manifests written before it was
    /// kept (where a merge's shards ran is unknown then).
    #[serde(default)]
    pub shards: Vec<ShardRun>,
}

/// Where and when one shard of a run set ran ([`Manifest::shards`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardRun {
    /// The shard, 1-based.
    pub shard: usize,
    /// Shards in all.
    pub shards: usize,
    /// The commit of the binary that ran it ([`build_commit`]).
    pub commit: Option<String>,
    /// Whether that binary's code had uncommitted changes.
    pub dirty: bool,
    /// The machine it ran on.
    pub host: String,
    /// Start (RFC 3339, UTC).
    pub started: String,
    /// End.
    pub finished: String,
    /// Wall time, seconds.
    pub wall_seconds: f64,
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
    /// Where and when this shard ran.
    pub ran: ShardRun,
}

/// What the work directory says it belongs to (`work/plan.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct WorkPlan {
    pub reproduction: String,
    pub config_sha256: String,
    pub runs: usize,
    /// The config itself, to say where another config differs (empty in older work).
    #[serde(default)]
    pub config: String,
}

/// One stored record (`work/runs/NNNNN.ron`).
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct Stored<S, R> {
    pub config_sha256: String,
    pub index: usize,
    pub spec: S,
    pub record: R,
}

/// `text` gzip-compressed, the same bytes on every platform: a pure-Rust encoder
/// (miniz_oxide) at a fixed level, and a header with no time stamp, name or system.
pub fn gzip(text: &str) -> Result<Vec<u8>, ReproError> {
    use std::io::Write;
    let mut enc = flate2::GzBuilder::new()
        .operating_system(255)
        .write(Vec::new(), flate2::Compression::new(6));
    enc.write_all(text.as_bytes())
        .and_then(|()| enc.finish())
        .map_err(|e| FileError::Compress(e.to_string()).into())
}

/// The text of a gzip file read from `path` (named in the error).
pub fn gunzip(bytes: &[u8], path: &Path) -> Result<String, ReproError> {
    use std::io::Read;
    let mut text = String::new();
    flate2::read::GzDecoder::new(bytes)
        .read_to_string(&mut text)
        .map_err(|e| FileError::NotGzip {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok(text)
}

/// Hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    format!("{:x}", Sha256::digest(bytes))
}

pub(crate) fn now_rfc3339() -> String {
    humantime::format_rfc3339_seconds(SystemTime::now()).to_string()
}

/// The git commit the binary was built from, embedded at compile time by the build script
/// (`build.rs`); `None` for a build outside a git checkout.
pub fn build_commit() -> Option<&'static str> {
    let c = env!("QDSEGA_COMMIT");
    (!c.is_empty()).then_some(c)
}

/// Whether the code the binary was built from differed from its commit (the code, the
/// build files and the built-in configs; not the results a run rewrites).
pub fn build_dirty() -> bool {
    env!("QDSEGA_DIRTY") == "true"
}

/// The build in words: its commit and dirty flag, or that it was built outside a git
/// checkout.
pub fn build_description() -> &'static str {
    env!("QDSEGA_BUILD")
}

/// The name of the machine this process runs on (`/proc/sys/kernel/hostname`,
/// `/etc/hostname` or `$HOSTNAME`), or `unknown`.
pub fn host_name() -> String {
    ["/proc/sys/kernel/hostname", "/etc/hostname"]
        .iter()
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .chain(std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_owned())
        .find(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".to_owned())
}

/// Pretty RON of `value`.
pub(crate) fn ron_text<T: Serialize>(value: &T) -> Result<String, ReproError> {
    Ok(ron::ser::to_string_pretty(value, ron::ser::PrettyConfig::default())
        .map_err(|e| FileError::Ron(e.to_string()))?)
}

/// A RON file read back.
pub(crate) fn read_ron<T: DeserializeOwned>(path: &Path) -> Result<T, ReproError> {
    let text = read_text(path)?;
    Ok(ron::from_str(&text).map_err(|e| FileError::Unreadable {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?)
}

/// An I/O error naming `path`.
pub(crate) fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> ReproError + '_ {
    move |e| ReproError::Io(IoError::new(path, e))
}

/// Path of run `index`'s record in the work directory `work`.
pub(crate) fn record_path(work: &Path, index: usize) -> PathBuf {
    work.join("runs").join(format!("{index:05}.ron"))
}

/// Path of run `index`'s checkpoint in the work directory of `dir`.
pub fn checkpoint_path(dir: &Path, index: usize) -> PathBuf {
    dir.join(WORK).join(format!("checkpoint-{index:05}.ron"))
}
