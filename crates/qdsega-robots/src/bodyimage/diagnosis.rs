//! What the shared reward pays along a known solution: the discounted return of following
//! it to the goal, against the best return of following it part way and then taking a
//! penalty.
//!
//! The reward is the handstand task's: goal reward 1, potential shaping
//! $F = k(\gamma\Phi(s^\prime) - \Phi(s))$, and a penalty that ends the trial with reward $-1$ and
//! no shaping term. Shaping is policy-invariant (Ng, Harada & Russell 1999) only if every
//! terminal transition is shaped alike; the penalty is not, so after $t$ moves a penalty
//! returns $\gamma^t (k\Phi_t - 1) - k\Phi_0$ while the goal after $T$ moves returns
//! $k(\gamma^T\Phi_T - \Phi_0) + \gamma^{T-1}$ (with the goal reward). For long solutions
//! — the ≥ 18 unit steps a raw-joint learner needs — ending in a penalty part way up can
//! pay more than reaching the goal, so the optimal policy of that reward does not reach
//! the goal. [`returns`] measures both on a path.

use crate::handstand::body::{ArmBody, Handstand, Pose};
use qdsega::engine::Task;

/// The discounted returns along `path` (hanging first): following it to its first goal
/// state, and the best of following its first `t` moves then a penalty (`t` = 0 … up to
/// the goal).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Returns {
    /// Moves to the first goal state of the path (or its length if none).
    pub moves: usize,
    /// The return of following the path to the goal.
    pub to_goal: f64,
    /// The largest return of a penalty after some prefix of the path.
    pub best_penalty: f64,
    /// The prefix length of that penalty.
    pub penalty_after: usize,
}

/// The returns along `path` under `task`, discount `gamma`, penalty reward `penalty`.
pub fn returns(task: &Handstand, path: &[Vec<u8>], gamma: f64, penalty: f64) -> Returns {
    let mut ret = 0.0;
    let mut discount = 1.0;
    let mut best = (penalty, 0usize);
    let mut moves = path.len().saturating_sub(1);
    for (t, w) in path.windows(2).enumerate() {
        let (from, to) = (Pose::new(&w[0]), Pose::new(&w[1]));
        let r = <Handstand as Task<ArmBody>>::reward(task, &from, &to, &w[1]).total();
        ret += discount * r;
        discount *= gamma;
        if <Handstand as Task<ArmBody>>::is_goal(task, &w[1], &to) {
            moves = t + 1;
            break;
        }
        let crash = ret + discount * penalty;
        if crash > best.0 {
            best = (crash, t + 1);
        }
    }
    Returns {
        moves,
        to_goal: ret,
        best_penalty: best.0,
        penalty_after: best.1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handstand::arm::{Arm, ArmParams};
    use crate::handstand::body::TaskParams;

    #[test]
    fn returns_follow_the_telescoped_shaping() {
        // BI.R14: on the 2-link arm, the path hanging → (q1 = 0°, q2 = 90°) → handstand with
        // k = 20, γ = 0.9: Φ = (tip + 2)/4 is 0, 0.75, 1. Move 1 pays 20·(0.9·0.75 − 0) =
        // 13.5; move 2 pays 1 + 20·(0.9·1 − 0.75) = 4; to the goal 13.5 + 0.9·4 = 17.1.
        // A penalty at once pays −1, after move 1 13.5 − 0.9 = 12.6: the goal is better.
        let arm = Arm::new(&ArmParams::with_links(2));
        let task = Handstand::new(arm.clone(), TaskParams::default(), 0.9);
        let path = vec![arm.hanging(), vec![9, 18], arm.handstand()];
        let r = returns(&task, &path, 0.9, -1.0);
        assert_eq!(r.moves, 2);
        assert!((r.to_goal - 17.1).abs() < 1e-9, "{r:?}");
        assert!((r.best_penalty - 12.6).abs() < 1e-9 && r.penalty_after == 1, "{r:?}");
    }
}
