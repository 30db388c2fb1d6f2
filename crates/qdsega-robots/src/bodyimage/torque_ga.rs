//! (f) The torque learner with QDSEGA's GA structuring its actions: the GA and the body
//! image separated.
//!
//! The same torque-driven snake, state and reward as [`super::torque`] (no lower agents), but
//! the actions are those of a **population of torque vectors** (one torque level per joint
//! per individual, §4.6), restructured every generation exactly as QDSEGA restructures its
//! desired states (Fig. 3):
//!
//! 1. the actions are the population's distinct phenotypes, in lexicographic order (§4.7);
//! 2. `episodes` learning episodes of the environment's length with eq. (1), ε-greedy (the
//!    engine's own [`choose`]), every generation's table starting at 0 (`q_init: Fresh`
//!    only); a row is added for each discretised state the first time it is visited, so the
//!    table's states are **the states visited** in this generation, in order of first visit;
//! 3. the greedy rollout (lowest action index among ties, [`QTable::argmax`]) over one
//!    episode, counted as learning time, as QDSEGA's per-generation rollout is;
//! 4. the fitness of every action by eqs. (2)–(6) over that table and this generation's usage
//!    counts ([`fitness_of_table`]), an individual's fitness its phenotype's;
//! 5. the next population by the engine's own selection and reproduction
//!    ([`ga::next_population`], first population [`ga::initial_population`] around the zero
//!    torque vector, level 0 of every joint, as QDSEGA's is around its initial state). With
//!    `keep_greedy` the actions of the greedy rollout are protected, as in the engine.
//!
//! What differs from QDSEGA is only what an action *is*: a torque held for one interval, not
//! a desired state that lower agents realise. The judged behaviour is the last generation's
//! greedy rollout. The entries reported are the largest N_s × N_a of the generations, as for
//! QDSEGA.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use super::torque::{rollout, TorqueBehaviour, TorqueOutcome};
use crate::handstand::body::IntMap;
use crate::snake::torque_env::{TorqueSnake, TORQUE_LEVELS};
use qdsega::config::{RangeError, Validate};
use qdsega::engine::explore::choose;
use qdsega::engine::{ga, Levels, QInit, QdsegaParams};
use qdsega::equations::eq1_update::{q_target, q_update};
use qdsega::equations::fitness_of_table;
use qdsega::qtable::QTable;
use qdsega::rng::{self, Rng};

/// The GA-structured torque learner.
#[derive(Debug, Clone)]
pub struct TorqueGa {
    /// QDSEGA's parameters: α, exploration, episodes per generation, p, weights, k_f and the
    /// GA. `learning.gamma` is replaced by [`Self::gamma`]; `learning.max_steps` and
    /// `learning.penalty` are unused (an episode is the environment's; there is no penalty).
    pub qdsega: QdsegaParams,
    /// γ of eq. (1) per control interval.
    pub gamma: f64,
    /// The GA's random stream of the run's seed.
    pub stream_ga: u64,
    /// The learning (exploration) stream of the run's seed.
    pub stream_learning: u64,
}

/// One generation's Q-table over the visited states.
#[derive(Debug, Clone, Default)]
struct Table {
    n_actions: usize,
    codes: Vec<u64>,
    values: Vec<f64>,
    /// Whether each entry was ever updated.
    updated: Vec<bool>,
    /// State code → row; looked up only, never iterated.
    rows: IntMap<u64, usize>,
}

impl Table {
    fn new(n_actions: usize) -> Self {
        Self {
            n_actions,
            ..Self::default()
        }
    }

    /// The row of `code`, added (all zeros) on the first visit.
    fn row_of(&mut self, code: u64) -> usize {
        if let Some(&r) = self.rows.get(&code) {
            return r;
        }
        let r = self.codes.len();
        self.codes.push(code);
        self.values.resize(self.values.len() + self.n_actions, 0.0);
        self.updated.resize(self.updated.len() + self.n_actions, false);
        self.rows.insert(code, r);
        r
    }

    fn row(&self, r: usize) -> &[f64] {
        &self.values[r * self.n_actions..(r + 1) * self.n_actions]
    }
}

