//! The environment every learner sees: the body behind a step meter and the task behind a
//! goal watch, sharing one tally.
//!
//! # Budget accounting
//!
//! Every move a learner asks the lower agents to try is one environment step, realised or
//! penalised ([`Meter`] counts every [`Body::try_move`]). Moves tried while the learner only
//! *evaluates* its greedy policy (a measurement that changes nothing it learns) are counted
//! apart, as evaluation moves, and not against the budget; QDSEGA's own greedy rollout of
//! every generation is part of its algorithm (its actions are kept by the GA) and counts as
//! steps. A learner checks [`Env::remaining`] before every step, so no run exceeds its
//! budget (test `bodyimage::every_attempted_move_counts_and_no_learner_exceeds_its_budget`).
//!
//! # Goals
//!
//! [`Watch`] passes every goal test to the task and records the step count at the first
//! goal it sees (in a learning episode or an evaluation) and the best progress (tip height
//! over the arm's length) of any state tested.

use std::cell::Cell;
use std::rc::Rc;

use crate::handstand::work::{self, Work};
use qdsega::engine::{Body, Levels, MoveResult, Reward, Task};

/// What the meter and the watch count, shared between them.
#[derive(Debug)]
pub struct Tally {
    steps: Cell<u64>,
    eval_moves: Cell<u64>,
    evaluating: Cell<bool>,
    first_goal: Cell<Option<u64>>,
    best_progress: Cell<f64>,
}

impl Tally {
    /// Environment steps taken.
    pub fn steps(&self) -> u64 {
        self.steps.get()
    }
}

impl Default for Tally {
    fn default() -> Self {
        Self {
            steps: Cell::new(0),
            eval_moves: Cell::new(0),
            evaluating: Cell::new(false),
            first_goal: Cell::new(None),
            best_progress: Cell::new(f64::NEG_INFINITY),
        }
    }
}

/// The body with every tried move counted.
pub struct Meter<B> {
    inner: B,
    tally: Rc<Tally>,
}

impl<B> Meter<B> {
    /// The wrapped body.
    pub fn inner(&self) -> &B {
        &self.inner
    }
}

impl<B: Body> Body for Meter<B> {
    type Physical = B::Physical;

    fn n_joints(&self) -> usize {
        self.inner.n_joints()
    }

    fn levels(&self) -> usize {
        self.inner.levels()
    }

    fn initial(&self) -> (Levels, B::Physical) {
        self.inner.initial()
    }

    fn try_move(&mut self, current: &[u8], physical: &B::Physical, desired: &[u8]) -> MoveResult<B::Physical> {
        let t = &self.tally;
        if t.evaluating.get() {
            t.eval_moves.set(t.eval_moves.get() + 1);
        } else {
            t.steps.set(t.steps.get() + 1);
        }
        work::add(Work::EnvSteps, 1);
        self.inner.try_move(current, physical, desired)
    }
}

/// Lets the engine drive a borrowed meter.
impl<B: Body> Body for &mut Meter<B> {
    type Physical = B::Physical;

    fn n_joints(&self) -> usize {
        (**self).n_joints()
    }

    fn levels(&self) -> usize {
        (**self).levels()
    }

    fn initial(&self) -> (Levels, B::Physical) {
        (**self).initial()
    }

    fn try_move(&mut self, current: &[u8], physical: &B::Physical, desired: &[u8]) -> MoveResult<B::Physical> {
        (**self).try_move(current, physical, desired)
    }
}

/// How far a state is toward the goal (for the record only; no learner reads it).
pub type TaskProgress = Box<dyn Fn(&[u8]) -> f64>;

/// The task with every goal test watched.
pub struct Watch<T> {
    inner: T,
    tally: Rc<Tally>,
    progress: TaskProgress,
}

impl<T> Watch<T> {
    fn seen(&self, levels: &[u8], goal: bool) {
        let t = &self.tally;
        let p = (self.progress)(levels);
        if p > t.best_progress.get() {
            t.best_progress.set(p);
        }
        if goal && t.first_goal.get().is_none() {
            t.first_goal.set(Some(t.steps.get()));
        }
    }
}

impl<B: Body, T: Task<B>> Task<Meter<B>> for Watch<T> {
    fn reward(&self, from: &B::Physical, to: &B::Physical, to_levels: &[u8]) -> Reward {
        self.inner.reward(from, to, to_levels)
    }

