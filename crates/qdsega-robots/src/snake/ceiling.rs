//! What caps the snake's gait under each realisation rule: the best wave cycle of the action
//! set, the best undulation under the same rule and unconstrained, measured without
//! learning.
//!
//! **Free execution.** Under every rule the lower agents' trajectory does not depend on the
//! verdict: the reference law (ramp from the measured joint angles under (a) and (b), the
//! carried Hermite stream under (c)) and the PD law do not look at the tolerances. So a
//! sequence is executed once continuously *without stopping* ([`free_rollout`]), each move's
//! largest tracking error, end error and end speed recorded ([`FreeMove`]), and the verdict
//! of any rule sharing that reference law, with any tolerances, follows from the record
//! ([`realised_by`], law SN.C17): rules (a) and (b) share one execution, and each via-point
//! slope σ of (c) serves every tracking bound. A judged execution stops at the first
//! penalty ([`judge`]): its progress is the progress after the last realised move, as in
//! `diagnosis::rollout`.
//!
//! **Undulation under a rule** ([`sampled_gait`]): the lateral undulation of the baseline
//! ($\phi_i(t) = \operatorname{clip}(\alpha\sin(\omega t + i\delta))$) sampled every step
//! time, $\phi^{\mathrm{to}}_m = \phi(m T_s)$, $m = 1 \dots \lfloor T/T_s \rfloor$, each sample
//! a desired state (not rounded to levels) executed as a move by the same lower agents
//! under the same rule, from the same start as the baseline (at rest on $\phi(0)$). Its
//! speed is the baseline's measure, $(p(T') - p(t_0'))\cdot\hat g / (T' - t_0')$, over the
//! move boundaries $t_0' = \lceil t_0/T_s\rceil T_s$, $T' = \lfloor T/T_s \rfloor T_s$; it
//! counts under a rule iff every move is realised. The *unconstrained* undulation is
//! `gait::simulate_gait`: the continuous reference, no verdict.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::body::{Locomotion, SnakePhysical};
use super::diagnosis::Rollout;
use super::dynamics::{SnakeModel, SnakeState};
use super::gait::{GaitGrid, GaitParams, Undulation};
use super::lower::{
    execute_move_from, LowerAgentParams, LowerError, MoveOutcome, PenaltyReason, Realisation, RefPoint,
};
use super::rule::RuleBody;
use qdsega::engine::{Body, Levels};
use qdsega::math;

/// One move of a free execution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FreeMove {
    /// Progress after this move, from the start of the sequence, m.
    pub progress: f64,
    /// Largest |reference − joint| over the move's samples, rad (NaN: diverged).
    pub max_tracking: f64,
    /// Largest |joint − target| at the end of the move, rad (NaN: diverged).
    pub end_error: f64,
    /// Largest |joint rate| at the end of the move, rad/s (NaN: diverged).
    pub end_speed: f64,
}

/// Whether `m` is realised under `lp`'s rule and tolerances (the lower agents' own
/// verdict, module docs).
pub fn realised_by(lp: &LowerAgentParams, m: &FreeMove) -> bool {
    match lp.realisation {
        Realisation::Rest => m.end_error <= lp.angle_tolerance && m.end_speed <= lp.rest_tolerance,
        Realisation::Converged => m.end_error <= lp.angle_tolerance,
        Realisation::Streamed { tracking_tolerance, .. } => m.max_tracking <= tracking_tolerance,
    }
}

/// The judged execution of a free record under `lp`: stopped at the first penalty.
pub fn judge(lp: &LowerAgentParams, moves: &[FreeMove]) -> Rollout {
    let realised = moves.iter().take_while(|m| realised_by(lp, m)).count();
    Rollout {
        progress: if realised == 0 {
            0.0
        } else {
            moves[realised - 1].progress
        },
        realised,
        penalised: realised < moves.len(),
    }
}

/// Executes `seq` from `body`'s initial state continuously under its lower agents' reference
/// law, never stopping (module docs).
///
/// # Errors
/// [`LowerError`] when the lower agents reject the input (a bug for levels of a valid
/// config).
pub fn free_rollout(body: &RuleBody, task: &Locomotion, seq: &[Levels]) -> Result<Vec<FreeMove>, LowerError> {
    let (_, mut p) = body.initial();
    let d0 = task.distance(p.snake());
    let mut out = Vec::with_capacity(seq.len());
    for a in seq {
        let to = body.levels.angles(a);
        let start = body.continuous_start(&p);
        let r = execute_move_from(&body.model, &body.lower, &mut p.state, &start, &to, 0.0, None)?;
        if matches!(
            r.outcome,
            MoveOutcome::Penalty {
                reason: PenaltyReason::Diverged { .. }
            }
        ) {
            out.push(FreeMove {
                progress: f64::NAN,
                max_tracking: f64::NAN,
                end_error: f64::NAN,
                end_speed: f64::NAN,
            });
            break;
        }
        out.push(FreeMove {
            progress: d0 - task.distance(p.snake()),
            max_tracking: r.max_tracking,
            end_error: r.end_error,
            end_speed: r.end_speed,
        });
        p.reference = r.end;
    }
    Ok(out)
}

