//! The snake (§7) run by run: [`SnakeSeedRun`] (one QDSEGA seed: learning, the continuous
//! re-simulation of the acquired behaviour, and where its gait stands), [`WaveRun`] and
//! [`PoolBeamRun`] (the best the action set allows, whatever a learner does), and
//! [`GaitRun`] (one lateral undulation of the baseline grid), and [`RuleDiagnosisRun`]
//! (round 2: the best wave cycle and the best undulation under one realisation rule).

use std::path::Path;

use serde::{Deserialize, Serialize};

use qdsega::engine::observers::Checkpoint;
use qdsega::engine::{Behaviour, GenerationRecord, Levels, Observer, Qdsega, QdsegaParams};
use qdsega::math;
use qdsega_robots::snake::body::{BodyMemo, Execution, GoalParams, JointLevels, Locomotion, SnakeBody};
use qdsega_robots::snake::ceiling;
use qdsega_robots::snake::diagnosis::{self, BeamResult, DiagnosisParams, Rollout, WaveResult};
use qdsega_robots::snake::dynamics::{SnakeModel, SnakeParams, SnakeState};
use qdsega_robots::snake::gait::{simulate_gait, GaitGrid, GaitParams, GaitResult, Undulation};
use qdsega_robots::snake::lower::{execute_move, LowerAgentParams, MoveOutcome, MoveTrace, Realisation};
use qdsega_robots::snake::rule::RuleBody;
use qdsega_runset::config::config_text;
use qdsega_runset::{sha256_hex, ReproError, Run, RunCost, Shared};

/// What every run of one snake config shares: the robot, its lower agents and levels, how
/// a learning move starts, the goal, the upper agent and the diagnosis's searches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeSetup {
    /// The robot.
    pub robot: SnakeParams,
    /// The lower agents.
    pub lower: LowerAgentParams,
    /// The upper agent's joint levels.
    pub levels: JointLevels,
    /// Where a learning move starts.
    pub execution: Execution,
    /// The far goal.
    pub goal: GoalParams,
    /// The upper agent.
    pub qdsega: QdsegaParams,
    /// What limits the gait (the searches over the action set).
    pub diagnosis: DiagnosisParams,
}

impl SnakeSetup {
    /// The body, executing as `execution`.
    pub fn body(&self, execution: Execution) -> Result<SnakeBody, ReproError> {
        let model = SnakeModel::new(&self.robot).map_err(|e| ReproError::Other(format!("robot: {e}")))?;
        Ok(SnakeBody::new(model, self.lower.clone(), self.levels.clone()).with_execution(execution))
    }

    /// Moves per behaviour (the horizon of every gait of the diagnosis).
    pub fn horizon(&self) -> usize {
        self.qdsega.learning.max_steps
    }

    /// Seconds one lower-agent move takes on one core (about 3 µs per RK4 step of the
    /// 5-link model, growing with the square of the links).
    fn move_seconds(&self) -> f64 {
        let n = self.robot.n_links as f64 / 5.0;
        self.lower.n_steps() as f64 * 3e-6 * n * n
    }

    /// Wave cycles of the action set: periods × amplitudes × phases × 2 directions.
    fn wave_cycles(&self) -> f64 {
        let d = &self.diagnosis;
        let mid = usize::from(self.levels.straight());
        let amplitudes = mid.min(self.levels.levels.saturating_sub(1 + mid)).max(1);
        d.max_period.saturating_sub(1) as f64 * amplitudes as f64 * d.phase_steps.saturating_sub(1) as f64 * 2.0
    }

