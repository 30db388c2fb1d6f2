//! (e) The snake learner with **no lower agents**: tabular Q-learning over joint torques, on
//! the torque-driven snake of [`crate::snake::torque_env`].
//!
//! The paper's contrast (§5): "in the conventional reinforcement learning … the agent has to
//! learn two things simultaneously, one is how to control the robot and the other is how to
//! complete the task using the robot". This learner has no body image: its action is a torque
//! level per joint (0, −τ_max, +τ_max: $3^{N-1}$ actions, held for one control interval),
//! its state the discretised joint angles and rates, and it must find a gait from the reward
//! alone.
//!
//! * Learning: eq. (1) on a sparse table ([`SparseQ`]: only visited entries are stored, an
//!   unvisited one is 0), ε-greedy with uniform ties (as the engine's), episodes of the
//!   environment's `episode_time` from QDSEGA's initial state; the reward is QDSEGA's (the
//!   decrease of the distance to the goal over the interval); an episode's last interval
//!   bootstraps like every other (the end of an episode is a time limit, as in the engine:
//!   no state is terminal, there is no penalty).
//! * Budget: `budget` simulated seconds of learning episodes (QDSEGA's learning budget,
//!   [`crate::snake::setup::SnakeSetup::qdsega_seconds`]).
//! * Result: the greedy policy (lowest action index among ties: at a state never visited,
//!   zero torque) rolled out over one episode from the initial state, as QDSEGA's final greedy
//!   behaviour is re-simulated. It is also rolled out after every `1/evaluations` of the
//!   budget, for the learning curve; these rollouts are measurements and not counted in the
//!   budget.
//!
//! [`TorqueGa`](super::torque_ga::TorqueGa) is the same learner with QDSEGA's GA structuring
//! its actions.

use rand::Rng as _;
use serde::{Deserialize, Serialize};

use super::sparse::SparseQ;
use crate::snake::torque_env::TorqueSnake;
use crate::snake::torque_patterns::search_policy;
use qdsega::config::{in_closed, in_closed_open, in_open_closed, positive, RangeError, Validate};
use qdsega::engine::{Exploration, QdsegaParams};
use qdsega::math;
use qdsega::rng::{self, Rng};

/// The Q-learning parameters of the torque learners.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueLearning {
    /// α of eq. (1), in (0, 1].
    pub alpha: f64,
    /// γ of eq. (1) **per control interval**, in [0, 1).
    pub gamma: f64,
    /// ε of ε-greedy exploration, in [0, 1].
    pub epsilon: f64,
}

impl TorqueLearning {
    /// QDSEGA's α and ε (`qdsega`'s learning parameters, which must be ε-greedy), and its
    /// discount per second of simulated time: γ per interval of `interval` seconds is
    /// γ_QDSEGA^(interval / `move_seconds`), so that a reward `t` seconds ahead is
    /// discounted alike by both learners (QDSEGA's γ is per move of `move_seconds`).
    pub fn of_qdsega(qdsega: &QdsegaParams, move_seconds: f64, interval: f64) -> Result<Self, RangeError> {
        let lp = &qdsega.learning;
        let Exploration::EpsilonGreedy { epsilon } = lp.exploration else {
            return Err(RangeError::new(
                "learning.exploration",
                lp.exploration,
                "EpsilonGreedy (the torque learner shares its ε)",
            ));
        };
        positive("move_seconds", move_seconds)?;
        positive("interval", interval)?;
        Ok(Self {
            alpha: lp.alpha,
            gamma: math::pow(lp.gamma, interval / move_seconds),
            epsilon,
        })
    }
}

impl Validate for TorqueLearning {
    fn validate(&self) -> Result<(), RangeError> {
        in_open_closed("alpha", self.alpha, 0.0, 1.0)?;
        in_closed_open("gamma", self.gamma, 0.0, 1.0)?;
        in_closed("epsilon", self.epsilon, 0.0, 1.0)
    }
}

/// A greedy rollout of a torque policy over one episode from the initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TorqueBehaviour {
    /// Progress toward the goal over the episode \[m\] (the sum of its rewards).
    pub progress: f64,
    /// Intervals executed.
    pub intervals: usize,
    /// Intervals whose (state, action) had never been updated.
    pub untried: usize,
    /// Largest |joint angle| at an interval's end \[deg\].
    pub max_angle_deg: f64,
    /// Whether the state stayed finite.
    pub finite: bool,
}

