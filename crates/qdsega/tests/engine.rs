//! Integration tests of the upper agent (spec/engine.md) on a toy body.

use qdsega::engine::{
    Body, Exploration, GaParams, LearningParams, MoveResult, QInit, QState, Qdsega, QdsegaParams, Reward, RunState,
    Space, Task,
};
use qdsega::qtable::QTable;

/// Two joints with 5 levels each; a move is realised iff it changes the levels by at most 2
/// in total (L1), else the lower agents answer with a penalty; the goal is [4, 4].
#[derive(Clone)]
struct Grid;

impl Body for Grid {
    type Physical = Vec<u8>;
    fn n_joints(&self) -> usize {
        2
    }
    fn levels(&self) -> usize {
        5
    }
    fn initial(&self) -> (Vec<u8>, Vec<u8>) {
        (vec![0, 0], vec![0, 0])
    }
    fn try_move(&mut self, current: &[u8], _p: &Vec<u8>, desired: &[u8]) -> MoveResult<Vec<u8>> {
        let d: i32 = current
            .iter()
            .zip(desired)
            .map(|(a, b)| (i32::from(*a) - i32::from(*b)).abs())
            .sum();
        if d <= 2 {
            MoveResult::Realised(desired.to_vec())
        } else {
            MoveResult::Penalty
        }
    }
}

struct Corner {
    shaping: f64,
}

impl Task<Grid> for Corner {
    fn reward(&self, from: &Vec<u8>, to: &Vec<u8>, _l: &[u8]) -> Reward {
        let h = |v: &Vec<u8>| f64::from(v[0] + v[1]) / 8.0;
        Reward {
            task: if to == &vec![4, 4] { 1.0 } else { 0.0 },
            shaping: self.shaping * (h(to) - h(from)),
        }
    }
    fn is_goal(&self, levels: &[u8], _p: &Vec<u8>) -> bool {
        levels == [4, 4]
    }
}

fn params(generations: usize) -> QdsegaParams {
    QdsegaParams {
        learning: LearningParams {
            episodes: 50,
            max_steps: 10,
            ..Default::default()
        },
        ga: GaParams {
            population: 30,
            generations,
            mutation_rate: 0.3,
            ..Default::default()
        },
    }
}

#[test]
fn same_seed_same_records() {
    // ENG.R5: the same seed and parameters give identical records and populations.
    let run = |seed| {
        let mut q = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(6), seed).unwrap();
        q.run(&mut []).unwrap();
        q.state().clone()
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3).population, run(4).population);
}

#[test]
fn resume_equals_uninterrupted() {
    // ENG.R4: saving the state after generation 3 (through RON, as the checkpoint does) and
    // resuming gives the same final state as running straight through.
    let mut straight = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(7), 11).unwrap();
    straight.run(&mut []).unwrap();

    let mut first = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(7), 11).unwrap();
    for _ in 0..3 {
        first.generation();
    }
    let text = ron::to_string(first.state()).unwrap();
    let state: RunState = ron::from_str(&text).unwrap();
    let mut resumed = Qdsega::resume(Grid, Corner { shaping: 1.0 }, params(7), state).unwrap();
    resumed.run(&mut []).unwrap();
    assert_eq!(resumed.state(), straight.state());
}

#[test]
fn inherited_q_resumes_and_changes_the_run() {
    // ENG.R11: with `QInit::Inherit` the last table is part of the resumable state (a run
    // resumed through RON after generation 3 equals the uninterrupted one), the default
    // keeps none, and inheriting changes what is learned.
    let inherit = || {
        let mut p = params(7);
        p.learning.q_init = QInit::Inherit;
        p
    };
    let mut straight = Qdsega::new(Grid, Corner { shaping: 1.0 }, inherit(), 11).unwrap();
    straight.run(&mut []).unwrap();
    assert!(straight.state().carried.is_some());

    let mut first = Qdsega::new(Grid, Corner { shaping: 1.0 }, inherit(), 11).unwrap();
    for _ in 0..3 {
        first.generation();
    }
    let text = ron::to_string(first.state()).unwrap();
    let state: RunState = ron::from_str(&text).unwrap();
    let mut resumed = Qdsega::resume(Grid, Corner { shaping: 1.0 }, inherit(), state).unwrap();
    resumed.run(&mut []).unwrap();
    assert_eq!(resumed.state(), straight.state());

    let mut fresh = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(7), 11).unwrap();
    fresh.run(&mut []).unwrap();
    assert!(fresh.state().carried.is_none());
    assert_ne!(fresh.state().records, straight.state().records);
}

