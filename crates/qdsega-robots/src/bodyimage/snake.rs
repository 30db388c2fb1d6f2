//! The round-2 snake learners on N-link snakes, one run each: QDSEGA with its PD lower
//! agents, and the torque learners without any ([`super::torque`], [`super::torque_ga`]).
//!
//! | kind | learner | actions | lower agents | structuring |
//! |---|---|---|---|---|
//! | [`SnakeLearner::Qdsega`] | QDSEGA as shipped for the snake | desired states (7 levels per joint) | PD, penalty | GA |
//! | [`SnakeLearner::Torque`] | tabular Q-learning, sparse | torque levels 0, ±τ_max per joint, held Δt | none | none |
//! | [`SnakeLearner::TorqueGa`] | the same Q-learning on a GA's population | torque levels, held Δt | none | GA |
//! | [`SnakeLearner::TorqueSearch`] | local search over tabular policies (no Q-values) | torque levels, held Δt | none | none |
//! | [`SnakeLearner::TorqueRandom`] | none: uniformly random torques (the chance reference) | torque levels, held Δt | none | none |
//!
//! Every learner gets the same snake (the per-N rule of [`crate::snake::links`]), the same
//! reward (decrease of the distance to the far goal), the same episode (20 s from the
//! straight snake at rest) and the same budget in simulated seconds: what QDSEGA's learning
//! takes, its per-generation greedy rollouts included (10 × (200 × 20 + 20) moves of 1 s =
//! 40 200 s). Each run is judged on one behaviour over one episode, executed continuously:
//! QDSEGA's last greedy behaviour re-simulated without resets (as `reproduce snake` judges
//! it), a torque learner's last greedy rollout. Its progress toward the goal over the
//! 20-s episode is the run's measure; a run **succeeds** when it reaches the configured
//! `success_progress`.

use serde::{Deserialize, Serialize};

use super::torque::{random_rollout, TorqueLearning, TorqueQ, TorqueSearch};
use super::torque_ga::TorqueGa;
use crate::snake::links::torque_limit;
use crate::snake::lower::{execute_move, MoveOutcome, MoveTrace};
use crate::snake::setup::SnakeSetup;
use crate::snake::torque_env::{Bins, TorqueEnvParams, TorqueSnake};
use qdsega::config::{positive, require, RangeError, Validate};
use qdsega::engine::{Qdsega, QdsegaError};

/// Which snake learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum SnakeLearner {
    /// QDSEGA with its PD lower agents (a body image).
    Qdsega,
    /// Tabular Q-learning over joint torques (no lower agents).
    Torque,
    /// The same over a GA's population of torque vectors.
    TorqueGa,
    /// Direct policy search over the same tabular torque policies (no Q-values).
    TorqueSearch,
    /// The chance reference: one episode of uniformly random torques, nothing learned.
    TorqueRandom,
}

impl SnakeLearner {
    /// Every learner, in table order.
    pub const ALL: [SnakeLearner; 5] = [
        Self::Qdsega,
        Self::Torque,
        Self::TorqueGa,
        Self::TorqueSearch,
        Self::TorqueRandom,
    ];

    /// The label of the CSV files.
    pub fn label(self) -> &'static str {
        match self {
            Self::Qdsega => "snake-qdsega",
            Self::Torque => "torque",
            Self::TorqueGa => "torque-ga",
            Self::TorqueSearch => "torque-search",
            Self::TorqueRandom => "torque-random",
        }
    }
}

/// The RNG streams of the torque learners (QDSEGA's engine uses 0 and 1; the arm learners
/// 2–4).
pub const STREAM_TORQUE: u64 = 5;
/// The GA stream of the GA-structured torque learner.
pub const STREAM_TORQUE_GA: u64 = 6;
/// Its learning stream.
pub const STREAM_TORQUE_GA_LEARNING: u64 = 7;
/// The random-torque reference's stream.
pub const STREAM_TORQUE_RANDOM: u64 = 8;
/// The policy search's stream.
pub const STREAM_TORQUE_SEARCH: u64 = 9;
/// Table entries the policy search changes per round.
pub const SEARCH_CHANGES: usize = 3;