    fn is_goal(&self, levels: &[u8], physical: &B::Physical) -> bool {
        let g = self.inner.is_goal(levels, physical);
        self.seen(levels, g);
        g
    }

    fn penalty_shaping(&self, from: &B::Physical, from_levels: &[u8]) -> f64 {
        self.inner.penalty_shaping(from, from_levels)
    }
}

/// Lets the engine use a borrowed watch on a borrowed meter.
impl<B: Body, T: Task<B>> Task<&mut Meter<B>> for &Watch<T> {
    fn reward(&self, from: &B::Physical, to: &B::Physical, to_levels: &[u8]) -> Reward {
        self.inner.reward(from, to, to_levels)
    }

    fn is_goal(&self, levels: &[u8], physical: &B::Physical) -> bool {
        let g = self.inner.is_goal(levels, physical);
        self.seen(levels, g);
        g
    }

    fn penalty_shaping(&self, from: &B::Physical, from_levels: &[u8]) -> f64 {
        self.inner.penalty_shaping(from, from_levels)
    }
}

/// A body, a task and a budget of environment steps, with their tally.
pub struct Env<B, T> {
    /// The metered body.
    pub body: Meter<B>,
    /// The watched task.
    pub task: Watch<T>,
    /// Environment steps a run may take.
    pub budget: u64,
    tally: Rc<Tally>,
}

impl<B: Body, T: Task<B>> Env<B, T> {
    /// `body` and `task` with `budget` steps; `progress` measures a state's progress.
    pub fn new(body: B, task: T, progress: TaskProgress, budget: u64) -> Self {
        let tally = Rc::new(Tally::default());
        let (initial, _) = body.initial();
        tally.best_progress.set(progress(&initial));
        Self {
            body: Meter {
                inner: body,
                tally: Rc::clone(&tally),
            },
            task: Watch {
                inner: task,
                tally: Rc::clone(&tally),
                progress,
            },
            budget,
            tally,
        }
    }

    /// Environment steps taken.
    pub fn steps(&self) -> u64 {
        self.tally.steps()
    }

    /// The shared tally (for a learner that lends the body and task to the engine).
    pub fn tally(&self) -> Rc<Tally> {
        Rc::clone(&self.tally)
    }

    /// Steps left in the budget.
    pub fn remaining(&self) -> u64 {
        self.budget.saturating_sub(self.steps())
    }

    /// Moves tried while evaluating (not counted as steps).
    pub fn eval_moves(&self) -> u64 {
        self.tally.eval_moves.get()
    }

    /// The step count at the first goal seen, if any.
    pub fn first_goal(&self) -> Option<u64> {
        self.tally.first_goal.get()
    }

    /// The best progress of any state tested (the initial state's at least).
    pub fn best_progress(&self) -> f64 {
        self.tally.best_progress.get()
    }

    /// Moves after this call are evaluation moves (`true`) or steps (`false`).
    pub fn set_evaluating(&self, on: bool) {
        self.tally.evaluating.set(on);
    }

    /// Tries `desired` from (`current`, `physical`): one step (or evaluation move).
    pub fn try_move(&mut self, current: &[u8], physical: &B::Physical, desired: &[u8]) -> MoveResult<B::Physical> {
        self.body.try_move(current, physical, desired)
    }

    /// The task's reward for a realised move.
    pub fn reward(&self, from: &B::Physical, to: &B::Physical, to_levels: &[u8]) -> Reward {
        self.task.inner.reward(from, to, to_levels)
    }

    /// The task's shaping of a penalty from (`from`, `from_levels`) (0 for the shipped
    /// tasks).
    pub fn penalty_shaping(&self, from: &B::Physical, from_levels: &[u8]) -> f64 {
        self.task.inner.penalty_shaping(from, from_levels)
    }

    /// The task's goal test, watched.
    pub fn is_goal(&self, levels: &[u8], physical: &B::Physical) -> bool {
        <Watch<T> as Task<Meter<B>>>::is_goal(&self.task, levels, physical)
    }

    /// Runs `f` with moves counted as evaluation moves.
    pub fn evaluating<R>(&mut self, f: impl FnOnce(&mut Self) -> R) -> R {
        self.set_evaluating(true);
        let r = f(self);
        self.set_evaluating(false);
        r
    }
}
