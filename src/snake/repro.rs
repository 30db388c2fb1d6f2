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

use super::body::{GoalParams, JointLevels, Locomotion, SnakeBody};
use super::dynamics::{SnakeModel, SnakeParams, SnakeState};
use super::gait::{grid_search, GaitGrid, GaitParams};
use super::lower::{execute_move, LowerAgentParams, MoveOutcome, MoveTrace};
use crate::claims::Claim;
use crate::config::{in_closed, non_negative, RangeError, Validate};
use crate::engine::observers::{Checkpoint, Progress};
use crate::engine::{Behaviour, GenerationRecord, Observer, Qdsega, QdsegaParams, RunState};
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
}

impl Default for SnakeClaims {
    fn default() -> Self {
        Self {
            s1_max_error_deg: 1.0,
            s2_min_progress: 0.1,
            s2_min_sign_changes: 2,
            min_rate: 0.5,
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
    /// Claim thresholds.
    pub claims: SnakeClaims,
}

impl Default for SnakeConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            robot: SnakeParams::default(),
            lower: LowerAgentParams::default(),
            levels: JointLevels::default(),
            goal: GoalParams::default(),
            qdsega: snake_qdsega(),
            seeds: SeedRange { first: 1, count: 8 },
            baseline: GaitGrid::default(),
            baseline_duration: 20.0,
            baseline_transient: 5.0,
            claims: SnakeClaims::default(),
        }
    }
}

/// The snake's upper agent: a small subset (population 20 of 2 401 actions), fewer and
/// shorter-lived episodes than the handstand's (every new move is a 1-s simulation), and
/// step mutations, since neighbouring joint levels are similar shapes.
pub fn snake_qdsega() -> QdsegaParams {
    use crate::engine::{GaParams, InitialPopulation, LearningParams, Mutation};
    QdsegaParams {
        learning: LearningParams {
            episodes: 100,
            max_steps: 20,
            ..LearningParams::default()
        },
        ga: GaParams {
            population: 20,
            generations: 20,
            initial: InitialPopulation::AroundInitial { gene_rate: 0.3 },
            mutation_rate: 0.1,
            mutation: Mutation::Step { max: 2 },
            ..GaParams::default()
        },
    }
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
        non_negative("claims.s1_max_error_deg", self.claims.s1_max_error_deg)?;
        non_negative("claims.s2_min_progress", self.claims.s2_min_progress)?;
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
    /// Distinct moves simulated while learning.
    pub distinct_moves: usize,
}

fn make_body(cfg: &SnakeConfig) -> Result<SnakeBody, ReproError> {
    let model = SnakeModel::new(&cfg.robot).map_err(|e| ReproError::Other(format!("robot: {e}")))?;
    Ok(SnakeBody::new(model, cfg.lower.clone(), cfg.levels.clone()))
}

