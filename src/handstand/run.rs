//! One handstand run and its judgement: the record a run returns, the summary row that
//! `runs.csv` keeps of it, and the claims H1–H6 judged from that row alone (so that
//! `qdsega verify` re-judges from the written rows exactly what the run judged).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::arm::{MoveCheck, ReferencePose};
use super::body::ArmBody;
use super::lens::ArmLens;
use super::repro::{setup, ClaimThresholds, HandstandConfig};
use crate::claims::Claim;
use crate::engine::observers::{Tagged, TaggedCheckpoint};
use crate::engine::{Behaviour, GenerationRecord, Observer, Qdsega, RunDiagnosis};
use crate::math;
use crate::repro::ReproError;

/// What one handstand run returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Per-generation records (with the lens's diagnosis).
    pub records: Vec<GenerationRecord>,
    /// The last generation's greedy behaviour.
    pub behaviour: Behaviour,
    /// Every move of the behaviour re-checked from scratch (not from the memo) is realised.
    pub moves_realisable: bool,
}

/// Runs `seed` under `reference` to the end. With a `checkpoint` path the run saves its
/// state there after every generation and continues from it when it is there.
pub fn run_one(
    cfg: &HandstandConfig,
    reference: &ReferencePose,
    seed: u64,
    checkpoint: Option<&Path>,
) -> Result<(RunRecord, ArmBody), ReproError> {
    let (body, task, limit) = setup(cfg, reference);
    let lens = ArmLens::new(body.arm.clone(), limit, cfg.max_step_deg, task.clone());
    // What a checkpoint belongs to: the config, the limit's reference and the seed.
    let tag =
        crate::runset::sha256_hex(format!("{}\n{reference:?}\nseed {seed}", crate::repro::config_text(cfg)).as_bytes());
    let resume = match checkpoint {
        Some(p) if p.exists() => {
            let text = crate::io::read_text(p)?;
            let saved: Tagged =
                ron::from_str(&text).map_err(|e| ReproError::Other(format!("{}: cannot resume: {e}", p.display())))?;
            if saved.tag != tag {
                return Err(ReproError::Other(format!(
                    "{}: the checkpoint belongs to another config or seed; run without --resume to start over",
                    p.display()
                )));
            }
            Some(saved.state)
        }
        _ => None,
    };
    let q = match resume {
        Some(state) => Qdsega::resume(body, task, cfg.qdsega.clone(), state),
        None => Qdsega::new(body, task, cfg.qdsega.clone(), seed),
    };
    let mut q = q.with_lens(Box::new(lens));
    let mut saver = checkpoint.map(|p| TaggedCheckpoint {
        path: p.to_path_buf(),
        tag: tag.clone(),
    });
    let mut observers: Vec<&mut dyn Observer> = Vec::new();
    if let Some(s) = saver.as_mut() {
        observers.push(s);
    }
    q.run(&mut observers)
        .map_err(|e| ReproError::Other(format!("saving the checkpoint: {e}")))?;
    let records = q.state().records.clone();
    let behaviour = match q.final_behaviour() {
        Some(b) => b,
        None => return Err(ReproError::Other("the run has no generation (generations: 0?)".into())),
    };
    let moves_realisable = behaviour.penalised.is_none()
        && behaviour
            .states
            .windows(2)
            .all(|w| q.body.arm.check_move(&w[0], &w[1], q.body.limit, q.body.max_step_deg) == MoveCheck::Realised);
    Ok((
        RunRecord {
            records,
            behaviour,
            moves_realisable,
        },
        q.body,
    ))
}

/// A rough cost of one run of `cfg` on one core ([`crate::runset::Plan::cost`]): the
/// Q-learning steps and the fitness and lens work on an N_s × N_a table per generation,
/// calibrated on the study (1 113 runs of the paper-literal and best configs in about 250 CPU-seconds on this machine), and the
/// memory of the table, the learner's memo and the lens's memo.
pub fn cost(cfg: &HandstandConfig) -> crate::runset::RunCost {
    let ga = &cfg.qdsega.ga;
    let lp = &cfg.qdsega.learning;
    let (g, p) = (ga.generations as f64, ga.population as f64);
    let steps = g * lp.episodes as f64 * lp.max_steps as f64;
    let n = cfg.arm.n_links as f64;
    crate::runset::RunCost {
        seconds: steps * 0.5e-6 * n / 10.0 + g * p * p * 2e-7,
        bytes: 8.0 * (p + 1.0) * p * 3.0 + 80.0 * steps.min(1e9) + 40.0 * g * p * p,
    }
}

