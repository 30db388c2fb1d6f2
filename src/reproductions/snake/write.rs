//! The snake's files, formatted from the records alone: `generations.csv` (figure seed),
//! `behaviour.ron` (the acquired desired states and the continuous re-simulation's summary),
//! `fig9.svg` (per joint: desired states as circles, the lower agent's reference dotted, the
//! response solid, from the figure run's recorded trace), `fig10.svg` (body outlines at
//! intervals, the centre of mass's path from start to end, and the goal direction as an
//! arrow), `fig_generations.svg`, `runs.csv` (one summary row per QDSEGA run: what S1–S4 and
//! the rates are judged from), `seeds.csv`, `fig_generations_seeds.svg`, `baseline.csv` (the
//! best lateral undulation under the same lower agents), `cycles.csv`, `diagnosis.csv`,
//! `diagnosis.ron`, with `round2` also `seeds-r2.csv` and `rules.csv`, and `claims.csv` (the
//! judge's verdicts on those rows). The rows are [`super::rows`]'.

use std::collections::BTreeMap;

use super::config::{SnakeClaims, SnakeConfig};
use super::error::SnakeError;
use super::judge::{judge, judge_round2, judge_row};
use super::plan::SnakePlan;
use super::rows::{
    rule_name, BaselineRow, DiagnosisRow, DiagnosisSummary, RuleCeilingRow, SnakeRunSummary, SnakeSeedRow, WaveCycleRow,
};
use crate::reproductions::charts::{gain_size_bands, gain_size_chart};
use crate::runs::snake::{Replay, ReplayTrace, RuleDiagnosis, SeedResult, SnakeSeedRecord, SnakeSeedRun};
use qdsega::engine::GenerationRecord;
use qdsega::math;
use qdsega_plot::{self as plot, Axis, Panel, Series, Style};
use qdsega_robots::snake::diagnosis::WaveResult;
use qdsega_robots::snake::gait::{argmax_speed, GaitResult};
use qdsega_runset::claims::{Claim, Verdict};
use qdsega_runset::{Finished, Records, ReproError, Sink};

/// Every output of the snake run set, through `out`; the claims.
pub fn write(plan: &SnakePlan, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
    let cfg = &plan.cfg;
    let figure = records.one(&plan.figure)?;
    let seeds = records.of(&plan.seeds)?;
    let held = records.of(&plan.round2)?;
    let rules: Vec<RuleDiagnosis> = records.of(&plan.rules)?.into_iter().map(|r| r.record).collect();
    let waves = records.one(&plan.waves)?.record;
    let pool = records.of(&plan.pool)?.into_iter().next().map(|r| r.record);
    let points: Vec<GaitResult> = records.of(&plan.baseline)?.into_iter().map(|r| r.record).collect();
    let rated = rated_results(cfg, &figure, &seeds)?;
    let single = &figure.record.run;
    write_figure_run(cfg, &figure.record, out)?;

    // Baseline: the best lateral undulation under the same lower agents and joint range.
    let best = argmax_speed(&points)
        .map(|k| &points[k])
        .ok_or(SnakeError::NoFiniteBaseline)?;
    out.csv(
        "baseline.csv",
        &[BaselineRow {
            amplitude_deg: best.undulation.amplitude.to_degrees(),
            phase_offset_deg: best.undulation.phase_offset.to_degrees(),
            frequency_rad_s: best.undulation.frequency,
            speed_m_per_s: best.speed,
            max_tracking_error_deg: best.max_tracking_error.to_degrees(),
            qdsega_speed_m_per_s: single.speed(),
            qdsega_fraction_of_best: single.speed() / best.speed,
        }],
    )?;
    out.csv("seeds.csv", &seed_rows(&cfg.claims, &rated, best.speed))?;
    let runs: Vec<&[GenerationRecord]> = rated.iter().map(|r| r.records.as_slice()).collect();
    out.text(
        "fig_generations_seeds.svg",
        &gain_size_bands(&format!("Snake across {} seeds", rated.len()), &runs)?,
    )?;

    // Diagnosis: the action set's wave cycles in both executions, each seed's position.
    let (_, wave_cont) = best_waves(&waves);
    out.csv("cycles.csv", &cycle_rows(cfg, &waves))?;
    let mut diag = rated_diagnosis_rows(cfg, &rated, &waves, &rules, best.speed);
    diag.extend(held_out_diagnosis_rows(cfg, &held, &rules, best.speed)?);
    out.csv("diagnosis.csv", &diag)?;
    if cfg.round2.is_some() {
        write_held_out(cfg, &held, &rules, best.speed, out)?;
    }
    out.ron(
        "diagnosis.ron",
        &DiagnosisSummary {
            figure_seed: cfg.seed,
            horizon: cfg.horizon(),
            best_undulation_speed: best.speed,
            best_wave_rest: waves_best(&waves, false),
            best_wave_continuous: waves_best(&waves, true),
            figure_population_beam_rest: single.population_beam.clone(),
            figure_population_beam_continuous: figure.record.population_beam_continuous.clone(),
            pool_beam_continuous: pool,
        },
    )?;
    let figure_rated = is_rated(cfg, figure.run.seed);
    // In run-set order: the figure run, the other seeds, the held-out seeds.
    let mut rows = vec![SnakeRunSummary::of(figure.index, "figure", figure_rated, single)];
    rows.extend(
        seeds
            .iter()
            .map(|r| SnakeRunSummary::of(r.index, "seed", true, &r.record.run)),
    );
    rows.extend(
        held.iter()
            .map(|r| SnakeRunSummary::of(r.index, "round2", false, &r.record.run)),
    );
    out.csv("runs.csv", &rows)?;
    let mut claims = judge(cfg, &rows, best.speed, wave_cont)?;
    claims.extend(judge_round2(cfg, &rows, &diag)?);
    out.claims(claims)
}

