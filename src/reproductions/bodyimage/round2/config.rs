//! Round 2 of the body-image measurement (spec/bodyimage.md, *Round 2*): the paper's
//! contrast on the snake — QDSEGA with its PD lower agents against torque learners without
//! any, on N = 3, 5, 7, 9 links — and round 1's confounds removed on the arms. Opt-in: the
//! `round2` section of the config (`reproductions/bodyimage/round2/config.ron`); the shipped
//! config has none, so round 1's run set and files are unchanged.
//!
//! * the snake runs ([`SnakeLearnerRun`](crate::runs::snake_learner::SnakeLearnerRun)) are written to `snake.csv`, one row per arm, N and
//!   seed (their columns differ from `bodyimage.csv`'s), and summarised per (arm, N) in
//!   `snake_summary.csv`, with the figures `snake_success.svg` and `snake_entries.svg`
//!   (log axis) against N;
//! * the arm variants ([`ArmVariant`]) are rows of `bodyimage.csv` labelled
//!   `learner/variant`;
//! * the claims BI3-prior, BI3-uniform, BI4, BI4-tuned and BI5 are judged from those two
//!   files alone ([`claims`]), so `qdsega verify` re-judges them.

use serde::{Deserialize, Serialize};

use crate::runs::learner::LearnerRow;
use qdsega::config::{in_closed, require, RangeError, Validate};
use qdsega_plot::{self as plot, Axis, Band, PlotError, Series, Style};
use qdsega_robots::bodyimage::confounds::ArmVariant;
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_robots::bodyimage::snake::{SnakeLearner, SnakeRunRow, TorqueSettings};
use qdsega_runset::claims::Claim;
use qdsega_runset::stats::{quantile, Rate};

/// One snake arm: a learner and, for a torque learner, α and ε when not QDSEGA's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SnakeArm {
    /// The arm's name (the `learner` column of `snake.csv`).
    pub name: String,
    /// The learner.
    pub learner: SnakeLearner,
    /// α (`None`: QDSEGA's).
    #[serde(default)]
    pub alpha: Option<f64>,
    /// ε (`None`: QDSEGA's).
    #[serde(default)]
    pub epsilon: Option<f64>,
}

/// The names of the arms the claims compare.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Round2Claims {
    /// A rate "holds" when its Wilson lower end is ≥ this; "falls below" when its upper end
    /// is < this.
    pub rate: f64,
    /// BI4 and BI5: the torque learner falls below at some N ≤ this.
    pub by_links: usize,
    /// BI4's body-image learner.
    pub qdsega: String,
    /// BI4's torque learner.
    pub torque: String,
    /// BI4-tuned's torque learner.
    pub torque_tuned: String,
    /// BI5's learner (the GA without the body image).
    pub torque_ga: String,
}

/// The round-2 section of the config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Round2Config {
    /// Links N of the snakes.
    pub snake_links: Vec<usize>,
    /// The snake arms.
    pub snake_arms: Vec<SnakeArm>,
    /// The torque learners' settings.
    pub torque: TorqueSettings,
    /// Progress over the judged episode that counts as success \[m\].
    pub success_progress: f64,
    /// The torque learners' budget as a multiple of QDSEGA's (1, the registered value: the
    /// same simulated time; smaller only in tests).
    #[serde(default = "one")]
    pub budget_factor: f64,
    /// The arm learners' variants run beside the shipped learners (every task, arm, seed).
    pub variants: Vec<(LearnerKind, ArmVariant)>,
    /// The claims' arms and thresholds.
    pub claims: Round2Claims,
}