#[test]
fn usage_counts_sum_to_steps_and_gain_counts_task_reward_only() {
    // ENG.R3 and ENG.R7: Σ N_u = steps; the gain is task reward per step, so with the goal
    // out of reach (no individual can reach [4, 4] from [0, 0] in one generation unless the
    // population holds a path) shaping alone never makes it positive.
    let mut q = Qdsega::new(Grid, Corner { shaping: 5.0 }, params(1), 2).unwrap();
    let out = q.generation();
    assert_eq!(out.usage.iter().sum::<u64>(), out.record.steps);
    let goal_reachable = out.record.goal_episodes > 0;
    assert_eq!(out.record.gain > 0.0, goal_reachable, "{:?}", out.record);
    assert_eq!(out.record.q_size, out.record.q_states * out.record.q_actions);
}

#[test]
fn penalties_end_trials_and_are_learned() {
    // ENG.R2: an action the body cannot realise from the initial state gets Q < 0 there and
    // every penalty ends its trial (so penalties ≤ episodes).
    let mut q = Qdsega::new(Grid, Corner { shaping: 0.0 }, params(1), 5).unwrap();
    let out = q.generation();
    assert!(out.record.penalties <= 50);
    for (a, levels) in out.space.actions.iter().enumerate() {
        let d: u32 = levels.iter().map(|&l| u32::from(l)).sum();
        if d > 2 && out.usage[a] > 0 {
            // Used from somewhere; from the initial state it can only have been penalised.
            assert!(
                out.q.get(0, a) <= 0.0,
                "action {levels:?} from the start: {}",
                out.q.get(0, a)
            );
        }
    }
}

#[test]
fn the_toy_task_is_learned() {
    // ENG.R8: on the toy grid (four realisable moves from [0, 0] to [4, 4], none of them in
    // the first population), the GA brings the needed actions into the subset and the
    // learner uses them: some generation's episodes reach the goal within 15 generations for
    // most seeds — a smoke test that learning and structuring work together.
    let solved = (0..10u64)
        .filter(|&seed| {
            let mut q = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(15), seed).unwrap();
            q.run(&mut []).unwrap();
            q.state().records.iter().any(|r| r.goal_episodes > 0)
        })
        .count();
    assert!(solved >= 7, "solved {solved} of 10");
}

/// Reports, for the lens test, whether a grid move would be realised (the body's own rule),
/// counting nothing the learner sees.
struct GridOracle;

impl qdsega::engine::MoveOracle for GridOracle {
    fn realised(&mut self, from: &[u8], to: &[u8]) -> bool {
        let d: i32 = from
            .iter()
            .zip(to)
            .map(|(a, b)| (i32::from(*a) - i32::from(*b)).abs())
            .sum();
        d <= 2
    }
    fn is_goal(&self, levels: &[u8]) -> bool {
        levels == [4, 4]
    }
    fn progress(&self, levels: &[u8]) -> f64 {
        f64::from(levels[0] + levels[1])
    }
}

struct GridLens;

impl qdsega::engine::Lens for GridLens {
    fn diagnose(
        &mut self,
        space: &qdsega::engine::Space,
        _b: &qdsega::engine::Behaviour,
    ) -> qdsega::engine::SubsetDiagnosis {
        qdsega::engine::lens::closed_subset(space, &mut GridOracle)
    }
}

#[test]
fn the_lens_changes_no_learning_result() {
    // ENG.R13: a run watched by the lens equals the same run without it in every record
    // (but the lens's columns), every population and both random streams.
    let mut plain = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(8), 21).unwrap();
    plain.run(&mut []).unwrap();
    let mut watched = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(8), 21)
        .unwrap()
        .with_lens(Box::new(GridLens));
    watched.run(&mut []).unwrap();
    let (a, b) = (plain.state(), watched.state());
    assert!(b.records.iter().all(|r| r.subset.is_some()));
    let stripped: Vec<_> = b
        .records
        .iter()
        .cloned()
        .map(|mut r| {
            r.subset = None;
            r
        })
        .collect();
    assert_eq!(a.records, stripped);
    assert_eq!(
        (&a.population, &a.rng_ga, &a.rng_learning),
        (&b.population, &b.rng_ga, &b.rng_learning)
    );
    // LENS.R3: the executor adds the entries Q-learning updated (at least one, at most one a
    // step and at most the table) and the actions no episode used.
    for r in &b.records {
        let d = r.subset.unwrap();
        assert!(d.q_visited >= 1 && d.q_visited as u64 <= r.steps && d.q_visited as usize <= r.q_size);
        assert!(d.unused_actions as usize <= r.q_actions);
        let used = r.q_actions - d.unused_actions as usize;
        assert!(used >= 1 && used as u64 <= r.steps);
    }
}

/// Stops the run once `after` generations are done.
struct StopAfter {
    after: usize,
}

impl<B> qdsega::engine::Observer<B> for StopAfter {
    fn stop(&self, state: &RunState) -> bool {
        state.generation >= self.after
    }
}