/// What a torque learner's run returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TorqueOutcome {
    /// The final greedy behaviour.
    pub behaviour: TorqueBehaviour,
    /// Q-table entries: stored (visited) entries of the sparse table; for the GA variant the
    /// largest N_s × N_a of its generations (QDSEGA's measure).
    pub entries: u64,
    /// Distinct discretised states visited while learning.
    pub states: u64,
    /// Learning intervals (the GA variant's per-generation greedy rollouts included).
    pub intervals: u64,
    /// Learning episodes.
    pub episodes: u64,
    /// Generations (GA variant only).
    pub generations: Option<usize>,
    /// Learning episodes ended because the state became non-finite.
    pub diverged: u64,
    /// The largest |torque| applied to any joint during the run \[N·m\].
    pub max_torque: f64,
    /// Mean progress per learning episode over the last tenth of the episodes \[m\].
    pub late_episode_progress: f64,
    /// The learning curve: (learning seconds spent, greedy progress) at each evaluation.
    pub curve: Vec<(f64, f64)>,
}

impl TorqueOutcome {
    /// The outcome before any learning (`generations`: `Some(0)` for the GA variant).
    pub(crate) fn empty(generations: Option<usize>) -> Self {
        TorqueOutcome {
            behaviour: TorqueBehaviour {
                progress: 0.0,
                intervals: 0,
                untried: 0,
                max_angle_deg: 0.0,
                finite: true,
            },
            entries: 0,
            states: 0,
            intervals: 0,
            episodes: 0,
            generations,
            diverged: 0,
            max_torque: 0.0,
            late_episode_progress: 0.0,
            curve: Vec::new(),
        }
    }
}

/// Rolls out the policy `choose` (state code → action code) for one episode from the
/// initial state; `tried(s, a)` says whether the pair was ever updated.
pub fn rollout(
    env: &mut TorqueSnake,
    mut choose: impl FnMut(u64) -> u64,
    tried: impl Fn(u64, u64) -> bool,
) -> TorqueBehaviour {
    let mut s = env.initial();
    let mut levels = Vec::with_capacity(env.n_joints());
    let mut b = TorqueBehaviour {
        progress: 0.0,
        intervals: 0,
        untried: 0,
        max_angle_deg: 0.0,
        finite: true,
    };
    for _ in 0..env.params().intervals_per_episode() {
        let code = env.state_code(&s);
        let a = choose(code);
        b.untried += usize::from(!tried(code, a));
        match env.step_action(&mut s, a, &mut levels) {
            Some(r) => b.progress += r,
            None => {
                b.finite = false;
                break;
            }
        }
        b.intervals += 1;
        for w in s.theta.windows(2) {
            b.max_angle_deg = b.max_angle_deg.max((w[0] - w[1]).abs().to_degrees());
        }
    }
    b
}

/// The chance reference: one episode of uniformly random torque levels (an action drawn
/// every interval from the stream `stream` of `seed`), judged as a learner's greedy rollout
/// is. Nothing is learned; it says what progress a policy that knows nothing reaches.
pub fn random_rollout(env: &mut TorqueSnake, seed: u64, stream: u64) -> TorqueBehaviour {
    let mut rng: Rng = rng::stream(seed, stream);
    let actions = env.actions();
    rollout(env, |_| rng.random_range(0..actions), |_, _| false)
}

/// (g) Direct policy search over the same tabular policies, without Q-values: the local
/// search of [`search_policy`] (from the all-zero table, `changes` random entries of the
/// last accepted rollout's states changed per round, kept if the episode's progress does not
/// fall), one learning episode per round, as many as `budget` seconds hold. No body image
/// and no Q-learning: a conventional learner that must learn control and task together,
/// by trial and error on whole episodes. Its behaviour is the best table's rollout.
#[derive(Debug, Clone)]
pub struct TorqueSearch {
    /// Learning budget in simulated seconds.
    pub budget: f64,
    /// Entries changed per round, ≥ 1.
    pub changes: usize,
    /// The random stream of the run's seed.
    pub stream: u64,
}

