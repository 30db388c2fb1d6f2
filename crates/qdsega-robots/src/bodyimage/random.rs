//! (d) Random search: the floor. Episodes of at most `episode_steps` desired states drawn
//! uniformly from all $L^n$, from the initial state; a penalty or the goal ends the
//! episode. Nothing is learned and no table is stored. The first episode that reaches the
//! goal is the policy: it is replayed as an evaluation (moves not counted as steps) and,
//! the body being deterministic, its replay reaches the goal at the same step count.

use rand::Rng as _;

use super::env::Env;
use super::learner::{Learner, LearnerOutcome};
use qdsega::engine::{Body, MoveResult, Task};
use qdsega::rng;

/// Random desired states.
#[derive(Debug, Clone, Copy)]
pub struct RandomSearch {
    /// Most desired states per episode.
    pub episode_steps: usize,
    /// The random stream of the run's seed.
    pub stream: u64,
}

impl Learner for RandomSearch {
    fn learn<B: Body, T: Task<B>>(&self, env: &mut Env<B, T>, seed: u64) -> LearnerOutcome {
        let mut rng = rng::stream(seed, self.stream);
        let levels = env.body.levels();
        let (initial, initial_phys) = env.body.initial();
        let mut out = LearnerOutcome::default();
        while env.remaining() > 0 {
            out.episodes += 1;
            let mut path = vec![initial.clone()];
            let mut phys = initial_phys.clone();
            let mut reached = false;
            for _ in 0..self.episode_steps {
                if env.remaining() == 0 {
                    break;
                }
                let desired: Vec<u8> = (0..initial.len()).map(|_| rng.random_range(0..levels) as u8).collect();
                let from = path.last().cloned().unwrap_or_default();
                match env.try_move(&from, &phys, &desired) {
                    MoveResult::Penalty => {
                        out.penalties += 1;
                        break;
                    }
                    MoveResult::Realised(next) => {
                        let goal = env.is_goal(&desired, &next);
                        path.push(desired);
                        phys = next;
                        if goal {
                            reached = true;
                            break;
                        }
                    }
                }
            }
            if reached {
                if replay(env, &path) {
                    out.greedy_success_at = Some(env.steps());
                    out.greedy_moves = Some(path.len() - 1);
                }
                break;
            }
        }
        out
    }
}

/// Replays `path` (initial state first) as an evaluation; whether it reaches the goal.
fn replay<B: Body, T: Task<B>>(env: &mut Env<B, T>, path: &[Vec<u8>]) -> bool {
    env.evaluating(|env| {
        let (_, mut phys) = env.body.initial();
        for w in path.windows(2) {
            match env.try_move(&w[0], &phys, &w[1]) {
                MoveResult::Penalty => return false,
                MoveResult::Realised(next) => phys = next,
            }
        }
        path.last().is_some_and(|l| env.is_goal(l, &phys))
    })
}
