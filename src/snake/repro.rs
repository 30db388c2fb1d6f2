//! `qdsega reproduce snake`: the paper's §7 (Figs. 9–10) in simulation, as one run set
//! ([`crate::runset`]).
//!
//! Runs, in order: the figure seed (checkpointed after every generation; it is also one of
//! the seeds of the rates when the seed range holds it), the other seeds of the rates, the
//! wave cycles of the action set, the beam search over every wave shape (only when
//! `diagnosis.pool_beam_continuous > 0`), then one run per gait of the lateral-undulation
//! baseline grid. Every run is a function of its spec and the config alone.
//!
//! Outputs under `<out>/snake/`: `generations.csv` (figure seed), `behaviour.ron` (the
//! acquired desired states and the continuous re-simulation's summary), `fig9.svg` (per
//! joint: desired states as circles, the lower agent's reference dotted, the response
//! solid), `fig10.svg` (body outlines at intervals and the path toward the goal),
//! `fig_generations.svg`, `runs.csv` (one summary row per QDSEGA run: what S1–S4 and the
//! rates are judged from), `seeds.csv`, `fig_generations_seeds.svg`, `baseline.csv` (the
//! best lateral undulation under the same lower agents), `cycles.csv`, `diagnosis.csv`,
//! `diagnosis.ron`, `claims.csv` and the manifest `run.ron`.

use std::collections::BTreeMap;
use std::path::Path;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::body::{BodyMemo, Execution, GoalParams, JointLevels, Locomotion, SnakeBody};
use super::diagnosis::{self, BeamResult, DiagnosisParams, Rollout, WaveResult};
use super::dynamics::{SnakeModel, SnakeParams, SnakeState};
use super::gait::{argmax_speed, grid_search, simulate_gait, GaitGrid, GaitParams, GaitResult};
use super::lower::{execute_move, LowerAgentParams, MoveOutcome, MoveTrace};
use crate::claims::Claim;
use crate::config::{in_closed, non_negative, RangeError, Validate};
use crate::engine::{Behaviour, GenerationRecord, Levels, Qdsega, QdsegaParams, RunState};
use crate::math;
use crate::plot::{self, Axis, Panel, Series, Style};
use crate::repro::{
    gain_size_bands, gain_size_chart, load_config, rate_claims, read_csv, write_claims, write_csv, write_ron,
    write_text, ReproError, RunOptions, SeedRange,
};
use crate::runset::{self, Plan};

/// The embedded default configuration.
pub const DEFAULT_CONFIG: &str = include_str!("../../reproductions/snake/config.ron");
const NAME: &str = "snake";

/// Claim thresholds, fixed before the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SnakeClaims {
    /// S1: the largest joint error at the end of any move of the re-simulated behaviour,
    /// degrees.
    pub s1_max_error_deg: f64,
    /// S2: the least progress toward the goal over the behaviour, m.
    pub s2_min_progress: f64,
    /// S2: winding: every joint's desired angle changes sign at least this often.
    pub s2_min_sign_changes: usize,
    /// Rates: pass when the 95% interval's lower end is at least this.
    pub min_rate: f64,
    /// S4: the acquired gait's speed (continuous re-simulation) as a fraction of the best
    /// lateral undulation's under the same lower agents and joint range, as a median over
    /// the seeds, at least this.
    pub s4_min_fraction: f64,
}

impl Default for SnakeClaims {
    fn default() -> Self {
        Self {
            s1_max_error_deg: 1.0,
            s2_min_progress: 0.1,
            s2_min_sign_changes: 2,
            min_rate: 0.5,
            s4_min_fraction: 0.5,
        }
    }
}

/// The snake reproduction's configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SnakeConfig {
    /// Figure seed.
    pub seed: u64,
    /// The robot.
    pub robot: SnakeParams,
    /// The lower agents.
    pub lower: LowerAgentParams,
    /// The upper agent's joint levels.
    pub levels: JointLevels,
    /// Where a learning move starts. Default rest-to-rest (memoised).
    pub execution: Execution,
    /// The far goal.
    pub goal: GoalParams,
    /// The upper agent.
    pub qdsega: QdsegaParams,
    /// Seeds for the rates.
    pub seeds: SeedRange,
    /// Baseline gait search (lateral undulation under the same lower agents).
    pub baseline: GaitGrid,
    /// Simulated time of each baseline gait, s.
    pub baseline_duration: f64,
    /// Transient excluded from the baseline speed, s.
    pub baseline_transient: f64,
    /// What limits the gait (`diagnosis.rs`).
    pub diagnosis: DiagnosisParams,
    /// Claim thresholds.
    pub claims: SnakeClaims,
}

impl Default for SnakeConfig {
    fn default() -> Self {
        Self {
            seed: 1000,
            robot: SnakeParams::default(),
            lower: LowerAgentParams::default(),
            levels: JointLevels::default(),
            execution: Execution::RestToRest,
            goal: GoalParams::default(),
            qdsega: snake_qdsega(),
            seeds: SeedRange { first: 1000, count: 20 },
            baseline: GaitGrid::default(),
            baseline_duration: 20.0,
            baseline_transient: 5.0,
            diagnosis: DiagnosisParams::default(),
            claims: SnakeClaims::default(),
        }
    }
}

/// Most gaits the baseline grid may hold (each is a run of its own).
pub const MAX_GAITS: usize = 1_000_000;

/// The snake's upper agent, the study's best arm (`combo-gem`, spec/snake-study.md): a
/// small subset (population 20 of 2 401 actions), 10 generations of 200 episodes of 20
/// steps (40 000 learning steps), ε = 0.4 and uniform mutation.
pub fn snake_qdsega() -> QdsegaParams {
    use crate::engine::{Exploration, GaParams, InitialPopulation, LearningParams, Mutation};
    QdsegaParams {
        learning: LearningParams {
            episodes: 200,
            max_steps: 20,
            exploration: Exploration::EpsilonGreedy { epsilon: 0.4 },
            ..LearningParams::default()
        },
        ga: GaParams {
            population: 20,
            generations: 10,
            initial: InitialPopulation::AroundInitial { gene_rate: 0.3 },
            mutation_rate: 0.1,
            mutation: Mutation::Uniform,
            ..GaParams::default()
        },
    }
}

/// The paper-literal upper agent (before the study): 20 generations of 100 episodes,
/// ε = 0.2 and step mutations of at most two levels (`variants/paper-literal.ron`).
pub fn paper_literal_qdsega() -> QdsegaParams {
    use crate::engine::Mutation;
    let mut q = snake_qdsega();
    q.learning.episodes = 100;
    q.learning.exploration = crate::engine::Exploration::EpsilonGreedy { epsilon: 0.2 };
    q.ga.generations = 20;
    q.ga.mutation = Mutation::Step { max: 2 };
    q
}

