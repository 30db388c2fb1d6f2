//! (a) QDSEGA as shipped, behind the [`Learner`] trait: the engine ([`Qdsega`]) with the
//! shipped handstand config's `qdsega` parameters, driving the metered body.
//!
//! Every move the engine tries counts as a step, its per-generation greedy rollout
//! included (the GA keeps that rollout's actions). A generation runs only if it cannot
//! overrun the budget (at most `episodes × max_steps` learning moves and `max_steps`
//! greedy moves), so the run stops at its last generation or before the budget, whichever
//! comes first, and at the first generation whose greedy rollout reaches the goal. The
//! entries stored are the largest dense table N_s × N_a of the generations run.

use std::rc::Rc;

use super::env::{Env, Tally};
use super::learner::{Learner, LearnerOutcome};
use qdsega::engine::{Body, GenerationOutcome, Observer, ObserverError, Qdsega, QdsegaParams, RunState, Task};

/// QDSEGA with `params`.
///
/// [`Learner::learn`] panics if `params` are out of range or the body breaks the `Body`
/// contract (the engine's `QdsegaError`): the trait has no error, and its callers pass
/// validated configurations and the crate's own bodies.
#[derive(Debug, Clone)]
pub struct QdsegaLearner {
    /// The engine's parameters.
    pub params: QdsegaParams,
}

impl QdsegaLearner {
    /// The most steps one generation can take.
    pub fn worst_generation(&self) -> u64 {
        let lp = &self.params.learning;
        (lp.episodes as u64).saturating_mul(lp.max_steps as u64) + lp.max_steps as u64
    }
}

/// The learner's own accounting, as an observer of the engine: what each generation
/// cost and found, and when to stop (the budget would be overrun by one more generation,
/// or the greedy rollout reached the goal).
struct Accounting<'a> {
    tally: Rc<Tally>,
    worst: u64,
    budget: u64,
    episodes: u64,
    out: &'a mut LearnerOutcome,
    done: bool,
}

impl<B> Observer<B> for Accounting<'_> {
    fn observe(&mut self, g: &GenerationOutcome, _state: &RunState) -> Result<(), ObserverError> {
        let out = &mut *self.out;
        out.generations = Some(out.generations.unwrap_or(0) + 1);
        out.entries = out.entries.max(g.record.q_size as u64);
        out.episodes += self.episodes;
        out.penalties += g.record.penalties;
        if g.record.greedy_goal {
            out.greedy_success_at = Some(self.tally.steps());
            out.greedy_moves = Some(g.behaviour.states.len().saturating_sub(1));
            self.done = true;
        }
        Ok(())
    }

    fn stop(&self, _state: &RunState) -> bool {
        self.done || self.tally.steps().saturating_add(self.worst) > self.budget
    }
}

impl Learner for QdsegaLearner {
    fn learn<B: Body, T: Task<B>>(&self, env: &mut Env<B, T>, seed: u64) -> LearnerOutcome {
        let mut out = LearnerOutcome {
            generations: Some(0),
            ..LearnerOutcome::default()
        };
        let mut accounting = Accounting {
            tally: env.tally(),
            worst: self.worst_generation(),
            budget: env.budget,
            episodes: self.params.learning.episodes as u64,
            out: &mut out,
            done: false,
        };
        // The learners' parameters come from validated configs and their bodies keep the
        // Body contract, so the engine refuses neither (`Learner::learn` has no error).
        let mut q = Qdsega::new(&mut env.body, &env.task, self.params.clone(), seed)
            .expect("a validated QDSEGA configuration on a body that keeps its contract");
        // The accounting observer never fails.
        let _ = q.run(&mut [&mut accounting]);
        out
    }
}
