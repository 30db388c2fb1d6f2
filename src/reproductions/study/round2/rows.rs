//! The rows of the study's round 2, made from the records alone: one [`R2Row`] per run
//! (`round2_runs.csv`, what H1r–H6r are judged from), the per-arm summary of
//! `round2.csv` ([`R2Summary`], filled by the judge: its rates and the selection rule's rank
//! are verdicts) and the per-arm, per-generation rows of `round2_generations.csv`.
//!
//! The size of the Q-table is read two ways: *dense*, the (N_s + 1) × N_a table of the
//! generation (the primary reading, registered before the runs), and *visited*, the entries
//! Q-learning updated in the generation (reported beside it).

use serde::{Deserialize, Serialize};

use super::config::{R2Stage, SizeReading};
use super::plan::StudyRound2Plan;
use crate::runs::arm::{first_success, ArmRecord};
use crate::runs::arm_row::ArmRunRow;
use qdsega::engine::GenerationRecord;
use qdsega_runset::stats::quantile;
use qdsega_runset::{Records, ReproError};

/// The generations of `round2_generations.csv`: 1 to this.
pub const GENERATION_ROWS: usize = 10;

/// Every row of round 2.
#[derive(Debug, Clone, PartialEq)]
pub struct Round2Rows {
    /// One row per run, in run-set order.
    pub runs: Vec<R2Row>,
    /// Per arm (in run order), its first [`GENERATION_ROWS`] generations.
    pub generations: Vec<R2GenerationRow>,
}

impl Round2Rows {
    /// The rows of `plan`'s records.
    pub fn of(plan: &StudyRound2Plan, records: &Records) -> Result<Self, ReproError> {
        let from = plan.cfg.claims.h4_from_generation;
        let (mut runs, mut generations) = (Vec::new(), Vec::new());
        for ((name, stage, _), list) in plan.arms.iter().zip(&plan.runs) {
            let recs = records.of(list)?;
            for r in &recs {
                runs.push(R2Row::of(r.index, name, *stage, r.run.seed, &r.record, from));
            }
            let mine: Vec<&ArmRecord> = recs.iter().map(|r| &r.record).collect();
            generations.extend(generation_rows(name, *stage, &mine, GENERATION_ROWS));
        }
        Ok(Self { runs, generations })
    }
}

/// One run of round 2, everything its claims are judged from (a row of `round2_runs.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct R2Row {
    /// Position in the run set.
    pub index: usize,
    /// The arm.
    pub arm: String,
    /// Development or held-out.
    pub stage: R2Stage,
    /// The seed.
    pub seed: u64,
    /// Generations run.
    pub generations: usize,
    /// Generation 1: gain.
    pub first_gain: f64,
    /// Generation 1: episodes that reached the goal.
    pub first_goal_episodes: u64,
    /// First generation with a goal episode (`None`: never).
    pub first_success: Option<usize>,
    /// Dense table (N_s × N_a) of generation 1.
    pub size_first: usize,
    /// Dense table at the generation of first success.
    pub size_at_success: Option<usize>,
    /// Largest dense table.
    pub size_peak: usize,
    /// Largest dense table from `h4_from_generation` on.
    pub size_peak_from: usize,
    /// Last dense table.
    pub size_final: usize,
    /// Entries visited in generation 1.
    pub visited_first: usize,
    /// Entries visited in the generation of first success.
    pub visited_at_success: Option<usize>,
    /// Most entries visited in a generation.
    pub visited_peak: usize,
    /// Most entries visited in a generation from `h4_from_generation` on.
    pub visited_peak_from: usize,
    /// Entries visited in the last generation.
    pub visited_final: usize,
    /// Distinct actions (N_a) of generation 1.
    pub actions_first: usize,
    /// Distinct actions of generation 2.
    pub actions_second: Option<usize>,
    /// Actions of generation 1 no episode used (fit_u = 0).
    pub unused_first: usize,
    /// Largest gain.
    pub max_gain: f64,
    /// Mean gain from `h4_from_generation` on (`None` if the run is shorter).
    pub mean_gain_from: Option<f64>,
    /// H6: the final greedy behaviour reaches the goal with realisable moves only.
    pub success: bool,
    /// Its moves.
    pub moves: usize,
    /// Learning steps over the run.
    pub learning_steps: u64,
}

