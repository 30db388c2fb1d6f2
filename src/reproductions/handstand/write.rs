//! The handstand's files: `generations.csv` (per-generation records of the figure seed,
//! with the lens's subset columns), `behaviour.ron` (the acquired pose sequence),
//! `fig6.svg`, `fig7.svg`, `runs.csv` (one summary row per run: what every claim is judged
//! from), `seeds.csv` (every seed's verdicts and diagnosis), `fig7_seeds.svg` (median and
//! interquartile band across seeds), `sweep.csv` and `sweep.svg` (success and witness
//! against the torque limit), and with an `f7` section `f7.csv` (every seed's F7 and its
//! items). They format the rows and the judge's verdicts; `claims.csv`
//! is the judge's.

use super::plan::HandstandPlan;
use super::rows::{BehaviourFile, GenerationRow, HandstandRows, HandstandSeedRow, SweepRow};
use crate::reproductions::charts::{gain_size_bands, gain_size_chart_over};
use crate::runs::arm::ArmRecord;
use qdsega::engine::{Behaviour, GenerationRecord};
use qdsega_plot::{self as plot, Axis, Band, Frame, Series, Style};
use qdsega_robots::handstand::arm::Arm;
use qdsega_runset::{ReproError, Sink};

/// Every output of the handstand run set but `claims.csv`, through `out`; `seed_verdicts`
/// are the judge's verdicts on H1–H6 of every seed row, in order.
pub fn write(
    plan: &HandstandPlan,
    rows: &HandstandRows,
    seed_verdicts: &[[bool; 6]],
    out: &mut Sink,
) -> Result<(), ReproError> {
    write_figure(&Arm::new(&plan.cfg.arm), &rows.figure, out)?;
    out.csv("runs.csv", &rows.runs)?;
    let seed_rows: Vec<HandstandSeedRow> = rows
        .seed_rows()
        .zip(seed_verdicts)
        .map(|(r, v)| HandstandSeedRow::of(r, *v))
        .collect();
    out.csv("seeds.csv", &seed_rows)?;
    let seed_runs: Vec<&[GenerationRecord]> = rows.seed_generations.iter().map(Vec::as_slice).collect();
    out.text(
        "fig7_seeds.svg",
        &gain_size_bands(&format!("Fig. 7 across {} seeds", seed_runs.len()), &seed_runs)?,
    )?;
    out.csv("sweep.csv", &rows.sweep)?;
    if plan.cfg.f7.is_some() {
        out.csv("f7.csv", &rows.f7)?;
    }
    out.text("sweep.svg", &sweep_figure(&rows.sweep)?)
}

/// The figure run's files: `generations.csv`, `behaviour.ron`, `fig6.svg`, `fig7.svg`.
pub fn write_figure(arm: &Arm, figure: &ArmRecord, out: &mut Sink) -> Result<(), ReproError> {
    let gen_rows: Vec<GenerationRow> = figure.records.iter().map(GenerationRow::from).collect();
    out.csv("generations.csv", &gen_rows)?;
    out.ron("behaviour.ron", &BehaviourFile::of(arm, &figure.behaviour))?;
    out.text("fig6.svg", &fig6(arm, &figure.behaviour)?)?;
    out.text("fig7.svg", &fig7(&figure.records)?)
}

/// Fig. 6: the poses of the acquired behaviour as stick figures, in order.
pub fn fig6(arm: &Arm, b: &Behaviour) -> Result<String, ReproError> {
    let frames: Vec<Frame> = b
        .states
        .iter()
        .enumerate()
        .map(|(i, l)| Frame {
            label: if i == 0 { "start".into() } else { format!("move {i}") },
            polyline: arm.joint_positions(&arm.angles(l)),
            highlight: None,
        })
        .collect();
    let title = format!(
        "Fig. 6 — acquired behaviour ({})",
        if b.reached_goal {
            "handstand reached"
        } else {
            "goal NOT reached"
        }
    );
    Ok(plot::stick_figures(&title, &frames, frames.len().clamp(1, 6))?)
}

/// Fig. 7: gain and Q-table size against generation, over a band marking the generations
/// whose closed subset was solvable (the lens).
pub fn fig7(records: &[GenerationRecord]) -> Result<String, ReproError> {
    let top = records.iter().map(|r| r.gain).fold(0.0, f64::max).max(0.01);
    let mut band = Band {
        name: "closed subset solvable (lens)".into(),
        x: Vec::new(),
        lo: Vec::new(),
        hi: Vec::new(),
    };
    for r in records {
        let h = if r.subset.is_some_and(|d| d.subset_solvable) {
            top
        } else {
            0.0
        };
        for x in [r.generation as f64 - 0.5, r.generation as f64 + 0.5] {
            band.x.push(x);
            band.lo.push(0.0);
            band.hi.push(h);
        }
    }
    Ok(gain_size_chart_over(
        "Fig. 7 — gain and size of the exploration subset",
        records,
        &[band],
    )?)
}

fn sweep_figure(rows: &[SweepRow]) -> Result<String, ReproError> {
    let pts: Vec<[f64; 2]> = rows.iter().map(|r| [r.torque_limit, r.rate]).collect();
    let witness: Vec<[f64; 2]> = rows
        .iter()
        .map(|r| [r.torque_limit, if r.witness_found { 1.0 } else { 0.0 }])
        .collect();
    let band = Band {
        name: "95% Wilson interval".into(),
        x: rows.iter().map(|r| r.torque_limit).collect(),
        lo: rows.iter().map(|r| r.ci_lo).collect(),
        hi: rows.iter().map(|r| r.ci_hi).collect(),
    };
    Ok(plot::xy_chart(
        "Success rate against the torque limit, beside the feasibility witness",
        &Axis {
            label: "torque limit (m g l)".into(),
            range: None,
        },
        &Axis {
            label: "success rate / witness found (1 = yes)".into(),
            range: Some((0.0, 1.05)),
        },
        &[
            Series {
                name: "acquired behaviour reaches the handstand".into(),
                points: pts,
                style: Style::LineWithCircles,
            },
            Series {
                name: "planner finds a realisable handstand".into(),
                points: witness,
                style: Style::Circles,
            },
        ],
        &[band],
    )?)
}
