//! The rows of the body-image measurement's round 3, made from the records alone:
//! `best_gait.csv` (v*(N), the fastest gait of the baseline grid at each N), `chance.csv`
//! (the chance reference on the development seeds), `snake.csv` (one row per learner, N and
//! held-out seed, the ×10 arm's included) and `snake_summary.csv` (per learner and N).
//!
//! A run's **speed share** is its judged speed toward the goal over v*(N).

use serde::{Deserialize, Serialize};

use super::plan::BodyImageRound3Plan;
use qdsega_robots::snake::gait::argmax_speed;
use qdsega_runset::stats::{fisher_greater, quantile, Rate, CHANCE_P};
use qdsega_runset::{Records, ReproError};

/// v*(N): the fastest gait of the baseline grid at N links.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestGaitRow {
    /// Links N.
    pub n_links: usize,
    /// The lower agents' torque limit τ_max(N) \[N·m\].
    pub torque_limit_nm: f64,
    /// Gaits of the grid.
    pub grid_points: usize,
    /// v*(N): its speed toward the goal after the transient \[m/s\].
    pub speed_m_per_s: f64,
    /// Its amplitude \[deg\].
    pub amplitude_deg: f64,
    /// Its phase offset \[deg\].
    pub phase_offset_deg: f64,
    /// Its frequency \[rad/s\].
    pub frequency: f64,
    /// Its largest tracking error after the transient \[deg\].
    pub max_tracking_error_deg: f64,
}

/// One held-out run of any learner (`snake.csv`) or one chance run (`chance.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Round3Row {
    /// The arm.
    pub learner: String,
    /// What a policy learner observes (`state`, `state+clock`); empty for the others.
    pub inputs: String,
    /// Links N.
    pub n_links: usize,
    /// Seed.
    pub seed: u64,
    /// τ_max(N) \[N·m\].
    pub torque_limit_nm: f64,
    /// Simulated seconds of learning \[s\].
    pub learning_s: f64,
    /// Progress toward the goal of the judged 20-s behaviour \[m\].
    pub progress_m: f64,
    /// The same per second \[m/s\].
    pub speed_m_per_s: f64,
    /// `speed_m_per_s` over v*(N).
    pub speed_share: f64,
    /// Whether `progress_m` reaches the success threshold.
    pub success: bool,
    /// The learning curve: progress at 1/K … K/K of the budget, `;`-separated \[m\] (empty for
    /// the chance reference).
    pub curve: String,
    /// Largest |torque| applied during the run \[N·m\] (the learners without lower agents).
    pub max_torque_nm: Option<f64>,
}

/// Per (learner, N) of `snake.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Round3SummaryRow {
    /// The arm.
    pub learner: String,
    /// Links N.
    pub n_links: usize,
    /// Runs.
    pub runs: usize,
    /// Successes.
    pub successes: usize,
    /// Their share.
    pub success_rate: f64,
    /// Its 95% Wilson interval's lower end.
    pub success_lo: f64,
    /// Its upper end.
    pub success_hi: f64,
    /// The speed share's first quartile.
    pub share_q1: f64,
    /// Its median.
    pub share_median: f64,
    /// Its third quartile.
    pub share_q3: f64,
    /// Runs whose speed share reaches BI7's level (`claims.share`).
    pub share_reached: usize,
    /// Median progress \[m\].
    pub progress_median_m: f64,
    /// One-sided Fisher exact p of its successes against the chance reference's on the same
    /// seeds and N (empty for the chance reference itself).
    pub chance_p: Option<f64>,
    /// Whether that p is below 0.05.
    pub beats_chance: Option<bool>,
}

/// The chance reference's speed shares on the development seeds at one N.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChanceSummaryRow {
    /// Links N.
    pub n_links: usize,
    /// Runs.
    pub runs: usize,
    /// Runs reaching the success threshold.
    pub successes: usize,
    /// Runs whose speed share reaches BI7's level.
    pub share_reached: usize,
    /// Their share of the runs.
    pub share_rate: f64,
}

/// Every row of round 3.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyImageRound3Rows {
    /// v*(N) per N.
    pub best: Vec<BestGaitRow>,
    /// The chance runs on the development seeds.
    pub chance: Vec<Round3Row>,
    /// Their summary per N.
    pub chance_summary: Vec<ChanceSummaryRow>,
    /// The held-out runs.
    pub snake: Vec<Round3Row>,
    /// Their summary.
    pub summary: Vec<Round3SummaryRow>,
}

