//! The body-image rows, made from the records alone: one [`LearnerRow`] per learning run
//! (`bodyimage.csv`, what every claim is judged from), one [`WitnessRow`] per arm
//! (`witness.csv`), the per (task, links, learner) summary (`summary.csv`) and the slope
//! fits per (task, learner) (`fits.csv`, which BI2 is judged from). The judge and the
//! writers both read them; neither makes its own.
//!
//! # Steps to success, censored
//!
//! A run that never reaches the goal within its budget has no step count; it enters the
//! fits at the budget (censored): its true count is larger, so censoring can only flatten
//! the slope of a learner that fails more often on larger arms. Every fit reports how many
//! of its runs were censored.
//!
//! # The fit
//!
//! Ordinary least squares of $y = \ln(\text{steps})$ on $x = n$ over every run of a learner
//! (one point per run): slope $b$ with standard error $\mathrm{se}(b) =
//! \sqrt{\hat\sigma^2 / S_{xx}}$, $\hat\sigma^2 = \sum r^2/(N - 2)$, and the 95% interval
//! $b \pm 1.96\thinspace\mathrm{se}$. BI2 compares $D = b_c - k\thinspace b_a$ with
//! $\mathrm{se}(D) = \sqrt{\mathrm{se}\_c^2 + k^2 \mathrm{se}\_a^2}$ (independent runs) and
//! passes iff $D - 1.96\thinspace\mathrm{se}(D) > 0$.
//!
//! The logarithm is [`qdsega::math::ln`] (pure Rust), so the written numbers do not depend
//! on a platform's `log`.

use serde::{Deserialize, Serialize};

use super::config::BodyImageConfig;
use super::plan::BodyImagePlan;
use crate::runs::learner::LearnerRow;
use crate::runs::shaped_witness::ShapedWitnessRecord;
use qdsega::math::ln;
use qdsega_runset::stats::{quantile, round9, Rate};
use qdsega_runset::{Records, ReproError};

/// Every row of the body-image run set but round 2's.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyImageRows {
    /// One row per learning run (round 2's variants after the shipped learners).
    pub learners: Vec<LearnerRow>,
    /// One row per arm, in `links` order.
    pub witness: Vec<WitnessRow>,
    /// Per (task, links, learner).
    pub summary: Vec<LearnerSummaryRow>,
    /// Per (task, learner).
    pub fits: Vec<FitRow>,
}

impl BodyImageRows {
    /// The rows of `plan`'s records.
    pub fn of(plan: &BodyImagePlan, records: &Records) -> Result<Self, ReproError> {
        let cfg = &plan.cfg;
        let bfs = records.of(&plan.bfs)?;
        let witness: Vec<WitnessRow> = records
            .of(&plan.witness)?
            .iter()
            .map(|w| {
                let (n, limit) = (w.run.witness.arm.n_links, w.run.witness.limit);
                let fewest = bfs.iter().find(|b| b.run.n_links == n).and_then(|b| b.record.optimum);
                WitnessRow::of(n, limit, cfg.limit_share, &w.record, fewest)
            })
            .collect();
        let mut learners: Vec<LearnerRow> = records.of(&plan.runs)?.into_iter().map(|r| r.record).collect();
        if let Some(r2) = &plan.round2 {
            learners.extend(records.of(&r2.variants)?.into_iter().map(|r| r.record));
        }
        Ok(Self {
            summary: summary(cfg, &learners, &witness),
            fits: fits(cfg, &learners),
            learners,
            witness,
        })
    }
}