/// The first generation (1-based) in which an episode reached the goal.
pub fn first_success(records: &[GenerationRecord]) -> Option<usize> {
    records.iter().find(|r| r.goal_episodes > 0).map(|r| r.generation)
}

/// The summary of one run that `runs.csv` keeps: everything the claims are judged from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Position in the run set.
    pub index: usize,
    /// What the run is for (`figure`, `seed`, `sweep`, or a study arm's name).
    pub role: String,
    /// The seed.
    pub seed: u64,
    /// Torque limit, m g l.
    pub limit: f64,
    /// Generations run.
    pub generations: usize,
    /// Generation 1: gain.
    pub first_gain: f64,
    /// Generation 1: episodes that reached the goal.
    pub first_goal_episodes: u64,
    /// Generation 1: Q-table size.
    pub first_q_size: usize,
    /// First generation with a goal episode.
    pub first_success: Option<usize>,
    /// Largest Q-table before the first success (all generations if none).
    pub peak_before_success: usize,
    /// Largest Q-table.
    pub peak_q_size: usize,
    /// Last Q-table.
    pub final_q_size: usize,
    /// Largest gain.
    pub max_gain: f64,
    /// Mean gain of the generations after the first success.
    pub mean_gain_after: Option<f64>,
    /// The final greedy behaviour reaches the goal.
    pub reached_goal: bool,
    /// It ended in a penalty.
    pub penalised: bool,
    /// Its moves.
    pub moves: usize,
    /// Its moves re-checked from scratch are all realised.
    pub moves_realisable: bool,
    /// First generation whose closed subset was solvable (the lens).
    pub first_solvable: Option<usize>,
    /// Generations whose subset was solvable.
    pub solvable_generations: usize,
    /// Generations whose greedy behaviour reached the goal.
    pub greedy_goal_generations: usize,
    /// Where the run lost the task ([`RunDiagnosis`]).
    pub diagnosis: RunDiagnosis,
    /// Learning steps taken over the run (a move the lower agents try counts as one).
    pub learning_steps: u64,
    /// Move tests the lens asked (not learning steps).
    pub lens_checks: u64,
}

impl RunRow {
    /// The row of `record`.
    pub fn of(index: usize, role: &str, seed: u64, limit: f64, record: &RunRecord) -> Self {
        let r = &record.records;
        let first = r.first();
        let success = first_success(r);
        let upto = success.unwrap_or(r.len());
        let after: Vec<f64> = success.map_or(Vec::new(), |g| {
            r.iter().filter(|x| x.generation > g).map(|x| x.gain).collect()
        });
        let solvable = |x: &GenerationRecord| x.subset.is_some_and(|d| d.subset_solvable);
        let per_gen: Vec<(bool, bool)> = r.iter().map(|x| (solvable(x), x.greedy_goal)).collect();
        let b = &record.behaviour;
        Self {
            index,
            role: role.to_owned(),
            seed,
            limit,
            generations: r.len(),
            first_gain: first.map_or(0.0, |x| x.gain),
            first_goal_episodes: first.map_or(0, |x| x.goal_episodes),
            first_q_size: first.map_or(0, |x| x.q_size),
            first_success: success,
            peak_before_success: r[..upto].iter().map(|x| x.q_size).max().unwrap_or(0),
            peak_q_size: r.iter().map(|x| x.q_size).max().unwrap_or(0),
            final_q_size: r.last().map_or(0, |x| x.q_size),
            max_gain: r.iter().map(|x| x.gain).fold(0.0, f64::max),
            mean_gain_after: (!after.is_empty()).then(|| after.iter().sum::<f64>() / after.len() as f64),
            reached_goal: b.reached_goal,
            penalised: b.penalised.is_some(),
            moves: b.states.len().saturating_sub(1),
            moves_realisable: record.moves_realisable,
            first_solvable: r.iter().find(|x| solvable(x)).map(|x| x.generation),
            solvable_generations: r.iter().filter(|x| solvable(x)).count(),
            greedy_goal_generations: r.iter().filter(|x| x.greedy_goal).count(),
            diagnosis: RunDiagnosis::of(&per_gen),
            learning_steps: r.iter().map(|x| x.steps).sum(),
            lens_checks: r.iter().filter_map(|x| x.subset.map(|d| d.lens_checks)).sum(),
        }
    }