/// How the torque learners discount.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Discount {
    /// QDSEGA's γ per second of simulated time: γ^(Δt / move time) per interval.
    SamePerSecond,
    /// QDSEGA's γ per decision, whatever the interval.
    SamePerDecision,
}

/// The torque learners' own settings (everything else is QDSEGA's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TorqueSettings {
    /// Control interval Δt \[s\].
    pub interval: f64,
    /// Largest integration step \[s\].
    pub dt: f64,
    /// Bins of every joint angle (degrees).
    pub angle_bins: Bins,
    /// Bins of every joint rate (rad/s).
    pub rate_bins: Bins,
    /// How γ carries over from QDSEGA.
    pub discount: Discount,
    /// α of eq. (1) (`None`: QDSEGA's).
    pub alpha: Option<f64>,
    /// ε of the exploration (`None`: QDSEGA's).
    pub epsilon: Option<f64>,
    /// Greedy evaluations of the tabular learner along its budget (the learning curve).
    pub evaluations: usize,
}

impl Default for TorqueSettings {
    fn default() -> Self {
        let e = TorqueEnvParams::default();
        Self {
            interval: e.interval,
            dt: e.dt,
            angle_bins: e.angle_bins,
            rate_bins: e.rate_bins,
            discount: Discount::SamePerSecond,
            alpha: None,
            epsilon: None,
            evaluations: 10,
        }
    }
}

/// A set of snake runs (development runs; the wiring into `reproduce bodyimage` comes later).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SnakeDevConfig {
    /// Links N of the snakes.
    pub links: Vec<usize>,
    /// Learners.
    pub learners: Vec<SnakeLearner>,
    /// Seeds.
    pub seeds: Vec<u64>,
    /// The snake set-up every N starts from. `None` in a file: the caller fills in the
    /// shipped snake (`reproductions::bodyimage::snake::shipped_snake`) before any run.
    pub base: Option<SnakeSetup>,
    /// The torque learners' settings.
    pub torque: TorqueSettings,
    /// Progress over the episode that counts as success \[m\].
    pub success_progress: f64,
    /// The torque learners' budget as a multiple of QDSEGA's (1: the same simulated time;
    /// the GA variant runs this many times QDSEGA's generations, rounded).
    pub budget_factor: f64,
}

impl Default for SnakeDevConfig {
    fn default() -> Self {
        Self {
            links: vec![3, 5, 7, 9],
            learners: SnakeLearner::ALL.to_vec(),
            seeds: vec![100],
            base: None,
            torque: TorqueSettings::default(),
            success_progress: 0.1,
            budget_factor: 1.0,
        }
    }
}

impl Validate for SnakeDevConfig {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            !self.links.is_empty() && self.links.iter().all(|&n| (2..=12).contains(&n)),
            "links",
            &self.links,
            "non-empty, each in [2, 12]",
        )?;
        require(!self.learners.is_empty(), "learners", &self.learners, "non-empty")?;
        require(!self.seeds.is_empty(), "seeds", &self.seeds, "non-empty")?;
        if let Some(b) = &self.base {
            b.validate().map_err(|e| e.within("base"))?;
        }
        let t = &self.torque;
        self.env_params(t, 0.5, 20.0)
            .validate()
            .map_err(|e| e.within("torque"))?;
        require(t.evaluations >= 1, "torque.evaluations", t.evaluations, ">= 1")?;
        positive("success_progress", self.success_progress)?;
        require(
            self.budget_factor.is_finite() && self.budget_factor > 0.0 && self.budget_factor <= 100.0,
            "budget_factor",
            self.budget_factor,
            "in (0, 100]",
        )
    }
}

impl SnakeDevConfig {
    fn env_params(&self, t: &TorqueSettings, torque_limit: f64, episode_time: f64) -> TorqueEnvParams {
        TorqueEnvParams {
            torque_limit,
            interval: t.interval,
            dt: t.dt,
            angle_bins: t.angle_bins,
            rate_bins: t.rate_bins,
            episode_time,
        }
    }

