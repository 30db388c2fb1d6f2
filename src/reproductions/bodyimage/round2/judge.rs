//! The claims of the body-image measurement's round 2 — BI4, BI4-tuned, BI5 on the snake,
//! BI3-prior and BI3-uniform on the arm variants — judged from the rows of `bodyimage.csv`
//! and `snake.csv` alone, so `qdsega verify` re-judges them. A run set with a `round2`
//! section judges only these.

use std::path::Path;

use super::config::BodyImageRound2Config;
use super::rows::snake_rate;
use crate::runs::learner::LearnerRow;
use qdsega_robots::bodyimage::confounds::ArmVariant;
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_robots::bodyimage::snake::SnakeRunRow;
use qdsega_runset::claims::Claim;
use qdsega_runset::stats::Rate;
use qdsega_runset::{read_csv, ReproError};

fn arm_rate(rows: &[LearnerRow], task: &str, n: usize, label: &str) -> Rate {
    let mine: Vec<&LearnerRow> = rows
        .iter()
        .filter(|r| r.task == task && r.n_links == n && r.learner == label)
        .collect();
    Rate::wilson(mine.iter().filter(|r| r.success).count(), mine.len())
}

/// What round 2's claims take from the run set's own config: how its seeds are named, and
/// BI3's task, arm and gap (BI3-prior and BI3-uniform are BI3 on the variants).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bi3Setting<'a> {
    /// The seeds, as the claims name them.
    pub seeds: &'a str,
    /// The task.
    pub task: &'a str,
    /// The arm's links.
    pub links: usize,
    /// The smallest difference of rates that passes.
    pub gap: f64,
}

/// The claims of a run set with a `round2` section, from its rows of `bodyimage.csv`
/// (`arms`) and `snake.csv` alone.
pub fn judge(r2: &BodyImageRound2Config, bi3: &Bi3Setting, arms: &[LearnerRow], snake: &[SnakeRunRow]) -> Vec<Claim> {
    claims(r2, bi3.seeds, bi3.task, bi3.links, bi3.gap, arms, snake)
}

/// The claims again, from `bodyimage.csv` and `snake.csv` in `dir` alone.
pub fn rejudge(r2: &BodyImageRound2Config, bi3: &Bi3Setting, dir: &Path) -> Result<Vec<Claim>, ReproError> {
    let arms: Vec<LearnerRow> = read_csv(&dir.join("bodyimage.csv"))?;
    let snake: Vec<SnakeRunRow> = read_csv(&dir.join("snake.csv"))?;
    Ok(judge(r2, bi3, &arms, &snake))
}

/// The round-2 claims, from the rows of `bodyimage.csv` and `snake.csv` alone. `seeds`
/// names the seeds (a development run says it is not a verdict).
fn claims(
    cfg: &BodyImageRound2Config,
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