/// Everything one generation produced.
#[derive(Debug, Clone)]
pub struct TorqueGeneration {
    /// Generation number, from 1.
    pub generation: usize,
    /// The population learned on.
    pub population: Vec<Levels>,
    /// The actions: its distinct phenotypes, in lexicographic order.
    pub actions: Vec<Levels>,
    /// The state code of each row of `q`, in order of first visit.
    pub states: Vec<u64>,
    /// The learned table: one row per visited state, one column per action.
    pub q: QTable,
    /// Usage counts N_u of each action in this generation's learning episodes.
    pub usage: Vec<u64>,
    /// Fitness of each action (eq. 6).
    pub fitness: Vec<f64>,
    /// Fitness of each individual of `population` (its phenotype's).
    pub individual_fitness: Vec<f64>,
    /// The greedy rollout on `q`.
    pub greedy: TorqueBehaviour,
    /// Learning intervals of this generation (the greedy rollout's included).
    pub intervals: u64,
    /// Mean progress per learning episode \[m\].
    pub mean_episode_progress: f64,
    /// Learning episodes ended because the state became non-finite.
    pub diverged: u64,
}

/// The resumable state of a run: the population and the two streams.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TorqueGaState {
    /// Generations completed.
    pub generation: usize,
    /// The population the next generation learns on.
    pub population: Vec<Levels>,
    /// GA stream.
    pub rng_ga: Rng,
    /// Learning stream.
    pub rng_learning: Rng,
}

impl TorqueGa {
    /// Refuses parameters the variant cannot honour (a carried-over table).
    pub fn check(&self) -> Result<(), RangeError> {
        self.qdsega.validate().map_err(|e| e.within("qdsega"))?;
        qdsega::config::in_closed_open("gamma", self.gamma, 0.0, 1.0)?;
        qdsega::config::require(
            self.qdsega.learning.q_init == QInit::Fresh,
            "qdsega.learning.q_init",
            self.qdsega.learning.q_init,
            "Fresh (the visited states change every generation)",
        )
    }

    /// Simulated seconds the run takes on `env`: generations × (episodes + 1) episodes.
    pub fn seconds(&self, env: &TorqueSnake) -> f64 {
        let per = (self.qdsega.learning.episodes + 1) as f64 * env.params().episode_time;
        per * self.qdsega.ga.generations as f64
    }

    /// The state before the first generation: the first population around zero torque.
    pub fn start(&self, env: &TorqueSnake, seed: u64) -> TorqueGaState {
        let mut rng_ga = rng::stream(seed, self.stream_ga);
        let zero = vec![0u8; env.n_joints()];
        let population = ga::initial_population(&self.qdsega.ga, &zero, TORQUE_LEVELS, &mut rng_ga);
        TorqueGaState {
            generation: 0,
            population,
            rng_ga,
            rng_learning: rng::stream(seed, self.stream_learning),
        }
    }

