//! `qdsega verify` of a tune (spec/tune.md, TUNE.R8): every batch directory verified as the
//! run set it is (manifest, hashes, every output re-derived from its records, `--rerun K`
//! runs re-executed), every batch re-planned from the ones before it and compared with its
//! recorded config (so no batch was chosen by hand), and `trials.csv` re-derived from the
//! batches and compared byte for byte.

use std::path::Path;

use super::batch::{self, BatchConfig, BatchPlan};
use super::drive::{batch_rows, finished_batch, plan_config, TRIALS};
use super::trials::State;
use super::{objective, Family, TuneVerified};
use qdsega_runset::config::config_text;
use qdsega_runset::{verify_with, Manifest, Verified, VerifyOptions, MANIFEST};

/// Checks the tune in `dir` (`<root>/NAME/tune/`) of family `F` (module docs).
pub fn verify<F: Family>(dir: &Path, opts: &VerifyOptions) -> TuneVerified {
    if !dir.exists() {
        return TuneVerified::Absent;
    }
    match check::<F>(dir, opts) {
        Ok(v) => v,
        Err(why) => TuneVerified::Broken(why),
    }
}

fn check<F: Family>(dir: &Path, opts: &VerifyOptions) -> Result<TuneVerified, String> {
    let first = dir.join(batch::name(0)).join(MANIFEST);
    let text = qdsega::io::read_text(&first).map_err(|e| format!("{}: no finished first batch: {e}", dir.display()))?;
    let m: Manifest = ron::from_str(&text).map_err(|e| format!("{}: corrupt manifest: {e}", first.display()))?;
    let cfg: BatchConfig = qdsega_runset::config::parse("the recorded batch config", &m.config)
        .map_err(|e| format!("{}: {e}", first.display()))?;
    let space = cfg.space;
    space
        .check::<F>("the recorded space", "")
        .map_err(|e| format!("{}: {e}", first.display()))?;
    let claims = objective::<F>(&space.objective).map_err(|e| e.to_string())?.claims;
    let mut state = State::new(space.clone(), claims);
    let mut reran = Vec::new();
    while let Some(cfg) = plan_config::<F>(&state, &space).map_err(|e| e.to_string())? {
        let name = batch::name(cfg.batch);
        let bdir = dir.join(&name);
        let text = config_text(&cfg);
        let manifest = finished_batch(&bdir, &text)
            .map_err(|e| e.to_string())?
            .ok_or_else(|| format!("{}: incomplete tune: this batch has not finished", bdir.display()))?;
        let v = verify_with(&bdir, &name, BatchPlan::<F>::recorded, opts);
        if let Verified::Broken(why) = v.verified {
            return Err(why);
        }
        reran.extend(v.reran.into_iter().map(|l| format!("{name}: {l}")));
        let rows = batch_rows(&bdir, &manifest, claims).map_err(|e| e.to_string())?;
        state.apply(&cfg.trials, rows).map_err(|e| e.to_string())?;
    }
    let path = dir.join(TRIALS);
    let written = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let derived = state.csv().map_err(|e| e.to_string())?;
    if written != derived {
        let line = written
            .lines()
            .zip(derived.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| written.lines().count().min(derived.lines().count()))
            + 1;
        return Err(format!(
            "{}: line {line}: does not follow from the batches' runs",
            path.display()
        ));
    }
    Ok(TuneVerified::Ok {
        batches: state.batches,
        trials: state.trials.len(),
        reran,
    })
}
