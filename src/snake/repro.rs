//! `qdsega reproduce snake`: the paper's §7 (Figs. 9–10) in simulation.
//!
//! Outputs under `<out>/snake/`: `generations.csv` (figure seed), `behaviour.ron` (the
//! acquired desired states and the continuous re-simulation's summary), `fig9.svg` (per
//! joint: desired states as circles, the lower agent's reference dotted, the response
//! solid), `fig10.svg` (body outlines at intervals and the path toward the goal),
//! `fig_generations.svg`, `seeds.csv`, `fig_generations_seeds.svg`, `baseline.csv` (the best
//! lateral undulation under the same lower agents), and `claims.csv`.

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::body::{Execution, GoalParams, JointLevels, Locomotion, SnakeBody};
use super::diagnosis::{self, DiagnosisParams, Rollout, WaveResult};
use super::dynamics::{SnakeModel, SnakeParams, SnakeState};
use super::gait::{grid_search, GaitGrid, GaitParams};
use super::lower::{execute_move, LowerAgentParams, MoveOutcome, MoveTrace};
use crate::claims::Claim;
use crate::config::{in_closed, non_negative, RangeError, Validate};
use crate::engine::observers::{Checkpoint, Progress};
use crate::engine::{Behaviour, GenerationRecord, Levels, Observer, Qdsega, QdsegaParams, RunState};
use crate::plot::{self, Axis, Panel, Series, Style};
use crate::repro::{
    gain_size_bands, gain_size_chart, load_checkpoint, load_config, rate_claims, write_claims, write_csv, write_ron,
    write_text, ReproError, RunOptions, SeedRange,
};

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
#[derive(Debug, Clone, Serialize)]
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

/// One seed's result.
#[derive(Debug, Clone, Serialize)]
pub struct SeedResult {
    /// The seed.
    pub seed: u64,
    /// Per-generation records.
    pub records: Vec<GenerationRecord>,
    /// The final generation's greedy behaviour.
    pub behaviour: Behaviour,
    /// Its continuous re-simulation.
    pub replay: Replay,
    /// Claims S1–S3 on this seed.
    pub claims: Vec<Claim>,
    /// Moves simulated while learning (rest-to-rest: distinct moves).
    pub distinct_moves: usize,
    /// The final generation's actions (distinct phenotypes).
    pub final_actions: Vec<Levels>,
    /// The behaviour executed rest-to-rest (the learner's own model of it).
    pub rest: Rollout,
    /// The best sequence over the final actions (beam search, rest-to-rest).
    pub population_beam: diagnosis::BeamResult,
}

impl SeedResult {
    /// Speed of the continuous re-simulation toward the goal, m/s.
    pub fn speed(&self) -> f64 {
        self.replay.progress / self.replay.duration.max(f64::MIN_POSITIVE)
    }
}

/// The body of `cfg`, executing as `execution`.
pub fn make_body(cfg: &SnakeConfig, execution: Execution) -> Result<SnakeBody, ReproError> {
    let model = SnakeModel::new(&cfg.robot).map_err(|e| ReproError::Other(format!("robot: {e}")))?;
    Ok(SnakeBody::new(model, cfg.lower.clone(), cfg.levels.clone()).with_execution(execution))
}

/// Runs one seed.
pub fn run_seed(
    cfg: &SnakeConfig,
    seed: u64,
    observers: &mut [&mut dyn Observer],
    resume: Option<RunState>,
) -> Result<(SeedResult, SnakeBody), ReproError> {
    let body = make_body(cfg, cfg.execution)?;
    let task = Locomotion::new(&cfg.goal);
    let mut q = match resume {
        Some(st) => Qdsega::resume(body, task, cfg.qdsega.clone(), st),
        None => Qdsega::new(body, task, cfg.qdsega.clone(), seed),
    };
    let last = q
        .run(observers)?
        .ok_or_else(|| ReproError::Other("the run had no generation left to run".into()))?;
    let records = q.state().records.clone();
    let behaviour = last.behaviour;
    let replay = replay(cfg, &q.body, &behaviour.states)?;
    let claims = judge(cfg, &behaviour, &replay);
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
            replay,
            claims,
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
    seeds
        .par_iter()
        .map(|&s| run_seed(cfg, s, &mut [], None).map(|r| r.0))
        .collect()
}

