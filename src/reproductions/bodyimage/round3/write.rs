//! The files of the body-image measurement's round 3: `best_gait.csv`, `chance.csv`,
//! `chance_summary.csv`, `snake.csv`, `snake_summary.csv`, and the figures against N —
//! `round3_success.svg` (success rate, 95% Wilson interval), `round3_share.svg` (median speed
//! share, quartiles) — and `round3_curves_N<n>.svg` (the median learning curve of every
//! learner that has one, quartiles), all formatted from the rows.

use super::config::BodyImageRound3Config;
use super::rows::{at, BodyImageRound3Rows, Round3SummaryRow};
use qdsega_plot::{self as plot, Axis, Band, PlotError, Series, Style};
use qdsega_runset::stats::quantile;
use qdsega_runset::{ReproError, Sink};

/// Round 3's files, through `out`.
pub fn write(cfg: &BodyImageRound3Config, rows: &BodyImageRound3Rows, out: &mut Sink) -> Result<(), ReproError> {
    out.csv("best_gait.csv", &rows.best)?;
    out.csv("chance.csv", &rows.chance)?;
    out.csv("chance_summary.csv", &rows.chance_summary)?;
    out.csv("snake.csv", &rows.snake)?;
    out.csv("snake_summary.csv", &rows.summary)?;
    for (name, svg) in figures(cfg, rows)? {
        out.text(&name, &svg)?;
    }
    Ok(())
}

/// The arms the figures show: the verdicts' arms (not the ×10 arm).
fn shown(cfg: &BodyImageRound3Config) -> Vec<String> {
    cfg.arm_names().iter().map(|s| s.to_string()).collect()
}

/// The figures (module docs).
pub fn figures(cfg: &BodyImageRound3Config, rows: &BodyImageRound3Rows) -> Result<Vec<(String, String)>, PlotError> {
    let x = Axis::auto("links N");
    let (mut success, mut success_bands, mut share, mut share_bands) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for name in shown(cfg) {
        let s: Vec<&Round3SummaryRow> = rows.summary.iter().filter(|r| r.learner == name).collect();
        let xs: Vec<f64> = s.iter().map(|r| r.n_links as f64).collect();
        success.push(Series::new(
            name.clone(),
            s.iter().map(|r| [r.n_links as f64, r.success_rate]).collect(),
            Style::LineWithCircles,
        ));
        success_bands.push(Band {
            name: String::new(),
            x: xs.clone(),
            lo: s.iter().map(|r| r.success_lo).collect(),
            hi: s.iter().map(|r| r.success_hi).collect(),
        });
        share.push(Series::new(
            name.clone(),
            s.iter().map(|r| [r.n_links as f64, r.share_median]).collect(),
            Style::LineWithCircles,
        ));
        share_bands.push(Band {
            name: String::new(),
            x: xs,
            lo: s.iter().map(|r| r.share_q1).collect(),
            hi: s.iter().map(|r| r.share_q3).collect(),
        });
    }
    let mut out = vec![
        (
            "round3_success.svg".to_owned(),
            plot::xy_chart(
                &format!(
                    "snake, round 3: progress ≥ {} m in the judged 20 s",
                    cfg.success_progress
                ),
                &x,
                &Axis::fixed("success rate (95% Wilson interval)", 0.0, 1.05),
                &success,
                &success_bands,
            )?,
        ),
        (
            "round3_share.svg".to_owned(),
            plot::xy_chart(
                "snake, round 3: speed over the best gait's v*(N)",
                &x,
                &Axis::auto("speed share (median, quartiles)"),
                &share,
                &share_bands,
            )?,
        ),
    ];
    for &n in &cfg.snake_links {
        let (mut series, mut bands) = (Vec::new(), Vec::new());
        for name in shown(cfg) {
            let curves: Vec<Vec<f64>> = at(&rows.snake, &name, n)
                .iter()
                .filter(|r| !r.curve.is_empty())
                .map(|r| r.curve.split(';').map(|v| v.parse().unwrap_or(f64::NAN)).collect())
                .collect();
            let Some(k) = curves.first().map(Vec::len) else {
                continue;
            };
            if k == 0 || curves.iter().any(|c| c.len() != k) {
                continue;
            }
            let xs: Vec<f64> = (1..=k).map(|j| j as f64 / k as f64).collect();
            let col = |j: usize| -> Vec<f64> { curves.iter().map(|c| c[j]).collect() };
            let q = |j: usize, p: f64| quantile(&col(j), p).unwrap_or(f64::NAN);
            series.push(Series::new(
                name.clone(),
                (0..k).map(|j| [xs[j], q(j, 0.5)]).collect(),
                Style::LineWithCircles,
            ));
            bands.push(Band {
                name: String::new(),
                x: xs,
                lo: (0..k).map(|j| q(j, 0.25)).collect(),
                hi: (0..k).map(|j| q(j, 0.75)).collect(),
            });
        }
        out.push((
            format!("round3_curves_N{n}.svg"),
            plot::xy_chart(
                &format!("snake, round 3, {n} links: learning curves"),
                &Axis::fixed("share of the learning budget", 0.0, 1.05),
                &Axis::auto("progress in 20 s, m (median, quartiles)"),
                &series,
                &bands,
            )?,
        ));
    }
    Ok(out)
}