impl BodyImageRound3Rows {
    /// The rows of `plan`'s records.
    ///
    /// # Errors
    /// A missing or unreadable record; an N without a finite gait.
    pub fn of(plan: &BodyImageRound3Plan, records: &Records) -> Result<Self, ReproError> {
        let cfg = &plan.cfg;
        let mut best = Vec::new();
        for (n, runs) in &plan.gaits {
            let fin = records.of(runs)?;
            let points: Vec<_> = fin.into_iter().map(|f| f.record).collect();
            let i = argmax_speed(&points)
                .ok_or_else(|| ReproError::Other(format!("no finite gait of the baseline grid at N = {n}")))?;
            let p = &points[i];
            let setup = &runs.get(0).expect("a grid has gaits").setup;
            best.push(BestGaitRow {
                n_links: *n,
                torque_limit_nm: setup.lower.torque_limit,
                grid_points: points.len(),
                speed_m_per_s: p.speed,
                amplitude_deg: p.undulation.amplitude.to_degrees(),
                phase_offset_deg: p.undulation.phase_offset.to_degrees(),
                frequency: p.undulation.frequency,
                max_tracking_error_deg: p.max_tracking_error.to_degrees(),
            });
        }
        let v = |n: usize| {
            best.iter()
                .find(|b| b.n_links == n)
                .map_or(f64::NAN, |b| b.speed_m_per_s)
        };
        let snake_row = |r: qdsega_robots::bodyimage::snake::SnakeRunRow| Round3Row {
            speed_share: r.speed_m_per_s / v(r.n_links),
            learner: r.learner,
            inputs: String::new(),
            n_links: r.n_links,
            seed: r.seed,
            torque_limit_nm: r.torque_limit_nm,
            learning_s: r.learning_s,
            progress_m: r.progress_m,
            speed_m_per_s: r.speed_m_per_s,
            success: r.success,
            curve: r.curve,
            max_torque_nm: r.max_torque_nm,
        };
        let chance: Vec<Round3Row> = records
            .of(&plan.chance)?
            .into_iter()
            .map(|f| snake_row(f.record))
            .collect();
        let mut snake: Vec<Round3Row> = records
            .of(&plan.snake)?
            .into_iter()
            .map(|f| snake_row(f.record))
            .collect();
        snake.extend(records.of(&plan.policy)?.into_iter().map(|f| {
            let r = f.record;
            Round3Row {
                speed_share: r.speed_m_per_s / v(r.n_links),
                learner: r.arm,
                inputs: r.inputs,
                n_links: r.n_links,
                seed: r.seed,
                torque_limit_nm: r.torque_limit_nm,
                learning_s: r.learning_s,
                progress_m: r.progress_m,
                speed_m_per_s: r.speed_m_per_s,
                success: r.success,
                curve: r.curve,
                max_torque_nm: Some(r.max_torque_nm),
            }
        }));
        let mut names: Vec<String> = cfg.arm_names().iter().map(|s| s.to_string()).collect();
        if let Some(x) = &cfg.extra {
            names.extend(x.arms.iter().map(|a| a.name.clone()));
        }
        let chance_summary = chance_summary(&chance, cfg.claims.share);
        Ok(Self {
            summary: summary(&names, &cfg.claims.random, cfg.claims.share, &snake),
            best,
            chance,
            chance_summary,
            snake,
        })
    }
}

/// The rows of `learner` at `n` links.
pub fn at<'a>(rows: &'a [Round3Row], learner: &str, n: usize) -> Vec<&'a Round3Row> {
    rows.iter().filter(|r| r.learner == learner && r.n_links == n).collect()
}

/// The success rate of `learner` at `n` links.
pub fn rate(rows: &[Round3Row], learner: &str, n: usize) -> Rate {
    let mine = at(rows, learner, n);
    Rate::wilson(mine.iter().filter(|r| r.success).count(), mine.len())
}

/// Per (learner, N) in `names` order: rates, speed shares, and the chance test against
/// `random` on the same seeds.
pub fn summary(names: &[String], random: &str, share: f64, rows: &[Round3Row]) -> Vec<Round3SummaryRow> {
    let mut links: Vec<usize> = rows.iter().map(|r| r.n_links).collect();
    links.sort_unstable();
    links.dedup();
    let mut out = Vec::new();
    for name in names {
        for &n in &links {
            let mine = at(rows, name, n);
            if mine.is_empty() {
                continue;
            }
            let seeds: Vec<u64> = mine.iter().map(|r| r.seed).collect();
            let shares: Vec<f64> = mine.iter().map(|r| r.speed_share).collect();
            let progress: Vec<f64> = mine.iter().map(|r| r.progress_m).collect();
            let r = rate(rows, name, n);
            let chance: Vec<&Round3Row> = at(rows, random, n)
                .into_iter()
                .filter(|c| seeds.contains(&c.seed))
                .collect();
            let p = (name != random).then(|| {
                fisher_greater(
                    (r.successes, r.runs),
                    (chance.iter().filter(|c| c.success).count(), chance.len()),
                )
            });
            let q = |x: f64| quantile(&shares, x).unwrap_or(f64::NAN);
            out.push(Round3SummaryRow {
                learner: name.clone(),
                n_links: n,
                runs: r.runs,
                successes: r.successes,
                success_rate: r.rate,
                success_lo: r.lo,
                success_hi: r.hi,
                share_q1: q(0.25),
                share_median: q(0.5),
                share_q3: q(0.75),
                share_reached: shares.iter().filter(|&&x| x >= share).count(),
                progress_median_m: quantile(&progress, 0.5).unwrap_or(f64::NAN),
                chance_p: p,
                beats_chance: p.map(|p| p < CHANCE_P),
            });
        }
    }
    out
}

/// Per N: how often the chance runs reach the success threshold and the speed share `share`.
pub fn chance_summary(chance: &[Round3Row], share: f64) -> Vec<ChanceSummaryRow> {
    let mut links: Vec<usize> = chance.iter().map(|r| r.n_links).collect();
    links.sort_unstable();
    links.dedup();
    links
        .into_iter()
        .map(|n| {
            let mine: Vec<&Round3Row> = chance.iter().filter(|r| r.n_links == n).collect();
            let reached = mine.iter().filter(|r| r.speed_share >= share).count();
            ChanceSummaryRow {
                n_links: n,
                runs: mine.len(),
                successes: mine.iter().filter(|r| r.success).count(),
                share_reached: reached,
                share_rate: reached as f64 / mine.len() as f64,
            }
        })
        .collect()
}
