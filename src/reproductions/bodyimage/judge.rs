//! The claims BI1–BI3, judged from the rows of `bodyimage.csv` alone (so `qdsega verify`
//! re-judges exactly what the run judged), BI2 on the fits of [`super::rows`].

use std::path::Path;

use super::config::BodyImageConfig;
use super::rows::{steps_fit, Fit, Z95};
use crate::runs::learner::LearnerRow;
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_runset::claims::Claim;
use qdsega_runset::stats::Rate;
use qdsega_runset::{read_csv, ReproError};

/// The success rate of `learner` on `task` at `n` links.
pub fn rate(rows: &[LearnerRow], task: &str, n: usize, learner: LearnerKind) -> Rate {
    let mine: Vec<&LearnerRow> = rows
        .iter()
        .filter(|r| r.task == task && r.n_links == n && r.learner == learner.label())
        .collect();
    Rate::wilson(mine.iter().filter(|r| r.success).count(), mine.len())
}

fn rates_text(cfg: &BodyImageConfig, rows: &[LearnerRow], task: &str, learner: LearnerKind) -> String {
    let per: Vec<String> = cfg
        .links
        .iter()
        .map(|&n| {
            let r = rate(rows, task, n, learner);
            format!("{}/{}", r.successes, r.runs)
        })
        .collect();
    format!("{} {}", learner.label(), per.join(" "))
}

fn fit_text(fit: Option<Fit>, censored: usize) -> String {
    match fit {
        Some(f) => format!(
            "{:.3} [{:.3}, {:.3}] ({} of {} censored)",
            f.slope,
            f.slope - Z95 * f.se,
            f.slope + Z95 * f.se,
            censored,
            f.points
        ),
        None => "no fit".into(),
    }
}

/// The claims (`spec/bodyimage.md`), from the rows.
pub fn claims(cfg: &BodyImageConfig, rows: &[LearnerRow]) -> Vec<Claim> {
    let c = &cfg.claims;
    let seeds = cfg.stage.seeds_text();
    let links = cfg.links.iter().map(|n| n.to_string()).collect::<Vec<_>>().join("/");
    let hs = c.handstand_task.as_str();
    let mut out = Vec::new();

    // BI1.
    let raw_lost: Vec<usize> = cfg
        .links
        .iter()
        .copied()
        .filter(|&n| n <= c.bi1_raw_by)
        .filter(|&n| {
            let r = rate(rows, hs, n, LearnerKind::RawJoints);
            r.runs > 0 && r.rate < c.bi1_rate
        })
        .collect();
    let qdsega_kept = cfg.links.iter().all(|&n| {
        let r = rate(rows, hs, n, LearnerKind::Qdsega);
        r.runs > 0 && r.rate >= c.bi1_rate
    });
    out.push(Claim::new(
        "BI1",
        "§1, §5",
        "conventional RL fails as the degrees of freedom grow; with a body image learning still succeeds",
        format!(
            "{seeds}, {hs}, successes at n = {links}: {}; {}; raw-joints first below {} at n = {}",
            rates_text(cfg, rows, hs, LearnerKind::RawJoints),
            rates_text(cfg, rows, hs, LearnerKind::Qdsega),
            c.bi1_rate,
            raw_lost.first().map_or("-".into(), |n| n.to_string())
        ),
        format!(
            "raw-joints rate < {} at some n ≤ {} and qdsega rate ≥ {} at every n",
            c.bi1_rate, c.bi1_raw_by, c.bi1_rate
        ),
        !raw_lost.is_empty() && qdsega_kept,
    ));

    // BI2, per task.
    for st in &c.steps_tasks {
        let (fc, cc) = steps_fit(rows, st, LearnerKind::RawJoints.label(), cfg.budget);
        let (fa, ca) = steps_fit(rows, st, LearnerKind::Qdsega.label(), cfg.budget);
        let (d_text, pass) = match (fc, fa) {
            (Some(fc), Some(fa)) => {
                let d = fc.slope - c.bi2_k * fa.slope;
                let se = (fc.se * fc.se + c.bi2_k * c.bi2_k * fa.se * fa.se).sqrt();
                (
                    format!(
                        "raw − {}×qdsega = {d:.3} [{:.3}, {:.3}]",
                        c.bi2_k,
                        d - Z95 * se,
                        d + Z95 * se
                    ),
                    d - Z95 * se > 0.0,
                )
            }
            _ => ("no fit".into(), false),
        };
        out.push(Claim::new(
            &format!("BI2-{st}"),
            "§1",
            "the exploration space, and so the learning time, grows exponentially with the degrees of freedom; the body image removes that",
            format!(
                "{seeds}, {st}, slope of ln(steps to success) per link, censored at {}: raw-joints {}; qdsega {}; {d_text}",
                cfg.budget,
                fit_text(fc, cc),
                fit_text(fa, ca)
            ),
            format!(
                "95% interval of raw-joints slope − {} × qdsega slope above 0",
                c.bi2_k
            ),
            pass,
        ));
    }

    // BI3.
    let n3 = c.bi3_links;
    let ra = rate(rows, hs, n3, LearnerKind::Qdsega);
    let rb = rate(rows, hs, n3, LearnerKind::BodyImage);
    out.push(Claim::new(
        "BI3",
        "§4.4, §5",
        "the GA's structuring of the action set (the closed subset) is what makes the body image work on a redundant arm",
        format!(
            "{seeds}, {hs}, {n3} links: qdsega {ra}; body-image {rb}; difference {:.2}",
            ra.rate - rb.rate
        ),
        format!("qdsega rate − body-image rate ≥ {}", c.bi3_gap),
        ra.runs > 0 && rb.runs > 0 && ra.rate - rb.rate >= c.bi3_gap,
    ));
    out
}

/// The claims again, from `bodyimage.csv` in `dir` alone.
pub fn rejudge(cfg: &BodyImageConfig, dir: &Path) -> Result<Vec<Claim>, ReproError> {
    let rows: Vec<LearnerRow> = read_csv(&dir.join("bodyimage.csv"))?;
    Ok(claims(cfg, &rows))
}
