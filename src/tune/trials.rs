//! The state of a tune, derived from its finished batches alone, and `trials.csv`
//! (spec/tune.md, TUNE.R5).
//!
//! [`State::apply`] takes one finished batch (its planned trials and the rows of its
//! `runs.csv`) and updates every trial's runs, the standing of each (trial, rung) the batch
//! completed, and the promotions ([`super::halving`]); [`State::next_batch`] plans the next
//! batch from that: the trials promoted after the last batch at their next rung, then up to
//! `batch` new trials from the sampler. There is no other state: a tune started again reads
//! its finished batches back in order and arrives where it stopped.
//!
//! `trials.csv` has one row per (trial, rung) finished, by trial, then rung: `trial`,
//! `batch` (the batch that finished the rung), `rung`, `seeds` (`first-last`), `runs`, one
//! column per parameter (its config value, named by its field path), one per claim (how many
//! of the runs pass it), `objective` (the first claim's rate), `measure` (the runs' mean
//! measure) and `promoted` (whether the trial went on to the next rung).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::halving::{self, Standing};
use super::sampler::Sampler;
use super::space::SearchSpace;
use qdsega_runset::ReproError;

/// One trial of a batch: a new one at rung 0, or a promoted one at its next rung.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchTrial {
    /// The trial's id (the order it was asked in).
    pub trial: usize,
    /// The rung it runs at in this batch (it runs the seeds this rung adds).
    pub rung: usize,
    /// Its coordinates, one per parameter ([`super::space::Kind::value`] gives the values).
    pub point: Vec<f64>,
}

/// One run's row of a batch's `runs.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// The trial.
    pub trial: usize,
    /// The rung it ran for.
    pub rung: usize,
    /// The seed.
    pub seed: u64,
    /// Whether it passes each claim of the objective.
    pub passes: Vec<bool>,
    /// Its measure.
    pub measure: f64,
}

/// A trial's result at one rung.
#[derive(Debug, Clone, PartialEq)]
pub struct RungResult {
    /// The batch that finished it.
    pub batch: usize,
    /// Its runs (the rung's seed count).
    pub runs: usize,
    /// Runs passing each claim.
    pub counts: Vec<usize>,
    /// The first claim's rate.
    pub objective: f64,
    /// The mean measure.
    pub measure: f64,
}

/// One trial as far as it has run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Its id.
    pub id: usize,
    /// Its coordinates.
    pub point: Vec<f64>,
    /// Its runs by seed.
    pub runs: BTreeMap<u64, RunRow>,
    /// Its results at rungs `0..rungs.len()`.
    pub rungs: Vec<RungResult>,
    /// Whether it went on from each of those rungs.
    pub promoted: Vec<bool>,
}

/// The state of a tune (module docs).
pub struct State {
    /// The space.
    pub space: SearchSpace,
    /// The objective's claims.
    pub claims: Vec<String>,
    /// Every trial asked, by id.
    pub trials: Vec<Trial>,
    /// Batches applied.
    pub batches: usize,
    /// (trial, rung) promoted after the last batch, to run next.
    pending: Vec<(usize, usize)>,
}

impl State {
    /// A tune with no batch yet.
    pub fn new(space: SearchSpace, claims: &[&str]) -> Self {
        Self {
            space,
            claims: claims.iter().map(|c| (*c).to_owned()).collect(),
            trials: Vec::new(),
            batches: 0,
            pending: Vec::new(),
        }
    }

    /// The trials of the next batch (module docs); `None` when the tune is done.
    pub fn next_batch(&self) -> Result<Option<Vec<BatchTrial>>, ReproError> {
        let mut out: Vec<BatchTrial> = self
            .pending
            .iter()
            .map(|&(t, rung)| BatchTrial {
                trial: t,
                rung,
                point: self.trials[t].point.clone(),
            })
            .collect();
        let asked = self.trials.len();
        let n = self.space.batch.min(self.space.trials.saturating_sub(asked));
        if n > 0 {
            let mut sampler = Sampler::new(&self.space)?;
            // Told in rank order: TPE sorts what it is told by value, stably, so trials of
            // equal objective are split into good and bad by the measure, then the id.
            let mut told: Vec<(Standing, &Trial)> = self
                .trials
                .iter()
                .filter_map(|t| {
                    t.rungs.last().map(|top| {
                        let s = Standing {
                            trial: t.id,
                            objective: top.objective,
                            measure: top.measure,
                        };
                        (s, t)
                    })
                })
                .collect();
            told.sort_by(|a, b| halving::rank(&a.0, &b.0));
            for (s, t) in told {
                sampler.tell(&t.point, s.objective)?;
            }
            for (k, point) in sampler.ask(self.batches, asked, n)?.into_iter().enumerate() {
                out.push(BatchTrial {
                    trial: asked + k,
                    rung: 0,
                    point,
                });
            }
        }
        Ok((!out.is_empty()).then_some(out))
    }

    /// The (trial, rung, seed) of every run of a batch of `trials`, in run-set order.
    pub fn runs_of(&self, trials: &[BatchTrial]) -> Vec<(usize, usize, u64)> {
        trials
            .iter()
            .flat_map(|t| self.space.new_seeds(t.rung).map(move |s| (t.trial, t.rung, s)))
            .collect()
    }