impl Validate for Round2Config {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            !self.snake_links.is_empty() && self.snake_links.iter().all(|n| (2..=12).contains(n)),
            "round2.snake_links",
            &self.snake_links,
            "non-empty, each in [2, 12]",
        )?;
        for (i, a) in self.snake_arms.iter().enumerate() {
            require(
                !a.name.is_empty() && self.snake_arms.iter().filter(|b| b.name == a.name).count() == 1,
                &format!("round2.snake_arms[{i}].name"),
                &a.name,
                "a unique, non-empty name",
            )?;
        }
        for (i, &(l, v)) in self.variants.iter().enumerate() {
            require(
                v.applies_to(l) && !v.is_shipped(),
                &format!("round2.variants[{i}]"),
                (l, v),
                "a variant other than Shipped that applies to its learner",
            )?;
        }
        require(
            self.success_progress.is_finite() && self.success_progress > 0.0,
            "round2.success_progress",
            self.success_progress,
            "> 0",
        )?;
        require(
            self.budget_factor.is_finite() && self.budget_factor > 0.0 && self.budget_factor <= 1.0,
            "round2.budget_factor",
            self.budget_factor,
            "in (0, 1]",
        )?;
        in_closed("round2.claims.rate", self.claims.rate, 0.0, 1.0)?;
        let c = &self.claims;
        for (field, name) in [
            ("qdsega", &c.qdsega),
            ("torque", &c.torque),
            ("torque_tuned", &c.torque_tuned),
            ("torque_ga", &c.torque_ga),
        ] {
            require(
                self.snake_arms.iter().any(|a| &a.name == name),
                &format!("round2.claims.{field}"),
                name,
                "the name of one of `snake_arms`",
            )?;
        }
        Ok(())
    }
}

fn one() -> f64 {
    1.0
}

/// The success rate of snake arm `arm` at `n` links.
pub fn snake_rate(rows: &[SnakeRunRow], arm: &str, n: usize) -> Rate {
    let mine: Vec<&SnakeRunRow> = rows.iter().filter(|r| r.learner == arm && r.n_links == n).collect();
    Rate::wilson(mine.iter().filter(|r| r.success).count(), mine.len())
}

/// One row of `snake_summary.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SnakeSummaryRow {
    learner: String,
    n_links: usize,
    torque_limit_nm: f64,
    runs: usize,
    successes: usize,
    success_rate: f64,
    success_lo: f64,
    success_hi: f64,
    progress_median_m: f64,
    speed_median_m_per_s: f64,
    entries_median: f64,
    states_median: f64,
    max_torque_nm: Option<f64>,
}

/// The round-2 figures against N, one line per snake arm: `snake_success.svg` (success
/// rate, 95% Wilson interval) and `snake_entries.svg` (median Q-table entries, log axis; the
/// random reference, which stores none, has no line).
pub fn figures(cfg: &Round2Config, summary: &[SnakeSummaryRow]) -> Result<Vec<(String, String)>, PlotError> {
    let x = Axis::auto("links N");
    let (mut success, mut bands, mut entries) = (Vec::new(), Vec::new(), Vec::new());
    for arm in &cfg.snake_arms {
        let rows: Vec<&SnakeSummaryRow> = summary.iter().filter(|r| r.learner == arm.name).collect();
        success.push(Series::new(
            arm.name.clone(),
            rows.iter().map(|r| [r.n_links as f64, r.success_rate]).collect(),
            Style::LineWithCircles,
        ));
        bands.push(Band {
            name: String::new(),
            x: rows.iter().map(|r| r.n_links as f64).collect(),
            lo: rows.iter().map(|r| r.success_lo).collect(),
            hi: rows.iter().map(|r| r.success_hi).collect(),
        });
        if arm.learner != SnakeLearner::TorqueRandom {
            entries.push(Series::new(
                arm.name.clone(),
                rows.iter()
                    .map(|r| [r.n_links as f64, r.entries_median.max(1.0)])
                    .collect(),
                Style::LineWithCircles,
            ));
        }
    }
    Ok(vec![
        (
            "snake_success.svg".into(),
            plot::xy_chart(
                &format!("snake: progress ≥ {} m in the judged 20 s", cfg.success_progress),
                &x,
                &Axis::fixed("success rate (95% Wilson interval)", 0.0, 1.05),
                &success,
                &bands,
            )?,
        ),
        (
            "snake_entries.svg".into(),
            plot::log_y_chart(
                "snake: Q-table entries",
                &x,
                &Axis::auto("entries (median)"),
                &entries,
                &[],
            )?,
        ),
    ])
}

