//! `qdsega verify` of one reproduction's directory: the manifest, every file's hash, and
//! every claim re-judged from the written records.

use std::path::Path;

use super::error::ReproError;
use super::manifest::{read_ron, sha256_hex, Manifest, MANIFEST, SHARD_MANIFEST, WORK};
use super::plan::{order, Plan};
use crate::claims::Claim;

/// A file of `dir` that looks like an output and that the manifest does not list: every
/// file but the manifest, the reproduction's own `config.ron` and hidden files (the lock,
/// temporary files); subdirectories (`variants/`, `study/`) are not outputs.
fn unlisted_file(dir: &Path, m: &Manifest) -> Option<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .ok()?
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != MANIFEST && n != "config.ron" && !n.starts_with('.'))
        .collect();
    names.sort();
    names.into_iter().find(|n| !m.files.iter().any(|f| &f.0 == n))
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
/// hash, and claims re-judged from the records equal to `claims.csv`. `plan_of` builds the
/// plan from the manifest's config.
pub fn verify_dir<P: Plan>(dir: &Path, name: &str, plan_of: impl Fn(&str) -> Result<P, ReproError>) -> Verified {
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
    let runs = match order(&plan) {
        Ok(r) => r.len(),
        Err(e) => return broken(format!("{}: {e}", mp.display())),
    };
    if m.reproduction != name || m.runs != runs {
        return broken(format!(
            "{}: the manifest does not describe this reproduction's run set (its name or number of runs differ)",
            mp.display()
        ));
    }
    if let Some(unlisted) = unlisted_file(dir, &m) {
        return broken(format!(
            "{}: the manifest does not describe this reproduction's outputs: {} is not listed",
            mp.display(),
            dir.join(unlisted).display()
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
