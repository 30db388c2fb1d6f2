//! The generation loop of the upper agent (the paper's Fig. 3).
//!
//! One generation: population → distinct phenotypes (the actions) → Q-table whose states
//! are the initial state plus the states the actions lead to (§4.7) → Q-learning episodes
//! with eq. (1), a penalty ending the trial → fitness of every action by eqs. (2)–(6) with
//! this generation's usage counts → selection and reproduction → the next population.
//!
//! All randomness comes from two ChaCha streams of the run's seed (GA and learning), held
//! in [`RunState`] so that a run saved after any generation and resumed continues exactly
//! as an uninterrupted one would.

use super::body::{Body, Levels, MoveResult, Task};
use super::contract::{self, QdsegaError};
use super::explore::choose;
use super::ga;
use super::lens::Lens;
use super::observers::{Observer, ObserverError};
use super::params::{GaParams, QInit, QdsegaParams};
use super::record::{GenerationOutcome, GenerationRecord, RunState};
use super::space::{Behaviour, Space};
use super::state;
use crate::equations::{eq1_update, eq23_normalise, eq4_fit_q, eq5_fit_u, eq6_fitness};
use crate::qtable::QTable;
use crate::rng;

/// Stream numbers of a run's generators (split by purpose, never by thread).
const STREAM_GA: u64 = 0;
const STREAM_LEARNING: u64 = 1;

/// The upper agent driving `body` on `task`.
pub struct Qdsega<B: Body, T: Task<B>> {
    /// The lower agents.
    pub body: B,
    /// The task.
    pub task: T,
    params: QdsegaParams,
    state: RunState,
    lens: Option<Box<dyn Lens>>,
}

/// What one generation's learning episodes left: the table, the usage counts N_u and the
/// tallies of its record.
struct Learned {
    q: QTable,
    usage: Vec<u64>,
    /// Entries updated (s · N_a + a), kept only when a lens watches the run.
    visited: Vec<bool>,
    steps: u64,
    penalties: u64,
    goals: u64,
    task_reward: f64,
}

impl<B: Body, T: Task<B>> Qdsega<B, T> {
    /// A new run from `seed`: the first population is drawn from the GA stream.
    ///
    /// # Errors
    /// [`QdsegaError::Params`] for a parameter out of range ([`Validate`]); another variant
    /// when the body breaks the [`Body`] contract: `levels()` outside 1..=256 (a level is a
    /// `u8`) or an initial state whose length is not `n_joints()` or whose levels are not
    /// below `levels()`.
    ///
    /// [`Validate`]: crate::config::Validate
    pub fn new(body: B, task: T, params: QdsegaParams, seed: u64) -> Result<Self, QdsegaError> {
        contract::check_new(&body, &params)?;
        let mut rng_ga = rng::stream(seed, STREAM_GA);
        let (initial, _) = body.initial();
        let population = ga::initial_population(&params.ga, &initial, body.levels(), &mut rng_ga);
        let state = RunState {
            generation: 0,
            population,
            rng_ga,
            rng_learning: rng::stream(seed, STREAM_LEARNING),
            records: Vec::new(),
            carried: None,
            behaviour: None,
        };
        Ok(Self {
            body,
            task,
            params,
            state,
            lens: None,
        })
    }

    /// Resumes a run from a saved state.
    ///
    /// # Errors
    /// Those of [`Qdsega::new`], and a state that does not fit the body and parameters: a
    /// population of another size than `ga.population`, an individual that is not an action
    /// of the body, or (with `QInit::Inherit`) a previous table of another size than its
    /// space.
    pub fn resume(body: B, task: T, params: QdsegaParams, state: RunState) -> Result<Self, QdsegaError> {
        contract::check_resume(&body, &params, &state)?;
        Ok(Self {
            body,
            task,
            params,
            state,
            lens: None,
        })
    }

    /// The same run with `lens` diagnosing every generation's closed subset (it fills
    /// [`GenerationRecord::subset`] and changes nothing else).
    pub fn with_lens(mut self, lens: Box<dyn Lens>) -> Self {
        self.lens = Some(lens);
        self
    }

    /// The resumable state.
    pub fn state(&self) -> &RunState {
        &self.state
    }

    /// The parameters.
    pub fn params(&self) -> &QdsegaParams {
        &self.params
    }

    /// The greedy behaviour of the last generation run, if any.
    pub fn final_behaviour(&self) -> Option<Behaviour> {
        self.state.behaviour.clone()
    }