/// Whether `seed` is one of the seeds of the rates.
fn is_rated(cfg: &SnakeConfig, seed: u64) -> bool {
    cfg.seeds.seeds().binary_search(&seed).is_ok()
}

/// The runs of the seeds of the rates, in seed order (the figure run among them when its
/// seed is one).
fn rated_results<'a>(
    cfg: &SnakeConfig,
    figure: &'a Finished<'_, SnakeSeedRun>,
    seeds: &'a [Finished<'_, SnakeSeedRun>],
) -> Result<Vec<&'a SeedResult>, SnakeError> {
    let mut by_seed: BTreeMap<u64, &SeedResult> = seeds.iter().map(|r| (r.run.seed, &r.record.run)).collect();
    if is_rated(cfg, figure.run.seed) {
        by_seed.insert(figure.run.seed, &figure.record.run);
    }
    cfg.seeds
        .seeds()
        .iter()
        .map(|s| by_seed.get(s).copied().ok_or(SnakeError::SeedWithoutRun(*s)))
        .collect()
}

/// The figure run's files: `generations.csv`, `behaviour.ron`, Figs. 9–10 from its trace,
/// `fig_generations.svg`.
fn write_figure_run(cfg: &SnakeConfig, figure: &SnakeSeedRecord, out: &mut Sink) -> Result<(), ReproError> {
    let single = &figure.run;
    let trace = figure.trace.as_ref().ok_or(SnakeError::NoTrace)?;
    out.csv("generations.csv", &single.records)?;
    out.ron("behaviour.ron", &(&single.behaviour, &single.replay))?;
    out.text("fig9.svg", &fig9(cfg, &single.replay, trace)?)?;
    out.text("fig10.svg", &fig10(cfg, &single.replay, trace)?)?;
    out.text(
        "fig_generations.svg",
        &gain_size_chart("Snake — gain (m per step) and Q-table size", &single.records)?,
    )?;
    Ok(())
}

/// The rows of `cycles.csv`: every wave cycle of the action set in both executions.
fn cycle_rows(cfg: &SnakeConfig, waves: &[WaveResult]) -> Vec<WaveCycleRow> {
    waves
        .iter()
        .map(|w| WaveCycleRow {
            period: w.cycle.period,
            amplitude_deg: f64::from(w.cycle.amplitude) * cfg.setup.levels.step_deg,
            phase_deg: w.cycle.phase_deg,
            direction: w.cycle.direction,
            rest_progress_m: w.rest.progress,
            rest_realised: w.rest.realised,
            continuous_progress_m: w.continuous.as_ref().map(|c| c.progress),
            continuous_realised: w.continuous.as_ref().map(|c| c.realised),
        })
        .collect()
}

