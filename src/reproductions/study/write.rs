//! The study's files: `runs.csv` (one summary row per QDSEGA run: what every claim is judged
//! from), `study.csv` (one row per arm), `curve.csv`, `reduced.csv`, `reduced_runs.csv`,
//! `study.svg` (success rate per arm with 95% intervals) and `curve.svg`. They format the
//! rows and the judge's verdicts; `claims.csv` is the judge's, round 2's files are its own.

use super::config::ArmStage;
use super::plan::StudyPlan;
use super::rows::{ArmRow, CurveRow, StudyRows};
use qdsega_plot::{self as plot, Axis, IntervalRow, Series, Style};
use qdsega_runset::{ReproError, Sink};

/// Every output of the study but round 2's and `claims.csv`, through `out`; `arm_verdicts`
/// are the judge's verdicts on every arm's runs (in arm order).
pub fn write(
    plan: &StudyPlan,
    rows: &StudyRows,
    arm_verdicts: &[Vec<[bool; 6]>],
    out: &mut Sink,
) -> Result<(), ReproError> {
    out.csv("runs.csv", &rows.runs)?;
    let arm_rows: Vec<ArmRow> = arm_verdicts
        .iter()
        .enumerate()
        .map(|(a, verdicts)| ArmRow::of(plan, a, &rows.runs, verdicts, rows.fewest))
        .collect();
    out.csv("study.csv", &arm_rows)?;
    let chart_rows: Vec<IntervalRow> = arm_rows
        .iter()
        .map(|r| IntervalRow {
            label: format!(
                "{} ({})",
                r.arm,
                if r.stage == ArmStage::Judged { "held-out" } else { "dev" }
            ),
            value: r.success_rate,
            lo: r.success_lo,
            hi: r.success_hi,
            group: usize::from(r.stage == ArmStage::Judged),
        })
        .collect();
    out.text(
        "study.svg",
        &plot::interval_chart(
            "Handstand study: the acquired behaviour reaches the handstand (H6), per arm",
            &format!("success rate at {} m g l, with 95% Wilson interval", plan.literal_limit),
            &chart_rows,
            &["development seeds (screening)", "held-out seeds (judged)"],
            0.5,
        )?,
    )?;
    out.csv("curve.csv", &rows.curve)?;
    out.text(
        "curve.svg",
        &curve_figure(&plan.cfg.curve.arm, &rows.curve, rows.bounds)?,
    )?;
    out.csv("reduced_runs.csv", &rows.reduced_runs)?;
    out.csv("reduced.csv", std::slice::from_ref(&rows.reduced))
}

fn curve_figure(arm: &str, rows: &[CurveRow], bounds: (f64, Option<f64>)) -> Result<String, ReproError> {
    let vertical = |x: f64| vec![[x, 0.0], [x, 1.05]];
    let mut extra = vec![Series::new(
        format!("proven lower bound on the critical limit ({:.2})", bounds.0),
        vertical(bounds.0),
        Style::Dotted,
    )];
    if let Some(u) = bounds.1 {
        extra.push(Series::new(
            format!("planner's upper bound on the critical limit ({u:.2})"),
            vertical(u),
            Style::Dashed,
        ));
    }
    let band = plot::Band {
        name: "95% Wilson interval".into(),
        x: rows.iter().map(|r| r.torque_limit).collect(),
        lo: rows.iter().map(|r| r.ci_lo).collect(),
        hi: rows.iter().map(|r| r.ci_hi).collect(),
    };
    Ok(plot::xy_chart(
        &format!("Arm `{arm}`: success rate against the torque limit, beside the planner's witness"),
        &Axis::auto("torque limit (m g l)"),
        &Axis::fixed("success rate / witness found (1 = yes)", 0.0, 1.05),
        &[
            Series::new(
                "acquired behaviour reaches the handstand",
                rows.iter().map(|r| [r.torque_limit, r.rate]).collect(),
                Style::LineWithCircles,
            ),
            Series::new(
                "planner finds a realisable handstand",
                rows.iter()
                    .map(|r| [r.torque_limit, if r.witness_found { 1.0 } else { 0.0 }])
                    .collect(),
                Style::Circles,
            ),
        ]
        .into_iter()
        .chain(extra)
        .collect::<Vec<_>>(),
        &[band],
    )?)
}