    /// The cost of simulating `moves` moves, and `continuous` more without the memo.
    fn cost_of(&self, moves: f64, continuous: f64) -> RunCost {
        RunCost {
            seconds: (moves + continuous) * self.move_seconds(),
            // The memo (about 1 kB a move) and the tables, records and beams beside it.
            bytes: 2e7 + 1e3 * moves,
        }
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
pub fn replay(setup: &SnakeSetup, body: &SnakeBody, levels: &[Vec<u8>]) -> Result<Replay, ReproError> {
    let model = &body.model;
    let task = Locomotion::new(&setup.goal);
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
        let out = execute_move(model, &setup.lower, &mut s, &from, &to, t, Some(&mut trace))
            .map_err(|e| ReproError::Other(format!("replay: {e}")))?;
        t += setup.lower.step_time;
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

impl Replay {
    /// The trace of the re-simulation (empty in a stored record: [`replay`] recomputes it).
    pub fn trace(&self) -> &MoveTrace {
        &self.trace
    }

    /// The same without its trace (as a record stores it).
    pub fn without_trace(&self) -> Replay {
        Replay {
            trace: MoveTrace::default(),
            ..self.clone()
        }
    }
}

impl SeedResult {
    /// Speed of the continuous re-simulation toward the goal, m/s.
    pub fn speed(&self) -> f64 {
        self.replay.progress / self.replay.duration.max(f64::MIN_POSITIVE)
    }
}

/// One QDSEGA seed of the snake: learning, the acquired behaviour re-simulated
/// continuously, and where its gait stands (its rest-to-rest rollout, the best sequence
/// over its final actions); with `continuous_beam` > 0 also that search executed
/// continuously (the figure run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeSeedRun {
    /// The config's shared part.
    pub setup: Shared<SnakeSetup>,
    /// The seed.
    pub seed: u64,
    /// Width of the continuous beam over the final actions (0: none).
    pub continuous_beam: usize,
    /// Saves its state and the learner's memo after every generation but the last.
    pub checkpointed: bool,
}

/// What a snake seed returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeSeedRecord {
    /// The run.
    pub run: SeedResult,
    /// The beam search over its final actions, continuous (`None` when its width is 0).
    pub population_beam_continuous: Option<BeamResult>,
}

impl SnakeSeedRun {
    /// Runs the seed to the end and diagnoses it.
    ///
    /// With a `checkpoint` path the run saves its state and its body's memo there after
    /// every generation but the last (the last generation's actions are part of the result,
    /// so a run killed after it repeats it), and continues from the file when it is there;
    /// the result equals an uninterrupted run's.
    pub fn run_seed(&self, checkpoint: Option<&Path>) -> Result<SeedResult, ReproError> {
        let s = &self.setup;
        let body = s.body(s.execution)?;
        let task = Locomotion::new(&s.goal);
        let tag = sha256_hex(config_text(&(s, self.seed)).as_bytes());
        let generations = s.qdsega.ga.generations;
        let mut saver = checkpoint.map(|p| Checkpoint::new(p, &tag, generations, |b: &SnakeBody| b.memo()));
        let saved = match &saver {
            Some(c) => c.load::<BodyMemo>().map_err(|e| ReproError::Other(e.to_string()))?,
            None => None,
        };
        let mut q = match saved {
            Some(c) => Qdsega::resume(body.with_memo(c.body), task, s.qdsega.clone(), c.state),
            None => Qdsega::new(body, task, s.qdsega.clone(), self.seed),
        }
        .map_err(ReproError::domain)?;
        let mut watchers: Vec<&mut dyn Observer<SnakeBody>> = Vec::new();
        if let Some(c) = saver.as_mut() {
            watchers.push(c);
        }
        let last = q
            .run(&mut watchers)
            .map_err(|e| ReproError::Other(format!("saving the checkpoint: {e}")))?
            .ok_or_else(|| ReproError::Other("the run had no generation left to run".into()))?;
        let records = q.state().records.clone();
        let behaviour = last.behaviour;
        let replay = replay(s, &q.body, &behaviour.states)?;
        let distinct_moves = q.body.distinct_moves();
        // Diagnosis on the learner's own (rest-to-rest) model; a rest-to-rest learner's memo
        // is reused, which changes no result.
        let mut rest_body = match s.execution {
            Execution::RestToRest => q.body,
            Execution::Continuous => s.body(Execution::RestToRest)?,
        };
        let task = Locomotion::new(&s.goal);
        let rest = diagnosis::rollout(&mut rest_body, &task, &behaviour.states[1..]);
        let final_actions = last.space.actions.clone();
        let population_beam = diagnosis::beam_search(
            &mut rest_body,
            &task,
            &final_actions,
            s.diagnosis.population_beam,
            s.horizon(),
        );
        Ok(SeedResult {
            seed: self.seed,
            records,
            behaviour,
            replay: replay.without_trace(),
            distinct_moves,
            final_actions,
            rest,
            population_beam,
        })
    }
}

impl Run for SnakeSeedRun {
    type Record = SnakeSeedRecord;

