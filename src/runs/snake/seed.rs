//! [`SnakeSeedRun`]: one QDSEGA seed of the snake. It learns; re-simulates the acquired
//! behaviour continuously, with no reset between moves ([`replay`], what S1–S4 judge),
//! keeping the re-simulation's trace when asked ([`ReplayTrace`], what Figs. 9–10 draw);
//! executes the behaviour on the learner's own rest-to-rest model and searches the best
//! sequence over its final actions there (and, when asked, continuously); and executes the
//! behaviour under each other realisation rule it is given, on the rule's reset model and
//! continuously ([`RuleExecution`]).

use std::path::Path;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{body, cost, SnakeRunError};
use qdsega::engine::observers::Checkpoint;
use qdsega::engine::{Behaviour, GenerationRecord, Levels, Observer, Qdsega};
use qdsega_robots::snake::body::{BodyMemo, Locomotion, MoveExecution, SnakeBody};
use qdsega_robots::snake::diagnosis::{self, BeamResult, Rollout};
use qdsega_robots::snake::dynamics::SnakeState;
use qdsega_robots::snake::lower::{execute_move, LowerAgentParams, MoveOutcome, MoveTrace, Realisation};
use qdsega_robots::snake::rule::{rule_replay, RuleBody, RuleReplay};
use qdsega_robots::snake::setup::SnakeSetup;
use qdsega_runset::config::config_text;
use qdsega_runset::{sha256_hex, ReproError, Run, RunCost, Shared};

/// The trace keeps the link centres every this many integration steps.
pub const CENTRE_EVERY: usize = 50;

/// The trace keeps the joints' reference and response every this many integration steps
/// (10 ms at the shipped 1-ms step).
pub const JOINT_EVERY: usize = 10;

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
}

/// The trace of a re-simulation as Figs. 9–10 draw it: the joints' reference and response
/// every [`JOINT_EVERY`] integration steps and the link centres every [`CENTRE_EVERY`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ReplayTrace {
    /// Times of the joint samples, s.
    pub t: Vec<f64>,
    /// The lower agents' reference joint angles at `t`, rad, per joint.
    pub reference: Vec<Vec<f64>>,
    /// The joint angles at `t`, rad, per joint.
    pub actual: Vec<Vec<f64>>,
    /// The link centres, m, tail first, every [`CENTRE_EVERY`] integration steps.
    pub centres: Vec<Vec<[f64; 2]>>,
}

impl ReplayTrace {
    /// The samples of `trace` (recording centres every [`CENTRE_EVERY`]) kept as the type
    /// says.
    pub fn of(trace: &MoveTrace) -> Self {
        let thin = |v: &[f64]| v.iter().step_by(JOINT_EVERY).copied().collect::<Vec<f64>>();
        Self {
            t: thin(&trace.t),
            reference: trace.reference.iter().map(|v| thin(v)).collect(),
            actual: trace.actual.iter().map(|v| thin(v)).collect(),
            centres: trace.centres.clone(),
        }
    }
}

/// Re-simulates `levels` (the initial state first) continuously on `body`'s model under
/// `setup`'s lower agents and goal, with no reset between moves; `trace`, when given,
/// records every sample.
///
/// # Errors
/// [`SnakeRunError::Replay`] when the lower agents refuse a move (a bug for the levels of
/// a valid config).
pub fn replay(
    setup: &SnakeSetup,
    body: &SnakeBody,
    levels: &[Vec<u8>],
    mut trace: Option<&mut MoveTrace>,
) -> Result<Replay, SnakeRunError> {
    let model = &body.model;
    let task = Locomotion::new(&setup.goal);
    let mut s: SnakeState = body.initial_state();
    let start_distance = task.distance(&s);
    let mut r = Replay {
        desired_deg: Vec::new(),
        realised: Vec::new(),
        end_error_deg: Vec::new(),
        com: vec![s.p],
        progress: 0.0,
        duration: 0.0,
        sign_changes: Vec::new(),
    };
    let mut t = 0.0;
    for w in levels.windows(2) {
        let from = model.joint_angles(&s);
        let to = body.levels.angles(&w[1]);
        let out = execute_move(model, &setup.lower, &mut s, &from, &to, t, trace.as_deref_mut())
            .map_err(SnakeRunError::Replay)?;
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
    /// Its continuous re-simulation.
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
}

/// One QDSEGA seed of the snake (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeSeedRun {
    /// The config's shared part.
    pub setup: Shared<SnakeSetup>,
    /// The seed.
    pub seed: u64,
    /// Width of the beam over the final actions on the learner's rest-to-rest model.
    pub rest_beam: usize,
    /// Width of the continuous beam over the final actions (0: none).
    pub continuous_beam: usize,
    /// Keeps the re-simulation's trace in the record (the figure run).
    pub traced: bool,
    /// The realisation rules, other than the setup's own, the behaviour is also executed
    /// under.
    pub other_rules: Vec<Realisation>,
    /// Saves its state and the learner's memo after every generation but the last.
    pub checkpointed: bool,
}