    /// The base set-up.
    ///
    /// # Errors
    /// A [`RangeError`] naming `base` when it was not filled in.
    pub fn base(&self) -> Result<SnakeSetup, RangeError> {
        self.base.clone().ok_or_else(|| {
            RangeError::new(
                "base",
                "None",
                "the snake set-up (the shipped snake: filled in by the caller)",
            )
        })
    }

    /// The torque-driven snake of `setup`: the rule's torque limit, QDSEGA's episode.
    pub fn torque_env(&self, setup: &SnakeSetup) -> Result<TorqueSnake, RangeError> {
        let model = crate::snake::dynamics::SnakeModel::new(&setup.robot)?;
        let params = self.env_params(&self.torque, setup.lower.torque_limit, setup.episode_seconds());
        TorqueSnake::new(model, params, &setup.goal)
    }

    /// The torque learners' α, γ per interval and ε.
    pub fn torque_learning(&self, setup: &SnakeSetup) -> Result<TorqueLearning, RangeError> {
        let mut l = TorqueLearning::of_qdsega(&setup.qdsega, setup.lower.step_time, self.torque.interval)?;
        if self.torque.discount == Discount::SamePerDecision {
            l.gamma = setup.qdsega.learning.gamma;
        }
        if let Some(a) = self.torque.alpha {
            l.alpha = a;
        }
        if let Some(e) = self.torque.epsilon {
            l.epsilon = e;
        }
        l.validate()?;
        Ok(l)
    }
}

/// One run's row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeRunRow {
    /// Learner label.
    pub learner: String,
    /// Links.
    pub n_links: usize,
    /// Seed.
    pub seed: u64,
    /// The torque limit of every joint \[N·m\].
    pub torque_limit_nm: f64,
    /// Progress toward the goal of the judged behaviour over the episode \[m\].
    pub progress_m: f64,
    /// The same per second of the episode \[m/s\].
    pub speed_m_per_s: f64,
    /// Whether `progress_m` reaches the success threshold.
    pub success: bool,
    /// Q-table entries (sparse: stored; GA learners: largest N_s × N_a).
    pub entries: u64,
    /// Distinct (discretised) states visited while learning (QDSEGA: its largest N_s).
    pub states: u64,
    /// Learning time in simulated seconds.
    pub learning_s: f64,
    /// Learning episodes.
    pub episodes: u64,
    /// Generations (GA learners).
    pub generations: Option<usize>,
    /// QDSEGA: moves its lower agents simulated (distinct rest-to-rest moves).
    pub moves_simulated: Option<u64>,
    /// QDSEGA: moves of the judged behaviour / of them realised in the continuous replay.
    pub behaviour_moves: Option<usize>,
    /// QDSEGA: moves of the judged behaviour realised.
    pub behaviour_realised: Option<usize>,
    /// Torque learners: intervals of the judged behaviour at (state, action) pairs never
    /// updated.
    pub behaviour_untried: Option<usize>,
    /// Largest |joint angle| of the judged behaviour \[deg\] (QDSEGA: every integration step
    /// of its continuous replay; torque learners: every interval's end).
    pub max_angle_deg: Option<f64>,
    /// Largest |torque| applied during the run \[N·m\] (torque learners).
    pub max_torque_nm: Option<f64>,
    /// Learning episodes that diverged (torque learners; should be 0).
    pub diverged: Option<u64>,
    /// Mean progress per learning episode late in the run \[m\] (torque learners; the policy
    /// search: its best episode's).
    pub late_episode_progress_m: Option<f64>,
    /// The greedy progress along the run (tabular: every 1/evaluations of the budget; GA:
    /// every generation), `;`-separated \[m\].
    pub curve: String,
    /// Wall time of the run \[s\] (set by the caller; not deterministic).
    pub wall_s: f64,
}