    fn run(&self, checkpoint: Option<&Path>) -> Result<SnakeSeedRecord, ReproError> {
        let run = self.run_seed(checkpoint)?;
        let s = &self.setup;
        let population_beam_continuous = if self.continuous_beam > 0 {
            let mut cont = s.body(Execution::Continuous)?;
            let task = Locomotion::new(&s.goal);
            Some(diagnosis::beam_search(
                &mut cont,
                &task,
                &run.final_actions,
                self.continuous_beam,
                s.horizon(),
            ))
        } else {
            None
        };
        Ok(SnakeSeedRecord {
            run,
            population_beam_continuous,
        })
    }

    fn cost(&self) -> RunCost {
        let s = &self.setup;
        let horizon = s.horizon() as f64;
        let (ga, lp) = (&s.qdsega.ga, &s.qdsega.learning);
        let p = ga.population as f64;
        // Rest-to-rest, a move is simulated once per (state, action) pair the tables ever
        // hold; continuously, every learning step is one.
        let steps = ga.generations as f64 * lp.episodes as f64 * lp.max_steps as f64;
        let learning = match s.execution {
            Execution::RestToRest => steps.min(ga.generations as f64 * p * (p + 1.0) / 2.0),
            Execution::Continuous => steps,
        };
        let beam = |width: usize| width as f64 * p * horizon;
        let rest_beam = beam(s.diagnosis.population_beam).min(p * (p + 1.0));
        s.cost_of(learning + rest_beam + 2.0 * horizon, beam(self.continuous_beam))
    }

    fn label(&self) -> String {
        format!("seed {}", self.seed)
    }

    fn checkpointed(&self) -> bool {
        self.checkpointed
    }
}

/// Every wave cycle of the action set, rest-to-rest and (the best) continuously.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaveRun {
    /// The config's shared part.
    pub setup: Shared<SnakeSetup>,
}

impl Run for WaveRun {
    type Record = Vec<WaveResult>;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<Vec<WaveResult>, ReproError> {
        let s = &self.setup;
        let mut rest = s.body(Execution::RestToRest)?;
        let cont = s.body(Execution::Continuous)?;
        let task = Locomotion::new(&s.goal);
        Ok(diagnosis::wave_search(
            &mut rest,
            &cont,
            &task,
            &s.diagnosis,
            s.horizon(),
        ))
    }

    fn cost(&self) -> RunCost {
        let s = &self.setup;
        s.cost_of(
            s.wave_cycles() * s.diagnosis.max_period as f64,
            s.diagnosis.continuous_top as f64 * s.horizon() as f64,
        )
    }

    fn label(&self) -> String {
        "every wave cycle of the action set".into()
    }
}

/// The beam search over every wave shape, executed continuously.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoolBeamRun {
    /// The config's shared part.
    pub setup: Shared<SnakeSetup>,
}

impl Run for PoolBeamRun {
    type Record = BeamResult;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<BeamResult, ReproError> {
        let s = &self.setup;
        let mut cont = s.body(Execution::Continuous)?;
        let task = Locomotion::new(&s.goal);
        let cycles = diagnosis::wave_cycles(&cont.levels, cont.model.n_joints(), &s.diagnosis);
        let pool = diagnosis::shape_pool(&cycles);
        Ok(diagnosis::beam_search(
            &mut cont,
            &task,
            &pool,
            s.diagnosis.pool_beam_continuous,
            s.horizon(),
        ))
    }

    fn cost(&self) -> RunCost {
        let s = &self.setup;
        // At most every shape of every cycle, at most every action.
        let actions = math::pow(s.levels.levels as f64, s.robot.n_links.saturating_sub(1) as f64);
        let pool = (s.wave_cycles() * s.diagnosis.max_period as f64).min(actions);
        let width = s.diagnosis.pool_beam_continuous as f64;
        s.cost_of(0.0, width * pool * s.horizon() as f64)
    }

    fn label(&self) -> String {
        "every wave shape, continuously".into()
    }
}

/// What every gait of the baseline grid shares: the robot, the lower agents, and the gait's
/// settings but its undulation (duration, transient, joint range, goal direction).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitSetup {
    /// The robot.
    pub robot: SnakeParams,
    /// The lower agents.
    pub lower: LowerAgentParams,
    /// The gait's settings (its undulation is each run's own).
    pub gait: GaitParams,
}

/// One lateral undulation under the lower agents (a gait of the baseline grid).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitRun {
    /// The grid's shared part.
    pub setup: Shared<GaitSetup>,
    /// The undulation.
    pub undulation: Undulation,
}