impl TorqueSearch {
    /// Learns on `env` with `seed`.
    pub fn learn(&self, env: &mut TorqueSnake, seed: u64) -> TorqueOutcome {
        let mut rng: Rng = rng::stream(seed, self.stream);
        let per_episode = env.params().intervals_per_episode() as u64;
        let episodes = (self.budget / env.params().episode_time + 1e-9).floor().max(1.0) as u64;
        // The all-zero table's episode is the first of the budget.
        let r = search_policy(env, (episodes - 1) as usize, self.changes, &mut rng);
        let table = r.table.clone();
        let behaviour = rollout(
            env,
            |s| table.get(&s).copied().unwrap_or(0),
            |s, _| table.contains_key(&s),
        );
        let late = r.accepted.last().copied().unwrap_or(0.0);
        TorqueOutcome {
            behaviour,
            entries: r.entries as u64,
            states: r.entries as u64,
            intervals: episodes * per_episode,
            episodes,
            generations: None,
            diverged: 0,
            max_torque: env.max_torque_applied(),
            late_episode_progress: late,
            curve: r.accepted.iter().map(|&p| (0.0, p)).collect(),
        }
    }
}

/// One update of eq. (1) as the learner made it: state, action, reward, next state.
pub type Transition = (u64, u64, f64, u64);

/// Tabular Q-learning over torque levels (module docs).
#[derive(Debug, Clone)]
pub struct TorqueQ {
    /// α, γ (per interval), ε.
    pub learning: TorqueLearning,
    /// Learning budget in simulated seconds: whole episodes of the environment's length.
    pub budget: f64,
    /// Greedy evaluations along the way (the last at the end of the budget), ≥ 1.
    pub evaluations: usize,
    /// The random stream of the run's seed.
    pub stream: u64,
}

impl TorqueQ {
    /// Learning episodes the budget holds on `env`.
    pub fn episodes(&self, env: &TorqueSnake) -> u64 {
        (self.budget / env.params().episode_time + 1e-9).floor().max(0.0) as u64
    }

    /// Learns on `env` with `seed`.
    pub fn learn(&self, env: &mut TorqueSnake, seed: u64) -> TorqueOutcome {
        self.learn_observed(env, seed, |_| {}).0
    }

    /// Learns on `env` with `seed`, handing every update to `observe`; also returns the
    /// table.
    pub fn learn_observed(
        &self,
        env: &mut TorqueSnake,
        seed: u64,
        mut observe: impl FnMut(Transition),
    ) -> (TorqueOutcome, SparseQ) {
        let mut rng: Rng = rng::stream(seed, self.stream);
        let lp = self.learning;
        let mut q = SparseQ::new(env.actions());
        let episodes = self.episodes(env);
        let per_episode = env.params().intervals_per_episode();
        let evaluations = self.evaluations.max(1) as u64;
        let mut visited = crate::handstand::body::IntMap::<u64, ()>::default();
        let mut levels = Vec::with_capacity(env.n_joints());
        let mut out = TorqueOutcome::empty(None);
        let late_from = episodes - episodes / 10;
        let (mut late_sum, mut late_n) = (0.0, 0u64);
        let mut next_eval = 1u64;
        for e in 0..episodes {
            out.episodes += 1;
            let mut state = env.initial();
            let mut s = env.state_code(&state);
            visited.entry(s).or_insert(());
            let mut progress = 0.0;
            for _ in 0..per_episode {
                let a = if rng.random_bool(lp.epsilon) {
                    rng.random_range(0..q.actions())
                } else {
                    q.explore_greedy(s, &mut rng)
                };
                out.intervals += 1;
                let Some(r) = env.step_action(&mut state, a, &mut levels) else {
                    out.diverged += 1;
                    break;
                };
                progress += r;
                let s2 = env.state_code(&state);
                visited.entry(s2).or_insert(());
                q.update(s, a, r, Some(s2), lp.alpha, lp.gamma);
                observe((s, a, r, s2));
                s = s2;
            }
            if e >= late_from {
                late_sum += progress;
                late_n += 1;
            }
            // Evaluate after the episodes that end each 1/evaluations of the budget.
            while next_eval <= evaluations && (e + 1) * evaluations >= next_eval * episodes {
                let b = rollout(env, |s| q.greedy(s), |s, a| q.is_stored(s, a));
                out.curve.push(((e + 1) as f64 * env.params().episode_time, b.progress));
                out.behaviour = b;
                next_eval += 1;
            }
        }
        if episodes == 0 {
            out.behaviour = rollout(env, |s| q.greedy(s), |s, a| q.is_stored(s, a));
        }
        out.entries = q.entries();
        out.states = visited.len() as u64;
        out.max_torque = env.max_torque_applied();
        out.late_episode_progress = if late_n > 0 { late_sum / late_n as f64 } else { 0.0 };
        (out, q)
    }
}