/// Runs one seed.
pub fn run_seed(
    cfg: &SnakeConfig,
    seed: u64,
    observers: &mut [&mut dyn Observer],
    resume: Option<RunState>,
) -> Result<(SeedResult, SnakeBody), ReproError> {
    let body = make_body(cfg)?;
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
    Ok((
        SeedResult {
            seed,
            records,
            behaviour,
            replay,
            claims,
            distinct_moves,
        },
        q.body,
    ))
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

#[derive(Serialize)]
struct SeedRow {
    seed: u64,
    distinct_moves: usize,
    final_gain: f64,
    progress_m: f64,
    speed_m_per_s: f64,
    s1: bool,
    s2: bool,
    s3: bool,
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
    let t0 = Instant::now();
    let (single, body) = run_seed(&cfg, cfg.seed, &mut [&mut progress, &mut checkpoint], resume)?;
    drop(progress);
    let single_time = t0.elapsed();
    write_csv(&dir.join("generations.csv"), &single.records)?;
    write_ron(&dir.join("behaviour.ron"), &(&single.behaviour, &single.replay))?;
    write_text(&dir.join("fig9.svg"), &fig9(&cfg, &single.replay)?)?;
    write_text(&dir.join("fig10.svg"), &fig10(&cfg, &single.replay)?)?;
    write_text(
        &dir.join("fig_generations.svg"),
        &gain_size_chart("Snake — gain (m per step) and Q-table size", &single.records)?,
    )?;

    let t1 = Instant::now();
    let seeds = cfg.seeds.seeds();
    let results: Vec<SeedResult> = seeds
        .par_iter()
        .map(|&s| run_seed(&cfg, s, &mut [], None).map(|r| r.0))
        .collect::<Result<_, _>>()?;
    let seeds_time = t1.elapsed();
    let rows: Vec<SeedRow> = results
        .iter()
        .map(|r| {
            let pass = |i: usize| r.claims[i].verdict == crate::claims::Verdict::Pass;
            SeedRow {
                seed: r.seed,
                distinct_moves: r.distinct_moves,
                final_gain: r.records.last().map_or(0.0, |x| x.gain),
                progress_m: r.replay.progress,
                speed_m_per_s: r.replay.progress / r.replay.duration.max(f64::MIN_POSITIVE),
                s1: pass(0),
                s2: pass(1),
                s3: pass(2),
            }
        })
        .collect();
    write_csv(&dir.join("seeds.csv"), &rows)?;
    let runs: Vec<&[GenerationRecord]> = results.iter().map(|r| r.records.as_slice()).collect();
    write_text(
        &dir.join("fig_generations_seeds.svg"),
        &gain_size_bands(&format!("Snake across {} seeds", results.len()), &runs)?,
    )?;

    // Baseline: the best lateral undulation under the same lower agents and joint range.
    let t2 = Instant::now();
    let lo = cfg.levels.angle(0);
    let hi = cfg.levels.angle((cfg.levels.levels - 1) as u8);
    let base = GaitParams {
        duration: cfg.baseline_duration,
        transient: cfg.baseline_transient,
        joint_range: [lo, hi],
        goal_direction: cfg.goal.direction_deg.to_radians(),
        ..Default::default()
    };
    let grid = grid_search(&body.model, &cfg.lower, &base, &cfg.baseline)
        .map_err(|e| ReproError::Other(format!("baseline: {e}")))?;
    let baseline_time = t2.elapsed();
    let qdsega_speed = single.replay.progress / single.replay.duration.max(f64::MIN_POSITIVE);
    if let Some(best) = grid.best.map(|i| &grid.points[i]) {
        write_csv(
            &dir.join("baseline.csv"),
            &[BaselineRow {
                amplitude_deg: best.undulation.amplitude.to_degrees(),
                phase_offset_deg: best.undulation.phase_offset.to_degrees(),
                frequency_rad_s: best.undulation.frequency,
                speed_m_per_s: best.speed,
                max_tracking_error_deg: best.max_tracking_error.to_degrees(),
                qdsega_speed_m_per_s: qdsega_speed,
                qdsega_fraction_of_best: qdsega_speed / best.speed,
            }],
        )?;
    }

    let mut claims = single.claims.clone();
    let per_seed: Vec<&[Claim]> = results.iter().map(|r| r.claims.as_slice()).collect();
    claims.extend(rate_claims(&single.claims, &per_seed, cfg.claims.min_rate));
    let claims = write_claims(&dir, claims)?;
    if !opts.quiet {
        eprintln!(
            "snake: figure seed {} in {:.2} s ({} distinct moves simulated); {} seeds in {:.2} s; baseline grid of {} gaits in {:.2} s; total {:.2} s",
            cfg.seed,
            single_time.as_secs_f64(),
            single.distinct_moves,
            seeds.len(),
            seeds_time.as_secs_f64(),
            grid.points.len(),
            baseline_time.as_secs_f64(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(claims)
}

/// Fig. 9: per joint against time, desired states (circles), the lower agent's reference
/// (dotted) and the response (solid), degrees.
pub fn fig9(cfg: &SnakeConfig, r: &Replay) -> Result<String, ReproError> {
    let tr = &r.trace;
    let panels: Vec<Panel> = (0..tr.actual.len())
        .map(|j| {
            // Every 10th sample (10 ms apart) is plenty for the eye and keeps the SVG small.
            let pts = |v: &Vec<f64>| {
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
                        points: pts(&tr.reference[j]),
                        style: Style::Dotted,
                    },
                    Series {
                        name: "response".into(),
                        points: pts(&tr.actual[j]),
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