    /// H6's test: the acquired behaviour reaches the goal with realisable moves only.
    pub fn success(&self) -> bool {
        self.reached_goal && !self.penalised && self.moves_realisable
    }
}

/// Claims H1–H6 of one run, judged from its row alone (spec/handstand.md).
pub fn judge_row(row: &RunRow, c: &ClaimThresholds) -> Vec<Claim> {
    let mut out = Vec::new();
    out.push(Claim::new(
        "H1",
        "Fig. 7",
        "first generation: gain 0, the task is not realised",
        format!("gain {:.4}, {} goal episodes", row.first_gain, row.first_goal_episodes),
        "gain = 0 and no goal episode".into(),
        row.first_gain == 0.0 && row.first_goal_episodes == 0,
    ));
    let upto = row.first_success.unwrap_or(row.generations);
    let growth = row.peak_before_success as f64 / row.first_q_size.max(1) as f64;
    out.push(Claim::new(
        "H2",
        "Fig. 7",
        "the Q-table grows while the gain is 0",
        format!(
            "{} → {} (×{growth:.2}) by generation {upto}",
            row.first_q_size, row.peak_before_success
        ),
        format!("growth ≥ ×{}", c.h2_min_growth),
        growth >= c.h2_min_growth,
    ));
    out.push(Claim::new(
        "H3",
        "Fig. 7",
        "the task is realised by the 2nd generation",
        row.first_success.map_or("never".into(), |g| format!("generation {g}")),
        format!("≤ generation {}", c.h3_latest_generation),
        row.first_success.is_some_and(|g| g <= c.h3_latest_generation),
    ));
    let size_ratio = row.final_q_size as f64 / row.peak_q_size.max(1) as f64;
    let mean_after = row.mean_gain_after.unwrap_or(0.0);
    let gain_ratio = if row.max_gain > 0.0 {
        mean_after / row.max_gain
    } else {
        0.0
    };
    out.push(Claim::new(
        "H4",
        "Fig. 7",
        "after the 3rd generation the Q-table shrinks while the gain stays high",
        format!("final/peak size {size_ratio:.2}; mean gain after first success / max gain {gain_ratio:.2}"),
        format!(
            "size ratio ≤ {}, gain ratio ≥ {}",
            c.h4_max_final_size_ratio, c.h4_min_gain_ratio
        ),
        row.first_success.is_some() && size_ratio <= c.h4_max_final_size_ratio && gain_ratio >= c.h4_min_gain_ratio,
    ));
    let (lo, hi) = c.h5_size_range;
    out.push(Claim::new(
        "H5",
        "§6.3",
        "the largest Q-table is about 10 000 entries, against 19^20 in all",
        format!(
            "{} entries ({:.1e} of 19^20)",
            row.peak_q_size,
            row.peak_q_size as f64 / math::pow(19.0, 20.0)
        ),
        format!("in [{lo}, {hi}]"),
        (lo..=hi).contains(&(row.peak_q_size as f64)),
    ));
    out.push(Claim::new(
        "H6",
        "Fig. 6",
        "the acquired behaviour reaches the handstand using only realisable moves",
        format!(
            "{} in {} moves; all moves realisable: {}",
            if row.reached_goal {
                "reaches the goal"
            } else {
                "does not reach the goal"
            },
            row.moves,
            row.moves_realisable && !row.penalised
        ),
        "goal reached, every move within the torque limit".into(),
        row.success(),
    ));
    out
}