impl R2Row {
    /// The row of one run; `from` is H4r's first generation.
    pub fn of(index: usize, arm: &str, stage: R2Stage, seed: u64, record: &ArmRecord, from: usize) -> Self {
        let r = &record.records;
        let first = r.first();
        let success = first_success(r);
        let at = |g: usize| r.iter().find(|x| x.generation == g);
        let visited = |x: &GenerationRecord| x.subset.map_or(0, |d| d.q_visited as usize);
        let later: Vec<&GenerationRecord> = r.iter().filter(|x| x.generation >= from).collect();
        let base = ArmRunRow::of(index, arm, seed, 0.0, record);
        Self {
            index,
            arm: arm.to_owned(),
            stage,
            seed,
            generations: r.len(),
            first_gain: first.map_or(0.0, |x| x.gain),
            first_goal_episodes: first.map_or(0, |x| x.goal_episodes),
            first_success: success,
            size_first: first.map_or(0, |x| x.q_size),
            size_at_success: success.and_then(at).map(|x| x.q_size),
            size_peak: r.iter().map(|x| x.q_size).max().unwrap_or(0),
            size_peak_from: later.iter().map(|x| x.q_size).max().unwrap_or(0),
            size_final: r.last().map_or(0, |x| x.q_size),
            visited_first: first.map_or(0, visited),
            visited_at_success: success.and_then(at).map(visited),
            visited_peak: r.iter().map(visited).max().unwrap_or(0),
            visited_peak_from: later.iter().map(|x| visited(x)).max().unwrap_or(0),
            visited_final: r.last().map_or(0, visited),
            actions_first: first.map_or(0, |x| x.q_actions),
            actions_second: at(2).map(|x| x.q_actions),
            unused_first: first.map_or(0, |x| x.subset.map_or(0, |d| d.unused_actions as usize)),
            max_gain: r.iter().map(|x| x.gain).fold(0.0, f64::max),
            mean_gain_from: (!later.is_empty()).then(|| later.iter().map(|x| x.gain).sum::<f64>() / later.len() as f64),
            success: base.success(),
            moves: base.moves,
            learning_steps: base.learning_steps,
        }
    }

    /// (generation 1, at first success, peak, peak from H4r's generation, final) under `reading`.
    pub fn sizes(&self, reading: SizeReading) -> (usize, Option<usize>, usize, usize, usize) {
        match reading {
            SizeReading::Dense => (
                self.size_first,
                self.size_at_success,
                self.size_peak,
                self.size_peak_from,
                self.size_final,
            ),
            SizeReading::Visited => (
                self.visited_first,
                self.visited_at_success,
                self.visited_peak,
                self.visited_peak_from,
                self.visited_final,
            ),
        }
    }
}

