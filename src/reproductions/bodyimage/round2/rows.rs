//! The rows of the body-image measurement's round 2, made from the records alone: one
//! [`SnakeRunRow`] per snake run (`snake.csv`: its columns differ from `bodyimage.csv`'s),
//! and per (snake arm, N) its rates and medians (`snake_summary.csv`). The arm variants'
//! rows are rows of `bodyimage.csv`, labelled `learner/variant`.

use serde::Serialize;

use super::config::BodyImageRound2Config;
use super::plan::BodyImageRound2Plan;
use qdsega_robots::bodyimage::snake::SnakeRunRow;
use qdsega_runset::stats::{quantile, Rate};
use qdsega_runset::{Records, ReproError};

/// Every row of round 2's snake runs.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyImageRound2Rows {
    /// One row per snake run, in run-set order.
    pub snake: Vec<SnakeRunRow>,
    /// Per (snake arm, N): rates and medians.
    pub summary: Vec<SnakeSummaryRow>,
}

impl BodyImageRound2Rows {
    /// The rows of `plan`'s records.
    pub fn of(plan: &BodyImageRound2Plan, records: &Records) -> Result<Self, ReproError> {
        let snake: Vec<SnakeRunRow> = records.of(&plan.snake)?.into_iter().map(|r| r.record).collect();
        Ok(Self {
            summary: snake_summary(&plan.cfg, &snake),
            snake,
        })
    }
}

/// The success rate of snake arm `arm` at `n` links.
pub fn snake_rate(rows: &[SnakeRunRow], arm: &str, n: usize) -> Rate {
    let mine: Vec<&SnakeRunRow> = rows.iter().filter(|r| r.learner == arm && r.n_links == n).collect();
    Rate::wilson(mine.iter().filter(|r| r.success).count(), mine.len())
}

/// One row of `snake_summary.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SnakeSummaryRow {
    /// The snake arm.
    pub learner: String,
    /// Links N.
    pub n_links: usize,
    /// The torque limit, N m.
    pub torque_limit_nm: f64,
    /// Runs.
    pub runs: usize,
    /// Runs that succeeded.
    pub successes: usize,
    /// Their share.
    pub success_rate: f64,
    /// Its 95% Wilson interval's lower end.
    pub success_lo: f64,
    /// Its upper end.
    pub success_hi: f64,
    /// Median progress over the judged episode, m.
    pub progress_median_m: f64,
    /// Median speed, m/s.
    pub speed_median_m_per_s: f64,
    /// Median Q-table entries.
    pub entries_median: f64,
    /// Median states.
    pub states_median: f64,
    /// Largest torque any run applied, N m.
    pub max_torque_nm: Option<f64>,
}

/// Per (arm, N): rate, medians of progress, speed, entries and states.
pub fn snake_summary(cfg: &BodyImageRound2Config, rows: &[SnakeRunRow]) -> Vec<SnakeSummaryRow> {
    let mut out = Vec::new();
    for arm in &cfg.snake_arms {
        for &n in &cfg.snake_links {
            let mine: Vec<&SnakeRunRow> = rows
                .iter()
                .filter(|r| r.learner == arm.name && r.n_links == n)
                .collect();
            if mine.is_empty() {
                continue;
            }
            let med = |f: &dyn Fn(&SnakeRunRow) -> f64| {
                let mut v: Vec<f64> = mine.iter().map(|r| f(r)).collect();
                v.sort_by(f64::total_cmp);
                quantile(&v, 0.5).unwrap_or(f64::NAN)
            };
            let r = snake_rate(rows, &arm.name, n);
            out.push(SnakeSummaryRow {
                learner: arm.name.clone(),
                n_links: n,
                torque_limit_nm: mine[0].torque_limit_nm,
                runs: r.runs,
                successes: r.successes,
                success_rate: r.rate,
                success_lo: r.lo,
                success_hi: r.hi,
                progress_median_m: med(&|r| r.progress_m),
                speed_median_m_per_s: med(&|r| r.speed_m_per_s),
                entries_median: med(&|r| r.entries as f64),
                states_median: med(&|r| r.states as f64),
                max_torque_nm: mine.iter().filter_map(|r| r.max_torque_nm).reduce(f64::max),
            });
        }
    }
    out
}
