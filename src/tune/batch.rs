//! One batch of a tune as an ordinary run set (spec/tune.md, TUNE.R6).
//!
//! Its effective config ([`BatchConfig`], what `run.ron` records) holds the tune's name, the
//! batch's index, the whole space and the batch's trials, so the run set follows from it
//! alone (for `--resume`, `--shard`, `merge` and `verify`): for each trial in order, one run
//! of the family's run kind per seed its rung adds ([`SearchSpace::new_seeds`]), on the trial's
//! config (the base with its values). The writers judge every run by the space's objective
//! and write `runs.csv` (`trial`, `rung`, `seed`, one 0/1 column per claim, `measure`) and a
//! `claims.csv` with no claim: a batch measures, it judges nothing.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::space::SearchSpace;
use super::trials::{BatchTrial, RunRow};
use super::{objective, Family, Objective};
use qdsega::config::{RangeError, Validate};
use qdsega_runset::claims::Claim;
use qdsega_runset::{Group, Order, Plan, Records, ReproError, Runs, ShardManifest, Shared, Sink};

/// The header of a claims file that holds no claim.
const NO_CLAIMS: &str = "id,source,paper,measured,tolerance,verdict\n";

/// The effective config of a batch (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchConfig {
    /// The family's name.
    pub tune: String,
    /// The batch's index.
    pub batch: usize,
    /// The space.
    pub space: SearchSpace,
    /// The trials, by id.
    pub trials: Vec<BatchTrial>,
}

impl Validate for BatchConfig {
    fn validate(&self) -> Result<(), RangeError> {
        self.space.validate().map_err(|e| e.within("space"))?;
        for (i, t) in self.trials.iter().enumerate() {
            qdsega::config::require(
                t.rung < self.space.rungs.len() && t.point.len() == self.space.parameters.len(),
                &format!("trials[{i}]"),
                t,
                "a rung of the space and one coordinate per parameter",
            )?;
        }
        Ok(())
    }
}

/// The directory name of batch `b`.
pub fn name(b: usize) -> String {
    format!("batch-{b:03}")
}

/// A batch's run set (module docs).
pub struct BatchPlan<F: Family> {
    runs: Runs<F::Run>,
    meta: Vec<(usize, usize, u64)>,
    objective: &'static Objective<F::Run>,
}

impl<F: Family> BatchPlan<F> {
    /// The run set of `cfg`; refused if it is another family's or a seed leaves the
    /// family's development seeds.
    pub fn new(cfg: &BatchConfig) -> Result<Self, ReproError> {
        if cfg.tune != F::NAME {
            return Err(ReproError::Other(format!(
                "the batch belongs to the tune `{}`, not `{}`",
                cfg.tune,
                F::NAME
            )));
        }
        let space = &cfg.space;
        let objective = objective::<F>(&space.objective)?;
        let base = space.base_text::<F>("the space's base")?;
        let (mut order, mut runs, mut meta) = (Order::default(), Runs::new("trials"), Vec::new());
        for t in &cfg.trials {
            let label = format!("trial {}", t.trial);
            let config = Shared::new(space.trial_config::<F>(&base, &space.values(&t.point), &label)?);
            for seed in space.new_seeds(t.rung) {
                if !F::DEV_SEEDS.contains(&seed) {
                    return Err(ReproError::Other(format!(
                        "{label}: seed {seed} is outside {}'s development seeds {}..{}",
                        F::NAME,
                        F::DEV_SEEDS.start,
                        F::DEV_SEEDS.end
                    )));
                }
                runs.push(&mut order, F::run(&config, seed));
                meta.push((t.trial, t.rung, seed));
            }
        }
        Ok(Self { runs, meta, objective })
    }

    /// The run set of a recorded config text (a manifest's or a shard's).
    pub fn recorded(text: &str) -> Result<Self, ReproError> {
        Self::new(&qdsega_runset::config::parse::<BatchConfig>(
            "the recorded batch config",
            text,
        )?)
    }
}