/// One arm's round-2 summary (a row of `round2.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct R2Summary {
    /// The arm.
    pub arm: String,
    /// Development or held-out.
    pub stage: R2Stage,
    /// Runs.
    pub runs: usize,
    /// H1r–H6r: rate and Wilson lower end, primary reading.
    pub h1: f64,
    /// H1r lower end.
    pub h1_lo: f64,
    /// H2r.
    pub h2: f64,
    /// H2r lower end.
    pub h2_lo: f64,
    /// H3r.
    pub h3: f64,
    /// H3r lower end.
    pub h3_lo: f64,
    /// H4r.
    pub h4: f64,
    /// H4r lower end.
    pub h4_lo: f64,
    /// H5r.
    pub h5: f64,
    /// H5r lower end.
    pub h5_lo: f64,
    /// H6r.
    pub h6: f64,
    /// H6r lower end.
    pub h6_lo: f64,
    /// Claims whose lower end is ≥ `min_rate` (the selection rule's first key).
    pub passing: usize,
    /// Sum of the six rates (its second key).
    pub rate_sum: f64,
    /// H2r, H4r, H5r under the other reading of the size.
    pub h2_other: f64,
    /// H4r, other reading.
    pub h4_other: f64,
    /// H5r, other reading.
    pub h5_other: f64,
    /// Share of runs realising the task by generation 1, 2, 3, 4 (the H1/H3r trade-off).
    pub success_by_1: f64,
    /// By generation 2.
    pub success_by_2: f64,
    /// By generation 3.
    pub success_by_3: f64,
    /// By generation 4.
    pub success_by_4: f64,
    /// Median first success (realising runs).
    pub first_success_median: Option<f64>,
    /// Median dense table of generation 1.
    pub size_first_median: Option<f64>,
    /// Median growth to the generation of first success (realising runs).
    pub growth_median: Option<f64>,
    /// Median peak dense table.
    pub size_peak_median: Option<f64>,
    /// Median distinct actions of generation 1 (of the population's individuals).
    pub actions_first_median: Option<f64>,
    /// Median distinct actions of generation 2.
    pub actions_second_median: Option<f64>,
    /// Median actions of generation 1 that no episode used (fit_u = 0).
    pub unused_first_median: Option<f64>,
    /// Learning steps per run (the rule's third key: lower is cheaper).
    pub learning_steps_per_run: f64,
    /// Rank by the selection rule (development arms; 1 = chosen by the rule).
    pub rank: Option<usize>,
}

/// One row of `round2_generations.csv`: an arm's runs at one generation (growth and early
/// success side by side).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct R2GenerationRow {
    /// The arm.
    pub arm: String,
    /// Development or held-out.
    pub stage: R2Stage,
    /// The generation.
    pub generation: usize,
    /// Runs.
    pub runs: usize,
    /// Share of runs with a goal episode by this generation.
    pub success_by: f64,
    /// Median dense table.
    pub size_median: Option<f64>,
    /// Median visited entries.
    pub visited_median: Option<f64>,
    /// Median distinct actions.
    pub actions_median: Option<f64>,
    /// Median actions unused by every episode (fit_u = 0).
    pub unused_median: Option<f64>,
    /// Median share of the run's generations with a solvable subset so far (lens).
    pub solvable_share: f64,
}

/// The first `generations` generations of every arm's runs.
pub fn generation_rows(arm: &str, stage: R2Stage, records: &[&ArmRecord], generations: usize) -> Vec<R2GenerationRow> {
    (1..=generations)
        .map(|g| {
            let at: Vec<&GenerationRecord> = records.iter().filter_map(|r| r.records.get(g - 1)).collect();
            let med =
                |f: &dyn Fn(&GenerationRecord) -> f64| quantile(&at.iter().map(|x| f(x)).collect::<Vec<_>>(), 0.5);
            let n = records.len().max(1) as f64;
            R2GenerationRow {
                arm: arm.to_owned(),
                stage,
                generation: g,
                runs: records.len(),
                success_by: records
                    .iter()
                    .filter(|r| first_success(&r.records).is_some_and(|f| f <= g))
                    .count() as f64
                    / n,
                size_median: med(&|x| x.q_size as f64),
                visited_median: med(&|x| x.subset.map_or(0.0, |d| d.q_visited as f64)),
                actions_median: med(&|x| x.q_actions as f64),
                unused_median: med(&|x| x.subset.map_or(0.0, |d| d.unused_actions as f64)),
                solvable_share: at
                    .iter()
                    .filter(|x| x.subset.is_some_and(|d| d.subset_solvable))
                    .count() as f64
                    / n,
            }
        })
        .collect()
}
