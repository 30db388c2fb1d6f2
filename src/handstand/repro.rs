//! `qdsega reproduce handstand`: the paper's §6 (Figs. 6–7), on one figure seed, on many
//! seeds, and over a sweep of the torque limit.
//!
//! Outputs under `<out>/handstand/`: `generations.csv` (per-generation records of the figure
//! seed), `behaviour.ron` (the acquired pose sequence), `fig6.svg`, `fig7.svg`,
//! `seeds.csv` (every seed's claim verdicts), `fig7_seeds.svg` (median and interquartile
//! band across seeds), `sweep.csv` and `sweep.svg` (success against torque limit),
//! `claims.csv`, and `checkpoint.ron` (the figure run's resumable state).

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::arm::{Arm, ArmParams, MoveCheck, ReferencePose};
use super::body::{ArmBody, Handstand, TaskParams};
use crate::claims::Claim;
use crate::config::{at_least, in_closed, positive, require, RangeError, Validate};
use crate::engine::observers::{Checkpoint, Progress};
use crate::engine::{Behaviour, GenerationRecord, Observer, Qdsega, QdsegaParams, RunState};
use crate::plot::{self, Axis, Band, Frame, Series, Style};
use crate::repro::{
    gain_size_bands, gain_size_chart, load_checkpoint, load_config, rate_claims, write_claims, write_csv, write_ron,
    write_text, ReproError, RunOptions, SeedRange,
};
use crate::stats::Rate;

/// The embedded default configuration.
pub const DEFAULT_CONFIG: &str = include_str!("../../reproductions/handstand/config.ron");
const NAME: &str = "handstand";

/// The torque-limit sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sweep {
    /// Reference poses, weak to strong; each gives one torque limit.
    pub references: Vec<ReferencePose>,
    /// Seeds per reference pose (the first ones of the seed range), ≥ 1.
    pub seeds: usize,
}

impl Default for Sweep {
    fn default() -> Self {
        Self {
            references: [1, 2, 3, 4, 5, 6, 8, 10]
                .into_iter()
                .map(|k| ReferencePose::FirstKHorizontal { k })
                .collect(),
            seeds: 10,
        }
    }
}

/// Claim thresholds, fixed before the run (each with its reason in the config file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClaimThresholds {
    /// H2: the Q-table must grow at least this factor between generation 1 and the first
    /// generation that realises the task.
    pub h2_min_growth: f64,
    /// H3: the task must first be realised no later than this generation.
    pub h3_latest_generation: usize,
    /// H4: the final Q-table at most this fraction of the largest.
    pub h4_max_final_size_ratio: f64,
    /// H4: mean gain after the first success at least this fraction of the largest gain.
    pub h4_min_gain_ratio: f64,
    /// H5: the largest Q-table within [lo, hi] entries.
    pub h5_size_range: (f64, f64),
    /// A claim's rate over seeds passes when its Wilson interval's lower end is at least
    /// this.
    pub min_rate: f64,
}

impl Default for ClaimThresholds {
    fn default() -> Self {
        Self {
            h2_min_growth: 1.2,
            h3_latest_generation: 4,
            h4_max_final_size_ratio: 0.7,
            h4_min_gain_ratio: 0.5,
            h5_size_range: (5_000.0, 15_000.0),
            min_rate: 0.5,
        }
    }
}

/// The whole reproduction's configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HandstandConfig {
    /// Seed of the figure run.
    pub seed: u64,
    /// The arm.
    pub arm: ArmParams,
    /// The pose whose joint-1 torque is every joint's limit (Fig. 5c).
    pub reference: ReferencePose,
    /// Largest angle between checked samples of a move, degrees, in (0, 1].
    pub max_step_deg: f64,
    /// Goal and reward.
    pub task: TaskParams,
    /// The upper agent.
    pub qdsega: QdsegaParams,
    /// Seeds for the rates.
    pub seeds: SeedRange,
    /// Torque-limit sweep.
    pub sweep: Sweep,
    /// Claim thresholds.
    pub claims: ClaimThresholds,
}