impl Run for GaitRun {
    type Record = GaitResult;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<GaitResult, ReproError> {
        let s = &self.setup;
        let model = SnakeModel::new(&s.robot).map_err(|e| ReproError::Other(format!("robot: {e}")))?;
        let gait = GaitParams {
            undulation: self.undulation,
            ..s.gait.clone()
        };
        simulate_gait(&model, &s.lower, &gait).map_err(|e| ReproError::Other(format!("baseline: {e}")))
    }

    fn cost(&self) -> RunCost {
        let s = &self.setup;
        let samples = s.gait.duration / s.lower.dt.max(f64::MIN_POSITIVE);
        let n = s.robot.n_links as f64 / 5.0;
        let per_move = s.lower.n_steps() as f64 * 3e-6 * n * n;
        RunCost {
            seconds: samples * per_move / s.lower.n_steps().max(1) as f64,
            bytes: 1e6,
        }
    }

    fn label(&self) -> String {
        let u = &self.undulation;
        format!(
            "α {:.1}°, δ {:.1}°, ω {} rad/s",
            u.amplitude.to_degrees(),
            u.phase_offset.to_degrees(),
            u.frequency
        )
    }
}

/// Round 2's diagnosis under one realisation rule (spec/snake.md §3): every wave cycle of
/// the action set on the rule's memoised reset model, the best of them executed
/// continuously under the rule (`diagnosis::wave_search_over`), and every gait of the
/// baseline grid sampled every step time as moves under the rule
/// (`ceiling::sampled_grid`): the best undulation under the rule, S4-r2's denominator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleDiagnosisRun {
    /// The config's shared part (its lower agents' rule is replaced by `rule`).
    pub setup: Shared<SnakeSetup>,
    /// The baseline grid's shared part.
    pub gait: Shared<GaitSetup>,
    /// The grid of undulations.
    pub grid: GaitGrid,
    /// The rule.
    pub rule: Realisation,
}

/// What [`RuleDiagnosisRun`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleDiagnosis {
    /// The rule.
    pub rule: Realisation,
    /// Every wave cycle, on the reset model and (the best) continuously, under the rule.
    pub waves: Vec<WaveResult>,
    /// The fastest undulation realised under the rule and its speed, m/s (`None`: none).
    pub undulation: Option<(Undulation, f64)>,
    /// Gaits of the grid whose every sampled move is realised under the rule.
    pub undulations_realised: usize,
}

impl RuleDiagnosisRun {
    /// The lower agents under the rule.
    pub fn lower(&self) -> LowerAgentParams {
        LowerAgentParams {
            realisation: self.rule,
            ..self.setup.lower.clone()
        }
    }
}

impl Run for RuleDiagnosisRun {
    type Record = RuleDiagnosis;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<RuleDiagnosis, ReproError> {
        let s = &self.setup;
        let model = SnakeModel::new(&s.robot).map_err(|e| ReproError::Other(format!("robot: {e}")))?;
        let lower = self.lower();
        let mut reset = RuleBody::new(model.clone(), lower.clone(), s.levels.clone(), Execution::RestToRest);
        let cont = reset.with_execution(Execution::Continuous);
        let task = Locomotion::new(&s.goal);
        let cycles = diagnosis::wave_cycles(&s.levels, model.n_joints(), &s.diagnosis);
        let waves = diagnosis::wave_search_over(
            &mut reset,
            &cont,
            &task,
            cycles,
            s.diagnosis.continuous_top,
            s.horizon(),
        );
        let gaits = ceiling::sampled_grid(&model, &lower, &self.gait.gait, &self.grid)
            .map_err(|e| ReproError::Other(format!("undulation under the rule: {e}")))?;
        let undulation = ceiling::best_sampled(&lower, &gaits).map(|(i, v)| (gaits[i].undulation, v));
        let undulations_realised = gaits.iter().filter(|g| g.feasible(&lower)).count();
        Ok(RuleDiagnosis {
            rule: self.rule,
            waves,
            undulation,
            undulations_realised,
        })
    }

    fn cost(&self) -> RunCost {
        let s = &self.setup;
        let moves_per_gait = self.gait.gait.duration / s.lower.step_time.max(f64::MIN_POSITIVE);
        s.cost_of(
            s.wave_cycles() * s.diagnosis.max_period as f64,
            s.diagnosis.continuous_top as f64 * s.horizon() as f64 + self.grid.len() as f64 * moves_per_gait,
        )
    }

    fn label(&self) -> String {
        format!("the diagnosis under rule {}", self.rule.label())
    }
}