/// Per arm: its limit, the fewest moves known and what the shared reward pays along its
/// witness (a row of `witness.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WitnessRow {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l.
    pub limit: f64,
    /// The limit's share of the straight swing-up's peak.
    pub share: f64,
    /// The straight swing-up is blocked.
    pub straight_swing_up_blocked: bool,
    /// BFS fewest moves from hanging to the straight handstand (small arms only).
    pub bfs_fewest_moves: Option<usize>,
    /// The planner's witness: its moves (an upper bound on the fewest).
    pub witness_moves: Option<usize>,
    /// The witness's unit-step path length (an upper bound on (c)'s shortest solution).
    pub witness_unit_steps: Option<usize>,
    /// The witness's peak static torque, m g l.
    pub witness_peak_torque: Option<f64>,
    /// Unit steps of the witness path to its first state in the handstand task's goal.
    pub unit_steps_to_goal: Option<usize>,
    /// The shared reward's discounted return of following those unit steps to the goal.
    pub unit_return_to_goal: Option<f64>,
    /// Its best return of a penalty after some prefix of them ([`qdsega_robots::bodyimage::diagnosis`]).
    pub unit_best_penalty_return: Option<f64>,
    /// The prefix length of that penalty, unit steps.
    pub unit_penalty_after: Option<usize>,
    /// The return of following the witness's moves (desired states) to the goal.
    pub moves_return_to_goal: Option<f64>,
    /// Its best return of a penalty after some prefix of the moves.
    pub moves_best_penalty_return: Option<f64>,
}

impl WitnessRow {
    /// The row of the `n`-link arm under `limit` (`share` of the straight swing-up's peak)
    /// from its witness record and, on small arms, its BFS fewest moves.
    pub fn of(n: usize, limit: f64, share: f64, r: &ShapedWitnessRecord, bfs: Option<usize>) -> Self {
        let w = r.witness.witness.as_ref();
        let (unit, moves) = (r.unit_returns, r.move_returns);
        WitnessRow {
            n_links: n,
            limit: round9(limit),
            share,
            straight_swing_up_blocked: r.straight_swing_up_blocked,
            bfs_fewest_moves: bfs,
            witness_moves: w.map(|w| w.moves.len() - 1),
            witness_unit_steps: w.map(|w| w.path.len() - 1),
            witness_peak_torque: w.map(|w| round9(w.peak_torque)),
            unit_steps_to_goal: unit.map(|r| r.moves),
            unit_return_to_goal: unit.map(|r| round9(r.to_goal)),
            unit_best_penalty_return: unit.map(|r| round9(r.best_penalty)),
            unit_penalty_after: unit.map(|r| r.penalty_after),
            moves_return_to_goal: moves.map(|r| round9(r.to_goal)),
            moves_best_penalty_return: moves.map(|r| round9(r.best_penalty)),
        }
    }
}

/// z of a two-sided 95% interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// A least-squares line through points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fit {
    /// Points.
    pub points: usize,
    /// Slope.
    pub slope: f64,
    /// Its standard error (0 with fewer than 3 points or no spread).
    pub se: f64,
    /// Intercept.
    pub intercept: f64,
}

/// OLS of `y` on `x` (module docs); `None` with fewer than 2 points or no spread in x.
pub fn ols(points: &[(f64, f64)]) -> Option<Fit> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let se = if n > 2 {
        let rss: f64 = points
            .iter()
            .map(|p| {
                let r = p.1 - intercept - slope * p.0;
                r * r
            })
            .sum();
        (rss / (nf - 2.0) / sxx).sqrt()
    } else {
        0.0
    };
    Some(Fit {
        points: n,
        slope,
        se,
        intercept,
    })
}

/// The fit of ln(steps to success) against n for the learner labelled `learner` (a
/// variant's label is `learner/variant`) on `task`, and how many runs were censored at the
/// budget.
pub fn steps_fit(rows: &[LearnerRow], task: &str, learner: &str, budget: u64) -> (Option<Fit>, usize) {
    let mine: Vec<&LearnerRow> = rows.iter().filter(|r| r.task == task && r.learner == learner).collect();
    let censored = mine.iter().filter(|r| r.steps_to_success.is_none()).count();
    let points: Vec<(f64, f64)> = mine
        .iter()
        .map(|r| {
            let s = r.steps_to_success.unwrap_or(budget).max(1);
            (r.n_links as f64, ln(s as f64))
        })
        .collect();
    (ols(&points), censored)
}

