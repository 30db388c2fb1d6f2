//! The handstand's rows, made from the records alone: one [`ArmRunRow`] per QDSEGA run
//! (`runs.csv`, what every claim is judged from), the figure run's generations
//! (`generations.csv`) and behaviour (`behaviour.ron`), and one row per sweep limit
//! (`sweep.csv`). The judge and the writers both read them; neither makes its own.

use serde::Serialize;

use super::plan::HandstandPlan;
use crate::runs::arm::{ArmRecord, ArmRun};
use crate::runs::arm_row::ArmRunRow;
use crate::runs::f7::F7Row;
use qdsega::engine::{Behaviour, GenerationRecord};
use qdsega_robots::handstand::arm::Arm;
use qdsega_runset::stats::Rate;
use qdsega_runset::{Finished, Records, ReproError};

/// Every row of the handstand's run set.
#[derive(Debug)]
pub struct HandstandRows {
    /// The figure run's record (Figs. 6–7).
    pub figure: ArmRecord,
    /// The per-generation records of every seed of the rates, in seed order.
    pub seed_generations: Vec<Vec<GenerationRecord>>,
    /// One row per QDSEGA run, in run-set order: the figure run, the seeds, then every sweep
    /// limit's seeds.
    pub runs: Vec<ArmRunRow>,
    /// One row per sweep limit, in sweep order.
    pub sweep: Vec<SweepRow>,
    /// F7 of every seed of the rates, in seed order (empty without an `f7` section).
    pub f7: Vec<F7Row>,
}

impl HandstandRows {
    /// The rows of `plan`'s records.
    pub fn of(plan: &HandstandPlan, records: &Records) -> Result<Self, ReproError> {
        let figure = records.one(&plan.figure)?;
        let seeds = records.of(&plan.seeds)?;
        let row = |role: &str, r: &Finished<ArmRun>| ArmRunRow::of(r.index, role, r.run.seed, r.run.limit(), &r.record);
        let mut runs = vec![row("figure", &figure)];
        runs.extend(seeds.iter().map(|r| row("seed", r)));
        let witnesses = records.of(&plan.witnesses)?;
        let mut sweep = Vec::new();
        for (k, (runs_k, at)) in plan.sweep.iter().zip(&plan.limits).enumerate() {
            let rows_k: Vec<ArmRunRow> = records.of(runs_k)?.iter().map(|r| row("sweep", r)).collect();
            let witness = witnesses.get(k).map(|w| &w.record);
            let found = witness.and_then(|w| w.witness.as_ref());
            let successes = rows_k.iter().filter(|r| r.success()).count();
            let rate = Rate::wilson(successes, rows_k.len());
            sweep.push(SweepRow {
                reference: at.reference.clone(),
                torque_limit: at.limit,
                straight_swing_possible: at.straight_swing_possible,
                witness_found: found.is_some(),
                witness_moves: witness.and_then(|w| w.moves()),
                witness_peak_torque: found.map(|w| w.peak_torque),
                runs: rows_k.len(),
                successes,
                rate: rate.rate,
                ci_lo: rate.lo,
                ci_hi: rate.hi,
            });
            runs.extend(rows_k);
        }
        let f7 = if plan.cfg.f7.is_some() {
            seeds.iter().map(|r| F7Row::of(r.run.seed, &r.record)).collect()
        } else {
            Vec::new()
        };
        Ok(Self {
            f7,
            figure: figure.record,
            seed_generations: seeds.into_iter().map(|r| r.record.records).collect(),
            runs,
            sweep,
        })
    }

    /// The rows of the seeds of the rates (role `seed`), in order.
    pub fn seed_rows(&self) -> impl Iterator<Item = &ArmRunRow> {
        self.runs.iter().filter(|r| r.role == "seed")
    }
}

/// One row of `generations.csv`: the engine's record with the lens's columns.
#[derive(Debug, Serialize)]
pub struct GenerationRow {
    generation: usize,
    gain: f64,
    greedy_gain: f64,
    greedy_goal: bool,
    greedy_steps: usize,
    q_states: usize,
    q_actions: usize,
    q_size: usize,
    steps: u64,
    penalties: u64,
    goal_episodes: u64,
    best_fitness: f64,
    mean_fitness: f64,
    subset_solvable: Option<bool>,
    subset_fewest_moves: Option<u32>,
    subset_reachable: Option<u32>,
    subset_best_tip: Option<f64>,
    lens_checks: Option<u64>,
}

