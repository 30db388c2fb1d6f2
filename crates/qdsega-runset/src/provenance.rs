//! Where results were made, beside where they are checked: the build (commit, dirty flag)
//! and host a manifest records, and each of its shards', against the verifying binary's
//! (`qdsega verify`).
//!
//! Re-deriving and rerunning use the verifying binary's code, so they check the results
//! against that code: where it is another commit than the one that made them, `verify`
//! warns. Results made by a dirty build cannot be traced to any commit: `verify` refuses
//! them unless asked not to (`--allow-dirty`). The shards of one run set must have run one
//! commit.

use super::manifest::{build_commit, build_dirty, host_name, Manifest, ShardRun};
use super::merge::short_commit;

/// A build and the host it ran on.
#[derive(Debug, Clone, PartialEq)]
pub struct Build {
    /// Its commit (`None`: built outside a git checkout).
    pub commit: Option<String>,
    /// Whether its code had uncommitted changes.
    pub dirty: bool,
    /// The host.
    pub host: String,
}

impl Build {
    /// This binary's build, on this host.
    pub fn this() -> Self {
        Self {
            commit: build_commit().map(str::to_owned),
            dirty: build_dirty(),
            host: host_name(),
        }
    }

    /// `commit 6dca00dcb6b3 (clean) on host vm`.
    pub fn describe(&self) -> String {
        format!(
            "commit {} ({}) on host {}",
            short_commit(&self.commit),
            if self.dirty { "dirty" } else { "clean" },
            if self.host.is_empty() { "unknown" } else { &self.host }
        )
    }
}

/// Where the results of one manifest were made, and where they are checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The build and host that wrote the outputs (the run, or the merge).
    pub made: Build,
    /// When that started.
    pub started: String,
    /// Each shard's build, host and times; empty where the manifest predates them.
    pub shards: Vec<ShardRun>,
    /// The verifying binary's build and host.
    pub this: Build,
}

impl Provenance {
    /// Of manifest `m`, checked by this binary.
    pub fn of(m: &Manifest) -> Self {
        Self {
            made: Build {
                commit: m.commit.clone(),
                dirty: m.dirty,
                host: m.host.clone(),
            },
            started: m.started.clone(),
            shards: m.shards.clone(),
            this: Build::this(),
        }
    }

    /// One line: who made the results, and who checks them.
    pub fn line(&self) -> String {
        let shards = match self.shards.as_slice() {
            [] | [_] => String::new(),
            all => {
                let mut hosts: Vec<&str> = all.iter().map(|s| s.host.as_str()).collect();
                hosts.sort_unstable();
                hosts.dedup();
                format!(
                    ", merged from {} shards of commit {} run on host {}",
                    all.len(),
                    short_commit(&all[0].commit),
                    hosts.join(", ")
                )
            }
        };
        format!(
            "made by {}, {}{shards}; checked by {}",
            self.made.describe(),
            self.started,
            self.this.describe()
        )
    }

    /// Every build that made part of the results: the writer's and each shard's.
    fn builds(&self) -> impl Iterator<Item = (Option<&String>, bool)> {
        std::iter::once((self.made.commit.as_ref(), self.made.dirty))
            .chain(self.shards.iter().map(|s| (s.commit.as_ref(), s.dirty)))
    }

    /// A warning where the results were made by another build or host than this binary.
    pub fn warning(&self) -> Option<String> {
        let other_commit = self.builds().any(|(c, _)| c != self.this.commit.as_ref());
        let dirty = self.this.dirty;
        let other_host = self.made.host != self.this.host;
        if !(other_commit || dirty || other_host) {
            return None;
        }
        let mut what = Vec::new();
        if other_commit {
            what.push("another commit");
        }
        if other_host {
            what.push("another host");
        }
        let code = if other_commit || dirty {
            "; re-deriving and rerunning check them against this binary's code, not the code that made them"
        } else {
            ""
        };
        let this = if dirty { " (this binary is a dirty build)" } else { "" };
        Some(format!(
            "made on {}{this}{code}",
            if what.is_empty() {
                "this commit".to_owned()
            } else {
                what.join(" and ")
            }
        ))
    }

    /// A note where the manifest does not say where its shards ran.
    pub fn note(&self) -> Option<String> {
        self.shards.is_empty().then(|| {
            "the manifest predates shard provenance: if these results were merged from shards, where and on which commit the shards ran is unknown".to_owned()
        })
    }

    /// Whether a dirty build made any part of the results.
    pub fn dirty(&self) -> bool {
        self.builds().any(|(_, d)| d)
    }

    /// The shards' commits, if they are not all one.
    pub fn mixed_commits(&self) -> Option<String> {
        let first = self.shards.first()?;
        self.shards.iter().any(|s| s.commit != first.commit).then(|| {
            self.shards
                .iter()
                .map(|s| format!("shard {}/{}: {}", s.shard, s.shards, short_commit(&s.commit)))
                .collect::<Vec<_>>()
                .join(", ")
        })
    }
}