#[test]
fn observers_stop_a_run_and_a_checkpoint_resumes_it() {
    // ENG.R16: an observer that asks to stop ends the run before its next generation; the
    // checkpoint observer saves the state after every generation before its `until` with
    // what it keeps of the body, and loading it (refused under another tag) and resuming
    // gives the uninterrupted run's final state.
    use qdsega::engine::observers::Checkpoint;
    let mut stopped = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(7), 11).unwrap();
    stopped.run(&mut [&mut StopAfter { after: 2 }]).unwrap();
    assert_eq!((stopped.state().generation, stopped.state().records.len()), (2, 2));

    let mut straight = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(7), 11).unwrap();
    straight.run(&mut []).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cp.ron");
    let mut saver = Checkpoint::new(&path, "tag", 5, |_: &Grid| 42u32);
    let mut saved_run = Qdsega::new(Grid, Corner { shaping: 1.0 }, params(7), 11).unwrap();
    saved_run.run(&mut [&mut saver]).unwrap();
    assert_eq!(saved_run.state(), straight.state());
    let saved = saver.load::<u32>().unwrap().expect("a checkpoint");
    assert_eq!((saved.state.generation, saved.body), (4, 42));
    let other = Checkpoint::new(&path, "another", 5, |_: &Grid| 0u32);
    assert!(other
        .load::<u32>()
        .unwrap_err()
        .to_string()
        .contains("another config or seed"));
    let mut resumed = Qdsega::resume(Grid, Corner { shaping: 1.0 }, params(7), saved.state).unwrap();
    resumed.run(&mut []).unwrap();
    assert_eq!(resumed.state(), straight.state());
}

/// One joint, three levels, always realised; the physical state remembers the level
/// before the current one, and a move earns 1 iff it goes back to that level.
struct Memory;
impl Body for Memory {
    type Physical = (u8, u8);
    fn n_joints(&self) -> usize {
        1
    }
    fn levels(&self) -> usize {
        3
    }
    fn initial(&self) -> (Vec<u8>, (u8, u8)) {
        (vec![0], (0, 0))
    }
    fn try_move(&mut self, _c: &[u8], p: &(u8, u8), d: &[u8]) -> MoveResult<(u8, u8)> {
        MoveResult::Realised((p.1, d[0]))
    }
}
struct Back;
impl Task<Memory> for Back {
    fn reward(&self, from: &(u8, u8), to: &(u8, u8), _l: &[u8]) -> Reward {
        Reward {
            task: if to.1 == from.0 && to.1 != from.1 { 1.0 } else { 0.0 },
            shaping: 0.0,
        }
    }
    fn is_goal(&self, _l: &[u8], _p: &(u8, u8)) -> bool {
        false
    }
}

/// The learned table of one generation on `Memory` (α = 1, γ = 0, random exploration,
/// the population every level).
fn learned(state: QState) -> (Space, QTable) {
    let params = QdsegaParams {
        learning: LearningParams {
            alpha: 1.0,
            gamma: 0.0,
            exploration: Exploration::EpsilonGreedy { epsilon: 1.0 },
            episodes: 300,
            max_steps: 6,
            state,
            ..Default::default()
        },
        ga: GaParams {
            population: 3,
            generations: 1,
            elite: 0,
            ..Default::default()
        },
    };
    let run = RunState {
        generation: 0,
        population: vec![vec![0], vec![1], vec![2]],
        rng_ga: qdsega::rng::stream(3, 0),
        rng_learning: qdsega::rng::stream(3, 1),
        records: Vec::new(),
        carried: None,
        behaviour: None,
    };
    let out = Qdsega::resume(Memory, Back, params, run).unwrap().generation();
    (out.space, out.q)
}

#[test]
fn last_two_tells_apart_what_the_levels_reached_cannot() {
    // ENG.R20: a move's reward depends on the level before the current one. With α = 1,
    // γ = 0 every entry of a LastTwo table is the reward of its (previous, current,
    // action), exactly, and the table has 3² states; a Reached table (3 states) holds
    // only the last reward seen, which for some entry contradicts the previous state.
    let reward = |p: usize, c: usize, a: usize| if a == p && a != c { 1.0 } else { 0.0 };
    let (space, q) = learned(QState::LastTwo);
    assert_eq!(q.n_states(), 9);
    for s in 0..9 {
        let (p, c) = QState::LastTwo.interior(3, s);
        for a in 0..3 {
            let t = space.state_of_action[a];
            assert_eq!(q.get(s, a), reward(p, c, t), "state ({p}, {c}) action {a}");
        }
    }
    let (space, q) = learned(QState::Reached);
    assert_eq!(q.n_states(), 3);
    let contradicted =
        (0..3).any(|c| (0..3).any(|a| (0..3).any(|p| q.get(c, a) != reward(p, c, space.state_of_action[a]))));
    assert!(contradicted);
}
