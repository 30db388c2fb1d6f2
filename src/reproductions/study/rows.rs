//! The study's rows, made from the records alone: one [`ArmRunRow`] per QDSEGA run
//! (`runs.csv`: every arm's runs, then the curve's; what the claims are judged from), the
//! curve's rows (`curve.csv`), the reduced arm's runs and summary (`reduced_runs.csv`,
//! `reduced.csv`), and the per-arm row of `study.csv` ([`ArmRow`], with the judge's
//! verdicts). The judge and the writers both read them; neither makes its own.

use serde::{Deserialize, Serialize};

use super::config::ArmStage;
use super::plan::StudyPlan;
use crate::runs::arm_row::ArmRunRow;
use crate::runs::reduced::{ReducedSeed, SeedTally};
use qdsega::engine::RunDiagnosis;
use qdsega_runset::stats::{quantile, Rate};
use qdsega_runset::{Records, ReproError};

/// Every row of the study's runs but round 2's.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRows {
    /// One row per QDSEGA run, in run-set order: every arm's (role = the arm's name), then
    /// the curve's (role `curve`).
    pub runs: Vec<ArmRunRow>,
    /// One row per limit of the curve.
    pub curve: Vec<CurveRow>,
    /// The planner's fewest moves at the first-reading limit.
    pub fewest: Option<usize>,
    /// Bounds on the critical limit: proven lower, planner's upper.
    pub bounds: (f64, Option<f64>),
    /// The reduced arm's runs.
    pub reduced_runs: Vec<ReducedSeed>,
    /// The reduced arm's summary.
    pub reduced: ReducedSummary,
}

impl StudyRows {
    /// The rows of `plan`'s records.
    pub fn of(plan: &StudyPlan, records: &Records) -> Result<Self, ReproError> {
        let mut runs = Vec::new();
        for (arm, list) in plan.cfg.arms.iter().zip(&plan.runs) {
            for r in records.of(list)? {
                runs.push(ArmRunRow::of(r.index, &arm.name, r.run.seed, r.run.limit(), &r.record));
            }
        }
        let mut curve_runs = Vec::new();
        for list in &plan.curve {
            for r in records.of(list)? {
                curve_runs.push(ArmRunRow::of(r.index, "curve", r.run.seed, r.run.limit(), &r.record));
            }
        }
        let witnesses = records.of(&plan.curve_witness)?;
        let curve = plan
            .cfg
            .curve
            .limits
            .iter()
            .enumerate()
            .map(|(k, &limit)| CurveRow::of(limit, &curve_runs, witnesses.get(k).and_then(|w| w.record.moves())))
            .collect();
        runs.extend(curve_runs);
        let critical = records.one(&plan.bounds)?.record;
        let optimum = records.one(&plan.optimum)?.record.optimum;
        let reduced_runs: Vec<ReducedSeed> = records.of(&plan.reduced)?.into_iter().map(|r| r.record).collect();
        Ok(Self {
            runs,
            curve,
            fewest: records.one(&plan.witness)?.record.moves(),
            bounds: (critical.lower_bound, critical.upper.upper_bound),
            reduced: ReducedSummary::of(plan, optimum, &reduced_runs),
            reduced_runs,
        })
    }
}

/// The reduced arm's results (a row of `reduced.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReducedSummary {
    /// Links.
    pub n_links: usize,
    /// Limit, m g l.
    pub limit: f64,
    /// BFS optimum.
    pub optimum: Option<usize>,
    /// Runs.
    pub runs: usize,
    /// Runs whose acquired behaviour reached the handstand.
    pub successes: usize,
    /// Median moves / optimum over the successful runs.
    pub median_ratio: Option<f64>,
    /// Runs never in subset (lens).
    pub never_in_subset: usize,
    /// In subset, not learned.
    pub in_subset_not_learned: usize,
    /// Learned, then lost.
    pub learned_then_lost: usize,
    /// Kept.
    pub kept: usize,
}

impl ReducedSummary {
    /// The reduced arm's summary from its runs and its BFS optimum.
    pub fn of(plan: &StudyPlan, optimum: Option<usize>, reduced: &[ReducedSeed]) -> Self {
        let t = SeedTally::of(reduced, optimum);
        Self {
            n_links: plan.cfg.reduced.n_links,
            limit: plan.reduced_limit,
            optimum,
            runs: t.runs,
            successes: t.successes,
            median_ratio: t.median_ratio,
            never_in_subset: t.never_in_subset,
            in_subset_not_learned: t.in_subset_not_learned,
            learned_then_lost: t.learned_then_lost,
            kept: t.kept,
        }
    }
}