impl Validate for SnakeConfig {
    fn validate(&self) -> Result<(), RangeError> {
        self.robot.validate().map_err(|e| e.within("robot"))?;
        self.lower.validate().map_err(|e| e.within("lower"))?;
        self.levels.validate().map_err(|e| e.within("levels"))?;
        self.goal.validate().map_err(|e| e.within("goal"))?;
        self.qdsega.validate().map_err(|e| e.within("qdsega"))?;
        self.seeds.validate().map_err(|e| e.within("seeds"))?;
        self.baseline.validate().map_err(|e| e.within("baseline"))?;
        crate::config::require(
            self.baseline.len() <= MAX_GAITS,
            "baseline",
            self.baseline.len(),
            &format!("at most {MAX_GAITS} gaits (amplitude × phase_offset × frequency points), one run each"),
        )?;
        crate::config::positive("baseline_duration", self.baseline_duration)?;
        crate::config::in_closed_open(
            "baseline_transient",
            self.baseline_transient,
            0.0,
            self.baseline_duration,
        )?;
        self.diagnosis.validate().map_err(|e| e.within("diagnosis"))?;
        non_negative("claims.s1_max_error_deg", self.claims.s1_max_error_deg)?;
        non_negative("claims.s2_min_progress", self.claims.s2_min_progress)?;
        non_negative("claims.s4_min_fraction", self.claims.s4_min_fraction)?;
        in_closed("claims.min_rate", self.claims.min_rate, 0.0, 1.0)
    }
}

/// The continuous re-simulation of an acquired behaviour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Replay {
    /// Desired joint angles of each move, degrees.
    pub desired_deg: Vec<Vec<f64>>,
    /// Whether each move was realised.
    pub realised: Vec<bool>,
    /// Largest |joint error| at the end of each move, degrees.
    pub end_error_deg: Vec<f64>,
    /// Centre of mass at the start of each move and at the end, m.
    pub com: Vec<[f64; 2]>,
    /// Progress toward the goal over the whole behaviour, m.
    pub progress: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Sign changes of each joint's desired angle over the behaviour.
    pub sign_changes: Vec<usize>,
    #[serde(skip)]
    trace: MoveTrace,
}

/// Re-simulates `levels` (the initial state first) continuously, with no reset between
/// moves, recording a trace.
pub fn replay(cfg: &SnakeConfig, body: &SnakeBody, levels: &[Vec<u8>]) -> Result<Replay, ReproError> {
    let model = &body.model;
    let task = Locomotion::new(&cfg.goal);
    let mut s: SnakeState = body.initial_state();
    let start_distance = task.distance(&s);
    let mut trace = MoveTrace::new(50);
    let mut r = Replay {
        desired_deg: Vec::new(),
        realised: Vec::new(),
        end_error_deg: Vec::new(),
        com: vec![s.p],
        progress: 0.0,
        duration: 0.0,
        sign_changes: Vec::new(),
        trace: MoveTrace::new(50),
    };
    let mut t = 0.0;
    for w in levels.windows(2) {
        let from = model.joint_angles(&s);
        let to = body.levels.angles(&w[1]);
        let out = execute_move(model, &cfg.lower, &mut s, &from, &to, t, Some(&mut trace))
            .map_err(|e| ReproError::Other(format!("replay: {e}")))?;
        t += cfg.lower.step_time;
        let phi = model.joint_angles(&s);
        r.end_error_deg.push(
            phi.iter()
                .zip(&to)
                .map(|(a, b)| (a - b).abs().to_degrees())
                .fold(0.0, f64::max),
        );
        r.realised.push(matches!(out, MoveOutcome::Realised { .. }));
        r.desired_deg.push(to.iter().map(|x| x.to_degrees()).collect());
        r.com.push(s.p);
    }
    r.progress = start_distance - task.distance(&s);
    r.duration = t;
    let nj = model.n_joints();
    r.sign_changes = (0..nj)
        .map(|j| {
            let signs: Vec<f64> = r
                .desired_deg
                .iter()
                .map(|d| d[j])
                .filter(|v| *v != 0.0)
                .map(f64::signum)
                .collect();
            signs.windows(2).filter(|w| w[0] != w[1]).count()
        })
        .collect();
    r.trace = trace;
    Ok(r)
}

/// One seed's result: what a QDSEGA run of the run set returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedResult {
    /// The seed.
    pub seed: u64,
    /// Per-generation records.
    pub records: Vec<GenerationRecord>,
    /// The final generation's greedy behaviour.
    pub behaviour: Behaviour,
    /// Its continuous re-simulation (without its trace: [`replay`] recomputes it).
    pub replay: Replay,
    /// Moves simulated while learning (rest-to-rest: distinct moves).
    pub distinct_moves: usize,
    /// The final generation's actions (distinct phenotypes).
    pub final_actions: Vec<Levels>,
    /// The behaviour executed rest-to-rest (the learner's own model of it).
    pub rest: Rollout,
    /// The best sequence over the final actions (beam search, rest-to-rest).
    pub population_beam: BeamResult,
}

impl SeedResult {
    /// Speed of the continuous re-simulation toward the goal, m/s.
    pub fn speed(&self) -> f64 {
        self.replay.progress / self.replay.duration.max(f64::MIN_POSITIVE)
    }

    /// Claims S1–S3 on this seed (judged from its summary row, as `runs.csv` keeps it).
    pub fn claims(&self, c: &SnakeClaims) -> Vec<Claim> {
        judge_row(&RunRow::of(0, "seed", true, self), c)
    }
}

/// The body of `cfg`, executing as `execution`.
pub fn make_body(cfg: &SnakeConfig, execution: Execution) -> Result<SnakeBody, ReproError> {
    let model = SnakeModel::new(&cfg.robot).map_err(|e| ReproError::Other(format!("robot: {e}")))?;
    Ok(SnakeBody::new(model, cfg.lower.clone(), cfg.levels.clone()).with_execution(execution))
}

/// A snake run's resumable state: the upper agent's state and the learner body's memo (so
/// that a resumed run simulates, and counts, exactly the moves of an uninterrupted one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeCheckpoint {
    /// What the run belongs to: a digest of the config and the seed.
    pub tag: String,
    /// The upper agent's state after the last generation saved.
    pub state: RunState,
    /// The learner body's memo.
    pub body: BodyMemo,
}

