//! Where the writers put a reproduction's outputs. Every file goes through the [`Sink`],
//! which writes it atomically and records its name and SHA-256: the manifest lists exactly
//! what was written, so no list of outputs is kept by hand and none can drift from the
//! writers. Before each file is written its name joins a journal in the work directory, so
//! that a fresh run also removes the outputs of a run that died before its manifest.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::error::ReproError;
pub use super::error::SinkError;
use super::manifest::{read_ron, ron_text, sha256_hex, Manifest, MANIFEST, SHARD_MANIFEST, WORK};
use crate::claims::{self, Claim};
use qdsega::io::write_atomic;

/// The journal of names written, in the work directory.
pub(crate) const JOURNAL: &str = "outputs.ron";

/// The outputs of one reproduction's directory, each recorded with its hash as it is
/// written.
#[derive(Debug)]
pub struct Sink {
    dir: PathBuf,
    journal: Option<PathBuf>,
    written: BTreeMap<String, String>,
    /// Kept in memory instead of written (`verify` re-deriving the outputs).
    memory: Option<BTreeMap<String, Vec<u8>>>,
}

impl Sink {
    /// A sink writing into `dir` (created if missing), without a journal.
    pub fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            journal: None,
            written: BTreeMap::new(),
            memory: None,
        }
    }

    /// A sink that writes nothing and keeps every file in memory, named as if in `dir`
    /// (`verify` compares what the writers would write with what is there).
    pub(crate) fn in_memory(dir: &Path) -> Self {
        Self {
            memory: Some(BTreeMap::new()),
            ..Self::new(dir)
        }
    }

    /// The files kept by an in-memory sink, in name order (empty for one that writes).
    pub(crate) fn contents(&self) -> impl Iterator<Item = (&str, &[u8])> {
        self.memory.iter().flatten().map(|(n, b)| (n.as_str(), b.as_slice()))
    }

    /// A sink whose names are journaled in `dir`'s work directory first.
    pub(crate) fn journaled(dir: &Path) -> Self {
        Self {
            journal: Some(dir.join(WORK).join(JOURNAL)),
            ..Self::new(dir)
        }
    }

    /// The path a name is written to (for messages).
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Writes `bytes` as output `name` (a plain file name, written once).
    pub fn bytes(&mut self, name: &str, bytes: &[u8]) -> Result<(), ReproError> {
        if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') || name == MANIFEST {
            return Err(SinkError::NotAName { name: name.to_owned() }.into());
        }
        if self.written.contains_key(name) {
            return Err(SinkError::Twice { path: self.path(name) }.into());
        }
        if let Some(memory) = &mut self.memory {
            memory.insert(name.to_owned(), bytes.to_vec());
        } else {
            if let Some(journal) = &self.journal {
                let names: Vec<&str> = self.written.keys().map(String::as_str).chain([name]).collect();
                write_atomic(journal, ron_text(&names)?.as_bytes())?;
            }
            write_atomic(&self.path(name), bytes)?;
        }
        self.written.insert(name.to_owned(), sha256_hex(bytes));
        Ok(())
    }

    /// Writes a text file.
    pub fn text(&mut self, name: &str, text: &str) -> Result<(), ReproError> {
        self.bytes(name, text.as_bytes())
    }

    /// Writes a value as pretty RON.
    pub fn ron<T: Serialize>(&mut self, name: &str, value: &T) -> Result<(), ReproError> {
        let text =
            ron::ser::to_string_pretty(value, ron::ser::PrettyConfig::default()).map_err(|e| SinkError::Serialize {
                path: self.path(name),
                message: e.to_string(),
            })?;
        self.text(name, &text)
    }

    /// Writes rows of serialisable records as CSV (header from the field names).
    pub fn csv<T: Serialize>(&mut self, name: &str, rows: &[T]) -> Result<(), ReproError> {
        let bad = |e: &dyn std::fmt::Display| SinkError::Serialize {
            path: self.path(name),
            message: e.to_string(),
        };
        let mut w = csv::Writer::from_writer(Vec::new());
        for r in rows {
            w.serialize(r).map_err(|e| bad(&e))?;
        }
        let bytes = w.into_inner().map_err(|e| bad(&e))?;
        self.bytes(name, &bytes)
    }

    /// Writes `claims.csv` and returns the claims.
    pub fn claims(&mut self, claims: Vec<Claim>) -> Result<Vec<Claim>, ReproError> {
        self.text("claims.csv", &claims::to_csv(&claims))?;
        Ok(claims)
    }

    /// Every output written, with its SHA-256, in name order.
    pub fn files(&self) -> Vec<(String, String)> {
        self.written.iter().map(|(n, h)| (n.clone(), h.clone())).collect()
    }
}

/// Removes what an earlier run left in `dir`: its manifests and the outputs its manifest or
/// its journal names (nothing else: other files and subdirectories stay).
pub(crate) fn remove_previous_outputs(dir: &Path) -> Result<(), ReproError> {
    let mut names: Vec<String> = vec![MANIFEST.into(), SHARD_MANIFEST.into()];
    if let Ok(m) = read_ron::<Manifest>(&dir.join(MANIFEST)) {
        names.extend(m.files.into_iter().map(|f| f.0));
    }
    if let Ok(journal) = read_ron::<Vec<String>>(&dir.join(WORK).join(JOURNAL)) {
        names.extend(journal);
    }
    for name in names.iter().filter(|n| !n.contains(['/', '\\']) && !n.starts_with('.')) {
        let p = dir.join(name);
        if p.is_file() {
            std::fs::remove_file(&p).map_err(|e| ReproError::Io(qdsega::io::IoError::new(&p, e)))?;
        }
    }
    Ok(())
}

/// Reads rows written by [`Sink::csv`].
pub fn read_csv<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, ReproError> {
    let text = qdsega::io::read_text(path)?;
    let mut r = csv::Reader::from_reader(text.as_bytes());
    r.deserialize()
        .enumerate()
        .map(|(i, row)| {
            row.map_err(|e| {
                SinkError::Row {
                    path: path.to_path_buf(),
                    row: i + 2,
                    message: e.to_string(),
                }
                .into()
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sink_records_what_it_writes() {
        // RUN.R13: every output goes through the sink, which lists it with its hash in name
        // order; a name written twice or one that is not a plain file name is refused; a
        // fresh run removes what the previous manifest and journal name, and nothing else.
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join(WORK)).unwrap();
        let mut sink = Sink::journaled(dir.path());
        sink.text("b.txt", "b").unwrap();
        sink.csv("a.csv", &[(1, 2)]).unwrap();
        assert!(sink.text("b.txt", "again").is_err());
        for bad in ["", "sub/x", ".hidden", MANIFEST] {
            assert!(sink.text(bad, "x").is_err(), "{bad}");
        }
        let files = sink.files();
        assert_eq!(
            files.iter().map(|f| f.0.as_str()).collect::<Vec<_>>(),
            ["a.csv", "b.txt"]
        );
        assert_eq!(files[1].1, sha256_hex(b"b"));
        std::fs::create_dir_all(dir.path().join("variants")).unwrap();
        std::fs::write(dir.path().join("config.ron"), "()").unwrap();
        remove_previous_outputs(dir.path()).unwrap();
        assert!(!dir.path().join("a.csv").exists() && !dir.path().join("b.txt").exists());
        assert!(dir.path().join("variants").is_dir() && dir.path().join("config.ron").exists());
    }
}