/// The acquired behaviour executed under one other realisation rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleExecution {
    /// The rule.
    pub rule: Realisation,
    /// The behaviour on the rule's memoised reset model (stopping at its first penalty).
    pub rest: Rollout,
    /// The behaviour re-simulated continuously under the rule.
    pub replay: RuleReplay,
}

/// What a snake seed returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeSeedRecord {
    /// The run.
    pub run: SeedResult,
    /// The beam search over its final actions, continuous (`None` when its width is 0).
    pub population_beam_continuous: Option<BeamResult>,
    /// The re-simulation's trace (`None` unless the run is traced).
    pub trace: Option<ReplayTrace>,
    /// The behaviour under each of the run's other rules, in their order.
    pub under_rules: Vec<RuleExecution>,
}

impl SnakeSeedRun {
    /// The seed `seed` of `setup` as a seed of the rates: a beam of width `rest_beam` over
    /// its final actions, nothing more.
    pub fn rated(setup: &Shared<SnakeSetup>, seed: u64, rest_beam: usize) -> Self {
        Self {
            setup: setup.clone(),
            seed,
            rest_beam,
            continuous_beam: 0,
            traced: false,
            other_rules: Vec::new(),
            checkpointed: false,
        }
    }

    /// Runs the seed to the end and diagnoses it; with `trace`, the re-simulation records
    /// its samples there.
    ///
    /// With a `checkpoint` path the run saves its state and its body's memo there after
    /// every generation but the last (the last generation's actions are part of the result,
    /// so a run killed after it repeats it), and continues from the file when it is there;
    /// the result equals an uninterrupted run's.
    pub fn run_seed(&self, checkpoint: Option<&Path>) -> Result<SeedResult, ReproError> {
        self.run_traced(checkpoint, None)
    }

    fn run_traced(&self, checkpoint: Option<&Path>, trace: Option<&mut MoveTrace>) -> Result<SeedResult, ReproError> {
        let s = &self.setup;
        let learner = body(s, s.execution)?;
        let task = Locomotion::new(&s.goal);
        let tag = sha256_hex(config_text(&(s, self.seed)).as_bytes());
        let generations = s.qdsega.ga.generations;
        let mut saver = checkpoint.map(|p| Checkpoint::new(p, &tag, generations, |b: &SnakeBody| b.memo()));
        let saved = match &saver {
            Some(c) => c.load::<BodyMemo>().map_err(SnakeRunError::Checkpoint)?,
            None => None,
        };
        let mut q = match saved {
            Some(c) => Qdsega::resume(learner.with_memo(c.body), task, s.qdsega.clone(), c.state),
            None => Qdsega::new(learner, task, s.qdsega.clone(), self.seed),
        }
        .map_err(SnakeRunError::from)?;
        let mut watchers: Vec<&mut dyn Observer<SnakeBody>> = Vec::new();
        if let Some(c) = saver.as_mut() {
            watchers.push(c);
        }
        let last = q.run(&mut watchers)?.ok_or(SnakeRunError::NoGeneration)?;
        let records = q.state().records.clone();
        let behaviour = last.behaviour;
        let replay = replay(s, &q.body, &behaviour.states, trace)?;
        let distinct_moves = q.body.distinct_moves();
        // Diagnosis on the learner's own (rest-to-rest) model; a rest-to-rest learner's memo
        // is reused, which changes no result.
        let mut rest_body = match s.execution {
            MoveExecution::RestToRest => q.body,
            MoveExecution::Continuous => body(s, MoveExecution::RestToRest)?,
        };
        let task = Locomotion::new(&s.goal);
        let rest = diagnosis::rollout(&mut rest_body, &task, &behaviour.states[1..]);
        let final_actions = last.space.actions.clone();
        let population_beam =
            diagnosis::beam_search(&mut rest_body, &task, &final_actions, self.rest_beam, s.horizon());
        Ok(SeedResult {
            seed: self.seed,
            records,
            behaviour,
            replay,
            distinct_moves,
            final_actions,
            rest,
            population_beam,
        })
    }