/// What a checkpoint of `seed` under `cfg` belongs to.
fn checkpoint_tag(cfg: &SnakeConfig, seed: u64) -> String {
    crate::runset::sha256_hex(format!("{}\nseed {seed}", crate::repro::config_text(cfg)).as_bytes())
}

fn read_snake_checkpoint(path: &Path, tag: &str) -> Result<SnakeCheckpoint, ReproError> {
    let text = crate::io::read_text(path)?;
    let cp: SnakeCheckpoint =
        ron::from_str(&text).map_err(|e| ReproError::Other(format!("{}: cannot resume: {e}", path.display())))?;
    if cp.tag != tag {
        return Err(ReproError::Other(format!(
            "{}: the checkpoint belongs to another config or seed; run without --resume to start over",
            path.display()
        )));
    }
    Ok(cp)
}

fn save_snake_checkpoint(path: &Path, tag: &str, state: &RunState, body: &SnakeBody) -> Result<(), ReproError> {
    let cp = SnakeCheckpoint {
        tag: tag.to_owned(),
        state: state.clone(),
        body: body.memo(),
    };
    let text = ron::ser::to_string(&cp).map_err(|e| ReproError::Other(format!("{}: {e}", path.display())))?;
    Ok(crate::io::write_atomic(path, text.as_bytes())?)
}

/// Runs one seed to the end and diagnoses it; also returns the rest-to-rest body (with the
/// learner's memo when the learner ran rest-to-rest).
///
/// With a `checkpoint` path the run saves its state and its body's memo there after every
/// generation but the last (the last generation's actions are part of the result, so a run
/// killed after it repeats it), and continues from the file when it is there; the result
/// equals an uninterrupted run's.
pub fn run_seed(
    cfg: &SnakeConfig,
    seed: u64,
    checkpoint: Option<&Path>,
) -> Result<(SeedResult, SnakeBody), ReproError> {
    let body = make_body(cfg, cfg.execution)?;
    let task = Locomotion::new(&cfg.goal);
    let tag = checkpoint_tag(cfg, seed);
    let saved = match checkpoint {
        Some(p) if p.exists() => Some(read_snake_checkpoint(p, &tag)?),
        _ => None,
    };
    let mut q = match saved {
        Some(c) => Qdsega::resume(body.with_memo(c.body), task, cfg.qdsega.clone(), c.state),
        None => Qdsega::new(body, task, cfg.qdsega.clone(), seed),
    };
    let mut last = None;
    while !q.finished() {
        let outcome = q.generation();
        if let Some(p) = checkpoint.filter(|_| !q.finished()) {
            save_snake_checkpoint(p, &tag, q.state(), &q.body)?;
        }
        last = Some(outcome);
    }
    let last = last.ok_or_else(|| ReproError::Other("the run had no generation left to run".into()))?;
    let records = q.state().records.clone();
    let behaviour = last.behaviour;
    let replay = replay(cfg, &q.body, &behaviour.states)?;
    let distinct_moves = q.body.distinct_moves();
    // Diagnosis on the learner's own (rest-to-rest) model; a rest-to-rest learner's memo
    // is reused, which changes no result.
    let mut rest_body = match cfg.execution {
        Execution::RestToRest => q.body,
        Execution::Continuous => make_body(cfg, Execution::RestToRest)?,
    };
    let task = Locomotion::new(&cfg.goal);
    let rest = diagnosis::rollout(&mut rest_body, &task, &behaviour.states[1..]);
    let final_actions = last.space.actions.clone();
    let population_beam = diagnosis::beam_search(
        &mut rest_body,
        &task,
        &final_actions,
        cfg.diagnosis.population_beam,
        cfg.qdsega.learning.max_steps,
    );
    Ok((
        SeedResult {
            seed,
            records,
            behaviour,
            replay: Replay {
                trace: MoveTrace::default(),
                ..replay
            },
            distinct_moves,
            final_actions,
            rest,
            population_beam,
        },
        rest_body,
    ))
}

/// Runs `seeds` in parallel (results in seed order, each exactly as a serial run).
pub fn run_seeds(cfg: &SnakeConfig, seeds: &[u64]) -> Result<Vec<SeedResult>, ReproError> {
    seeds.par_iter().map(|&s| run_seed(cfg, s, None).map(|r| r.0)).collect()
}

/// The settings of every baseline gait but the undulation: `cfg`'s duration, transient,
/// joint range (the levels' range) and goal direction.
pub fn baseline_params(cfg: &SnakeConfig) -> GaitParams {
    let lo = cfg.levels.angle(0);
    let hi = cfg.levels.angle((cfg.levels.levels - 1) as u8);
    GaitParams {
        duration: cfg.baseline_duration,
        transient: cfg.baseline_transient,
        joint_range: [lo, hi],
        goal_direction: cfg.goal.direction_deg.to_radians(),
        ..Default::default()
    }
}

/// The best lateral undulation of `cfg.baseline` under `cfg`'s lower agents and joint range
/// (the whole grid at once; the run set runs one gait per run, with the same results).
pub fn baseline(cfg: &SnakeConfig) -> Result<super::gait::GridResult, ReproError> {
    let model = SnakeModel::new(&cfg.robot).map_err(|e| ReproError::Other(format!("robot: {e}")))?;
    grid_search(&model, &cfg.lower, &baseline_params(cfg), &cfg.baseline)
        .map_err(|e| ReproError::Other(format!("baseline: {e}")))
}

/// S4 over seeds: the median of the seeds' speeds over `best_speed` (`fractions`, one per
/// seed) against `claims.s4_min_fraction`; `ceiling` (m/s), when given, is quoted.
pub fn judge_s4(cfg: &SnakeConfig, fractions: &[f64], best_speed: f64, ceiling: Option<f64>) -> Claim {
    let median = crate::stats::quantile(fractions, 0.5).unwrap_or(f64::NAN);
    let ceiling = ceiling.map_or(String::new(), |c| {
        format!("; best wave cycle of the action set {:.0}%", 100.0 * c / best_speed)
    });
    Claim::new(
        "S4",
        "Fig. 10 (ours: speed)",
        "the winding motion accomplishes the locomotion task",
        format!(
            "median speed {:.0}% of the best undulation ({best_speed:.3} m/s) over {} seeds{ceiling}",
            100.0 * median,
            fractions.len()
        ),
        format!("median ≥ {:.0}%", 100.0 * cfg.claims.s4_min_fraction),
        median >= cfg.claims.s4_min_fraction,
    )
}