/// [`free_rollout`] of every sequence, in parallel (results in order; each as a serial
/// run).
///
/// # Errors
/// The first [`LowerError`].
pub fn free_rollouts(
    body: &RuleBody,
    task: &Locomotion,
    seqs: &[Vec<Levels>],
) -> Result<Vec<Vec<FreeMove>>, LowerError> {
    seqs.par_iter().map(|s| free_rollout(body, task, s)).collect()
}

/// The fully realised sequence of largest progress under `lp` (first on ties), as (index,
/// progress).
pub fn best_realised(lp: &LowerAgentParams, frees: &[Vec<FreeMove>]) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for (i, f) in frees.iter().enumerate() {
        let r = judge(lp, f);
        if !r.penalised && r.progress.is_finite() && best.is_none_or(|(_, b)| r.progress > b) {
            best = Some((i, r.progress));
        }
    }
    best
}

/// One undulation sampled as moves (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampledGait {
    /// The gait.
    pub undulation: Undulation,
    /// Every move, free (progress: displacement of the centre of mass along the goal
    /// direction from the start).
    pub moves: Vec<FreeMove>,
    /// The first move counted in the speed: the first that starts at or after the transient.
    pub first_counted: usize,
    /// The step time, s.
    pub step_time: f64,
}

impl SampledGait {
    /// Speed over the counted moves, m/s (NaN if the execution diverged or no move counts).
    pub fn speed(&self) -> f64 {
        let n = self.moves.len();
        if n <= self.first_counted || self.moves.iter().any(|m| !m.progress.is_finite()) {
            return f64::NAN;
        }
        let p0 = if self.first_counted == 0 {
            0.0
        } else {
            self.moves[self.first_counted - 1].progress
        };
        (self.moves[n - 1].progress - p0) / ((n - self.first_counted) as f64 * self.step_time)
    }

    /// Whether every move is realised under `lp`.
    pub fn feasible(&self, lp: &LowerAgentParams) -> bool {
        !self.moves.is_empty() && self.moves.iter().all(|m| realised_by(lp, m))
    }

    /// Largest tracking error over every move, rad.
    pub fn max_tracking(&self) -> f64 {
        self.moves.iter().map(|m| m.max_tracking).fold(0.0, f64::max)
    }
}

/// The undulation of `gait` sampled every `lp.step_time` and executed as moves under `lp`
/// (module docs), never stopping.
///
/// # Errors
/// [`LowerError`] for invalid parameters.
pub fn sampled_gait(model: &SnakeModel, lp: &LowerAgentParams, gait: &GaitParams) -> Result<SampledGait, LowerError> {
    let nj = model.n_joints();
    let g = &gait.undulation;
    let [lo, hi] = gait.joint_range;
    let target = |t: f64| -> Vec<f64> { (0..nj).map(|i| g.reference(i, t).clamp(lo, hi)).collect() };
    let t_s = lp.step_time;
    // Whole moves within the duration, and the first that starts at or after the transient
    // (the same slack as `LowerAgentParams::n_steps`).
    let n_moves = ((gait.duration / t_s) * (1.0 + 1e-12)).floor() as usize;
    let first_counted = ((gait.transient / t_s) * (1.0 - 1e-12)).ceil().max(0.0) as usize;
    let phi0 = target(0.0);
    let mut s = SnakeState::at_rest(&phi0, 0.0, [0.0, 0.0]);
    let mut reference = RefPoint::at_rest(&phi0);
    let (sn, cs) = math::sin_cos(gait.goal_direction);
    let along = |s: &SnakeState| s.p[0] * cs + s.p[1] * sn;
    let mut moves = Vec::with_capacity(n_moves);
    for m in 1..=n_moves {
        let to = target(m as f64 * t_s);
        let start = match lp.realisation {
            Realisation::Streamed { .. } => reference.clone(),
            Realisation::Rest | Realisation::Converged => RefPoint::at_rest(&model.joint_angles(&s)),
        };
        let r = execute_move_from(model, lp, &mut s, &start, &to, 0.0, None)?;
        if !s.is_finite() {
            moves.push(FreeMove {
                progress: f64::NAN,
                max_tracking: f64::NAN,
                end_error: f64::NAN,
                end_speed: f64::NAN,
            });
            break;
        }
        moves.push(FreeMove {
            progress: along(&s),
            max_tracking: r.max_tracking,
            end_error: r.end_error,
            end_speed: r.end_speed,
        });
        reference = r.end;
    }
    Ok(SampledGait {
        undulation: *g,
        moves,
        first_counted,
        step_time: t_s,
    })
}