    /// Runs one generation from `state` and moves it to the next population.
    pub fn generation(&self, env: &mut TorqueSnake, state: &mut TorqueGaState) -> TorqueGeneration {
        let lp = &self.qdsega.learning;
        let distinct: BTreeSet<&Levels> = state.population.iter().collect();
        let actions: Vec<Levels> = distinct.into_iter().cloned().collect();
        let n_a = actions.len();
        let mut table = Table::new(n_a);
        let mut usage = vec![0u64; n_a];
        let per_episode = env.params().intervals_per_episode();
        let (mut intervals, mut diverged, mut progress_sum) = (0u64, 0u64, 0.0);
        for _ in 0..lp.episodes {
            let mut phys = env.initial();
            let mut s = table.row_of(env.state_code(&phys));
            for _ in 0..per_episode {
                let a = choose(table.row(s), lp.exploration, &mut state.rng_learning);
                usage[a] += 1;
                intervals += 1;
                let Some(r) = env.step(&mut phys, &actions[a]) else {
                    diverged += 1;
                    break;
                };
                progress_sum += r;
                let s2 = table.row_of(env.state_code(&phys));
                let max_next = table.row(s2).iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let i = s * n_a + a;
                table.values[i] = q_update(table.values[i], q_target(r, Some(max_next), self.gamma), lp.alpha);
                table.updated[i] = true;
                s = s2;
            }
        }
        let rows: Vec<Vec<f64>> = (0..table.codes.len()).map(|r| table.row(r).to_vec()).collect();
        // Every generation visits at least the initial state and has one action.
        let q = QTable::from_rows(&rows).expect("finite values, at least one state and one action");
        let fitness = fitness_of_table(&q, &usage, lp.p, lp.weights, lp.k_f);
        let individual_fitness: Vec<f64> = state
            .population
            .iter()
            .map(|g| actions.binary_search(g).map_or(0.0, |a| fitness[a]))
            .collect();
        // The greedy rollout, on the table (an unvisited state takes action 0).
        let mut used: Vec<Levels> = Vec::new();
        let greedy = {
            let (codes, updated) = (&table.rows, &table.updated);
            let choose_greedy = |code: u64| -> u64 {
                let a = codes.get(&code).map_or(0, |&r| q.argmax(r));
                if !used.contains(&actions[a]) {
                    used.push(actions[a].clone());
                }
                a as u64
            };
            let tried = |code: u64, a: u64| codes.get(&code).is_some_and(|&r| updated[r * n_a + a as usize]);
            rollout_actions(env, &actions, choose_greedy, tried)
        };
        intervals += greedy.intervals as u64;
        let protected: &[Levels] = if self.qdsega.ga.keep_greedy { &used } else { &[] };
        let next = ga::next_population(
            &self.qdsega.ga,
            &state.population,
            &individual_fitness,
            TORQUE_LEVELS,
            protected,
            &vec![0u8; env.n_joints()],
            &mut state.rng_ga,
        );
        let population = std::mem::replace(&mut state.population, next);
        state.generation += 1;
        TorqueGeneration {
            generation: state.generation,
            population,
            actions,
            states: table.codes.clone(),
            q,
            usage,
            fitness,
            individual_fitness,
            greedy,
            intervals,
            mean_episode_progress: progress_sum / lp.episodes.max(1) as f64,
            diverged,
        }
    }

    /// Runs every generation on `env` with `seed`.
    pub fn learn(&self, env: &mut TorqueSnake, seed: u64) -> TorqueOutcome {
        self.learn_observed(env, seed, |_| {})
    }

    /// Runs every generation, handing each to `observe`.
    pub fn learn_observed(
        &self,
        env: &mut TorqueSnake,
        seed: u64,
        mut observe: impl FnMut(&TorqueGeneration),
    ) -> TorqueOutcome {
        let mut state = self.start(env, seed);
        let generations = self.qdsega.ga.generations;
        let mut out = TorqueOutcome::empty(Some(0));
        let mut visited = IntMap::<u64, ()>::default();
        for _ in 0..generations {
            let g = self.generation(env, &mut state);
            out.entries = out.entries.max(g.q.size() as u64);
            for &c in &g.states {
                visited.entry(c).or_insert(());
            }
            out.intervals += g.intervals;
            out.episodes += self.qdsega.learning.episodes as u64;
            out.diverged += g.diverged;
            out.curve
                .push((out.intervals as f64 * env.params().interval, g.greedy.progress));
            out.late_episode_progress = g.mean_episode_progress;
            out.behaviour = g.greedy.clone();
            out.generations = Some(g.generation);
            observe(&g);
        }
        out.states = visited.len() as u64;
        out.max_torque = env.max_torque_applied();
        out
    }
}

/// [`rollout`] over the actions of a population: `choose` returns an action index.
fn rollout_actions(
    env: &mut TorqueSnake,
    actions: &[Levels],
    mut choose: impl FnMut(u64) -> u64,
    tried: impl Fn(u64, u64) -> bool,
) -> TorqueBehaviour {
    // `rollout` steps by base-3 action codes; translate the index into its phenotype's code.
    let codes: Vec<u64> = actions
        .iter()
        .map(|l| super::tabular::code(l, TORQUE_LEVELS as u64))
        .collect();
    let index_of = |code: u64| codes.iter().position(|&c| c == code).unwrap_or(0) as u64;
    rollout(env, |s| codes[choose(s) as usize], |s, c| tried(s, index_of(c)))
}