/// One row of `study.csv`: an arm's runs, their rates and what limited them.
#[derive(Debug, Clone, Serialize)]
pub struct ArmRow {
    /// The arm.
    pub arm: String,
    added: String,
    /// Screening or judged.
    pub stage: ArmStage,
    seeds: String,
    runs: usize,
    /// Share of runs whose acquired behaviour reached the handstand.
    pub success_rate: f64,
    /// Its 95% Wilson interval's lower end.
    pub success_lo: f64,
    /// Its upper end.
    pub success_hi: f64,
    h1_rate: f64,
    h2_rate: f64,
    h3_rate: f64,
    h3_lo: f64,
    h4_rate: f64,
    h4_lo: f64,
    h5_rate: f64,
    h6_rate: f64,
    h6_lo: f64,
    first_success_median: Option<f64>,
    ever_solvable: usize,
    solvable_generation_share: f64,
    never_in_subset: usize,
    in_subset_not_learned: usize,
    learned_then_lost: usize,
    kept: usize,
    moves_median: Option<f64>,
    planner_fewest: Option<usize>,
    learning_steps_per_run: f64,
    lens_tests_per_run: f64,
}

impl ArmRow {
    /// The row of arm `a` of `plan`: its runs among `rows`, with `verdicts` (the judge's
    /// H1–H6 of each of them, in order) and the planner's `fewest` moves.
    pub fn of(plan: &StudyPlan, a: usize, rows: &[ArmRunRow], verdicts: &[[bool; 6]], fewest: Option<usize>) -> Self {
        let arm = &plan.cfg.arms[a];
        let mine: Vec<&ArmRunRow> = rows.iter().filter(|r| r.role == arm.name).collect();
        let rate = |i: usize| Rate::wilson(verdicts.iter().filter(|v| v[i]).count(), verdicts.len());
        let n = mine.len().max(1) as f64;
        let firsts: Vec<f64> = mine.iter().filter_map(|r| r.first_success).map(|g| g as f64).collect();
        let moves: Vec<f64> = mine.iter().filter(|r| r.success()).map(|r| r.moves as f64).collect();
        let count = |d: RunDiagnosis| mine.iter().filter(|r| r.diagnosis == d).count();
        let success = Rate::wilson(mine.iter().filter(|r| r.success()).count(), mine.len());
        let seeds = arm.seeds(&plan.cfg);
        let kind = if arm.stage == ArmStage::Screening {
            "dev"
        } else {
            "heldout"
        };
        Self {
            arm: arm.name.clone(),
            added: arm.added.clone(),
            stage: arm.stage,
            seeds: format!("{kind} {}..={}", seeds.first, seeds.first + seeds.count as u64 - 1),
            runs: mine.len(),
            success_rate: success.rate,
            success_lo: success.lo,
            success_hi: success.hi,
            h1_rate: rate(0).rate,
            h2_rate: rate(1).rate,
            h3_rate: rate(2).rate,
            h3_lo: rate(2).lo,
            h4_rate: rate(3).rate,
            h4_lo: rate(3).lo,
            h5_rate: rate(4).rate,
            h6_rate: rate(5).rate,
            h6_lo: rate(5).lo,
            first_success_median: quantile(&firsts, 0.5),
            ever_solvable: mine.iter().filter(|r| r.first_solvable.is_some()).count(),
            solvable_generation_share: mine
                .iter()
                .map(|r| r.solvable_generations as f64 / r.generations.max(1) as f64)
                .sum::<f64>()
                / n,
            never_in_subset: count(RunDiagnosis::NeverInSubset),
            in_subset_not_learned: count(RunDiagnosis::InSubsetNotLearned),
            learned_then_lost: count(RunDiagnosis::LearnedThenLost),
            kept: count(RunDiagnosis::Kept),
            moves_median: quantile(&moves, 0.5),
            planner_fewest: fewest,
            learning_steps_per_run: mine.iter().map(|r| r.learning_steps as f64).sum::<f64>() / n,
            lens_tests_per_run: mine.iter().map(|r| r.lens_checks as f64).sum::<f64>() / n,
        }
    }
}

/// The one column of `study.csv` the claims read back.
#[derive(Debug, Deserialize)]
pub struct ArmFewest {
    /// The planner's fewest moves at the first-reading limit.
    pub planner_fewest: Option<usize>,
}

/// One row of `curve.csv`: the curve arm at one limit, beside the planner's witness there.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveRow {
    /// The limit, m g l.
    pub torque_limit: f64,
    /// Runs.
    pub runs: usize,
    /// Runs whose acquired behaviour reached the handstand.
    pub successes: usize,
    /// Their share.
    pub rate: f64,
    /// Its 95% Wilson interval's lower end.
    pub ci_lo: f64,
    /// Its upper end.
    pub ci_hi: f64,
    /// The planner found a witness.
    pub witness_found: bool,
    /// The witness's moves.
    pub witness_moves: Option<usize>,
}

impl CurveRow {
    /// The row at `limit` from the curve's runs and the witness's moves there.
    fn of(limit: f64, curve: &[ArmRunRow], witness: Option<usize>) -> Self {
        let mine: Vec<&ArmRunRow> = curve.iter().filter(|r| (r.limit - limit).abs() < 1e-12).collect();
        let s = mine.iter().filter(|r| r.success()).count();
        let rate = Rate::wilson(s, mine.len());
        Self {
            torque_limit: limit,
            runs: mine.len(),
            successes: s,
            rate: rate.rate,
            ci_lo: rate.lo,
            ci_hi: rate.hi,
            witness_found: witness.is_some(),
            witness_moves: witness,
        }
    }
}