/// The best undulation under a rule over the behaviour's duration, m (NaN: none).
fn undulation_m(cfg: &SnakeConfig, d: &RuleDiagnosis) -> f64 {
    d.undulation.map_or(f64::NAN, |u| u.1 * cfg.duration())
}

/// The config's own rule's diagnosis, if the run set holds it.
fn own_rule<'a>(cfg: &SnakeConfig, rules: &'a [RuleDiagnosis]) -> Option<&'a RuleDiagnosis> {
    rules.iter().find(|r| r.rule == cfg.setup.lower.realisation)
}

/// The rows of `diagnosis.csv` of the seeds of the rates (`round` 1), under the config's
/// rule.
fn rated_diagnosis_rows(
    cfg: &SnakeConfig,
    rated: &[&SeedResult],
    waves: &[WaveResult],
    rules: &[RuleDiagnosis],
    best_speed: f64,
) -> Vec<DiagnosisRow> {
    let (wave_rest, wave_cont) = best_waves(waves);
    let free = best_speed * cfg.duration();
    let undulation_rule_m = own_rule(cfg, rules).map_or(f64::NAN, |d| undulation_m(cfg, d));
    rated
        .iter()
        .map(|r| DiagnosisRow {
            round: 1,
            rule: rule_name(&cfg.setup.lower.realisation),
            seed: r.seed,
            qdsega_rest_m: r.rest.progress,
            qdsega_continuous_m: r.replay.progress,
            population_beam_rest_m: r.population_beam.progress,
            final_actions: r.final_actions.len(),
            best_wave_rest_m: wave_rest,
            best_wave_continuous_m: wave_cont,
            best_undulation_m: free,
            undulation_rule_m,
            undulation_free_m: free,
        })
        .collect()
}