impl Default for HandstandConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            arm: ArmParams::default(),
            reference: ReferencePose::FirstKHorizontal { k: 3 },
            max_step_deg: 1.0,
            task: TaskParams::default(),
            qdsega: QdsegaParams::default(),
            seeds: SeedRange::default(),
            sweep: Sweep::default(),
            claims: ClaimThresholds::default(),
        }
    }
}

impl Validate for HandstandConfig {
    fn validate(&self) -> Result<(), RangeError> {
        self.arm.validate().map_err(|e| e.within("arm"))?;
        check_reference("reference", &self.reference, &self.arm)?;
        in_closed("max_step_deg", self.max_step_deg, f64::MIN_POSITIVE, 1.0)?;
        self.task.validate().map_err(|e| e.within("task"))?;
        self.qdsega.validate().map_err(|e| e.within("qdsega"))?;
        at_least("seeds.count", self.seeds.count, 1)?;
        at_least("sweep.seeds", self.sweep.seeds, 1)?;
        for (i, r) in self.sweep.references.iter().enumerate() {
            check_reference(&format!("sweep.references[{i}]"), r, &self.arm)?;
        }
        let c = &self.claims;
        positive("claims.h2_min_growth", c.h2_min_growth)?;
        at_least("claims.h3_latest_generation", c.h3_latest_generation, 1)?;
        in_closed("claims.h4_max_final_size_ratio", c.h4_max_final_size_ratio, 0.0, 1.0)?;
        in_closed("claims.h4_min_gain_ratio", c.h4_min_gain_ratio, 0.0, 1.0)?;
        let (lo, hi) = c.h5_size_range;
        require(
            lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi,
            "claims.h5_size_range",
            c.h5_size_range,
            "finite, 0 <= lo <= hi",
        )?;
        in_closed("claims.min_rate", c.min_rate, 0.0, 1.0)
    }
}

fn check_reference(field: &str, r: &ReferencePose, arm: &ArmParams) -> Result<(), RangeError> {
    match r {
        ReferencePose::FirstKHorizontal { k } => require(
            *k >= 1 && *k <= arm.n_links,
            &format!("{field}.k"),
            k,
            &format!("in 1..={}", arm.n_links),
        ),
        ReferencePose::Angles(a) => require(
            a.len() == arm.n_links && a.iter().all(|x| x.is_finite()),
            field,
            a,
            &format!("{} finite angles (degrees)", arm.n_links),
        ),
    }
}

/// One seed's run: records, acquired behaviour and verdicts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedResult {
    /// The seed.
    pub seed: u64,
    /// Per-generation records.
    pub records: Vec<GenerationRecord>,
    /// The final generation's greedy behaviour.
    pub behaviour: Behaviour,
    /// Claims H1–H6 judged on this seed.
    pub claims: Vec<Claim>,
    /// Distinct moves the lower agents checked.
    pub distinct_moves: usize,
}

/// The arm, its torque limit, the body and the task of a config, for `reference`.
pub fn setup(cfg: &HandstandConfig, reference: &ReferencePose) -> (ArmBody, Handstand, f64) {
    let arm = Arm::new(&cfg.arm);
    let limit = arm.torque_limit(reference);
    let body = ArmBody::new(arm.clone(), limit, cfg.max_step_deg);
    let task = Handstand::new(arm, cfg.task.clone(), cfg.qdsega.learning.gamma);
    (body, task, limit)
}

/// Runs one seed to the end (no observers but those given).
pub fn run_seed(
    cfg: &HandstandConfig,
    reference: &ReferencePose,
    seed: u64,
    observers: &mut [&mut dyn Observer],
    resume: Option<RunState>,
) -> Result<(SeedResult, ArmBody), ReproError> {
    let (body, task, _) = setup(cfg, reference);
    let mut q = match resume {
        Some(state) => Qdsega::resume(body, task, cfg.qdsega.clone(), state),
        None => Qdsega::new(body, task, cfg.qdsega.clone(), seed),
    };
    let last = q.run(observers)?;
    let records = q.state().records.clone();
    let behaviour = match last {
        Some(o) => o.behaviour,
        None => {
            return Err(ReproError::Other(
                "the run had no generation left to run (already finished?)".into(),
            ))
        }
    };
    let claims = judge(cfg, &records, &behaviour, &mut q.body);
    let distinct_moves = q.body.distinct_moves();
    Ok((
        SeedResult {
            seed,
            records,
            behaviour,
            claims,
            distinct_moves,
        },
        q.body,
    ))
}

