//! The study's claims (spec/study.md): H1–H6 of the paper-literal and the best arm as rates
//! over held-out seeds, the best arm's moves against the planner's fewest (M-best), and the
//! reduced arm under the best arm's learner (R4-n-best), judged from the written rows alone;
//! and every arm's runs' verdicts on H1–H6 (for `study.csv`).

use std::path::Path;

use super::error::StudyError;
use super::plan::StudyPlan;
use super::rows::{ArmFewest, ReducedSummary, StudyRows};
use crate::runs::arm_row::{arm_claims, arm_verdicts, ArmRunRow};
use crate::runs::reduced::ReducedSeed;
use qdsega_runset::claims::{Claim, Verdict};
use qdsega_runset::stats::{quantile, Rate};
use qdsega_runset::{read_csv, ReproError};

/// What the judge finds in the rows.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyJudgement {
    /// The claims (round 2's are its own judge's).
    pub claims: Vec<Claim>,
    /// Per arm (in arm order), its runs' verdicts on H1–H6 under its own thresholds, in order.
    pub arm_verdicts: Vec<Vec<[bool; 6]>>,
}

/// The judgement of the rows.
pub fn judge(plan: &StudyPlan, rows: &StudyRows) -> StudyJudgement {
    let arm_verdicts = plan
        .cfg
        .arms
        .iter()
        .zip(&plan.arms)
        .map(|(arm, cfg)| {
            rows.runs
                .iter()
                .filter(|r| r.role == arm.name)
                .map(|r| arm_verdicts(r, &cfg.claims))
                .collect()
        })
        .collect();
    StudyJudgement {
        claims: claims(plan, &rows.runs, rows.fewest, &rows.reduced),
        arm_verdicts,
    }
}

/// The claims, from `runs.csv`'s rows (role = the arm's name; `curve` for the curve),
/// the planner's fewest moves and the reduced arm's summary.
pub fn claims(plan: &StudyPlan, rows: &[ArmRunRow], fewest: Option<usize>, reduced: &ReducedSummary) -> Vec<Claim> {
    // Every arm is judged by the first-reading base's thresholds (arms may not change
    // them: the config is refused otherwise).
    let thresholds = &plan.arms[plan.arm_index(&plan.cfg.literal)].claims;
    let min_rate = thresholds.min_rate;
    let mut out = Vec::new();
    for (which, name) in [("literal", &plan.cfg.literal), ("best", &plan.cfg.best)] {
        let judged: Vec<&ArmRunRow> = rows.iter().filter(|r| r.role == *name).collect();
        let per: Vec<Vec<Claim>> = judged.iter().map(|r| arm_claims(r, thresholds)).collect();
        for i in 0..6 {
            let passed = per.iter().filter(|c| c[i].verdict == Verdict::Pass).count();
            let rate = Rate::wilson(passed, per.len());
            let base = per.first().map(|c| c[i].clone());
            let (source, paper) = base.map_or((String::new(), String::new()), |b| (b.source, b.paper));
            out.push(Claim::new(
                &format!("H{}-{which}", i + 1),
                &source,
                &paper,
                format!(
                    "round 1: {name}, held-out seeds {}–{}: {rate}",
                    plan.cfg.heldout_seeds.first,
                    plan.cfg.heldout_seeds.first + plan.cfg.heldout_seeds.count as u64 - 1
                ),
                format!("95% CI lower end ≥ {min_rate}"),
                rate.lo >= min_rate,
            ));
        }
    }
    let best: Vec<&ArmRunRow> = rows.iter().filter(|r| r.role == plan.cfg.best && r.success()).collect();
    let moves: Vec<f64> = best.iter().map(|r| r.moves as f64).collect();
    let median = quantile(&moves, 0.5);
    out.push(Claim::new(
        "M-best",
        "Fig. 6 (ours: quality)",
        "the acquired behaviour is a short handstand",
        format!(
            "round 1: median moves {} over {} successful held-out runs; planner's fewest {}",
            median.map_or("-".into(), |m| format!("{m}")),
            moves.len(),
            fewest.map_or("-".into(), |f| f.to_string())
        ),
        format!("median ≤ {} × the planner's fewest", plan.cfg.max_moves_ratio),
        matches!((median, fewest), (Some(m), Some(f)) if m <= plan.cfg.max_moves_ratio * f as f64),
    ));
    let r = &plan.cfg.reduced;
    out.push(Claim::new(
        &format!("R4-{}-best", r.n_links),
        "Fig. 6 (ours: quality)",
        "QDSEGA acquires a handstand behaviour of realisable moves",
        format!(
            "round 1: {}-link arm, limit {:.4}, learner of `{}`: {}/{} held-out seeds reach the handstand; median moves/optimum {}",
            r.n_links,
            reduced.limit,
            r.arm,
            reduced.successes,
            reduced.runs,
            reduced.median_ratio.map_or("-".into(), |m| format!("{m:.2}"))
        ),
        format!("success rate ≥ {}, median ratio ≤ {}", r.min_success_rate, r.max_median_ratio),
        reduced.runs > 0
            && reduced.successes as f64 / reduced.runs as f64 >= r.min_success_rate
            && reduced.median_ratio.is_some_and(|m| m <= r.max_median_ratio),
    ));
    out
}

/// The claims again, from the files in `dir` alone.
pub fn rejudge(plan: &StudyPlan, dir: &Path) -> Result<Vec<Claim>, ReproError> {
    let rows: Vec<ArmRunRow> = read_csv(&dir.join("runs.csv"))?;
    let bfs: Vec<ReducedSummary> = read_csv(&dir.join("reduced.csv"))?;
    let optimum = bfs
        .first()
        .ok_or_else(|| ReproError::domain(StudyError::NoReducedRow))?
        .optimum;
    // The reduced arm's claim from its per-seed rows, not from the summary's aggregates.
    let runs: Vec<ReducedSeed> = read_csv(&dir.join("reduced_runs.csv"))?;
    let arms: Vec<ArmFewest> = read_csv(&dir.join("study.csv"))?;
    let fewest = arms.first().and_then(|a| a.planner_fewest);
    Ok(claims(plan, &rows, fewest, &ReducedSummary::of(plan, optimum, &runs)))
}