    /// Whether every configured generation has run.
    pub fn finished(&self) -> bool {
        self.state.generation >= self.params.ga.generations
    }

    /// Runs the remaining generations; after each, every observer in turn is given the
    /// outcome ([`Observer::observe`], then [`Observer::observe_body`]). The run stops
    /// early when an observer asks ([`Observer::stop`]). Returns the last generation's
    /// outcome (`None` if none was run).
    ///
    /// # Errors
    /// The first observer's failure; the run stops there.
    pub fn run(&mut self, observers: &mut [&mut dyn Observer<B>]) -> Result<Option<GenerationOutcome>, ObserverError> {
        let mut last = None;
        while !self.finished() && !observers.iter().any(|o| o.stop(&self.state)) {
            let outcome = self.generation();
            for o in observers.iter_mut() {
                o.observe(&outcome, &self.state)?;
                o.observe_body(&outcome, &self.state, &self.body)?;
            }
            last = Some(outcome);
        }
        Ok(last)
    }

    /// Runs one generation and moves to the next population.
    ///
    /// The episode loop itself allocates nothing (only the body and the task may, e.g. the
    /// arm's memos as they grow), so its cost is the lower agents' and the equations'.
    pub fn generation(&mut self) -> GenerationOutcome {
        let lp = self.params.learning.clone();
        let (initial, initial_physical) = self.body.initial();
        let space = Space::new(&initial, &self.state.population);
        let n_a = space.actions.len();
        // Table states: the interior states, or pairs of them (`state.rs`).
        let n_q = lp.state.count(space.states.len());
        let Learned {
            q,
            usage,
            visited,
            steps,
            penalties,
            goals,
            task_reward,
        } = self.learn(&space, &initial_physical);

        // Fitness, eqs. (2)–(6).
        let q_norm = eq23_normalise::normalise(&q, lp.p);
        let w = eq4_fit_q::weights(lp.weights, n_q);
        let fit_q = eq4_fit_q::fit_q(&q_norm, &w);
        let fit_u = eq5_fit_u::fit_u(&usage);
        let fitness = eq6_fitness::fitness(&fit_q, &fit_u, lp.k_f);
        let individual_fitness: Vec<f64> = self
            .state
            .population
            .iter()
            .map(|g| space.action_index(g).map_or(0.0, |a| fitness[a]))
            .collect();

        let behaviour = self.greedy(&space, &q);
        let subset = self.lens.as_mut().map(|l| {
            let mut d = l.diagnose(&space, &behaviour);
            d.q_visited = visited.iter().filter(|&&v| v).count() as u32;
            d.unused_actions = usage.iter().filter(|&&u| u == 0).count() as u32;
            d
        });
        let greedy_gain = if behaviour.rewards.is_empty() {
            0.0
        } else {
            behaviour.rewards.iter().sum::<f64>() / behaviour.rewards.len() as f64
        };
        let record = GenerationRecord {
            generation: self.state.generation + 1,
            gain: if steps > 0 { task_reward / steps as f64 } else { 0.0 },
            greedy_gain,
            greedy_goal: behaviour.reached_goal,
            greedy_steps: behaviour.rewards.len() + usize::from(behaviour.penalised.is_some()),
            q_states: n_q,
            q_actions: n_a,
            q_size: q.size(),
            steps,
            penalties,
            goal_episodes: goals,
            best_fitness: fitness.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            mean_fitness: individual_fitness.iter().sum::<f64>() / individual_fitness.len().max(1) as f64,
            subset,
        };

        let protected: &[Levels] = if self.params.ga.keep_greedy {
            &behaviour.states[1..]
        } else {
            &[]
        };
        // The next population's size: `ga.population`, or as `ga.grow` says.
        let ga = &self.params.ga;
        let size = ga.grow.map_or(ga.population, |g| {
            g.next_size(
                self.state.population.len(),
                ga.population,
                record.gain,
                record.goal_episodes,
            )
        });
        let sized;
        let ga = if size == ga.population {
            ga
        } else {
            sized = GaParams {
                population: size,
                ..ga.clone()
            };
            &sized
        };
        let next = ga::next_population(
            ga,
            &self.state.population,
            &individual_fitness,
            self.body.levels(),
            protected,
            &initial,
            &mut self.state.rng_ga,
        );
        self.state.population = next;
        self.state.generation += 1;
        if self.params.learning.q_init == QInit::Inherit {
            self.state.carried = Some((space.clone(), q.clone()));
        }
        self.state.records.push(record.clone());
        self.state.behaviour = Some(behaviour.clone());
        GenerationOutcome {
            record,
            space,
            q,
            fitness,
            usage,
            behaviour,
        }
    }