impl From<&GenerationRecord> for GenerationRow {
    fn from(r: &GenerationRecord) -> Self {
        Self {
            generation: r.generation,
            gain: r.gain,
            greedy_gain: r.greedy_gain,
            greedy_goal: r.greedy_goal,
            greedy_steps: r.greedy_steps,
            q_states: r.q_states,
            q_actions: r.q_actions,
            q_size: r.q_size,
            steps: r.steps,
            penalties: r.penalties,
            goal_episodes: r.goal_episodes,
            best_fitness: r.best_fitness,
            mean_fitness: r.mean_fitness,
            subset_solvable: r.subset.map(|d| d.subset_solvable),
            subset_fewest_moves: r.subset.map(|d| d.subset_fewest_moves),
            subset_reachable: r.subset.map(|d| d.subset_reachable),
            subset_best_tip: r.subset.map(|d| d.subset_best_progress),
            lens_checks: r.subset.map(|d| d.lens_checks),
        }
    }
}

/// One row of `seeds.csv`: a seed's run, its verdicts on H1–H6 and where it lost the task.
#[derive(Debug, Serialize)]
pub struct HandstandSeedRow {
    seed: u64,
    first_success: Option<usize>,
    first_solvable: Option<usize>,
    solvable_generations: usize,
    diagnosis: &'static str,
    peak_q_size: usize,
    final_q_size: usize,
    behaviour_moves: usize,
    h1: bool,
    h2: bool,
    h3: bool,
    h4: bool,
    h5: bool,
    h6: bool,
}

impl HandstandSeedRow {
    /// The row of `r` with its verdicts on H1–H6 (the judge's).
    pub fn of(r: &ArmRunRow, verdicts: [bool; 6]) -> Self {
        let [h1, h2, h3, h4, h5, h6] = verdicts;
        Self {
            seed: r.seed,
            first_success: r.first_success,
            first_solvable: r.first_solvable,
            solvable_generations: r.solvable_generations,
            diagnosis: r.diagnosis.label(),
            peak_q_size: r.peak_q_size,
            final_q_size: r.final_q_size,
            behaviour_moves: r.moves,
            h1,
            h2,
            h3,
            h4,
            h5,
            h6,
        }
    }
}

/// One row of `sweep.csv`: a sweep limit, its witness and its seeds' success rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    /// The reference pose's label.
    pub reference: String,
    /// Its torque limit, m g l.
    pub torque_limit: f64,
    /// The straight swing-up is realised under it.
    pub straight_swing_possible: bool,
    /// The planner found a witness.
    pub witness_found: bool,
    /// The witness's moves.
    pub witness_moves: Option<usize>,
    /// The witness's peak static torque, m g l.
    pub witness_peak_torque: Option<f64>,
    /// Runs at this limit.
    pub runs: usize,
    /// Runs whose acquired behaviour reached the handstand (H6).
    pub successes: usize,
    /// Their share.
    pub rate: f64,
    /// Its 95% Wilson interval's lower end.
    pub ci_lo: f64,
    /// Its upper end.
    pub ci_hi: f64,
}

/// One pose of the acquired behaviour, as written to `behaviour.ron`.
#[derive(Debug, Serialize)]
pub struct BehaviourPose {
    levels: Vec<u8>,
    degrees: Vec<f64>,
    tip: [f64; 2],
    max_torque: f64,
}

/// `behaviour.ron`: the acquired behaviour, pose by pose.
#[derive(Debug, Serialize)]
pub struct BehaviourFile<'a> {
    reached_goal: bool,
    penalised: &'a Option<Vec<u8>>,
    poses: Vec<BehaviourPose>,
}

impl<'a> BehaviourFile<'a> {
    /// The behaviour `b` on `arm`: every pose's angles, tip and largest static torque.
    pub fn of(arm: &Arm, b: &'a Behaviour) -> Self {
        let poses = b
            .states
            .iter()
            .map(|l| {
                let q = arm.angles(l);
                BehaviourPose {
                    levels: l.clone(),
                    degrees: q.iter().map(|x| (x.to_degrees() * 1e6).round() / 1e6).collect(),
                    tip: arm.tip(&q).map(|x| (x * 1e9).round() / 1e9),
                    max_torque: (arm.max_abs_torque(&q) * 1e9).round() / 1e9,
                }
            })
            .collect();
        Self {
            reached_goal: b.reached_goal,
            penalised: &b.penalised,
            poses,
        }
    }
}
