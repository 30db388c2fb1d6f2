//! (a) QDSEGA as shipped, behind the [`Learner`] trait: the engine ([`Qdsega`]) with the
//! shipped handstand config's `qdsega` parameters, driving the metered body.
//!
//! Every move the engine tries counts as a step, its per-generation greedy rollout
//! included (the GA keeps that rollout's actions). A generation runs only if it cannot
//! overrun the budget (at most `episodes × max_steps` learning moves and `max_steps`
//! greedy moves), so the run stops at its last generation or before the budget, whichever
//! comes first, and at the first generation whose greedy rollout reaches the goal. The
//! entries stored are the largest dense table N_s × N_a of the generations run.

use super::env::Env;
use super::learner::{Learner, Outcome};
use crate::engine::{Body, Qdsega, QdsegaParams, Task};

/// QDSEGA with `params`.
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

impl Learner for QdsegaLearner {
    fn learn<B: Body, T: Task<B>>(&self, env: &mut Env<B, T>, seed: u64) -> Outcome {
        let worst = self.worst_generation();
        let budget = env.budget;
        let tally = env.tally();
        let mut out = Outcome {
            generations: Some(0),
            ..Outcome::default()
        };
        let mut q = Qdsega::new(&mut env.body, &env.task, self.params.clone(), seed);
        let mut generations = 0;
        while !q.finished() && tally.steps().saturating_add(worst) <= budget {
            let g = q.generation();
            generations += 1;
            out.entries = out.entries.max(g.record.q_size as u64);
            out.episodes += self.params.learning.episodes as u64;
            out.penalties += g.record.penalties;
            if g.record.greedy_goal {
                out.greedy_success_at = Some(tally.steps());
                out.greedy_moves = Some(g.behaviour.states.len().saturating_sub(1));
                break;
            }
        }
        out.generations = Some(generations);
        out
    }
}