/// The first generation (1-based) in which an episode reached the goal.
pub fn first_success(records: &[GenerationRecord]) -> Option<usize> {
    records.iter().find(|r| r.goal_episodes > 0).map(|r| r.generation)
}

/// Judges H1–H6 on one seed.
pub fn judge(
    cfg: &HandstandConfig,
    records: &[GenerationRecord],
    behaviour: &Behaviour,
    body: &mut ArmBody,
) -> Vec<Claim> {
    let c = &cfg.claims;
    let mut out = Vec::new();
    let first = &records[0];
    out.push(Claim::new(
        "H1",
        "Fig. 7",
        "first generation: gain 0, the task is not realised",
        format!("gain {:.4}, {} goal episodes", first.gain, first.goal_episodes),
        "gain = 0 and no goal episode".into(),
        first.gain == 0.0 && first.goal_episodes == 0,
    ));
    let success = first_success(records);
    let upto = success.unwrap_or(records.len());
    let peak_early = records[..upto].iter().map(|r| r.q_size).max().unwrap_or(0);
    let growth = peak_early as f64 / first.q_size as f64;
    out.push(Claim::new(
        "H2",
        "Fig. 7",
        "the Q-table grows while the gain is 0",
        format!("{} → {} (×{growth:.2}) by generation {upto}", first.q_size, peak_early),
        format!("growth ≥ ×{}", c.h2_min_growth),
        growth >= c.h2_min_growth,
    ));
    out.push(Claim::new(
        "H3",
        "Fig. 7",
        "the task is realised by the 2nd generation",
        success.map_or("never".into(), |g| format!("generation {g}")),
        format!("≤ generation {}", c.h3_latest_generation),
        success.is_some_and(|g| g <= c.h3_latest_generation),
    ));
    let peak = records.iter().map(|r| r.q_size).max().unwrap_or(0);
    let last = records.last().map_or(0, |r| r.q_size);
    let max_gain = records.iter().map(|r| r.gain).fold(0.0, f64::max);
    let after: Vec<f64> = success.map_or(Vec::new(), |g| {
        records.iter().filter(|r| r.generation > g).map(|r| r.gain).collect()
    });
    let mean_after = if after.is_empty() {
        0.0
    } else {
        after.iter().sum::<f64>() / after.len() as f64
    };
    let size_ratio = last as f64 / peak.max(1) as f64;
    let gain_ratio = if max_gain > 0.0 { mean_after / max_gain } else { 0.0 };
    out.push(Claim::new(
        "H4",
        "Fig. 7",
        "after the 3rd generation the Q-table shrinks while the gain stays high",
        format!("final/peak size {size_ratio:.2}; mean gain after first success / max gain {gain_ratio:.2}"),
        format!(
            "size ratio ≤ {}, gain ratio ≥ {}",
            c.h4_max_final_size_ratio, c.h4_min_gain_ratio
        ),
        success.is_some() && size_ratio <= c.h4_max_final_size_ratio && gain_ratio >= c.h4_min_gain_ratio,
    ));
    let (lo, hi) = c.h5_size_range;
    out.push(Claim::new(
        "H5",
        "§6.3",
        "the largest Q-table is about 10 000 entries, against 19^20 in all",
        format!("{peak} entries ({:.1e} of 19^20)", peak as f64 / 19f64.powi(20)),
        format!("in [{lo}, {hi}]"),
        (lo..=hi).contains(&(peak as f64)),
    ));
    // H6: re-check every move of the behaviour from scratch (not from the memo).
    let moves_ok = behaviour
        .states
        .windows(2)
        .all(|w| body.arm.check_move(&w[0], &w[1], body.limit, body.max_step_deg) == MoveCheck::Realised);
    let ok6 = behaviour.reached_goal && behaviour.penalised.is_none() && moves_ok;
    out.push(Claim::new(
        "H6",
        "Fig. 6",
        "the acquired behaviour reaches the handstand using only realisable moves",
        format!(
            "{} in {} moves; all moves realisable: {}",
            if behaviour.reached_goal {
                "reaches the goal"
            } else {
                "does not reach the goal"
            },
            behaviour.states.len() - 1,
            moves_ok && behaviour.penalised.is_none()
        ),
        "goal reached, every move within the torque limit".into(),
        ok6,
    ));
    out
}

