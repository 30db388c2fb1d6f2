//! Tabular Q-learning over an action space, with a sparse table ([`SparseQ`]): learners
//! (b) and (c).
//!
//! * (b) [`DesiredStates`] — the body image without structuring: an action is any desired
//!   interior state ($19^n$), realised by the lower agents or penalised, exactly as
//!   QDSEGA's actions, but all of them at once and no GA. The state is the configuration.
//! * (c) [`UnitSteps`] — no body image: an action moves every joint by −1, 0 or +1 level
//!   ($3^n$); a joint at the end of its range stays there (the target is clamped). The
//!   move is checked by the same stepping-motor lower agents ([`crate::handstand::arm::Arm::check_move`]
//!   through the body), and the same torque-limit penalty ends the trial. The state is the
//!   configuration: the learner must learn to drive its body and to solve the task at once.
//!
//! Both learn by eq. (1) with QDSEGA's α, γ, ε and penalty, the task's reward (goal reward,
//! potential shaping) and an episode of at most `episode_steps` steps from the initial
//! state; a penalty or the goal ends the episode. The greedy policy is evaluated (moves not
//! counted as steps, [`super::env`]) after every episode that reached the goal, after the
//! first episode that ends at or past every multiple of `eval_every` steps, and when the
//! budget is spent; the run stops at the first evaluation that reaches the goal.

use rand::Rng as _;

use super::env::Env;
use super::learner::{EvalEnd, Evaluation, Learner, LearnerOutcome, QParams};
use super::sparse::SparseQ;
use qdsega::engine::{Body, MoveResult, Task};
use qdsega::rng::{self, Rng};

/// An action space over configurations.
pub trait ActionSpace {
    /// The number of actions.
    fn count(&self) -> u64;
    /// Writes into `out` the desired state action `a` orders from `current`.
    fn target(&self, current: &[u8], a: u64, out: &mut Vec<u8>);
}

/// (b): every desired state; action `a` is the configuration whose code is `a`.
#[derive(Debug, Clone, Copy)]
pub struct DesiredStates {
    /// Joints.
    pub n: usize,
    /// Levels per joint.
    pub levels: usize,
}

impl ActionSpace for DesiredStates {
    fn count(&self) -> u64 {
        power(self.levels as u64, self.n)
    }

    fn target(&self, _current: &[u8], a: u64, out: &mut Vec<u8>) {
        decode(a, self.levels as u64, self.n, out);
    }
}

/// (c): unit joint steps; digit `d` of `a` (base 3, joint 1 most significant) moves its
/// joint by `d − 1` levels, clamped to the range.
#[derive(Debug, Clone, Copy)]
pub struct UnitSteps {
    /// Joints.
    pub n: usize,
    /// Levels per joint.
    pub levels: usize,
}

impl ActionSpace for UnitSteps {
    fn count(&self) -> u64 {
        power(3, self.n)
    }

    fn target(&self, current: &[u8], a: u64, out: &mut Vec<u8>) {
        decode(a, 3, self.n, out);
        let top = self.levels.saturating_sub(1) as i16;
        for (o, &c) in out.iter_mut().zip(current) {
            let v = i16::from(c) + i16::from(*o) - 1;
            *o = v.clamp(0, top) as u8;
        }
    }
}

pub use crate::codes::{code, decode, power};

/// Tabular Q-learning over `space`.
#[derive(Debug, Clone)]
pub struct Tabular<S> {
    /// The action space.
    pub space: S,
    /// Shared Q-learning parameters.
    pub q: QParams,
    /// Most steps per episode (and per evaluation rollout).
    pub episode_steps: usize,
    /// Evaluate the greedy policy at least every this many steps.
    pub eval_every: u64,
    /// The random stream of the run's seed.
    pub stream: u64,
}

impl<S: ActionSpace> Tabular<S> {
    /// The greedy rollout on `q` ([`SparseQ::greedy`]) from the initial state.
    fn evaluate<B: Body, T: Task<B>>(&self, env: &mut Env<B, T>, q: &SparseQ, levels: u64) -> Evaluation {
        env.evaluating(|env| {
            let (mut s_levels, mut phys) = env.body.initial();
            let mut desired = Vec::with_capacity(s_levels.len());
            let mut untried = 0;
            for moves in 1..=self.episode_steps {
                let s = code(&s_levels, levels);
                let a = q.greedy(s);
                untried += usize::from(!q.is_stored(s, a));
                self.space.target(&s_levels, a, &mut desired);
                let end = match env.try_move(&s_levels, &phys, &desired) {
                    MoveResult::Penalty => Some(EvalEnd::Penalty),
                    MoveResult::Realised(next) => {
                        let goal = env.is_goal(&desired, &next);
                        std::mem::swap(&mut s_levels, &mut desired);
                        phys = next;
                        goal.then_some(EvalEnd::Goal)
                    }
                };
                if let Some(end) = end {
                    return Evaluation { end, moves, untried };
                }
            }
            Evaluation {
                end: EvalEnd::Horizon,
                moves: self.episode_steps,
                untried,
            }
        })
    }
}