/// The text of `runs.csv` of `rows`, under the objective's `claims`.
fn runs_csv(claims: &[&str], rows: &[RunRow]) -> Result<String, ReproError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let bad = |e: csv::Error| ReproError::Other(format!("runs.csv: {e}"));
    let mut header = vec!["trial", "rung", "seed"];
    header.extend(claims);
    header.push("measure");
    w.write_record(&header).map_err(bad)?;
    for r in rows {
        let mut row = vec![r.trial.to_string(), r.rung.to_string(), r.seed.to_string()];
        row.extend(r.passes.iter().map(|&p| u8::from(p).to_string()));
        row.push(format!("{:?}", r.measure));
        w.write_record(&row).map_err(bad)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| ReproError::Other(format!("runs.csv: {e}")))?;
    String::from_utf8(bytes).map_err(|e| ReproError::Other(format!("runs.csv: {e}")))
}

/// The rows of a batch's `runs.csv` at `path`, whose claim columns are `claims`.
pub fn read_runs(path: &Path, claims: &[&str]) -> Result<Vec<RunRow>, ReproError> {
    let text = qdsega::io::read_text(path)?;
    let bad = |line: usize, m: String| ReproError::Other(format!("{}:{line}: {m}", path.display()));
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r
        .headers()
        .map_err(|e| bad(1, e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let mut expected = vec!["trial", "rung", "seed"];
    expected.extend(claims);
    expected.push("measure");
    if header != expected {
        return Err(bad(
            1,
            format!("header is `{}`, expected `{}`", header.join(","), expected.join(",")),
        ));
    }
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| bad(line, e.to_string()))?;
        let field = |k: usize| rec.get(k).unwrap_or("");
        let num = |k: usize| -> Result<u64, ReproError> {
            field(k).parse::<u64>().map_err(|_| {
                bad(
                    line,
                    format!("`{}` = `{}` is not a whole number", expected[k], field(k)),
                )
            })
        };
        let passes = (0..claims.len())
            .map(|c| match field(3 + c) {
                "0" => Ok(false),
                "1" => Ok(true),
                other => Err(bad(line, format!("`{}` = `{other}` is not 0 or 1", claims[c]))),
            })
            .collect::<Result<Vec<bool>, _>>()?;
        let k = 3 + claims.len();
        let measure: f64 = field(k)
            .parse()
            .map_err(|_| bad(line, format!("`measure` = `{}` is not a number", field(k))))?;
        rows.push(RunRow {
            trial: num(0)? as usize,
            rung: num(1)? as usize,
            seed: num(2)?,
            passes,
            measure,
        });
    }
    Ok(rows)
}

impl<F: Family> Plan for BatchPlan<F> {
    fn groups(&self) -> Vec<&dyn Group> {
        vec![&self.runs]
    }

    fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
        let mut rows = Vec::with_capacity(self.meta.len());
        for (f, &(trial, rung, seed)) in records.of(&self.runs)?.into_iter().zip(&self.meta) {
            let v = (self.objective.judge)(f.run, &f.record);
            if v.passes.len() != self.objective.claims.len() {
                return Err(ReproError::Other(format!(
                    "the objective `{}` judged trial {trial}, seed {seed} on {} claims, not its {}",
                    self.objective.name,
                    v.passes.len(),
                    self.objective.claims.len()
                )));
            }
            rows.push(RunRow {
                trial,
                rung,
                seed,
                passes: v.passes,
                measure: v.measure,
            });
        }
        out.text("runs.csv", &runs_csv(self.objective.claims, &rows)?)?;
        out.text("claims.csv", NO_CLAIMS)?;
        Ok(Vec::new())
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        // No claims; the rows must still read back (the re-derivation compares their bytes).
        read_runs(&dir.join("runs.csv"), self.objective.claims)?;
        Ok(Vec::new())
    }
}

/// Merges the shards of batch `name` of family `F` into `out` (the tune's directory).
pub fn merge<F: Family>(name: &str, shards: &[(PathBuf, ShardManifest)], out: &Path) -> Result<(), ReproError> {
    let config = &shards
        .first()
        .ok_or_else(|| ReproError::Other(format!("no shard of {name} given")))?
        .1
        .config;
    qdsega_runset::merge(name, config, &BatchPlan::<F>::recorded(config)?, shards, out)?;
    Ok(())
}