/// The summary of one QDSEGA run that `runs.csv` keeps: everything S1–S4 and the rates are
/// judged from ([`judge_row`], [`SnakePlan::judge`]), so that `qdsega verify` re-judges
/// from the written rows exactly what the run judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Position in the run set.
    pub index: usize,
    /// What the run is for: `figure` or `seed`.
    pub role: String,
    /// The seed.
    pub seed: u64,
    /// Counted in the rates and S4 (a seed of the rates; the figure run when its seed is
    /// one of them).
    pub rated: bool,
    /// Generations run.
    pub generations: usize,
    /// Gain of the last generation.
    pub final_gain: f64,
    /// Moves simulated while learning.
    pub distinct_moves: usize,
    /// Moves of the re-simulated behaviour.
    pub moves: usize,
    /// Of them, realised in the continuous re-simulation.
    pub realised_moves: usize,
    /// Largest |joint error| at the end of a move of the re-simulation, degrees (0 without
    /// moves).
    pub max_end_error_deg: f64,
    /// Progress toward the goal over the re-simulation, m.
    pub progress_m: f64,
    /// Its simulated time, s.
    pub duration_s: f64,
    /// Fewest sign changes of a joint's desired angle.
    pub fewest_sign_changes: usize,
    /// The greedy rollout ended in a penalty.
    pub penalised: bool,
}

impl RunRow {
    /// The row of `r`.
    pub fn of(index: usize, role: &str, rated: bool, r: &SeedResult) -> Self {
        let p = &r.replay;
        Self {
            index,
            role: role.to_owned(),
            seed: r.seed,
            rated,
            generations: r.records.len(),
            final_gain: r.records.last().map_or(0.0, |x| x.gain),
            distinct_moves: r.distinct_moves,
            moves: p.realised.len(),
            realised_moves: p.realised.iter().filter(|x| **x).count(),
            max_end_error_deg: p.end_error_deg.iter().copied().fold(0.0, f64::max),
            progress_m: p.progress,
            duration_s: p.duration,
            fewest_sign_changes: p.sign_changes.iter().copied().min().unwrap_or(0),
            penalised: r.behaviour.penalised.is_some(),
        }
    }

    /// Speed of the continuous re-simulation toward the goal, m/s.
    pub fn speed(&self) -> f64 {
        self.progress_m / self.duration_s.max(f64::MIN_POSITIVE)
    }
}

/// Claims S1–S3 of one run, judged from its row alone.
pub fn judge_row(row: &RunRow, c: &SnakeClaims) -> Vec<Claim> {
    let max_err = row.max_end_error_deg;
    let moves = row.moves;
    let min_changes = row.fewest_sign_changes;
    vec![
        Claim::new(
            "S1",
            "Fig. 9",
            "joint angles converge to the desired values the upper agent acquired",
            format!("largest end-of-move error {max_err:.3}° over {moves} moves"),
            format!("≤ {}° at the end of every move, ≥ 1 move", c.s1_max_error_deg),
            moves > 0 && max_err <= c.s1_max_error_deg,
        ),
        Claim::new(
            "S2",
            "Fig. 10",
            "a winding motion is realised and the robot gets closer to the goal",
            format!(
                "progress {:.3} m in {:.0} s; fewest sign changes of a joint {min_changes}",
                row.progress_m, row.duration_s
            ),
            format!(
                "progress ≥ {} m and every joint changes sign ≥ {} times",
                c.s2_min_progress, c.s2_min_sign_changes
            ),
            row.progress_m >= c.s2_min_progress && min_changes >= c.s2_min_sign_changes,
        ),
        Claim::new(
            "S3",
            "§7.2",
            "the acquired behaviour consists only of realisable actions",
            format!(
                "{} of {moves} moves realised in the continuous re-simulation{}",
                row.realised_moves,
                if row.penalised {
                    "; the greedy rollout ended in a penalty"
                } else {
                    ""
                }
            ),
            "every move realised, no penalty".into(),
            moves > 0 && row.realised_moves == moves && !row.penalised,
        ),
    ]
}

/// One row of `seeds.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct SeedRow {
    /// The seed.
    pub seed: u64,
    /// Moves simulated while learning.
    pub distinct_moves: usize,
    /// Gain of the last generation.
    pub final_gain: f64,
    /// Progress of the continuous re-simulation, m.
    pub progress_m: f64,
    /// Its speed, m/s.
    pub speed_m_per_s: f64,
    /// Speed over the best undulation's.
    pub fraction_of_best_undulation: f64,
    /// Fewest sign changes of a joint's desired angle.
    pub fewest_sign_changes: usize,
    /// S1 on this seed.
    pub s1: bool,
    /// S2 on this seed.
    pub s2: bool,
    /// S3 on this seed.
    pub s3: bool,
}

