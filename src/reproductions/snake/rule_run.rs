//! One QDSEGA run of the snake under any realisation rule (`lower::Realisation`), watched
//! by the winding lens (`lens`), its behaviour re-simulated and judged under the same rule.
//!
//! The learner drives a [`RuleBody`] executing as the config's `execution` says (reset
//! model, memoised, or continuous) with the config's Q-table states
//! (`qdsega.learning.state`). After the last generation its greedy behaviour is
//! re-simulated continuously under the rule ([`rule_replay`]) and judged by the claims'
//! own row judge (`judge::judge_row`), executed on the learner's reset model (its own
//! estimate of the behaviour's progress), and, when asked, a beam search over the final
//! generation's actions on that model says what the subset held. Under rule (a) with the
//! reset model this is exactly the reproduction's run (law RULE.B3).

use serde::{Deserialize, Serialize};

use super::config::{SnakeClaims, SnakeConfig};
use super::judge::judge_row;
use super::rows::SnakeRunSummary;
use qdsega::config::RangeError;
use qdsega::engine::{Behaviour, GenerationRecord, Levels, Qdsega};
use qdsega_robots::snake::body::{Locomotion, MoveExecution};
use qdsega_robots::snake::diagnosis::{beam_search, rollout, BeamResult, Rollout};
use qdsega_robots::snake::lens::{WindingDiagnosis, WindingLens};
use qdsega_robots::snake::lower::LowerError;
use qdsega_robots::snake::rule::{rule_replay, RuleBody, RuleLocomotion, RuleReplay};
use qdsega_runset::claims::Claim;

/// What a rule run computes beside learning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RuleRunOptions {
    /// Run the winding lens on every generation.
    pub lens: bool,
    /// Beam width over the final actions on the reset model (0: off).
    pub beam_width: usize,
}

/// One rule run's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleRun {
    /// The seed.
    pub seed: u64,
    /// Per-generation records.
    pub records: Vec<GenerationRecord>,
    /// The lens's diagnosis of every generation (empty without the lens).
    pub lens: Vec<WindingDiagnosis>,
    /// Whether each generation's greedy behaviour wound (empty without the lens).
    pub greedy_winds: Vec<bool>,
    /// The final generation's greedy behaviour.
    pub behaviour: Behaviour,
    /// Its continuous re-simulation under the rule.
    pub replay: RuleReplay,
    /// Moves simulated while learning.
    pub simulated: usize,
    /// The final generation's actions.
    pub final_actions: Vec<Levels>,
    /// The behaviour executed by the learner's reset model.
    pub model_rollout: Rollout,
    /// The best sequence over the final actions on the reset model (when asked).
    pub beam: Option<BeamResult>,
}

impl RuleRun {
    /// The summary row the claims are judged from (as `runs.csv` keeps it).
    pub fn row(&self) -> SnakeRunSummary {
        let p = &self.replay;
        SnakeRunSummary {
            index: 0,
            role: "seed".to_owned(),
            seed: self.seed,
            rated: true,
            generations: self.records.len(),
            final_gain: self.records.last().map_or(0.0, |x| x.gain),
            distinct_moves: self.simulated,
            moves: p.realised.len(),
            realised_moves: p.realised.iter().filter(|x| **x).count(),
            max_end_error_deg: p.end_error_deg.iter().copied().fold(0.0, f64::max),
            progress_m: p.progress,
            duration_s: p.duration,
            fewest_sign_changes: p.fewest_sign_changes(),
            penalised: self.behaviour.penalised.is_some(),
        }
    }

    /// Claims S1–S3 of this run.
    pub fn claims(&self, c: &SnakeClaims) -> Vec<Claim> {
        judge_row(&self.row(), c)
    }
}

/// Why a seed could not be run under its rule.
#[derive(Debug, thiserror::Error)]
pub enum RuleRunError {
    /// The config is out of range.
    #[error("config: {0}")]
    Config(#[source] RangeError),
    /// The robot's parameters are out of range.
    #[error("robot: {0}")]
    Robot(#[source] RangeError),
    /// The winding lens cannot pack the robot or the winding bound.
    #[error("lens: {0}")]
    Lens(String),
    /// The config runs no generation.
    #[error("the run had no generation")]
    NoGeneration,
    /// The lower agents refused a move of the re-simulation.
    #[error("replay: {0}")]
    Replay(#[source] LowerError),
    /// The engine refused the body or its parameters.
    #[error("engine: {0}")]
    Engine(#[source] qdsega::engine::QdsegaError),
}

/// The rule body of `cfg`, executing learning moves as `cfg.setup.execution` says.
///
/// # Errors
/// [`RuleRunError::Robot`] for an invalid robot.
pub fn rule_body(cfg: &SnakeConfig) -> Result<RuleBody, RuleRunError> {
    let s = &cfg.setup;
    let model = qdsega_robots::snake::dynamics::SnakeModel::new(&s.robot).map_err(RuleRunError::Robot)?;
    Ok(RuleBody::new(model, s.lower.clone(), s.levels.clone(), s.execution))
}

/// Runs `seed` under `cfg` (module docs).
///
/// # Errors
/// A [`RuleRunError`] for an invalid config or a lens that cannot pack the robot.
pub fn run_rule_seed(cfg: &SnakeConfig, seed: u64, opts: &RuleRunOptions) -> Result<RuleRun, RuleRunError> {
    use qdsega::config::Validate as _;
    cfg.validate().map_err(RuleRunError::Config)?;
    let body = rule_body(cfg)?;
    let horizon = cfg.horizon();
    let mut lens = if opts.lens {
        Some(WindingLens::new(&body, horizon, cfg.claims.s2_min_sign_changes).map_err(RuleRunError::Lens)?)
    } else {
        None
    };
    let task = Locomotion::new(&cfg.setup.goal);
    let mut q = Qdsega::new(body, RuleLocomotion(task.clone()), cfg.setup.qdsega.clone(), seed)
        .map_err(RuleRunError::Engine)?;
    let (mut diag, mut greedy_winds, mut last) = (Vec::new(), Vec::new(), None);
    while !q.finished() {
        let outcome = q.generation();
        if let Some(l) = lens.as_mut() {
            let d = l.diagnose(&outcome.space, &outcome.behaviour);
            greedy_winds.push(l.greedy_winds(&d));
            diag.push(d);
        }
        last = Some(outcome);
    }
    let last = last.ok_or(RuleRunError::NoGeneration)?;
    let behaviour = last.behaviour;
    let replay = rule_replay(&q.body, &task, &behaviour.states, None).map_err(RuleRunError::Replay)?;
    let simulated = q.body.simulated();
    let records = q.state().records.clone();
    // The learner's reset model: its own body when it learned on it (the memo changes no
    // result).
    let mut model = match q.body.execution {
        MoveExecution::RestToRest => q.body,
        MoveExecution::Continuous => q.body.with_execution(MoveExecution::RestToRest),
    };
    let model_rollout = rollout(&mut model, &task, &behaviour.states[1..]);
    let final_actions = last.space.actions.clone();
    let beam = (opts.beam_width > 0).then(|| beam_search(&mut model, &task, &final_actions, opts.beam_width, horizon));
    Ok(RuleRun {
        seed,
        records,
        lens: diag,
        greedy_winds,
        behaviour,
        replay,
        simulated,
        final_actions,
        model_rollout,
        beam,
    })
}