    /// The generation's learning episodes on `space`, each from the initial state: eq. (1)
    /// after every move, a penalty or the goal ending the trial.
    fn learn(&mut self, space: &Space, initial_physical: &B::Physical) -> Learned {
        let lp = &self.params.learning;
        let (n_s, n_a) = (space.states.len(), space.actions.len());
        let n_q = lp.state.count(n_s);
        let mut q = match (lp.q_init, &self.state.carried) {
            (QInit::Inherit, Some((prev_space, prev))) => state::inherit(lp.state, prev_space, prev, space),
            _ => QTable::zeros(n_q, n_a),
        };
        let mut usage = vec![0u64; n_a];
        // Entries updated this generation (the "visited" size of the table), counted only
        // for the lens's record.
        let mut visited = vec![false; if self.lens.is_some() { n_q * n_a } else { 0 }];
        let (mut steps, mut penalties, mut goals, mut task_reward) = (0u64, 0u64, 0u64, 0.0f64);

        for _ in 0..lp.episodes {
            let mut s = 0usize;
            let mut physical = initial_physical.clone();
            for _ in 0..lp.max_steps {
                let a = choose(q.row(s), lp.exploration, &mut self.state.rng_learning);
                usage[a] += 1;
                if let Some(v) = visited.get_mut(s * n_a + a) {
                    *v = true;
                }
                steps += 1;
                let current = &space.states[lp.state.interior(n_s, s).1];
                match self.body.try_move(current, &physical, &space.actions[a]) {
                    MoveResult::Penalty => {
                        // `+ 0.0` for a task without penalty shaping: the penalty bit for bit.
                        let r = lp.penalty + self.task.penalty_shaping(&physical, current);
                        eq1_update::update(&mut q, s, a, r, None, lp.alpha, lp.gamma);
                        penalties += 1;
                        break;
                    }
                    MoveResult::Realised(next) => {
                        let r = self.task.reward(&physical, &next, &space.actions[a]);
                        task_reward += r.task;
                        let s2 = lp.state.next(n_s, s, space.state_of_action[a]);
                        let goal = self.task.is_goal(&space.actions[a], &next);
                        eq1_update::update(&mut q, s, a, r.total(), (!goal).then_some(s2), lp.alpha, lp.gamma);
                        physical = next;
                        s = s2;
                        if goal {
                            goals += 1;
                            break;
                        }
                    }
                }
            }
        }
        Learned {
            q,
            usage,
            visited,
            steps,
            penalties,
            goals,
            task_reward,
        }
    }

