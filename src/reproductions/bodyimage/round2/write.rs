//! The files of the body-image measurement's round 2: `snake.csv` (one row per snake arm, N
//! and seed), `snake_summary.csv` (per arm and N) and the figures `snake_success.svg` and
//! `snake_entries.svg` against N.

use super::config::BodyImageRound2Config;
use super::rows::{BodyImageRound2Rows, SnakeSummaryRow};
use qdsega_plot::{self as plot, Axis, Band, PlotError, Series, Style};
use qdsega_robots::bodyimage::snake::SnakeLearner;
use qdsega_runset::{ReproError, Sink};

/// Round 2's files, through `out`.
pub fn write(cfg: &BodyImageRound2Config, rows: &BodyImageRound2Rows, out: &mut Sink) -> Result<(), ReproError> {
    out.csv("snake.csv", &rows.snake)?;
    out.csv("snake_summary.csv", &rows.summary)?;
    for (name, svg) in figures(cfg, &rows.summary)? {
        out.text(&name, &svg)?;
    }
    Ok(())
}

/// The round-2 figures against N, one line per snake arm: `snake_success.svg` (success
/// rate, 95% Wilson interval) and `snake_entries.svg` (median Q-table entries, log axis; the
/// random reference, which stores none, has no line).
pub fn figures(cfg: &BodyImageRound2Config, summary: &[SnakeSummaryRow]) -> Result<Vec<(String, String)>, PlotError> {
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