/// Per-seed verdict row of `seeds.csv`.
#[derive(Debug, Serialize)]
struct SeedRow {
    seed: u64,
    first_success: Option<usize>,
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

/// A sweep row of `sweep.csv`.
#[derive(Debug, Serialize)]
struct SweepRow {
    reference: String,
    torque_limit: f64,
    straight_swing_possible: bool,
    runs: usize,
    successes: usize,
    rate: f64,
    ci_lo: f64,
    ci_hi: f64,
}

/// The figure run: the figure seed with progress and a checkpoint after every generation;
/// writes `generations.csv`, `behaviour.ron`, `fig6.svg` and `fig7.svg`.
pub fn figure(cfg: &HandstandConfig, opts: &RunOptions) -> Result<(SeedResult, ArmBody), ReproError> {
    let dir = opts.dir(NAME);
    let checkpoint_path = dir.join("checkpoint.ron");
    let resume = load_checkpoint(&checkpoint_path, opts.resume)?;
    let mut progress = Progress::new("handstand", cfg.qdsega.ga.generations, opts.quiet);
    let mut checkpoint = Checkpoint { path: checkpoint_path };
    let (single, body) = run_seed(
        cfg,
        &cfg.reference,
        cfg.seed,
        &mut [&mut progress, &mut checkpoint],
        resume,
    )?;
    drop(progress);
    write_csv(&dir.join("generations.csv"), &single.records)?;
    write_behaviour(&dir.join("behaviour.ron"), &body.arm, &single.behaviour)?;
    write_text(&dir.join("fig6.svg"), &fig6(&body.arm, &single.behaviour)?)?;
    write_text(&dir.join("fig7.svg"), &fig7(&single.records)?)?;
    Ok((single, body))
}

/// The configuration `opts` asks for (file or built-in, with the seed overrides).
pub fn config(opts: &RunOptions) -> Result<HandstandConfig, ReproError> {
    let mut cfg: HandstandConfig = load_config(opts, "reproductions/handstand/config.ron (built in)", DEFAULT_CONFIG)?;
    if let Some(s) = opts.seed {
        cfg.seed = s;
    }
    if let Some(r) = &opts.seeds {
        cfg.seeds = SeedRange {
            first: r.start,
            count: (r.end - r.start) as usize,
        };
    }
    Ok(cfg)
}

/// Runs the reproduction; returns its claims.
pub fn reproduce(opts: &RunOptions) -> Result<Vec<Claim>, ReproError> {
    let started = Instant::now();
    let cfg = config(opts)?;
    let dir = opts.dir(NAME);
    let reference = cfg.reference.clone();

    // 1. The figure seed, with progress and a checkpoint after every generation.
    let t0 = Instant::now();
    let (single, _body) = figure(&cfg, opts)?;
    let single_time = t0.elapsed();

    // 2. Many seeds, in parallel; each seed's result depends only on its seed.
    let t1 = Instant::now();
    let seeds = cfg.seeds.seeds();
    let results = run_seeds(&cfg, &reference, &seeds)?;
    let seeds_time = t1.elapsed();
    let rows: Vec<SeedRow> = results.iter().map(seed_row).collect();
    write_csv(&dir.join("seeds.csv"), &rows)?;
    write_text(&dir.join("fig7_seeds.svg"), &fig7_seeds(&results)?)?;

    // 3. Torque-limit sweep.
    let t2 = Instant::now();
    let sweep_seeds: Vec<u64> = seeds.iter().copied().take(cfg.sweep.seeds).collect();
    let mut sweep_rows = Vec::new();
    for r in &cfg.sweep.references {
        let (body, _, limit) = setup(&cfg, r);
        let straight = body
            .arm
            .check_move(&body.arm.hanging(), &body.arm.handstand(), limit, cfg.max_step_deg)
            == MoveCheck::Realised;
        let res = run_seeds(&cfg, r, &sweep_seeds)?;
        let successes = res
            .iter()
            .filter(|s| s.behaviour.reached_goal && s.behaviour.penalised.is_none())
            .count();
        let rate = Rate::wilson(successes, res.len());
        sweep_rows.push(SweepRow {
            reference: reference_label(r),
            torque_limit: limit,
            straight_swing_possible: straight,
            runs: res.len(),
            successes,
            rate: rate.rate,
            ci_lo: rate.lo,
            ci_hi: rate.hi,
        });
    }
    let sweep_time = t2.elapsed();
    write_csv(&dir.join("sweep.csv"), &sweep_rows)?;
    write_text(&dir.join("sweep.svg"), &sweep_figure(&sweep_rows)?)?;

    // 4. Claims: the figure seed's, then each claim's rate over seeds.
    let mut claims = single.claims.clone();
    let per_seed: Vec<&[Claim]> = results.iter().map(|r| r.claims.as_slice()).collect();
    claims.extend(rate_claims(&single.claims, &per_seed, cfg.claims.min_rate));
    let claims = write_claims(&dir, claims)?;
    if !opts.quiet {
        eprintln!(
            "handstand: figure seed {} in {:.2} s ({} distinct moves checked); {} seeds in {:.2} s; sweep of {} limits × {} seeds in {:.2} s; total {:.2} s",
            cfg.seed,
            single_time.as_secs_f64(),
            single.distinct_moves,
            seeds.len(),
            seeds_time.as_secs_f64(),
            cfg.sweep.references.len(),
            sweep_seeds.len(),
            sweep_time.as_secs_f64(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(claims)
}

/// Runs `seeds` in parallel (rayon); the result is in seed order and identical to a serial
/// run, since each seed owns its generators and body.
pub fn run_seeds(
    cfg: &HandstandConfig,
    reference: &ReferencePose,
    seeds: &[u64],
) -> Result<Vec<SeedResult>, ReproError> {
    seeds
        .par_iter()
        .map(|&s| run_seed(cfg, reference, s, &mut [], None).map(|(r, _)| r))
        .collect()
}

fn seed_row(r: &SeedResult) -> SeedRow {
    let pass = |i: usize| r.claims[i].verdict == crate::claims::Verdict::Pass;
    SeedRow {
        seed: r.seed,
        first_success: first_success(&r.records),
        peak_q_size: r.records.iter().map(|x| x.q_size).max().unwrap_or(0),
        final_q_size: r.records.last().map_or(0, |x| x.q_size),
        behaviour_moves: r.behaviour.states.len() - 1,
        h1: pass(0),
        h2: pass(1),
        h3: pass(2),
        h4: pass(3),
        h5: pass(4),
        h6: pass(5),
    }
}

fn reference_label(r: &ReferencePose) -> String {
    match r {
        ReferencePose::FirstKHorizontal { k } => format!("first {k} horizontal"),
        ReferencePose::Angles(a) => format!("angles {a:?}"),
    }
}

/// One pose of the acquired behaviour, as written to `behaviour.ron`.
#[derive(Debug, Serialize)]
struct Pose {
    levels: Vec<u8>,
    degrees: Vec<f64>,
    tip: [f64; 2],
    max_torque: f64,
}

fn write_behaviour(path: &Path, arm: &Arm, b: &Behaviour) -> Result<(), ReproError> {
    #[derive(Serialize)]
    struct Out<'a> {
        reached_goal: bool,
        penalised: &'a Option<Vec<u8>>,
        poses: Vec<Pose>,
    }
    let poses = b
        .states
        .iter()
        .map(|l| {
            let q = arm.angles(l);
            Pose {
                levels: l.clone(),
                degrees: q.iter().map(|x| (x.to_degrees() * 1e6).round() / 1e6).collect(),
                tip: arm.tip(&q).map(|x| (x * 1e9).round() / 1e9),
                max_torque: (arm.max_abs_torque(&q) * 1e9).round() / 1e9,
            }
        })
        .collect();
    write_ron(
        path,
        &Out {
            reached_goal: b.reached_goal,
            penalised: &b.penalised,
            poses,
        },
    )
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

/// Fig. 7: gain and Q-table size against generation.
pub fn fig7(records: &[GenerationRecord]) -> Result<String, ReproError> {
    gain_size_chart("Fig. 7 — gain and size of the exploration subset", records)
}

/// Fig. 7 across seeds: medians with interquartile bands.
pub fn fig7_seeds(results: &[SeedResult]) -> Result<String, ReproError> {
    let runs: Vec<&[GenerationRecord]> = results.iter().map(|r| r.records.as_slice()).collect();
    gain_size_bands(&format!("Fig. 7 across {} seeds", results.len()), &runs)
}

fn sweep_figure(rows: &[SweepRow]) -> Result<String, ReproError> {
    let pts: Vec<[f64; 2]> = rows.iter().map(|r| [r.torque_limit, r.rate]).collect();
    let band = Band {
        name: "95% Wilson interval".into(),
        x: rows.iter().map(|r| r.torque_limit).collect(),
        lo: rows.iter().map(|r| r.ci_lo).collect(),
        hi: rows.iter().map(|r| r.ci_hi).collect(),
    };
    Ok(plot::xy_chart(
        "Success rate against the torque limit",
        &Axis {
            label: "torque limit (m g l)".into(),
            range: None,
        },
        &Axis {
            label: "success rate".into(),
            range: Some((0.0, 1.0)),
        },
        &[Series {
            name: "acquired behaviour reaches the handstand".into(),
            points: pts,
            style: Style::LineWithCircles,
        }],
        &[band],
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(generation: usize, gain: f64, q_size: usize) -> GenerationRecord {
        GenerationRecord {
            generation,
            gain,
            greedy_gain: 0.0,
            greedy_goal: false,
            greedy_steps: 0,
            q_states: 0,
            q_actions: 0,
            q_size,
            steps: 100,
            penalties: 0,
            goal_episodes: u64::from(gain > 0.0),
            best_fitness: 0.0,
            mean_fitness: 0.0,
        }
    }

    /// The verdicts of H1–H6 for `records` and a behaviour that stays hanging.
    fn verdicts(cfg: &HandstandConfig, records: &[GenerationRecord]) -> Vec<bool> {
        let (mut body, _, _) = setup(cfg, &cfg.reference);
        let b = Behaviour {
            states: vec![body.arm.hanging()],
            rewards: vec![],
            reached_goal: false,
            penalised: None,
        };
        judge(cfg, records, &b, &mut body)
            .iter()
            .map(|c| c.verdict == crate::claims::Verdict::Pass)
            .collect()
    }

    #[test]
    fn claims_follow_the_paper_shaped_run() {
        // HS.R4: a run shaped like the paper's Fig. 7 — gain 0 and size 4 000 in generation 1,
        // 9 000 and success in generation 2, then the size falls to 5 000 with the gain kept —
        // passes H1–H5; the behaviour decides H6.
        let cfg = HandstandConfig::default();
        let records = vec![
            record(1, 0.0, 4000),
            record(2, 0.2, 9000),
            record(3, 0.25, 7000),
            record(4, 0.25, 5000),
        ];
        let verdicts = verdicts(&cfg, &records);
        assert_eq!(verdicts, [true, true, true, true, true, false], "{verdicts:?}");
    }

    #[test]
    fn claims_fail_when_never_solved() {
        // HS.R5: a run that never reaches the goal fails H3, H4 and H6 and keeps H1.
        let cfg = HandstandConfig::default();
        let records = vec![record(1, 0.0, 4000), record(2, 0.0, 9000), record(3, 0.0, 9000)];
        let verdicts = verdicts(&cfg, &records);
        assert_eq!(verdicts, [true, true, false, false, true, false], "{verdicts:?}");
    }
}