    /// Applies the next batch: its `trials` as planned and the `rows` of its `runs.csv`.
    pub fn apply(&mut self, trials: &[BatchTrial], rows: Vec<RunRow>) -> Result<(), ReproError> {
        let bad = |m: String| ReproError::Other(format!("batch {}: {m}", self.batches));
        let expected = self.runs_of(trials);
        let got: Vec<(usize, usize, u64)> = rows.iter().map(|r| (r.trial, r.rung, r.seed)).collect();
        if got != expected {
            return Err(bad("its runs.csv does not hold the runs its trials plan".into()));
        }
        if rows.iter().any(|r| r.passes.len() != self.claims.len()) {
            return Err(bad("a row of runs.csv has not one verdict per claim".into()));
        }
        for t in trials {
            if t.rung == 0 {
                if t.trial != self.trials.len() {
                    return Err(bad(format!("trial {} is new out of order", t.trial)));
                }
                self.trials.push(Trial {
                    id: t.trial,
                    point: t.point.clone(),
                    runs: BTreeMap::new(),
                    rungs: Vec::new(),
                    promoted: vec![false; self.space.rungs.len()],
                });
            } else if !self.pending.contains(&(t.trial, t.rung)) {
                return Err(bad(format!("trial {} was not promoted to rung {}", t.trial, t.rung)));
            }
        }
        for r in rows {
            self.trials[r.trial].runs.insert(r.seed, r);
        }
        for t in trials {
            let result = self.result(t.trial, t.rung)?;
            self.trials[t.trial].rungs.push(result);
        }
        self.pending.clear();
        for r in 0..self.space.rungs.len().saturating_sub(1) {
            let finished: Vec<Standing> = self
                .trials
                .iter()
                .filter_map(|t| {
                    t.rungs.get(r).map(|x| Standing {
                        trial: t.id,
                        objective: x.objective,
                        measure: x.measure,
                    })
                })
                .collect();
            let promoted: Vec<usize> = self.trials.iter().filter(|t| t.promoted[r]).map(|t| t.id).collect();
            for t in halving::promote(&finished, &promoted, self.space.keep) {
                self.trials[t].promoted[r] = true;
                self.pending.push((t, r + 1));
            }
        }
        self.pending.sort_unstable();
        self.batches += 1;
        Ok(())
    }

    /// Trial `t`'s result at rung `rung`, from its runs on the rung's seeds.
    fn result(&self, t: usize, rung: usize) -> Result<RungResult, ReproError> {
        let trial = &self.trials[t];
        let mut counts = vec![0; self.claims.len()];
        let mut sum = 0.0;
        let seeds = self.space.rung_seeds(rung);
        let runs = seeds.clone().count();
        for s in seeds {
            let row = trial
                .runs
                .get(&s)
                .ok_or_else(|| ReproError::Other(format!("trial {t} has no run of seed {s} at rung {rung}")))?;
            for (c, &p) in counts.iter_mut().zip(&row.passes) {
                *c += usize::from(p);
            }
            sum += row.measure;
        }
        Ok(RungResult {
            batch: self.batches,
            runs,
            objective: counts.first().copied().unwrap_or(0) as f64 / runs as f64,
            measure: sum / runs as f64,
            counts,
        })
    }

    /// Whether every trial has been asked and none is waiting for its next rung.
    pub fn done(&self) -> bool {
        self.trials.len() >= self.space.trials && self.pending.is_empty()
    }

    /// The text of `trials.csv` (module docs).
    pub fn csv(&self) -> Result<String, ReproError> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let bad = |e: csv::Error| ReproError::Other(format!("trials.csv: {e}"));
        let mut header: Vec<String> = ["trial", "batch", "rung", "seeds", "runs"].map(String::from).to_vec();
        header.extend(self.space.parameters.iter().map(|p| p.name.clone()));
        header.extend(self.claims.iter().cloned());
        header.extend(["objective", "measure", "promoted"].map(String::from));
        w.write_record(&header).map_err(bad)?;
        for t in &self.trials {
            let values = self.space.values(&t.point);
            for (r, x) in t.rungs.iter().enumerate() {
                let seeds = self.space.rung_seeds(r);
                let mut row = vec![
                    t.id.to_string(),
                    x.batch.to_string(),
                    r.to_string(),
                    format!("{}-{}", seeds.start, seeds.end - 1),
                    x.runs.to_string(),
                ];
                row.extend(values.iter().cloned());
                row.extend(x.counts.iter().map(usize::to_string));
                row.extend([
                    x.objective.to_string(),
                    x.measure.to_string(),
                    t.promoted[r].to_string(),
                ]);
                w.write_record(&row).map_err(bad)?;
            }
        }
        let bytes = w
            .into_inner()
            .map_err(|e| ReproError::Other(format!("trials.csv: {e}")))?;
        String::from_utf8(bytes).map_err(|e| ReproError::Other(format!("trials.csv: {e}")))
    }
}
