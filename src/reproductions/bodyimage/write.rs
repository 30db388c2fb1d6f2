//! The body-image files: `bodyimage.csv` (one row per run), `summary.csv` (one per task,
//! arm and learner), `fits.csv` (the slope of ln(steps to success) against n per task and
//! learner), `witness.csv` (per arm: its limit, the fewest moves known and the returns
//! along its witness), and the figures `success_<task>.svg`, `steps_<task>.svg`,
//! `entries_<task>.svg`. They format the rows; `claims.csv` is the judge's.
//!
//! Steps and entries are plotted on logarithmic axes ([`plot::log_y_chart`]: placed by
//! [`qdsega::math::log10`], pure Rust, ticks at the decades), so the figures' bytes do not
//! depend on a platform's `log`.

use super::config::BodyImageConfig;
use super::rows::{BodyImageRows, LearnerSummaryRow};
use qdsega_plot::{self as plot, Axis, Band, Series, Style};
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_runset::{ReproError, Sink};

/// Every output of the run set but round 2's and `claims.csv`, through `out`.
pub fn write(cfg: &BodyImageConfig, rows: &BodyImageRows, out: &mut Sink) -> Result<(), ReproError> {
    out.csv("bodyimage.csv", &rows.learners)?;
    out.csv("witness.csv", &rows.witness)?;
    out.csv("summary.csv", &rows.summary)?;
    out.csv("fits.csv", &rows.fits)?;
    for t in &cfg.tasks {
        for (name, svg) in figures(cfg, &t.name, &rows.summary)? {
            out.text(&name, &svg)?;
        }
    }
    Ok(())
}

/// The three figures of `task`: (file name, SVG text).
pub fn figures(
    cfg: &BodyImageConfig,
    task: &str,
    summary: &[LearnerSummaryRow],
) -> Result<Vec<(String, String)>, ReproError> {
    let mine = |l: LearnerKind| -> Vec<&LearnerSummaryRow> {
        summary
            .iter()
            .filter(|r| r.task == task && r.learner == l.label())
            .collect()
    };
    let x = Axis::auto("links n");
    let (mut s_series, mut s_bands) = (Vec::new(), Vec::new());
    let (mut t_series, mut t_bands) = (Vec::new(), Vec::new());
    let (mut e_series, mut e_bands) = (Vec::new(), Vec::new());
    for &l in &cfg.learners {
        let rows = mine(l);
        let xs: Vec<f64> = rows.iter().map(|r| r.n_links as f64).collect();
        s_series.push(Series::new(
            l.label(),
            rows.iter().map(|r| [r.n_links as f64, r.success_rate]).collect(),
            Style::LineWithCircles,
        ));
        s_bands.push(Band {
            name: String::new(),
            x: xs.clone(),
            lo: rows.iter().map(|r| r.success_lo).collect(),
            hi: rows.iter().map(|r| r.success_hi).collect(),
        });
        // Placed by log₁₀ on the figures' log axes; at least 1 so every value is > 0.
        let lg = |v: f64| v.max(1.0);
        t_series.push(Series::new(
            l.label(),
            rows.iter().map(|r| [r.n_links as f64, lg(r.steps_median)]).collect(),
            Style::LineWithCircles,
        ));
        t_bands.push(Band {
            name: String::new(),
            x: xs.clone(),
            lo: rows.iter().map(|r| lg(r.steps_q25)).collect(),
            hi: rows.iter().map(|r| lg(r.steps_q75)).collect(),
        });
        if l != LearnerKind::Random {
            e_series.push(Series::new(
                l.label(),
                rows.iter().map(|r| [r.n_links as f64, lg(r.entries_median)]).collect(),
                Style::LineWithCircles,
            ));
            e_bands.push(Band {
                name: String::new(),
                x: xs,
                lo: rows.iter().map(|r| lg(r.entries_q25)).collect(),
                hi: rows.iter().map(|r| lg(r.entries_q75)).collect(),
            });
        }
    }
    // Titles stay short enough for the figure's width (the goal and the limit rule are in
    // the README and REPORT); random search stores no table and has no entries line.
    Ok(vec![
        (
            format!("success_{task}.svg"),
            plot::xy_chart(
                &format!("{task}: success within {} steps", cfg.budget),
                &x,
                &Axis::fixed("success rate (95% Wilson interval)", 0.0, 1.05),
                &s_series,
                &s_bands,
            )?,
        ),
        (
            format!("steps_{task}.svg"),
            plot::log_y_chart(
                &format!("{task}: steps to first success"),
                &x,
                &Axis::auto(format!("steps (median, quartiles; failures at {})", cfg.budget)),
                &t_series,
                &t_bands,
            )?,
        ),
        (
            format!("entries_{task}.svg"),
            plot::log_y_chart(
                &format!("{task}: Q-table entries stored"),
                &x,
                &Axis::auto("entries (median, quartiles)"),
                &e_series,
                &e_bands,
            )?,
        ),
    ])
}