    /// The behaviour of `run` under `rule`: on the rule's reset model (a fresh memo) and
    /// continuously.
    fn under_rule(&self, run: &SeedResult, rule: Realisation) -> Result<RuleExecution, SnakeRunError> {
        let s = &self.setup;
        let lower = LowerAgentParams {
            realisation: rule,
            ..s.lower.clone()
        };
        let model = body(s, MoveExecution::RestToRest)?.model;
        let mut reset = RuleBody::new(model, lower, s.levels.clone(), MoveExecution::RestToRest);
        let continuous = reset.with_execution(MoveExecution::Continuous);
        let task = Locomotion::new(&s.goal);
        let rest = diagnosis::rollout(&mut reset, &task, &run.behaviour.states[1..]);
        let replay = rule_replay(&continuous, &task, &run.behaviour.states, None).map_err(SnakeRunError::Replay)?;
        Ok(RuleExecution { rule, rest, replay })
    }
}

impl Run for SnakeSeedRun {
    type Record = SnakeSeedRecord;

    fn run(&self, checkpoint: Option<&Path>) -> Result<SnakeSeedRecord, ReproError> {
        let mut samples = self.traced.then(|| MoveTrace::new(CENTRE_EVERY));
        let run = self.run_traced(checkpoint, samples.as_mut())?;
        let s = &self.setup;
        let population_beam_continuous = if self.continuous_beam > 0 {
            let mut cont = body(s, MoveExecution::Continuous)?;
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
        let under_rules = self
            .other_rules
            .iter()
            .map(|&rule| self.under_rule(&run, rule))
            .collect::<Result<_, _>>()?;
        Ok(SnakeSeedRecord {
            run,
            population_beam_continuous,
            trace: samples.as_ref().map(ReplayTrace::of),
            under_rules,
        })
    }

    fn cost(&self) -> RunCost {
        let s = &self.setup;
        let horizon = s.horizon() as f64;
        let p = s.qdsega.ga.population as f64;
        let (steps, learning) = cost::learning(s);
        let beam = |width: usize| width as f64 * p * horizon;
        let rest_beam = beam(self.rest_beam).min(p * (p + 1.0));
        // Each other rule: the behaviour on a fresh reset model and continuously.
        let rules = self.other_rules.len() as f64 * 2.0 * horizon;
        let moves = cost::of_moves(
            s,
            learning + rest_beam + 2.0 * horizon,
            beam(self.continuous_beam) + rules,
        );
        RunCost {
            seconds: moves.seconds + steps * cost::LEARNING_STEP_SECONDS,
            ..moves
        }
    }

    fn label(&self) -> String {
        format!("seed {}", self.seed)
    }

    fn checkpointed(&self) -> bool {
        self.checkpointed
    }
}

/// Runs the seeds `seeds` of `setup` in parallel as seeds of the rates, with a beam of
/// width `rest_beam` over each one's final actions (results in seed order, each exactly
/// as a serial run).
///
/// # Errors
/// The first seed's error.
pub fn run_seeds(setup: &SnakeSetup, rest_beam: usize, seeds: &[u64]) -> Result<Vec<SeedResult>, ReproError> {
    let shared = Shared::new(setup.clone());
    seeds
        .par_iter()
        .map(|&s| SnakeSeedRun::rated(&shared, s, rest_beam).run_seed(None))
        .collect()
}