/// The rows of `diagnosis.csv` of the held-out seeds (`round` 2): every seed under every
/// rule of the diagnosis, the config's own from the seed's run, the others from its
/// executions under them.
fn held_out_diagnosis_rows(
    cfg: &SnakeConfig,
    held: &[Finished<'_, SnakeSeedRun>],
    rules: &[RuleDiagnosis],
    best_speed: f64,
) -> Result<Vec<DiagnosisRow>, SnakeError> {
    let mut diag = Vec::new();
    for d in rules {
        let (w_rest, w_cont) = best_waves(&d.waves);
        let own = d.rule == cfg.setup.lower.realisation;
        for h in held {
            let r = &h.record.run;
            let (rest_m, cont_m) = if own {
                (r.rest.progress, r.replay.progress)
            } else {
                let e = h.record.under_rules.iter().find(|e| e.rule == d.rule).ok_or_else(|| {
                    SnakeError::NoRuleExecution {
                        seed: r.seed,
                        rule: rule_name(&d.rule),
                    }
                })?;
                (e.rest.progress, e.replay.progress)
            };
            diag.push(DiagnosisRow {
                round: 2,
                rule: rule_name(&d.rule),
                seed: r.seed,
                qdsega_rest_m: rest_m,
                qdsega_continuous_m: cont_m,
                population_beam_rest_m: if own { r.population_beam.progress } else { f64::NAN },
                final_actions: r.final_actions.len(),
                best_wave_rest_m: w_rest,
                best_wave_continuous_m: w_cont,
                best_undulation_m: undulation_m(cfg, d),
                undulation_rule_m: undulation_m(cfg, d),
                undulation_free_m: best_speed * cfg.duration(),
            });
        }
    }
    Ok(diag)
}

/// `seeds-r2.csv` (the held-out seeds against the best undulation under the config's rule)
/// and `rules.csv` (one row per rule of the diagnosis).
fn write_held_out(
    cfg: &SnakeConfig,
    held: &[Finished<'_, SnakeSeedRun>],
    rules: &[RuleDiagnosis],
    best_speed: f64,
    out: &mut Sink,
) -> Result<(), ReproError> {
    let duration = cfg.duration();
    let und = own_rule(cfg, rules).map_or(f64::NAN, |d| d.undulation.map_or(f64::NAN, |u| u.1));
    let held_results: Vec<&SeedResult> = held.iter().map(|h| &h.record.run).collect();
    out.csv("seeds-r2.csv", &seed_rows(&cfg.claims, &held_results, und))?;
    let step_deg = cfg.setup.levels.step_deg;
    let summary: Vec<RuleCeilingRow> = rules
        .iter()
        .map(|d| {
            let (w_rest, w_cont) = best_waves(&d.waves);
            let wave = waves_best(&d.waves, true);
            RuleCeilingRow {
                rule: rule_name(&d.rule),
                best_wave_rest_m: w_rest,
                best_wave_continuous_m: w_cont,
                best_wave_m_per_s: w_cont / duration,
                best_wave: wave.map_or(String::new(), |w| {
                    format!(
                        "K {} A {}° δ {:.0}° s {}",
                        w.cycle.period,
                        f64::from(w.cycle.amplitude) * step_deg,
                        w.cycle.phase_deg,
                        w.cycle.direction
                    )
                }),
                undulation_rule_m_per_s: d.undulation.map_or(f64::NAN, |u| u.1),
                undulation_rule: d.undulation.map_or(String::new(), |(u, _)| {
                    format!(
                        "α {:.0}° δ {:.0}° ω {:.1}",
                        u.amplitude.to_degrees(),
                        u.phase_offset.to_degrees(),
                        u.frequency
                    )
                }),
                undulations_realised: d.undulations_realised,
                undulation_free_m_per_s: best_speed,
                wave_over_rule_undulation: w_cont / duration / d.undulation.map_or(f64::NAN, |u| u.1),
                s4_denominator: d.rule == cfg.setup.lower.realisation,
            }
        })
        .collect();
    out.csv("rules.csv", &summary)
}

/// The rows of `seeds.csv`, in the order of `results`: each seed's row of `runs.csv` and
/// its verdicts S1–S3.
pub fn seed_rows(c: &SnakeClaims, results: &[&SeedResult], best_speed: f64) -> Vec<SnakeSeedRow> {
    results
        .iter()
        .map(|r| {
            let claims = judge_row(&SnakeRunSummary::of(0, "seed", true, r), c);
            let pass = |i: usize| claims[i].verdict == Verdict::Pass;
            SnakeSeedRow {
                seed: r.seed,
                distinct_moves: r.distinct_moves,
                final_gain: r.records.last().map_or(0.0, |x| x.gain),
                progress_m: r.replay.progress,
                speed_m_per_s: r.speed(),
                fraction_of_best_undulation: r.speed() / best_speed,
                fewest_sign_changes: r.replay.sign_changes.iter().copied().min().unwrap_or(0),
                s1: pass(0),
                s2: pass(1),
                s3: pass(2),
            }
        })
        .collect()
}

/// The best realised progress among the wave results, rest-to-rest and continuous (NaN
/// when none is realised).
pub fn best_waves(waves: &[WaveResult]) -> (f64, f64) {
    let rest = waves_best(waves, false).map_or(f64::NAN, |w| w.rest.progress);
    let cont = waves_best(waves, true)
        .and_then(|w| w.continuous)
        .map_or(f64::NAN, |c| c.progress);
    (rest, cont)
}

/// The wave result of largest realised progress (rest-to-rest or continuous), first on ties.
pub fn waves_best(waves: &[WaveResult], continuous: bool) -> Option<WaveResult> {
    let value = |w: &WaveResult| {
        if continuous {
            w.continuous.as_ref().filter(|c| !c.penalised).map(|c| c.progress)
        } else {
            (!w.rest.penalised).then_some(w.rest.progress)
        }
    };
    let mut best: Option<(usize, f64)> = None;
    for (i, w) in waves.iter().enumerate() {
        if let Some(v) = value(w) {
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((i, v));
            }
        }
    }
    best.map(|(i, _)| waves[i].clone())
}

/// Fig. 9: per joint against time, desired states (circles), the lower agent's reference
/// (dotted) and the response (solid) of the re-simulation `r` with its trace `tr`, degrees.
pub fn fig9(cfg: &SnakeConfig, r: &Replay, tr: &ReplayTrace) -> Result<String, ReproError> {
    // One panel per joint, also when the behaviour has no move (a greedy rollout penalised
    // at once): its panels are then empty.
    let n_joints = cfg.setup.robot.n_links.saturating_sub(1);
    let empty = Vec::new();
    let joint = |v: &'_ Vec<Vec<f64>>, j: usize| v.get(j).unwrap_or(&empty).clone();
    let panels: Vec<Panel> = (0..n_joints)
        .map(|j| {
            let pts = |v: Vec<f64>| {
                tr.t.iter()
                    .zip(v)
                    .map(|(t, x)| [*t, x.to_degrees()])
                    .collect::<Vec<_>>()
            };
            let desired: Vec<[f64; 2]> = r
                .desired_deg
                .iter()
                .enumerate()
                .map(|(k, d)| [(k + 1) as f64 * cfg.setup.lower.step_time, d[j]])
                .collect();
            Panel {
                title: format!("joint {}", j + 1),
                x: Axis::auto("time (s)"),
                y: Axis::auto("angle (deg)"),
                series: vec![
                    Series {
                        name: "desired state (upper agent)".into(),
                        points: desired,
                        style: Style::Circles,
                    },
                    Series {
                        name: "reference (lower agent)".into(),
                        points: pts(joint(&tr.reference, j)),
                        style: Style::Dotted,
                    },
                    Series {
                        name: "response".into(),
                        points: pts(joint(&tr.actual, j)),
                        style: Style::Line,
                    },
                ],
            }
        })
        .collect();
    Ok(plot::panels("Fig. 9 — transient responses of the joints", &panels, 2)?)
}

/// Fig. 10: body outlines at intervals and the path of the centre of mass, from the trace
/// `tr` of the re-simulation `r`.
pub fn fig10(cfg: &SnakeConfig, r: &Replay, tr: &ReplayTrace) -> Result<String, ReproError> {
    let every = (tr.centres.len() / 12).max(1);
    let outlines: Vec<Vec<[f64; 2]>> = tr.centres.iter().step_by(every).cloned().collect();
    let path: Vec<[f64; 2]> = tr
        .centres
        .iter()
        .map(|c| {
            let n = c.len() as f64;
            [
                c.iter().map(|p| p[0]).sum::<f64>() / n,
                c.iter().map(|p| p[1]).sum::<f64>() / n,
            ]
        })
        .collect();
    // The goal direction as an arrow beside the path (below it, clear of the body's sweep),
    // from the start's abscissa along the goal, as long as the progress (at least 0.3 m).
    let g = cfg.setup.goal.position();
    let d = math::hypot(g[0], g[1]).max(f64::MIN_POSITIVE);
    let (u, n) = ([g[0] / d, g[1] / d], [-g[1] / d, g[0] / d]);
    let start = path.first().copied().unwrap_or([0.0, 0.0]);
    let end = path.last().copied().unwrap_or(start);
    let len = r.progress.max(0.3);
    let base = [start[0] - 0.45 * n[0], start[1] - 0.45 * n[1]];
    let at = |along: f64, side: f64| {
        [
            base[0] + along * u[0] + side * n[0],
            base[1] + along * u[1] + side * n[1],
        ]
    };
    let (shaft, head, head_len) = (0.012, 0.045, 0.09);
    let arrow = [
        at(0.0, -shaft),
        at(len - head_len, -shaft),
        at(len - head_len, -head),
        at(len, 0.0),
        at(len - head_len, head),
        at(len - head_len, shaft),
        at(0.0, shaft),
    ];
    Ok(plot::plane(
        &format!(
            "Fig. 10 — seed {}: the centre of mass moves {:.2} m toward the goal in {:.0} s",
            cfg.seed, r.progress, r.duration
        ),
        &outlines,
        &path,
        &[
            ("start".into(), start),
            (format!("end: {:+.2} m toward the goal", r.progress), end),
            (
                format!(
                    "goal direction ({:.0}°, {:.0} m away)",
                    cfg.setup.goal.direction_deg, cfg.setup.goal.distance
                ),
                at(len, 0.0),
            ),
        ],
        Some(&arrow),
        &[],
    )?)
}