/// One row of `summary.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LearnerSummaryRow {
    /// The task.
    pub task: String,
    /// Links.
    pub n_links: usize,
    /// The learner's label.
    pub learner: String,
    /// Runs.
    pub runs: usize,
    /// Runs that reached the goal.
    pub successes: usize,
    /// Their share.
    pub success_rate: f64,
    /// Its 95% Wilson interval's lower end.
    pub success_lo: f64,
    /// Its upper end.
    pub success_hi: f64,
    /// Runs whose evaluated greedy policy reached the goal.
    pub greedy_successes: usize,
    /// Their share.
    pub greedy_rate: f64,
    /// Median steps to success, failures censored at the budget.
    pub steps_median: f64,
    /// Lower quartile of the same.
    pub steps_q25: f64,
    /// Upper quartile of the same.
    pub steps_q75: f64,
    /// Runs censored at the budget.
    pub censored: usize,
    /// Median steps to success over the successful runs only.
    pub steps_median_successful: Option<f64>,
    /// Median steps to greedy success, failures at the budget.
    pub greedy_steps_median: f64,
    /// Median moves of the successful greedy policies.
    pub greedy_moves_median: Option<f64>,
    /// The fewest moves known (BFS, else the witness's).
    pub fewest_moves: Option<usize>,
    /// Median Q-table entries.
    pub entries_median: f64,
    /// Lower quartile of the same.
    pub entries_q25: f64,
    /// Upper quartile of the same.
    pub entries_q75: f64,
    /// Most entries of any run.
    pub entries_max: u64,
    /// Median distinct move checks.
    pub move_checks_median: f64,
    /// Median environment steps used.
    pub steps_used_median: f64,
    /// Median best tip height over the arm's length.
    pub best_tip_median: f64,
}

/// One row of `fits.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitRow {
    task: String,
    learner: String,
    runs: usize,
    censored: usize,
    slope: Option<f64>,
    slope_lo: Option<f64>,
    slope_hi: Option<f64>,
}

fn q(values: &[f64], p: f64) -> f64 {
    quantile(values, p).unwrap_or(0.0)
}

fn rows_of<'a>(rows: &'a [LearnerRow], task: &str, n: usize, label: &str) -> Vec<&'a LearnerRow> {
    rows.iter()
        .filter(|r| r.task == task && r.n_links == n && r.learner == label)
        .collect()
}

/// Every learner label of `bodyimage.csv`: the shipped learners in config order, then round
/// 2's variants (`learner/variant`) in config order, so that `summary.csv` and `fits.csv`
/// cover every row.
pub fn labels(cfg: &BodyImageConfig) -> Vec<String> {
    let shipped = cfg.learners.iter().map(|l| l.label().to_owned());
    let variants = cfg
        .round2
        .iter()
        .flat_map(|r2| r2.variants.iter().map(|(l, v)| format!("{}/{}", l.label(), v.label())));
    shipped.chain(variants).collect()
}