    /// The greedy rollout on `q` (ties: lowest action index, [`QTable::argmax`]).
    fn greedy(&mut self, space: &Space, q: &QTable) -> Behaviour {
        let (initial, mut physical) = self.body.initial();
        let mut b = Behaviour {
            states: vec![initial],
            rewards: Vec::new(),
            reached_goal: false,
            penalised: None,
        };
        let mut s = 0usize;
        for _ in 0..self.params.learning.max_steps {
            let a = q.argmax(s);
            let current = &space.states[self.params.learning.state.interior(space.states.len(), s).1];
            match self.body.try_move(current, &physical, &space.actions[a]) {
                MoveResult::Penalty => {
                    b.penalised = Some(space.actions[a].clone());
                    break;
                }
                MoveResult::Realised(next) => {
                    b.rewards
                        .push(self.task.reward(&physical, &next, &space.actions[a]).task);
                    s = self
                        .params
                        .learning
                        .state
                        .next(space.states.len(), s, space.state_of_action[a]);
                    b.states.push(space.actions[a].clone());
                    let goal = self.task.is_goal(&space.actions[a], &next);
                    physical = next;
                    if goal {
                        b.reached_goal = true;
                        break;
                    }
                }
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::body::Reward;
    use crate::engine::params::{GaParams, InitialPopulation, LearningParams};

    /// One joint, three levels; every move is realised; reaching level 2 is the goal.
    struct Line;
    impl Body for Line {
        type Physical = ();
        fn n_joints(&self) -> usize {
            1
        }
        fn levels(&self) -> usize {
            3
        }
        fn initial(&self) -> (Levels, ()) {
            (vec![0], ())
        }
        fn try_move(&mut self, _c: &[u8], _p: &(), _d: &[u8]) -> MoveResult<()> {
            MoveResult::Realised(())
        }
    }
    struct ToTwo;
    impl Task<Line> for ToTwo {
        fn reward(&self, _f: &(), _t: &(), to: &[u8]) -> Reward {
            Reward {
                task: if to == [2] { 1.0 } else { 0.0 },
                shaping: 0.0,
            }
        }
        fn is_goal(&self, levels: &[u8], _p: &()) -> bool {
            levels == [2]
        }
    }

    #[test]
    fn goal_is_terminal() {
        // ENG.R9, ENG.R10: with α = 1 the goal action's Q from the start is exactly the goal
        // reward (no bootstrap), and the goal state's row stays at its initial zero because
        // no trial goes on from the goal.
        let params = QdsegaParams {
            learning: LearningParams {
                alpha: 1.0,
                episodes: 50,
                ..Default::default()
            },
            ga: GaParams {
                population: 3,
                initial: InitialPopulation::Uniform,
                ..Default::default()
            },
        };
        let mut q = Qdsega::new(Line, ToTwo, params, 1).unwrap();
        // Force the population to hold every level.
        q.state.population = vec![vec![0], vec![1], vec![2]];
        let out = q.generation();
        let goal_action = out.space.action_index(&[2]).unwrap();
        let goal_state = out.space.state_of_action[goal_action];
        assert_eq!(out.q.get(0, goal_action), 1.0);
        assert!(
            out.q.row(goal_state).iter().all(|&v| v == 0.0),
            "goal row updated: {:?}",
            out.q.row(goal_state)
        );
    }

    /// A body of one joint with any number of levels and any initial levels.
    struct Wide(usize, Levels);
    impl Body for Wide {
        type Physical = ();
        fn n_joints(&self) -> usize {
            1
        }
        fn levels(&self) -> usize {
            self.0
        }
        fn initial(&self) -> (Levels, ()) {
            (self.1.clone(), ())
        }
        fn try_move(&mut self, _c: &[u8], _p: &(), _d: &[u8]) -> MoveResult<()> {
            MoveResult::Realised(())
        }
    }
    impl Task<Wide> for ToTwo {
        fn reward(&self, _f: &(), _t: &(), _to: &[u8]) -> Reward {
            Reward {
                task: 0.0,
                shaping: 0.0,
            }
        }
        fn is_goal(&self, _levels: &[u8], _p: &()) -> bool {
            false
        }
    }

    #[test]
    fn a_growing_population_grows_while_the_gain_is_0_and_then_keeps_or_returns() {
        // ENG.R28: with `ga.grow`, after a generation with gain 0 and no goal episode the
        // next population is ⌈factor × size⌉ up to `max`; after one with a goal episode it
        // keeps its size (`keep`) or returns to `population`; a saved state of a size in
        // [population, max] resumes. Without `grow` the size never changes.
        let grow = |keep| GaParams {
            population: 4,
            elite: 1,
            initial: InitialPopulation::Uniform,
            grow: Some(crate::engine::params::Growth {
                factor: 1.5,
                max: 10,
                keep,
            }),
            ..Default::default()
        };
        let params = |ga| QdsegaParams {
            learning: LearningParams {
                episodes: 5,
                ..Default::default()
            },
            ga,
        };
        let mut q = Qdsega::new(Wide(19, vec![0]), ToTwo, params(grow(false)), 3).unwrap();
        let sizes: Vec<usize> = (0..5)
            .map(|_| {
                q.generation();
                q.state.population.len()
            })
            .collect();
        assert_eq!(sizes, [6, 9, 10, 10, 10]);
        let state = q.state.clone();
        assert!(Qdsega::resume(Wide(19, vec![0]), ToTwo, params(grow(false)), state.clone()).is_ok());
        assert!(Qdsega::resume(
            Wide(19, vec![0]),
            ToTwo,
            params(GaParams {
                grow: None,
                ..grow(false)
            }),
            state
        )
        .is_err());
        for (keep, after) in [(false, 4), (true, 6)] {
            let mut q = Qdsega::new(Line, ToTwo, params(grow(keep)), 1).unwrap();
            q.state.population = vec![vec![1]; 6];
            q.state.population[0] = vec![2];
            let out = q.generation();
            assert!(out.record.goal_episodes > 0);
            assert_eq!(q.state.population.len(), after, "keep {keep}");
        }
        let mut fixed = Qdsega::new(
            Wide(19, vec![0]),
            ToTwo,
            params(GaParams {
                grow: None,
                ..grow(false)
            }),
            3,
        )
        .unwrap();
        fixed.generation();
        assert_eq!(fixed.state.population.len(), 4);
        let bad = GaParams {
            grow: Some(crate::engine::params::Growth {
                factor: 1.0,
                max: 10,
                keep: false,
            }),
            ..grow(false)
        };
        assert!(crate::config::Validate::validate(&bad)
            .unwrap_err()
            .to_string()
            .contains("grow.factor"));
        let small = GaParams {
            grow: Some(crate::engine::params::Growth {
                factor: 2.0,
                max: 3,
                keep: false,
            }),
            ..grow(false)
        };
        assert!(crate::config::Validate::validate(&small)
            .unwrap_err()
            .to_string()
            .contains("grow.max"));
    }

    #[test]
    fn a_body_beyond_256_levels_is_refused() {
        // ENG.R19: 256 levels is the most a level (a u8) holds; 0, 257 or more is an error
        // naming `levels()`, not a panic.
        let run = |n| Qdsega::new(Wide(n, vec![0]), ToTwo, QdsegaParams::default(), 1);
        assert_eq!(run(256).unwrap().state.population.len(), 100);
        for n in [0, 257, 1000] {
            let err = run(n).err().expect("refused");
            assert_eq!(err, QdsegaError::Levels(n));
            assert!(err.to_string().contains("outside 1..=256"), "{err}");
        }
    }

    #[test]
    fn a_body_with_a_wrong_initial_state_is_refused() {
        // ENG.R19: an initial state of another length than n_joints() or with a level not
        // below levels() is an error naming Body::initial(), not a panic.
        for initial in [vec![], vec![0, 0], vec![3]] {
            let err = Qdsega::new(Wide(3, initial.clone()), ToTwo, QdsegaParams::default(), 1)
                .err()
                .expect("refused");
            assert_eq!(
                err,
                QdsegaError::Initial {
                    initial,
                    n_joints: 1,
                    levels: 3
                }
            );
            assert!(err.to_string().starts_with("Body::initial() gives"), "{err}");
        }
    }

    #[test]
    fn parameters_out_of_range_are_refused() {
        // ENG.R25: `new` and `resume` validate the parameters: a value out of range is an
        // error naming its field, not a run.
        let mut params = QdsegaParams::default();
        params.ga.elite = params.ga.population + 1;
        let err = Qdsega::new(Line, ToTwo, params.clone(), 1).err().expect("refused");
        let QdsegaError::Params(range) = &err else {
            panic!("not a range error: {err}")
        };
        assert_eq!(range.field, "ga.elite");
        let state = Qdsega::new(Line, ToTwo, QdsegaParams::default(), 1).unwrap().state;
        let err = Qdsega::resume(Line, ToTwo, params, state).err().expect("refused");
        assert!(matches!(err, QdsegaError::Params(_)), "{err}");
    }

    #[test]
    fn a_saved_state_that_does_not_fit_is_refused() {
        // ENG.R26: `resume` refuses a state whose population has another size than
        // ga.population, holds an individual that is not an action of the body, or (with
        // Inherit) carries a table of another size than its space; the state it saved
        // itself resumes.
        let params = QdsegaParams {
            learning: LearningParams {
                q_init: QInit::Inherit,
                episodes: 5,
                ..Default::default()
            },
            ga: GaParams {
                population: 4,
                generations: 2,
                ..Default::default()
            },
        };
        let mut run = Qdsega::new(Line, ToTwo, params.clone(), 3).unwrap();
        run.generation();
        let saved = run.state.clone();
        assert!(Qdsega::resume(Line, ToTwo, params.clone(), saved.clone()).is_ok());
        let resume = |state: RunState| Qdsega::resume(Line, ToTwo, params.clone(), state).err();

        let mut short = saved.clone();
        short.population.pop();
        assert_eq!(resume(short), Some(QdsegaError::Population { len: 3, expected: 4 }));

        for (bad, index) in [(vec![3u8], 2), (vec![0, 0], 0)] {
            let mut state = saved.clone();
            state.population[index] = bad.clone();
            assert_eq!(
                resume(state),
                Some(QdsegaError::Individual {
                    index,
                    individual: bad,
                    n_joints: 1,
                    levels: 3
                })
            );
        }

        let mut wrong = saved.clone();
        let (space, _) = wrong.carried.clone().expect("Inherit keeps the table");
        wrong.carried = Some((
            space.clone(),
            QTable::zeros(space.states.len() + 1, space.actions.len()),
        ));
        let err = resume(wrong).expect("refused");
        assert!(matches!(err, QdsegaError::Carried { .. }), "{err}");
    }
}