/// The rows of `seeds.csv`, in the order of `results`.
pub fn seed_rows(c: &SnakeClaims, results: &[&SeedResult], best_speed: f64) -> Vec<SeedRow> {
    results
        .iter()
        .map(|r| {
            let claims = r.claims(c);
            let pass = |i: usize| claims[i].verdict == crate::claims::Verdict::Pass;
            SeedRow {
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

/// The row of `baseline.csv`: the best undulation and the figure run against it.
#[derive(Serialize, Deserialize)]
struct BaselineRow {
    amplitude_deg: f64,
    phase_offset_deg: f64,
    frequency_rad_s: f64,
    speed_m_per_s: f64,
    max_tracking_error_deg: f64,
    qdsega_speed_m_per_s: f64,
    qdsega_fraction_of_best: f64,
}

/// One row of `diagnosis.csv`: where each seed's gait stands (progress over the horizon, m).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DiagnosisRow {
    /// The seed.
    pub seed: u64,
    /// The acquired behaviour executed rest-to-rest (the learner's model).
    pub qdsega_rest_m: f64,
    /// The same behaviour executed continuously (the judged re-simulation).
    pub qdsega_continuous_m: f64,
    /// The best sequence over the final generation's actions (beam, rest-to-rest).
    pub population_beam_rest_m: f64,
    /// Distinct actions of the final generation.
    pub final_actions: usize,
    /// The best wave cycle of the action set, rest-to-rest.
    pub best_wave_rest_m: f64,
    /// The best wave cycle of the action set, continuous.
    pub best_wave_continuous_m: f64,
    /// The best undulation's speed times the behaviour's duration.
    pub best_undulation_m: f64,
}

/// One row of `cycles.csv`.
#[derive(Serialize)]
struct CycleRow {
    period: usize,
    amplitude_deg: f64,
    phase_deg: f64,
    direction: i8,
    rest_progress_m: f64,
    rest_realised: usize,
    continuous_progress_m: Option<f64>,
    continuous_realised: Option<usize>,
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

/// One run of the snake run set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SnakeSpec {
    /// The figure seed (Figs. 9–10), checkpointed after every generation; also a seed of
    /// the rates when the seed range holds it.
    Figure {
        /// The seed.
        seed: u64,
    },
    /// A seed of the rates (any but the figure seed).
    Seed {
        /// The seed.
        seed: u64,
    },
    /// Every wave cycle of the action set, rest-to-rest and (the best) continuously.
    Waves,
    /// The beam search over every wave shape, continuously.
    PoolBeam,
    /// One gait of the baseline grid.
    Baseline {
        /// Index into [`GaitGrid::gaits`].
        point: usize,
    },
}

/// The figure run's record: its seed result and the beam search over its final actions
/// executed continuously.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FigureRecord {
    /// The run.
    pub run: SeedResult,
    /// The beam search over its final actions, continuous (`None` when its width is 0).
    pub population_beam_continuous: Option<BeamResult>,
}

/// What one run of the snake run set returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SnakeRecord {
    /// [`SnakeSpec::Figure`].
    Figure(Box<FigureRecord>),
    /// [`SnakeSpec::Seed`].
    Seed(Box<SeedResult>),
    /// [`SnakeSpec::Waves`], in generation order.
    Waves(Vec<WaveResult>),
    /// [`SnakeSpec::PoolBeam`].
    PoolBeam(BeamResult),
    /// [`SnakeSpec::Baseline`].
    Gait(Box<GaitResult>),
}

/// The snake reproduction as a run set.
pub struct SnakePlan {
    /// The effective config.
    pub cfg: SnakeConfig,
}

/// Seconds one lower-agent move takes on one core (about 3 µs per RK4 step of the 5-link
/// model, growing with the square of the links).
fn move_seconds(cfg: &SnakeConfig) -> f64 {
    let n = cfg.robot.n_links as f64 / 5.0;
    cfg.lower.n_steps() as f64 * 3e-6 * n * n
}

impl SnakePlan {
    /// Moves per behaviour (the horizon of every gait of the diagnosis).
    fn horizon(&self) -> usize {
        self.cfg.qdsega.learning.max_steps
    }

    /// The judged behaviour's simulated time, s.
    fn duration(&self) -> f64 {
        self.horizon() as f64 * self.cfg.lower.step_time
    }

    /// Claims from the summary rows, the best undulation's speed (m/s) and the best wave
    /// cycle's continuous progress (m): the figure run's S1–S3, their rates over the rated
    /// runs, and S4.
    pub fn judge(
        &self,
        rows: &[RunRow],
        best_speed: f64,
        best_wave_continuous_m: f64,
    ) -> Result<Vec<Claim>, ReproError> {
        let c = &self.cfg.claims;
        let figure = match rows.iter().filter(|r| r.role == "figure").collect::<Vec<_>>()[..] {
            [f] if f.seed == self.cfg.seed => f,
            _ => {
                return Err(ReproError::Other(format!(
                    "runs.csv does not hold exactly one figure run of seed {}",
                    self.cfg.seed
                )))
            }
        };
        let rated: Vec<&RunRow> = rows.iter().filter(|r| r.rated).collect();
        let mut seeds: Vec<u64> = rated.iter().map(|r| r.seed).collect();
        seeds.sort_unstable();
        if seeds != self.cfg.seeds.seeds() {
            return Err(ReproError::Other(format!(
                "runs.csv: the rated runs are not the config's {} seeds from {}",
                self.cfg.seeds.count, self.cfg.seeds.first
            )));
        }
        let mut claims = judge_row(figure, c);
        let per_seed: Vec<Vec<Claim>> = rated.iter().map(|r| judge_row(r, c)).collect();
        let refs: Vec<&[Claim]> = per_seed.iter().map(Vec::as_slice).collect();
        claims.extend(rate_claims(&claims.clone(), &refs, c.min_rate));
        let fractions: Vec<f64> = rated.iter().map(|r| r.speed() / best_speed).collect();
        claims.push(judge_s4(
            &self.cfg,
            &fractions,
            best_speed,
            Some(best_wave_continuous_m / self.duration()),
        ));
        Ok(claims)
    }
}

impl Plan for SnakePlan {
    type Spec = SnakeSpec;
    type Record = SnakeRecord;

    fn name(&self) -> &'static str {
        NAME
    }

    fn config_ron(&self) -> String {
        crate::repro::config_text(&self.cfg)
    }

    fn specs(&self) -> Vec<SnakeSpec> {
        let cfg = &self.cfg;
        let mut v = vec![SnakeSpec::Figure { seed: cfg.seed }];
        v.extend(
            cfg.seeds
                .seeds()
                .into_iter()
                .filter(|&s| s != cfg.seed)
                .map(|seed| SnakeSpec::Seed { seed }),
        );
        v.push(SnakeSpec::Waves);
        if cfg.diagnosis.pool_beam_continuous > 0 {
            v.push(SnakeSpec::PoolBeam);
        }
        v.extend((0..cfg.baseline.len()).map(|point| SnakeSpec::Baseline { point }));
        v
    }

    fn cost(&self, spec: &SnakeSpec) -> runset::RunCost {
        let cfg = &self.cfg;
        let per_move = move_seconds(cfg);
        let horizon = self.horizon() as f64;
        let (ga, lp) = (&cfg.qdsega.ga, &cfg.qdsega.learning);
        let p = ga.population as f64;
        // Rest-to-rest, a move is simulated once per (state, action) pair the tables ever
        // hold; continuously, every learning step is one.
        let steps = ga.generations as f64 * lp.episodes as f64 * lp.max_steps as f64;
        let learning = match cfg.execution {
            Execution::RestToRest => steps.min(ga.generations as f64 * p * (p + 1.0) / 2.0),
            Execution::Continuous => steps,
        };
        let beam = |width: usize, pool: f64| width as f64 * pool * horizon;
        // The wave family: periods × amplitudes × phases × 2 directions.
        let d = &cfg.diagnosis;
        let mid = usize::from(cfg.levels.straight());
        let amplitudes = mid.min(cfg.levels.levels.saturating_sub(1 + mid)).max(1);
        let wave_cycles =
            d.max_period.saturating_sub(1) as f64 * amplitudes as f64 * d.phase_steps.saturating_sub(1) as f64 * 2.0;
        let (moves, continuous) = match spec {
            SnakeSpec::Figure { .. } | SnakeSpec::Seed { .. } => {
                let rest_beam = beam(cfg.diagnosis.population_beam, p).min(p * (p + 1.0));
                let figure = matches!(spec, SnakeSpec::Figure { .. });
                let cont_beam = if figure {
                    beam(cfg.diagnosis.population_beam_continuous, p)
                } else {
                    0.0
                };
                (learning + rest_beam + 2.0 * horizon, cont_beam)
            }
            SnakeSpec::Waves => (
                wave_cycles * cfg.diagnosis.max_period as f64,
                cfg.diagnosis.continuous_top as f64 * horizon,
            ),
            SnakeSpec::PoolBeam => {
                // At most every shape of every cycle, at most every action.
                let actions = math::pow(cfg.levels.levels as f64, cfg.robot.n_links.saturating_sub(1) as f64);
                let pool = (wave_cycles * cfg.diagnosis.max_period as f64).min(actions);
                (0.0, beam(cfg.diagnosis.pool_beam_continuous, pool))
            }
            SnakeSpec::Baseline { .. } => {
                let samples = cfg.baseline_duration / cfg.lower.dt.max(f64::MIN_POSITIVE);
                return runset::RunCost {
                    seconds: samples * per_move / cfg.lower.n_steps().max(1) as f64,
                    bytes: 1e6,
                };
            }
        };
        runset::RunCost {
            seconds: (moves + continuous) * per_move,
            // The memo (about 1 kB a move) and the tables, records and beams beside it.
            bytes: 2e7 + 1e3 * moves,
        }
    }

    fn checkpointed(&self, spec: &SnakeSpec) -> bool {
        matches!(spec, SnakeSpec::Figure { .. })
    }

    fn label(&self, spec: &SnakeSpec) -> String {
        match spec {
            SnakeSpec::Figure { seed } => format!("figure seed {seed}"),
            SnakeSpec::Seed { seed } => format!("seed {seed}"),
            SnakeSpec::Waves => "wave cycles of the action set".into(),
            SnakeSpec::PoolBeam => "beam search over every wave shape".into(),
            SnakeSpec::Baseline { point } => match self.cfg.baseline.gait(*point) {
                Some(u) => format!(
                    "baseline gait {point} (α {:.1}°, δ {:.1}°, ω {} rad/s)",
                    u.amplitude.to_degrees(),
                    u.phase_offset.to_degrees(),
                    u.frequency
                ),
                None => format!("baseline gait {point}"),
            },
        }
    }

    fn run(&self, spec: &SnakeSpec, checkpoint: &Path) -> Result<SnakeRecord, ReproError> {
        let cfg = &self.cfg;
        let task = Locomotion::new(&cfg.goal);
        Ok(match spec {
            SnakeSpec::Figure { seed } => {
                let (run, _) = run_seed(cfg, *seed, Some(checkpoint))?;
                let width = cfg.diagnosis.population_beam_continuous;
                let population_beam_continuous = if width > 0 {
                    let mut cont = make_body(cfg, Execution::Continuous)?;
                    Some(diagnosis::beam_search(
                        &mut cont,
                        &task,
                        &run.final_actions,
                        width,
                        self.horizon(),
                    ))
                } else {
                    None
                };
                SnakeRecord::Figure(Box::new(FigureRecord {
                    run,
                    population_beam_continuous,
                }))
            }
            SnakeSpec::Seed { seed } => SnakeRecord::Seed(Box::new(run_seed(cfg, *seed, None)?.0)),
            SnakeSpec::Waves => {
                let mut rest = make_body(cfg, Execution::RestToRest)?;
                let cont = make_body(cfg, Execution::Continuous)?;
                SnakeRecord::Waves(diagnosis::wave_search(
                    &mut rest,
                    &cont,
                    &task,
                    &cfg.diagnosis,
                    self.horizon(),
                ))
            }
            SnakeSpec::PoolBeam => {
                let mut cont = make_body(cfg, Execution::Continuous)?;
                let cycles = diagnosis::wave_cycles(&cont.levels, cont.model.n_joints(), &cfg.diagnosis);
                let pool = diagnosis::shape_pool(&cycles);
                SnakeRecord::PoolBeam(diagnosis::beam_search(
                    &mut cont,
                    &task,
                    &pool,
                    cfg.diagnosis.pool_beam_continuous,
                    self.horizon(),
                ))
            }
            SnakeSpec::Baseline { point } => {
                let undulation = cfg
                    .baseline
                    .gait(*point)
                    .ok_or_else(|| ReproError::Other(format!("baseline: no gait {point} in the grid")))?;
                let model = SnakeModel::new(&cfg.robot).map_err(|e| ReproError::Other(format!("robot: {e}")))?;
                let gait = GaitParams {
                    undulation,
                    ..baseline_params(cfg)
                };
                let r = simulate_gait(&model, &cfg.lower, &gait)
                    .map_err(|e| ReproError::Other(format!("baseline: {e}")))?;
                SnakeRecord::Gait(Box::new(r))
            }
        })
    }

    fn outputs(&self) -> Vec<String> {
        [
            "generations.csv",
            "behaviour.ron",
            "fig9.svg",
            "fig10.svg",
            "fig_generations.svg",
            "runs.csv",
            "seeds.csv",
            "fig_generations_seeds.svg",
            "baseline.csv",
            "cycles.csv",
            "diagnosis.csv",
            "diagnosis.ron",
            "claims.csv",
        ]
        .map(String::from)
        .to_vec()
    }

    fn write(&self, specs: &[SnakeSpec], records: &[SnakeRecord], dir: &Path) -> Result<Vec<Claim>, ReproError> {
        let cfg = &self.cfg;
        let mismatch = |i: usize| ReproError::Other(format!("run {i}: its record does not belong to its spec"));
        let n_gaits = cfg.baseline.len();
        let mut figure: Option<&FigureRecord> = None;
        let mut by_seed: BTreeMap<u64, &SeedResult> = BTreeMap::new();
        let mut gaits: Vec<Option<&GaitResult>> = vec![None; n_gaits];
        let (mut waves, mut pool) = (None, None);
        let mut rows = Vec::new();
        let rated: Vec<u64> = cfg.seeds.seeds();
        for (i, (spec, record)) in specs.iter().zip(records).enumerate() {
            match (spec, record) {
                (SnakeSpec::Figure { seed }, SnakeRecord::Figure(f)) => {
                    let is_rated = rated.binary_search(seed).is_ok();
                    rows.push(RunRow::of(i, "figure", is_rated, &f.run));
                    if is_rated {
                        by_seed.insert(*seed, &f.run);
                    }
                    figure = Some(f);
                }
                (SnakeSpec::Seed { seed }, SnakeRecord::Seed(r)) => {
                    rows.push(RunRow::of(i, "seed", true, r));
                    by_seed.insert(*seed, r);
                }
                (SnakeSpec::Waves, SnakeRecord::Waves(w)) => waves = Some(w),
                (SnakeSpec::PoolBeam, SnakeRecord::PoolBeam(b)) => pool = Some(b),
                (SnakeSpec::Baseline { point }, SnakeRecord::Gait(g)) => {
                    *gaits.get_mut(*point).ok_or_else(|| mismatch(i))? = Some(g);
                }
                _ => return Err(mismatch(i)),
            }
        }
        let figure = figure.ok_or_else(|| ReproError::Other("the run set has no figure run".into()))?;
        let waves = waves.ok_or_else(|| ReproError::Other("the run set has no wave-cycle run".into()))?;
        let results: Vec<&SeedResult> = rated
            .iter()
            .map(|s| {
                by_seed
                    .get(s)
                    .copied()
                    .ok_or_else(|| ReproError::Other(format!("seed {s} has no run")))
            })
            .collect::<Result<_, _>>()?;
        let points: Vec<GaitResult> = gaits
            .into_iter()
            .enumerate()
            .map(|(k, g)| {
                g.cloned()
                    .ok_or_else(|| ReproError::Other(format!("baseline gait {k} has no run")))
            })
            .collect::<Result<_, _>>()?;

        // The figure run. Its trace is not kept in the record: re-simulating the behaviour
        // gives it, and must give the recorded re-simulation again.
        let single = &figure.run;
        let body = make_body(cfg, cfg.execution)?;
        let traced = replay(cfg, &body, &single.behaviour.states)?;
        let untraced = Replay {
            trace: MoveTrace::default(),
            ..traced.clone()
        };
        if ron::to_string(&untraced).ok() != ron::to_string(&single.replay).ok() {
            return Err(ReproError::Other(
                "the figure run's behaviour does not re-simulate to its recorded re-simulation".into(),
            ));
        }
        write_csv(&dir.join("generations.csv"), &single.records)?;
        write_ron(&dir.join("behaviour.ron"), &(&single.behaviour, &single.replay))?;
        write_text(&dir.join("fig9.svg"), &fig9(cfg, &traced)?)?;
        write_text(&dir.join("fig10.svg"), &fig10(cfg, &traced)?)?;
        write_text(
            &dir.join("fig_generations.svg"),
            &gain_size_chart("Snake — gain (m per step) and Q-table size", &single.records)?,
        )?;

        // Baseline: the best lateral undulation under the same lower agents and joint range.
        let best = argmax_speed(&points)
            .map(|k| &points[k])
            .ok_or_else(|| ReproError::Other("baseline: no gait of the grid has a finite speed".into()))?;
        write_csv(
            &dir.join("baseline.csv"),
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
        write_csv(&dir.join("runs.csv"), &rows)?;
        write_csv(&dir.join("seeds.csv"), &seed_rows(&cfg.claims, &results, best.speed))?;
        let runs: Vec<&[GenerationRecord]> = results.iter().map(|r| r.records.as_slice()).collect();
        write_text(
            &dir.join("fig_generations_seeds.svg"),
            &gain_size_bands(&format!("Snake across {} seeds", results.len()), &runs)?,
        )?;

        // Diagnosis: the action set's wave cycles in both executions, each seed's position.
        let (wave_rest, wave_cont) = best_waves(waves);
        let cycles: Vec<CycleRow> = waves
            .iter()
            .map(|w| CycleRow {
                period: w.cycle.period,
                amplitude_deg: f64::from(w.cycle.amplitude) * cfg.levels.step_deg,
                phase_deg: w.cycle.phase_deg,
                direction: w.cycle.direction,
                rest_progress_m: w.rest.progress,
                rest_realised: w.rest.realised,
                continuous_progress_m: w.continuous.as_ref().map(|c| c.progress),
                continuous_realised: w.continuous.as_ref().map(|c| c.realised),
            })
            .collect();
        write_csv(&dir.join("cycles.csv"), &cycles)?;
        let duration = self.duration();
        let diag: Vec<DiagnosisRow> = results
            .iter()
            .map(|r| DiagnosisRow {
                seed: r.seed,
                qdsega_rest_m: r.rest.progress,
                qdsega_continuous_m: r.replay.progress,
                population_beam_rest_m: r.population_beam.progress,
                final_actions: r.final_actions.len(),
                best_wave_rest_m: wave_rest,
                best_wave_continuous_m: wave_cont,
                best_undulation_m: best.speed * duration,
            })
            .collect();
        write_csv(&dir.join("diagnosis.csv"), &diag)?;
        write_ron(
            &dir.join("diagnosis.ron"),
            &DiagnosisSummary {
                figure_seed: cfg.seed,
                horizon: self.horizon(),
                best_undulation_speed: best.speed,
                best_wave_rest: waves_best(waves, false),
                best_wave_continuous: waves_best(waves, true),
                figure_population_beam_rest: single.population_beam.clone(),
                figure_population_beam_continuous: figure.population_beam_continuous.clone(),
                pool_beam_continuous: pool.cloned(),
            },
        )?;
        write_claims(dir, self.judge(&rows, best.speed, wave_cont)?)
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        let rows: Vec<RunRow> = read_csv(&dir.join("runs.csv"))?;
        let first = |what: &str| ReproError::Other(format!("{}: no row", dir.join(what).display()));
        let baseline: Vec<BaselineRow> = read_csv(&dir.join("baseline.csv"))?;
        let best = baseline.first().ok_or_else(|| first("baseline.csv"))?;
        let diag: Vec<DiagnosisRow> = read_csv(&dir.join("diagnosis.csv"))?;
        let wave = diag.first().ok_or_else(|| first("diagnosis.csv"))?;
        self.judge(&rows, best.speed_m_per_s, wave.best_wave_continuous_m)
    }
}

/// The configuration `opts` asks for (file or built-in, with the seed overrides).
pub fn config(opts: &RunOptions) -> Result<SnakeConfig, ReproError> {
    let mut cfg: SnakeConfig = load_config(opts, "reproductions/snake/config.ron (built in)", DEFAULT_CONFIG)?;
    if let Some(s) = opts.seed {
        cfg.seed = s;
    }
    if let Some(r) = &opts.seeds {
        cfg.seeds = SeedRange::from_range(r);
    }
    Ok(cfg)
}

/// The plan of a config text (a manifest's or a shard's).
pub fn plan_of(config: &str) -> Result<SnakePlan, ReproError> {
    Ok(SnakePlan {
        cfg: crate::config::parse("the recorded snake config", config)?,
    })
}

/// Runs the reproduction as `opts` says; its claims (none for a shard).
pub fn reproduce(opts: &RunOptions) -> Result<runset::Outcome, ReproError> {
    let plan = SnakePlan { cfg: config(opts)? };
    runset::execute(&plan, &opts.out, &opts.execution())
}

/// `diagnosis.ron`: the figure seed's and the action set's best gaits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiagnosisSummary {
    /// The figure seed.
    pub figure_seed: u64,
    /// Moves per gait.
    pub horizon: usize,
    /// The best undulation's speed, m/s.
    pub best_undulation_speed: f64,
    /// The best wave cycle, rest-to-rest.
    pub best_wave_rest: Option<WaveResult>,
    /// The best wave cycle re-simulated continuously.
    pub best_wave_continuous: Option<WaveResult>,
    /// The best sequence over the figure seed's final actions, rest-to-rest.
    pub figure_population_beam_rest: diagnosis::BeamResult,
    /// The same search executed continuously.
    pub figure_population_beam_continuous: Option<diagnosis::BeamResult>,
    /// The best sequence over every wave shape, executed continuously.
    pub pool_beam_continuous: Option<diagnosis::BeamResult>,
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
/// (dotted) and the response (solid), degrees.
pub fn fig9(cfg: &SnakeConfig, r: &Replay) -> Result<String, ReproError> {
    let tr = &r.trace;
    // One panel per joint, also when the behaviour has no move (a greedy rollout penalised
    // at once): its panels are then empty.
    let n_joints = cfg.robot.n_links.saturating_sub(1);
    let empty = Vec::new();
    let joint = |v: &'_ Vec<Vec<f64>>, j: usize| v.get(j).unwrap_or(&empty).clone();
    let panels: Vec<Panel> = (0..n_joints)
        .map(|j| {
            // Every 10th sample (10 ms apart) is plenty for the eye and keeps the SVG small.
            let pts = |v: Vec<f64>| {
                tr.t.iter()
                    .zip(v)
                    .step_by(10)
                    .map(|(t, x)| [*t, x.to_degrees()])
                    .collect::<Vec<_>>()
            };
            let desired: Vec<[f64; 2]> = r
                .desired_deg
                .iter()
                .enumerate()
                .map(|(k, d)| [(k + 1) as f64 * cfg.lower.step_time, d[j]])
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

/// Fig. 10: body outlines at intervals and the path of the centre of mass.
pub fn fig10(cfg: &SnakeConfig, r: &Replay) -> Result<String, ReproError> {
    let tr = &r.trace;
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
    let g = cfg.goal.position();
    let d = math::hypot(g[0], g[1]).max(f64::MIN_POSITIVE);
    let end = path.last().copied().unwrap_or([0.0, 0.0]);
    let arrow = [end[0] + 0.2 * g[0] / d, end[1] + 0.2 * g[1] / d];
    Ok(plot::plane(
        &format!(
            "Fig. 10 — realised locomotion ({:.2} m toward the goal in {:.0} s)",
            r.progress, r.duration
        ),
        &outlines,
        &path,
        &[
            (format!("toward the goal ({:.0} m)", cfg.goal.distance), arrow),
            ("start".into(), path.first().copied().unwrap_or([0.0, 0.0])),
        ],
        None,
        &[],
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(text: &str) -> SnakePlan {
        SnakePlan {
            cfg: crate::config::parse("t", text).unwrap(),
        }
    }

    #[test]
    fn the_plan_lists_figure_seeds_diagnosis_and_gaits() {
        // SNT.R12: run-set order: the figure seed, the other seeds of the rates (the figure
        // seed is not run twice), the wave cycles, the beam over the wave shapes when it is
        // on, then one run per baseline gait.
        let plan = small(
            "(seed: 6, seeds: (first: 5, count: 3), diagnosis: (pool_beam_continuous: 2),
              baseline: (amplitude: (min: 0.5, max: 0.5, points: 1), phase_offset: (min: 1.0, max: 1.0, points: 1),
                         frequency: (min: 1.0, max: 2.0, points: 2)))",
        );
        assert_eq!(
            plan.specs(),
            vec![
                SnakeSpec::Figure { seed: 6 },
                SnakeSpec::Seed { seed: 5 },
                SnakeSpec::Seed { seed: 7 },
                SnakeSpec::Waves,
                SnakeSpec::PoolBeam,
                SnakeSpec::Baseline { point: 0 },
                SnakeSpec::Baseline { point: 1 },
            ]
        );
        let off = small("(seed: 9, seeds: (first: 5, count: 1))");
        assert_eq!(
            off.specs()[..3],
            [
                SnakeSpec::Figure { seed: 9 },
                SnakeSpec::Seed { seed: 5 },
                SnakeSpec::Waves,
            ]
        );
        assert_eq!(off.specs().len(), 3 + GaitGrid::default().len());
    }

    fn row(index: usize, role: &str, seed: u64, rated: bool, progress_m: f64) -> RunRow {
        RunRow {
            index,
            role: role.into(),
            seed,
            rated,
            generations: 2,
            final_gain: 0.0,
            distinct_moves: 10,
            moves: 20,
            realised_moves: 20,
            max_end_error_deg: 0.5,
            progress_m,
            duration_s: 20.0,
            fewest_sign_changes: 3,
            penalised: false,
        }
    }

    #[test]
    fn claims_are_judged_from_the_rows_of_the_configs_seeds() {
        // SNT.R13: S1–S3 of the figure row, their rates over the rated rows (the figure row
        // counts when its seed is one of them) and S4's median of speed / best speed; rows
        // whose rated seeds are not the config's, or without the figure run, are refused.
        let plan = small("(seed: 6, seeds: (first: 5, count: 2))");
        let rows = [row(0, "figure", 6, true, 2.0), row(1, "seed", 5, true, 0.5)];
        let claims = plan.judge(&rows, 0.1, 1.0).unwrap();
        let ids: Vec<&str> = claims.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["S1", "S2", "S3", "S1-rate", "S2-rate", "S3-rate", "S4"]);
        assert!(claims[3].measured.starts_with("2/2"), "{}", claims[3].measured);
        // Speeds 0.1 and 0.025 m/s against 0.1: median 62.5% ≥ 50%.
        assert_eq!(
            claims[6].verdict,
            crate::claims::Verdict::Pass,
            "{}",
            claims[6].measured
        );
        assert!(claims[6].measured.contains("over 2 seeds"), "{}", claims[6].measured);
        let other = [row(0, "figure", 6, true, 2.0), row(1, "seed", 4, true, 0.5)];
        assert!(plan.judge(&other, 0.1, 1.0).is_err());
        let no_figure = [row(1, "seed", 5, true, 0.5), row(2, "seed", 6, true, 0.5)];
        assert!(plan.judge(&no_figure, 0.1, 1.0).is_err());
    }
}