/// [`sampled_gait`] for every gait of `grid` (other settings from `base`), in grid order,
/// in parallel.
///
/// # Errors
/// The first [`LowerError`].
pub fn sampled_grid(
    model: &SnakeModel,
    lp: &LowerAgentParams,
    base: &GaitParams,
    grid: &GaitGrid,
) -> Result<Vec<SampledGait>, LowerError> {
    grid.gaits()
        .into_par_iter()
        .map(|undulation| {
            sampled_gait(
                model,
                lp,
                &GaitParams {
                    undulation,
                    ..base.clone()
                },
            )
        })
        .collect()
}

/// The fastest sampled gait realised under `lp` (first in grid order on ties), as (index,
/// speed).
pub fn best_sampled(lp: &LowerAgentParams, gaits: &[SampledGait]) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for (i, g) in gaits.iter().enumerate() {
        let v = g.speed();
        if g.feasible(lp) && v.is_finite() && best.is_none_or(|(_, b)| v > b) {
            best = Some((i, v));
        }
    }
    best
}

/// What one execution law is measured on ([`ceiling_rows`]).
#[derive(Debug, Clone)]
pub struct CeilingInput {
    /// The body (model, levels; its lower agents are replaced by each law's).
    pub body: RuleBody,
    /// The task.
    pub task: Locomotion,
    /// Moves per behaviour.
    pub horizon: usize,
    /// The wave cycles of the action set.
    pub cycles: Vec<super::diagnosis::WaveCycle>,
    /// The undulation's settings but the gait (duration, transient, range, direction).
    pub gait: GaitParams,
    /// The undulation grid.
    pub grid: GaitGrid,
}

/// One row of the ceiling measurements: one rule with its tolerances, under one set of
/// lower-agent timings and torque limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CeilingRow {
    /// `rest`, `converged` or `streamed`.
    pub rule: String,
    /// Step time T_s, s.
    pub step_time: f64,
    /// Ramp time T_r, s (rules (a), (b); NaN under (c), whose segment spans the step).
    pub ramp_time: f64,
    /// Via-point slope σ (rule (c); NaN otherwise).
    pub via_slope: f64,
    /// Torque limit, N·m.
    pub torque_limit: f64,
    /// The rule's angle bound, degrees: the end tolerance under (a), (b), the tracking bound
    /// under (c).
    pub tolerance_deg: f64,
    /// Best fully realised wave cycle's progress over the horizon, m (NaN: none).
    pub best_wave_m: f64,
    /// Its speed, m/s.
    pub best_wave_m_per_s: f64,
    /// Its period K, amplitude (degrees), phase (degrees) and direction.
    pub best_wave: String,
    /// Wave cycles fully realised.
    pub waves_realised: usize,
    /// Best undulation sampled as moves and realised under the rule, m/s (NaN: none).
    pub undulation_rule_m_per_s: f64,
    /// Its α (degrees), δ (degrees), ω (rad/s).
    pub undulation_rule: String,
    /// Best unconstrained undulation (continuous reference, no verdict), m/s.
    pub undulation_free_m_per_s: f64,
}