/// The best lateral undulation of `cfg.baseline` under `cfg`'s lower agents and joint range.
pub fn baseline(cfg: &SnakeConfig) -> Result<super::gait::GridResult, ReproError> {
    let model = SnakeModel::new(&cfg.robot).map_err(|e| ReproError::Other(format!("robot: {e}")))?;
    let lo = cfg.levels.angle(0);
    let hi = cfg.levels.angle((cfg.levels.levels - 1) as u8);
    let base = GaitParams {
        duration: cfg.baseline_duration,
        transient: cfg.baseline_transient,
        joint_range: [lo, hi],
        goal_direction: cfg.goal.direction_deg.to_radians(),
        ..Default::default()
    };
    grid_search(&model, &cfg.lower, &base, &cfg.baseline).map_err(|e| ReproError::Other(format!("baseline: {e}")))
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

/// Judges S1–S3.
pub fn judge(cfg: &SnakeConfig, b: &Behaviour, r: &Replay) -> Vec<Claim> {
    let c = &cfg.claims;
    let max_err = r.end_error_deg.iter().copied().fold(0.0, f64::max);
    let moves = r.realised.len();
    let min_changes = r.sign_changes.iter().copied().min().unwrap_or(0);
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
                r.progress, r.duration
            ),
            format!(
                "progress ≥ {} m and every joint changes sign ≥ {} times",
                c.s2_min_progress, c.s2_min_sign_changes
            ),
            r.progress >= c.s2_min_progress && min_changes >= c.s2_min_sign_changes,
        ),
        Claim::new(
            "S3",
            "§7.2",
            "the acquired behaviour consists only of realisable actions",
            format!(
                "{} of {moves} moves realised in the continuous re-simulation{}",
                r.realised.iter().filter(|x| **x).count(),
                if b.penalised.is_some() {
                    "; the greedy rollout ended in a penalty"
                } else {
                    ""
                }
            ),
            "every move realised, no penalty".into(),
            moves > 0 && r.realised.iter().all(|x| *x) && b.penalised.is_none(),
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

/// The rows of `seeds.csv`.
pub fn seed_rows(results: &[SeedResult], best_speed: f64) -> Vec<SeedRow> {
    results
        .iter()
        .map(|r| {
            let pass = |i: usize| r.claims[i].verdict == crate::claims::Verdict::Pass;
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

#[derive(Serialize)]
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
#[derive(Debug, Clone, Serialize)]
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

/// Runs the reproduction; returns its claims.
pub fn reproduce(opts: &RunOptions) -> Result<Vec<Claim>, ReproError> {
    let started = Instant::now();
    let mut cfg: SnakeConfig = load_config(opts, "reproductions/snake/config.ron (built in)", DEFAULT_CONFIG)?;
    if let Some(s) = opts.seed {
        cfg.seed = s;
    }
    if let Some(r) = &opts.seeds {
        cfg.seeds = SeedRange::from_range(r);
    }
    let dir = opts.dir(NAME);

    let checkpoint_path = dir.join("checkpoint.ron");
    let resume = load_checkpoint(&checkpoint_path, opts.resume)?;
    let mut progress = Progress::new("snake", cfg.qdsega.ga.generations, opts.quiet);
    let mut checkpoint = Checkpoint { path: checkpoint_path };
    // The figure run (with progress and checkpoints) and the other seeds of the rates run
    // side by side; the figure seed's run is reused when it is one of them (a run is a
    // function of its seed and config alone, whoever observes it).
    let t0 = Instant::now();
    let seeds = cfg.seeds.seeds();
    let others: Vec<u64> = seeds.iter().copied().filter(|&s| s != cfg.seed).collect();
    let (single, rest) = rayon::join(
        || run_seed(&cfg, cfg.seed, &mut [&mut progress, &mut checkpoint], resume).map(|r| r.0),
        || run_seeds(&cfg, &others),
    );
    drop(progress);
    let single = single?;
    let mut rest = rest?.into_iter();
    write_csv(&dir.join("generations.csv"), &single.records)?;
    write_ron(&dir.join("behaviour.ron"), &(&single.behaviour, &single.replay))?;
    write_text(&dir.join("fig9.svg"), &fig9(&cfg, &single.replay)?)?;
    write_text(&dir.join("fig10.svg"), &fig10(&cfg, &single.replay)?)?;
    write_text(
        &dir.join("fig_generations.svg"),
        &gain_size_chart("Snake — gain (m per step) and Q-table size", &single.records)?,
    )?;
    let results: Vec<SeedResult> = seeds
        .iter()
        .map(|&s| {
            if s == cfg.seed {
                Ok(single.clone())
            } else {
                rest.next()
                    .ok_or_else(|| ReproError::Other("a seed's result is missing".into()))
            }
        })
        .collect::<Result<_, _>>()?;
    let seeds_time = t0.elapsed();

    // Baseline: the best lateral undulation under the same lower agents and joint range.
    let t2 = Instant::now();
    let grid = baseline(&cfg)?;
    let baseline_time = t2.elapsed();
    let best = grid
        .best_point()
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
    write_csv(&dir.join("seeds.csv"), &seed_rows(&results, best.speed))?;
    let runs: Vec<&[GenerationRecord]> = results.iter().map(|r| r.records.as_slice()).collect();
    write_text(
        &dir.join("fig_generations_seeds.svg"),
        &gain_size_bands(&format!("Snake across {} seeds", results.len()), &runs)?,
    )?;

    // Diagnosis: the action set's wave cycles in both executions, each seed's position.
    let t3 = Instant::now();
    let task = Locomotion::new(&cfg.goal);
    let horizon = cfg.qdsega.learning.max_steps;
    let mut rest_body = make_body(&cfg, Execution::RestToRest)?;
    let mut cont_body = make_body(&cfg, Execution::Continuous)?;
    let waves = diagnosis::wave_search(&mut rest_body, &cont_body, &task, &cfg.diagnosis, horizon);
    let (wave_rest, wave_cont) = best_waves(&waves);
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
    let duration = horizon as f64 * cfg.lower.step_time;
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
    let pop_cont = (cfg.diagnosis.population_beam_continuous > 0).then(|| {
        diagnosis::beam_search(
            &mut cont_body,
            &task,
            &single.final_actions,
            cfg.diagnosis.population_beam_continuous,
            horizon,
        )
    });
    let pool_cont = (cfg.diagnosis.pool_beam_continuous > 0).then(|| {
        let pool = diagnosis::shape_pool(&waves.iter().map(|w| w.cycle.clone()).collect::<Vec<_>>());
        diagnosis::beam_search(
            &mut cont_body,
            &task,
            &pool,
            cfg.diagnosis.pool_beam_continuous,
            horizon,
        )
    });
    write_ron(
        &dir.join("diagnosis.ron"),
        &DiagnosisSummary {
            figure_seed: cfg.seed,
            horizon,
            best_undulation_speed: best.speed,
            best_wave_rest: waves_best(&waves, false),
            best_wave_continuous: waves_best(&waves, true),
            figure_population_beam_rest: single.population_beam.clone(),
            figure_population_beam_continuous: pop_cont,
            pool_beam_continuous: pool_cont,
        },
    )?;
    let diagnosis_time = t3.elapsed();

    let mut claims = single.claims.clone();
    let per_seed: Vec<&[Claim]> = results.iter().map(|r| r.claims.as_slice()).collect();
    claims.extend(rate_claims(&single.claims, &per_seed, cfg.claims.min_rate));
    let fractions: Vec<f64> = results.iter().map(|r| r.speed() / best.speed).collect();
    claims.push(judge_s4(&cfg, &fractions, best.speed, Some(wave_cont / duration)));
    let claims = write_claims(&dir, claims)?;
    if !opts.quiet {
        eprintln!(
            "snake: figure seed {} ({} moves simulated) and {} seeds in {:.2} s; baseline grid of {} gaits in {:.2} s; diagnosis in {:.2} s; total {:.2} s",
            cfg.seed,
            single.distinct_moves,
            seeds.len(),
            seeds_time.as_secs_f64(),
            grid.points.len(),
            baseline_time.as_secs_f64(),
            diagnosis_time.as_secs_f64(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(claims)
}

/// `diagnosis.ron`: the figure seed's and the action set's best gaits.
#[derive(Debug, Clone, Serialize)]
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
    let d = (g[0].hypot(g[1])).max(f64::MIN_POSITIVE);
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