impl<S: ActionSpace> Learner for Tabular<S> {
    fn learn<B: Body, T: Task<B>>(&self, env: &mut Env<B, T>, seed: u64) -> LearnerOutcome {
        self.learn_exploring(env, seed, None)
    }
}

/// Draws one action code from a distribution over the actions (an exploration prior).
pub type Prior<'a> = &'a mut dyn FnMut(&mut Rng) -> u64;

impl<S: ActionSpace> Tabular<S> {
    /// Learns as [`Learner::learn`]; with a `prior`, every exploring draw — the ε-random
    /// action and the choice among the unvisited actions of a greedy tie — comes from it
    /// instead of the uniform distribution ([`SparseQ::explore_greedy_with`]). Without one
    /// the draws, and so the run, are exactly [`Learner::learn`]'s.
    pub fn learn_exploring<B: Body, T: Task<B>>(
        &self,
        env: &mut Env<B, T>,
        seed: u64,
        mut prior: Option<Prior<'_>>,
    ) -> LearnerOutcome {
        let mut rng: Rng = rng::stream(seed, self.stream);
        let levels = env.body.levels() as u64;
        let mut q = SparseQ::new(self.space.count());
        let mut out = LearnerOutcome::default();
        let eval_every = self.eval_every.max(1);
        let mut next_eval = eval_every;
        let (initial, initial_phys) = env.body.initial();
        let mut desired = Vec::with_capacity(initial.len());
        while env.remaining() > 0 {
            out.episodes += 1;
            let mut s_levels = initial.clone();
            let mut phys = initial_phys.clone();
            let mut s = code(&s_levels, levels);
            let mut reached = false;
            for _ in 0..self.episode_steps {
                if env.remaining() == 0 {
                    break;
                }
                let a = match prior.as_mut() {
                    None => {
                        if rng.random_bool(self.q.epsilon) {
                            rng.random_range(0..q.actions())
                        } else {
                            q.explore_greedy(s, &mut rng)
                        }
                    }
                    Some(draw) => {
                        if rng.random_bool(self.q.epsilon) {
                            draw(&mut rng)
                        } else {
                            q.explore_greedy_with(s, &mut rng, &mut **draw)
                        }
                    }
                };
                self.space.target(&s_levels, a, &mut desired);
                match env.try_move(&s_levels, &phys, &desired) {
                    MoveResult::Penalty => {
                        // `+ 0.0` for the shipped tasks: the penalty bit for bit.
                        let r = self.q.penalty + env.penalty_shaping(&phys, &s_levels);
                        q.update(s, a, r, None, self.q.alpha, self.q.gamma);
                        out.penalties += 1;
                        break;
                    }
                    MoveResult::Realised(next) => {
                        let r = env.reward(&phys, &next, &desired);
                        let goal = env.is_goal(&desired, &next);
                        let s2 = code(&desired, levels);
                        q.update(s, a, r.total(), (!goal).then_some(s2), self.q.alpha, self.q.gamma);
                        std::mem::swap(&mut s_levels, &mut desired);
                        phys = next;
                        s = s2;
                        if goal {
                            reached = true;
                            break;
                        }
                    }
                }
            }
            let due = env.steps() >= next_eval || env.remaining() == 0;
            if reached || due {
                while next_eval <= env.steps() {
                    next_eval += eval_every;
                }
                let e = self.evaluate(env, &q, levels);
                out.last_eval = Some(e);
                if e.end == EvalEnd::Goal {
                    out.greedy_success_at = Some(env.steps());
                    out.greedy_moves = Some(e.moves);
                    break;
                }
            }
        }
        out.entries = q.entries();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn action_codes_decode_to_their_targets() {
        // BI.R6: desired-state action a is the configuration of code a (base 19, joint 1
        // first); unit-step action digits 0/1/2 move a joint by −1/0/+1, clamped at the
        // range ends.
        let b = DesiredStates { n: 2, levels: 19 };
        let mut out = Vec::new();
        b.target(&[0, 0], 19 * 3 + 7, &mut out);
        assert_eq!(out, vec![3, 7]);
        assert_eq!(code(&out, 19), 64);
        assert_eq!(b.count(), 361);
        let c = UnitSteps { n: 3, levels: 19 };
        assert_eq!(c.count(), 27);
        // digits (2, 0, 1): +1, −1, 0.
        c.target(&[5, 0, 18], 2 * 9 + 1, &mut out);
        assert_eq!(out, vec![6, 0, 18]);
        c.target(&[5, 3, 18], 2 * 9 + 2 * 3 + 2, &mut out);
        assert_eq!(out, vec![6, 4, 18]);
    }
}