/// `summary.csv`'s rows, in (task, links, learner) order, round 2's variants after the learners.
pub fn summary(cfg: &BodyImageConfig, rows: &[LearnerRow], witness: &[WitnessRow]) -> Vec<LearnerSummaryRow> {
    let mut out = Vec::new();
    let budget = cfg.budget as f64;
    for t in &cfg.tasks {
        for &n in &cfg.links {
            let fewest = witness
                .iter()
                .find(|w| w.n_links == n)
                .and_then(|w| w.bfs_fewest_moves.or(w.witness_moves));
            for l in &labels(cfg) {
                let mine = rows_of(rows, &t.name, n, l);
                let rate = Rate::wilson(mine.iter().filter(|r| r.success).count(), mine.len());
                let greedy = mine.iter().filter(|r| r.greedy_success).count();
                let steps: Vec<f64> = mine
                    .iter()
                    .map(|r| r.steps_to_success.map_or(budget, |s| s as f64))
                    .collect();
                let ok: Vec<f64> = mine
                    .iter()
                    .filter_map(|r| r.steps_to_success)
                    .map(|s| s as f64)
                    .collect();
                let gsteps: Vec<f64> = mine
                    .iter()
                    .map(|r| r.steps_to_greedy.map_or(budget, |s| s as f64))
                    .collect();
                let gmoves: Vec<f64> = mine.iter().filter_map(|r| r.greedy_moves).map(|m| m as f64).collect();
                let entries: Vec<f64> = mine.iter().map(|r| r.entries as f64).collect();
                let col = |f: &dyn Fn(&LearnerRow) -> f64| -> Vec<f64> { mine.iter().map(|r| f(r)).collect() };
                out.push(LearnerSummaryRow {
                    task: t.name.clone(),
                    n_links: n,
                    learner: l.clone(),
                    runs: mine.len(),
                    successes: rate.successes,
                    success_rate: round9(rate.rate),
                    success_lo: round9(rate.lo),
                    success_hi: round9(rate.hi),
                    greedy_successes: greedy,
                    greedy_rate: round9(greedy as f64 / mine.len().max(1) as f64),
                    steps_median: q(&steps, 0.5),
                    steps_q25: q(&steps, 0.25),
                    steps_q75: q(&steps, 0.75),
                    censored: mine.len() - ok.len(),
                    steps_median_successful: quantile(&ok, 0.5),
                    greedy_steps_median: q(&gsteps, 0.5),
                    greedy_moves_median: quantile(&gmoves, 0.5),
                    fewest_moves: fewest,
                    entries_median: q(&entries, 0.5),
                    entries_q25: q(&entries, 0.25),
                    entries_q75: q(&entries, 0.75),
                    entries_max: mine.iter().map(|r| r.entries).max().unwrap_or(0),
                    move_checks_median: q(&col(&|r| r.move_checks as f64), 0.5),
                    steps_used_median: q(&col(&|r| r.steps as f64), 0.5),
                    best_tip_median: round9(q(&col(&|r| r.best_tip), 0.5)),
                });
            }
        }
    }
    out
}

/// `fits.csv`'s rows, in (task, learner) order, round 2's variants after the learners.
pub fn fits(cfg: &BodyImageConfig, rows: &[LearnerRow]) -> Vec<FitRow> {
    let mut out = Vec::new();
    for t in &cfg.tasks {
        for l in &labels(cfg) {
            let (f, censored) = steps_fit(rows, &t.name, l, cfg.budget);
            out.push(FitRow {
                task: t.name.clone(),
                learner: l.clone(),
                runs: f.map_or(0, |f| f.points),
                censored,
                slope: f.map(|f| round9(f.slope)),
                slope_lo: f.map(|f| round9(f.slope - Z95 * f.se)),
                slope_hi: f.map(|f| round9(f.slope + Z95 * f.se)),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ols_recovers_a_line_and_its_error() {
        // BI.R9: points on y = 2 + 3x have slope 3, intercept 2, se 0; adding ±1 residuals at
        // x = 0,1,2,3 (+1, −1, −1, +1) leaves slope 3 and gives se = sqrt(4/2/5) = 0.632.
        let f = ols(&[(0.0, 2.0), (1.0, 5.0), (2.0, 8.0)]).unwrap();
        assert!((f.slope - 3.0).abs() < 1e-12 && (f.intercept - 2.0).abs() < 1e-12 && f.se < 1e-12);
        let g = ols(&[(0.0, 3.0), (1.0, 4.0), (2.0, 7.0), (3.0, 12.0)]).unwrap();
        assert!((g.slope - 3.0).abs() < 1e-12, "{g:?}");
        assert!((g.se - (0.4f64).sqrt()).abs() < 1e-12, "{g:?}");
        assert!(ols(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
    }
}