/// The measurements of [`CeilingRow`] for the execution law `law` (its reference law,
/// timings and torque limit) judged by each of `judges` (the same law with other rules'
/// verdicts or tolerances: they must share its reference law, module docs), with
/// `undulation_free` the unconstrained best speed for its torque limit.
///
/// # Errors
/// A message when the lower agents reject the input.
pub fn ceiling_rows(
    input: &CeilingInput,
    law: &LowerAgentParams,
    judges: &[LowerAgentParams],
    undulation_free: f64,
) -> Result<Vec<CeilingRow>, String> {
    let body = input.body.with_lower(law.clone());
    let seqs: Vec<Vec<Levels>> = input
        .cycles
        .iter()
        .map(|c| super::diagnosis::repeat(&c.shapes, input.horizon))
        .collect();
    let frees = free_rollouts(&body, &input.task, &seqs).map_err(|e| e.to_string())?;
    let gaits = sampled_grid(&body.model, law, &input.gait, &input.grid).map_err(|e| e.to_string())?;
    let duration = input.horizon as f64 * law.step_time;
    let step_deg = input.body.levels.step_deg;
    Ok(judges
        .iter()
        .map(|j| {
            let streamed = match j.realisation {
                Realisation::Streamed {
                    tracking_tolerance,
                    via_slope,
                } => Some((tracking_tolerance, via_slope)),
                _ => None,
            };
            let wave = best_realised(j, &frees);
            let und = best_sampled(j, &gaits);
            CeilingRow {
                rule: j.realisation.label().to_owned(),
                step_time: j.step_time,
                ramp_time: if streamed.is_some() { f64::NAN } else { j.ramp_time },
                via_slope: streamed.map_or(f64::NAN, |s| s.1),
                torque_limit: j.torque_limit,
                // Rounded to 1e-9° so that 3° reads 3, not 3.0000000000000004.
                tolerance_deg: (streamed.map_or(j.angle_tolerance, |s| s.0).to_degrees() * 1e9).round() / 1e9,
                best_wave_m: wave.map_or(f64::NAN, |w| w.1),
                best_wave_m_per_s: wave.map_or(f64::NAN, |w| w.1 / duration),
                best_wave: wave.map_or(String::new(), |(i, _)| {
                    let c = &input.cycles[i];
                    format!(
                        "K {} A {}° δ {:.0}° s {}",
                        c.period,
                        f64::from(c.amplitude) * step_deg,
                        c.phase_deg,
                        c.direction
                    )
                }),
                waves_realised: frees.iter().filter(|f| !judge(j, f).penalised).count(),
                undulation_rule_m_per_s: und.map_or(f64::NAN, |u| u.1),
                undulation_rule: und.map_or(String::new(), |(i, _)| {
                    let u = &gaits[i].undulation;
                    format!(
                        "α {:.0}° δ {:.0}° ω {:.1}",
                        u.amplitude.to_degrees(),
                        u.phase_offset.to_degrees(),
                        u.frequency
                    )
                }),
                undulation_free_m_per_s: undulation_free,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::snake::body::{GoalParams, JointLevels, MoveExecution};
    use crate::snake::diagnosis::{repeat, rollout, wave_cycle};
    use crate::snake::dynamics::SnakeParams;

    fn body(realisation: Realisation) -> RuleBody {
        let lower = LowerAgentParams {
            realisation,
            ..Default::default()
        };
        RuleBody::new(
            SnakeModel::new(&SnakeParams::default()).unwrap(),
            lower,
            JointLevels::default(),
            MoveExecution::Continuous,
        )
    }

    #[test]
    fn a_judged_free_record_is_the_stopped_rollout() {
        // SNC.R1 (and SN.C17): for each rule, a wave executed freely and judged under the rule gives
        // the moves realised, the penalty and the progress of the continuous rollout that
        // stops at its first penalty (to the bit).
        let task = Locomotion::new(&GoalParams::default());
        let lv = JointLevels::default();
        for realisation in [
            Realisation::Rest,
            Realisation::Converged,
            Realisation::Streamed {
                tracking_tolerance: 2f64.to_radians(),
                via_slope: 1.0,
            },
        ] {
            for (k, amp) in [(5, 3), (3, 3), (4, 2)] {
                let seq = repeat(&wave_cycle(&lv, 4, k, amp, std::f64::consts::FRAC_PI_2, 1), 8);
                let mut b = body(realisation);
                let free = free_rollout(&b, &task, &seq).unwrap();
                let judged = judge(&b.lower, &free);
                let direct = rollout(&mut b, &task, &seq);
                assert_eq!(judged, direct, "{realisation:?} K {k} A {amp}");
            }
        }
    }

    #[test]
    fn a_sampled_gait_counts_the_moves_after_the_transient() {
        // SNC.R2: 20 s of 1-s moves after a 5-s transient: 20 moves, the speed over moves
        // 6–20; with a 0.7-s step 28 moves, counted from move 8 (5.6 s).
        let model = SnakeModel::new(&SnakeParams::default()).unwrap();
        let gait = GaitParams::default();
        let lp = LowerAgentParams::default();
        let g = sampled_gait(&model, &lp, &gait).unwrap();
        assert_eq!((g.moves.len(), g.first_counted), (20, 5));
        let v = (g.moves[19].progress - g.moves[4].progress) / 15.0;
        assert_eq!(g.speed(), v);
        let lp = LowerAgentParams {
            step_time: 0.7,
            ramp_time: 0.5,
            ..Default::default()
        };
        let g = sampled_gait(&model, &lp, &gait).unwrap();
        assert_eq!((g.moves.len(), g.first_counted), (28, 8));
    }
}