/// Per (arm, N): rate, medians of progress, speed, entries and states.
pub fn snake_summary(cfg: &Round2Config, rows: &[SnakeRunRow]) -> Vec<SnakeSummaryRow> {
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

fn arm_rate(rows: &[LearnerRow], task: &str, n: usize, label: &str) -> Rate {
    let mine: Vec<&LearnerRow> = rows
        .iter()
        .filter(|r| r.task == task && r.n_links == n && r.learner == label)
        .collect();
    Rate::wilson(mine.iter().filter(|r| r.success).count(), mine.len())
}

/// The round-2 claims, from the rows of `bodyimage.csv` and `snake.csv` alone. `seeds`
/// names the seeds (a development run says it is not a verdict).
pub fn claims(
    cfg: &Round2Config,
    seeds: &str,
    task: &str,
    bi3_links: usize,
    bi3_gap: f64,
    arms: &[LearnerRow],
    snake: &[SnakeRunRow],
) -> Vec<Claim> {
    let c = &cfg.claims;
    let links = &cfg.snake_links;
    let per = |arm: &str| -> String {
        links
            .iter()
            .map(|&n| {
                let r = snake_rate(snake, arm, n);
                format!("N={n} {}/{} [{:.2}, {:.2}]", r.successes, r.runs, r.lo, r.hi)
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    let holds_everywhere = |arm: &str| {
        links.iter().all(|&n| {
            let r = snake_rate(snake, arm, n);
            r.runs > 0 && r.lo >= c.rate
        })
    };
    let falls_by = |arm: &str| {
        links.iter().filter(|&&n| n <= c.by_links).any(|&n| {
            let r = snake_rate(snake, arm, n);
            r.runs > 0 && r.hi < c.rate
        })
    };
    let mut out = Vec::new();
    for (id, torque) in [("BI4", &c.torque), ("BI4-tuned", &c.torque_tuned)] {
        out.push(Claim::new(
            id,
            "§5",
            "without a body image the agent must learn to control the robot and to complete the task together, so learning fails as the DOF grow; with one (QDSEGA) it keeps working",
            format!("{seeds}, snake: {} {}; {torque} {}", c.qdsega, per(&c.qdsega), per(torque)),
            format!(
                "{torque}'s Wilson upper end < {} at some N ≤ {}, {}'s lower end ≥ {} at every N",
                c.rate, c.by_links, c.qdsega, c.rate
            ),
            falls_by(torque) && holds_everywhere(&c.qdsega),
        ));
    }
    out.push(Claim::new(
        "BI5",
        "§4.4, §5",
        "the GA's structuring alone, without the body image, does not make the learner work",
        format!("{seeds}, snake: {} {}", c.torque_ga, per(&c.torque_ga)),
        format!(
            "{}'s Wilson upper end < {} at some N ≤ {}",
            c.torque_ga, c.rate, c.by_links
        ),
        falls_by(&c.torque_ga),
    ));
    let gap = |a: &str, b: &str, id: &str, what: &str| {
        let (ra, rb) = (arm_rate(arms, task, bi3_links, a), arm_rate(arms, task, bi3_links, b));
        Claim::new(
            id,
            "§4.4, §5",
            what,
            format!(
                "{seeds}, {task}, {bi3_links} links: {a} {ra}; {b} {rb}; difference {:.2}",
                ra.rate - rb.rate
            ),
            format!("{a} rate − {b} rate ≥ {bi3_gap}"),
            ra.runs > 0 && rb.runs > 0 && ra.rate - rb.rate >= bi3_gap,
        )
    };
    let prior = format!("body-image/{}", ArmVariant::BodyImageQdsegaPrior.label());
    let uniform = format!("qdsega/{}", ArmVariant::QdsegaUniformFirst.label());
    let has = |l: LearnerKind, v: ArmVariant| cfg.variants.contains(&(l, v));
    if has(LearnerKind::BodyImage, ArmVariant::BodyImageQdsegaPrior) {
        out.push(gap(
            LearnerKind::Qdsega.label(),
            &prior,
            "BI3-prior",
            "BI3 with (b) exploring from QDSEGA's first-population distribution: the GA, not the distribution it starts from, makes the difference",
        ));
    }
    if has(LearnerKind::Qdsega, ArmVariant::QdsegaUniformFirst) {
        out.push(gap(
            &uniform,
            LearnerKind::BodyImage.label(),
            "BI3-uniform",
            "BI3 with QDSEGA starting from a uniform first population: the GA, not the distribution it starts from, makes the difference",
        ));
    }
    out
}