/// Why a snake run could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SnakeLearnerError {
    /// A configuration value out of range.
    #[error(transparent)]
    Range(#[from] RangeError),
    /// The engine refused the body or its parameters.
    #[error(transparent)]
    Engine(#[from] QdsegaError),
}

impl SnakeRunRow {
    /// The row of `learner`'s run on the `n`-link snake with `seed` under `torque_limit_nm`,
    /// before the run: every measurement empty.
    pub fn before(learner: SnakeLearner, n: usize, seed: u64, torque_limit_nm: f64) -> Self {
        Self {
            learner: learner.label().to_owned(),
            n_links: n,
            seed,
            torque_limit_nm,
            progress_m: 0.0,
            speed_m_per_s: 0.0,
            success: false,
            entries: 0,
            states: 0,
            learning_s: 0.0,
            episodes: 0,
            generations: None,
            moves_simulated: None,
            behaviour_moves: None,
            behaviour_realised: None,
            behaviour_untried: None,
            max_angle_deg: None,
            max_torque_nm: None,
            diverged: None,
            late_episode_progress_m: None,
            curve: String::new(),
            wall_s: 0.0,
        }
    }
}

/// One run of `learner` on the `n`-link snake with `seed`.
pub fn run_one(
    cfg: &SnakeDevConfig,
    n: usize,
    learner: SnakeLearner,
    seed: u64,
) -> Result<SnakeRunRow, SnakeLearnerError> {
    cfg.validate()?;
    let setup = SnakeSetup::for_links(&cfg.base()?, n)?;
    let episode = setup.episode_seconds();
    let mut row = SnakeRunRow::before(learner, n, seed, torque_limit(n)?);
    let curve = |c: &[(f64, f64)]| c.iter().map(|(_, p)| format!("{p:.4}")).collect::<Vec<_>>().join(";");
    match learner {
        SnakeLearner::Qdsega => run_qdsega(&setup, &mut row, seed)?,
        SnakeLearner::Torque => {
            let mut env = cfg.torque_env(&setup)?;
            let learning = cfg.torque_learning(&setup)?;
            let learner = TorqueQ {
                learning,
                budget: setup.qdsega_seconds() * cfg.budget_factor,
                evaluations: cfg.torque.evaluations,
                stream: STREAM_TORQUE,
            };
            let out = learner.learn(&mut env, seed);
            fill_torque(&mut row, &out, cfg.torque.interval);
            row.curve = curve(&out.curve);
        }
        SnakeLearner::TorqueGa => {
            let mut env = cfg.torque_env(&setup)?;
            let learning = cfg.torque_learning(&setup)?;
            let mut qdsega = setup.qdsega.clone();
            qdsega.ga.generations = ((qdsega.ga.generations as f64 * cfg.budget_factor).round() as usize).max(1);
            qdsega.learning.alpha = learning.alpha;
            qdsega.learning.exploration = qdsega::engine::Exploration::EpsilonGreedy {
                epsilon: learning.epsilon,
            };
            let learner = TorqueGa {
                qdsega,
                gamma: learning.gamma,
                stream_ga: STREAM_TORQUE_GA,
                stream_learning: STREAM_TORQUE_GA_LEARNING,
            };
            learner.check()?;
            let out = learner.learn(&mut env, seed);
            fill_torque(&mut row, &out, cfg.torque.interval);
            row.curve = curve(&out.curve);
        }
        SnakeLearner::TorqueSearch => {
            let mut env = cfg.torque_env(&setup)?;
            let learner = TorqueSearch {
                budget: setup.qdsega_seconds() * cfg.budget_factor,
                changes: SEARCH_CHANGES,
                stream: STREAM_TORQUE_SEARCH,
            };
            let out = learner.learn(&mut env, seed);
            fill_torque(&mut row, &out, cfg.torque.interval);
            row.curve = curve(&out.curve);
        }
        SnakeLearner::TorqueRandom => {
            let mut env = cfg.torque_env(&setup)?;
            let b = random_rollout(&mut env, seed, STREAM_TORQUE_RANDOM);
            row.progress_m = b.progress;
            row.behaviour_untried = Some(b.untried);
            row.max_angle_deg = Some(b.max_angle_deg);
            row.max_torque_nm = Some(env.max_torque_applied());
        }
    }
    row.speed_m_per_s = row.progress_m / episode;
    row.success = row.progress_m >= cfg.success_progress;
    Ok(row)
}

/// QDSEGA's run with `seed` on `setup` (already carried to its N links), filling `row`'s
/// QDSEGA fields and its progress; `run_one` sets the speed and success.
///
/// # Errors
/// [`SnakeLearnerError`] when the engine refuses the set-up.
pub fn run_qdsega(setup: &SnakeSetup, row: &mut SnakeRunRow, seed: u64) -> Result<(), SnakeLearnerError> {
    let body = setup.body()?;
    let mut q = Qdsega::new(body, setup.task(), setup.qdsega.clone(), seed)?;
    let mut greedy = Vec::new();
    while !q.finished() {
        let g = q.generation();
        row.entries = row.entries.max(g.record.q_size as u64);
        row.states = row.states.max(g.record.q_states as u64);
        row.learning_s += g.record.steps as f64 * setup.lower.step_time;
        greedy.push(g.behaviour);
    }
    // The per-generation greedy rollouts are learning time too.
    row.learning_s += greedy
        .iter()
        .map(|b| b.rewards.len() + usize::from(b.penalised.is_some()))
        .sum::<usize>() as f64
        * setup.lower.step_time;
    row.episodes = (setup.qdsega.learning.episodes * setup.qdsega.ga.generations) as u64;
    row.generations = Some(setup.qdsega.ga.generations);
    row.moves_simulated = Some(q.body.distinct_moves() as u64);
    let behaviour = q
        .final_behaviour()
        .ok_or_else(|| RangeError::new("qdsega.ga.generations", 0, ">= 1"))?;
    let (progress, realised, max_angle) = continuous_replay(setup, &q.body, &behaviour.states)?;
    row.progress_m = progress;
    row.max_angle_deg = Some(max_angle);
    row.behaviour_moves = Some(behaviour.states.len() - 1);
    row.behaviour_realised = Some(realised);
    row.curve = greedy
        .iter()
        .map(|b| format!("{:.4}", b.rewards.iter().sum::<f64>()))
        .collect::<Vec<_>>()
        .join(";");
    Ok(())
}

fn fill_torque(row: &mut SnakeRunRow, out: &super::torque::TorqueOutcome, interval: f64) {
    row.progress_m = out.behaviour.progress;
    row.entries = out.entries;
    row.states = out.states;
    row.learning_s = out.intervals as f64 * interval;
    row.episodes = out.episodes;
    row.generations = out.generations;
    row.behaviour_untried = Some(out.behaviour.untried);
    row.max_angle_deg = Some(out.behaviour.max_angle_deg);
    row.max_torque_nm = Some(out.max_torque);
    row.diverged = Some(out.diverged);
    row.late_episode_progress_m = Some(out.late_episode_progress);
}

/// Re-simulates the desired states `states` (the initial state first) continuously, without
/// any reset (as `reproduce snake` judges a behaviour): the progress toward the goal, the
/// moves realised and the largest |joint angle| of any integration step \[deg\].
pub fn continuous_replay(
    setup: &SnakeSetup,
    body: &crate::snake::body::SnakeBody,
    states: &[qdsega::engine::Levels],
) -> Result<(f64, usize, f64), RangeError> {
    let task = setup.task();
    let mut s = body.initial_state();
    let start = task.distance(&s);
    let mut realised = 0;
    let mut max_angle = 0.0_f64;
    for desired in states.iter().skip(1) {
        let from = body.model.joint_angles(&s);
        let to = body.levels.angles(desired);
        let mut trace = MoveTrace::new(0);
        let out = execute_move(&body.model, &setup.lower, &mut s, &from, &to, 0.0, Some(&mut trace))
            .map_err(|e| RangeError::new("behaviour", desired, e.to_string()))?;
        realised += usize::from(matches!(out, MoveOutcome::Realised { .. }));
        for phi in trace.actual.iter().flatten().chain(&body.model.joint_angles(&s)) {
            max_angle = max_angle.max(phi.abs().to_degrees());
        }
    }
    Ok((start - task.distance(&s), realised, max_angle))
}
