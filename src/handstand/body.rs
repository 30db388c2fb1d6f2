//! The handstand arm as a QDSEGA body and task (paper §6, MODEL.md §2).
//!
//! **Body.** The lower agents are stepping motors: from the current configuration every
//! joint moves toward its desired level at one constant speed and stops there. The move is
//! realised iff the static torque of every joint stays within the limit along the whole
//! path ([`Arm::check_move`]); otherwise the upper agent is penalised. The arm is
//! quasi-static, so the physical state is the configuration itself and a move's outcome
//! depends only on (from, to): outcomes are memoised in an ordered map.
//!
//! **Task.** Reach the handstand: the goal is any configuration whose tip height is at least
//! `goal_height` times the arm's length. The task reward is `goal_reward` on reaching it,
//! 0 otherwise; the learner also receives the potential-based shaping
//! $F = k_\Phi\,(\gamma\,\Phi(s') - \Phi(s))$ with $\Phi = (y_\mathrm{tip} + L)/(2L) \in [0, 1]$
//! (Ng, Harada & Russell 1999: it leaves the optimal policy unchanged), which the gain does
//! not count.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::arm::{Arm, MoveCheck};
use crate::config::{non_negative, positive, require, RangeError, Validate};
use crate::engine::{Body, Levels, MoveResult, Reward, Task};

/// The quasi-static arm driven by stepping motors.
#[derive(Debug, Clone)]
pub struct ArmBody {
    /// The arm model.
    pub arm: Arm,
    /// Torque limit of every joint, m g l.
    pub limit: f64,
    /// Largest angle between two checked samples of a move, degrees.
    pub max_step_deg: f64,
    memo: BTreeMap<(Levels, Levels), MoveCheck>,
    /// Move checks asked for (including memo hits).
    pub asked: u64,
}

impl ArmBody {
    /// A body for `arm` with torque limit `limit` (m g l) and path resolution `max_step_deg`.
    pub fn new(arm: Arm, limit: f64, max_step_deg: f64) -> Self {
        Self {
            arm,
            limit,
            max_step_deg,
            memo: BTreeMap::new(),
            asked: 0,
        }
    }

    /// The outcome of the move `from` → `to`, memoised.
    pub fn check(&mut self, from: &[u8], to: &[u8]) -> MoveCheck {
        self.asked += 1;
        let key = (from.to_vec(), to.to_vec());
        if let Some(c) = self.memo.get(&key) {
            return *c;
        }
        let c = self.arm.check_move(from, to, self.limit, self.max_step_deg);
        self.memo.insert(key, c);
        c
    }

    /// Every distinct move checked so far with its outcome, in lexicographic order.
    pub fn visited(&self) -> &BTreeMap<(Levels, Levels), MoveCheck> {
        &self.memo
    }
}

impl Body for ArmBody {
    type Physical = Levels;

    fn n_joints(&self) -> usize {
        self.arm.n_links()
    }

    fn levels(&self) -> usize {
        self.arm.levels()
    }

    fn initial(&self) -> (Levels, Levels) {
        let h = self.arm.hanging();
        (h.clone(), h)
    }

    fn try_move(&mut self, current: &[u8], _physical: &Levels, desired: &[u8]) -> MoveResult<Levels> {
        match self.check(current, desired) {
            MoveCheck::Realised => MoveResult::Realised(desired.to_vec()),
            MoveCheck::Blocked { .. } => MoveResult::Penalty,
        }
    }
}

/// Parameters of the handstand task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskParams {
    /// Goal: tip height at least this fraction of the arm's length, in (0, 1]. Default 0.95
    /// (q1 = 80° with the rest straight already counts; our choice, so that the goal is a
    /// small region rather than one configuration out of 19^10).
    pub goal_height: f64,
    /// Task reward on reaching the goal, > 0. Default 1.
    pub goal_reward: f64,
    /// Weight k_Φ of the potential-based tip-height shaping, ≥ 0 (0 = sparse goal reward
    /// only). Default 20: in 60-generation pilots weights 1, 5, 10 and 20 reached the goal
    /// in 0/3, 1/4, 1/6 and 1/6 seeds (20: 2/8 over 100 generations), too few runs to
    /// rank 5–20 (REPORT.md).
    pub shaping: f64,
}

impl Default for TaskParams {
    fn default() -> Self {
        Self {
            goal_height: 0.95,
            goal_reward: 1.0,
            shaping: 20.0,
        }
    }
}

impl Validate for TaskParams {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            self.goal_height > 0.0 && self.goal_height <= 1.0,
            "goal_height",
            self.goal_height,
            "in (0, 1]",
        )?;
        positive("goal_reward", self.goal_reward)?;
        non_negative("shaping", self.shaping)
    }
}

/// The handstand task on an arm.
#[derive(Debug, Clone)]
pub struct Handstand {
    arm: Arm,
    params: TaskParams,
    gamma: f64,
    length: f64,
}

impl Handstand {
    /// The task for `arm`; `gamma` is the learner's discount (for the shaping term).
    pub fn new(arm: Arm, params: TaskParams, gamma: f64) -> Self {
        let length = arm.n_links() as f64 * arm.params().link_length;
        Self {
            arm,
            params,
            gamma,
            length,
        }
    }

    /// Tip height of a configuration, in link lengths.
    pub fn tip_height(&self, levels: &[u8]) -> f64 {
        self.arm.tip(&self.arm.angles(levels))[1]
    }

    /// Whether `levels` is in the goal region (tip height ≥ `goal_height` × arm length).
    pub fn reached(&self, levels: &[u8]) -> bool {
        // A small slack so that exactly 0.95·L is not lost to rounding of sin/cos sums.
        self.tip_height(levels) >= self.params.goal_height * self.length - 1e-9
    }

    /// The shaping potential Φ ∈ [0, 1] (0 hanging, 1 straight up).
    pub fn potential(&self, levels: &[u8]) -> f64 {
        (self.tip_height(levels) + self.length) / (2.0 * self.length)
    }
}

impl Task<ArmBody> for Handstand {
    fn reward(&self, from: &Levels, to: &Levels, _to_levels: &[u8]) -> Reward {
        let task = if self.is_goal(to, to) {
            self.params.goal_reward
        } else {
            0.0
        };
        let shaping = self.params.shaping * (self.gamma * self.potential(to) - self.potential(from));
        Reward { task, shaping }
    }

    fn is_goal(&self, levels: &[u8], _physical: &Levels) -> bool {
        self.reached(levels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handstand::arm::{ArmParams, ReferencePose};

    fn task() -> (ArmBody, Handstand) {
        let arm = Arm::new(&ArmParams::default());
        let limit = arm.torque_limit(&ReferencePose::FirstKHorizontal { k: 3 });
        (
            ArmBody::new(arm.clone(), limit, 1.0),
            Handstand::new(arm, TaskParams::default(), 0.9),
        )
    }

    #[test]
    fn goal_region_and_potential() {
        // HS.R1: hanging has Φ = 0 and the handstand Φ = 1; q1 = 80° with the rest straight
        // (tip 9.85 ≥ 9.5) is a goal, q1 = 70° (tip 9.40) is not.
        let (body, t) = task();
        let hang = body.arm.hanging();
        let up = body.arm.handstand();
        assert!(t.potential(&hang).abs() < 1e-12 && (t.potential(&up) - 1.0).abs() < 1e-12);
        let mut c = up.clone();
        c[0] -= 1;
        assert!(t.is_goal(&c, &c));
        c[0] -= 1;
        assert!(!t.is_goal(&c, &c));
    }

    #[test]
    fn reward_splits_task_and_shaping() {
        // HS.R2: hanging → handstand earns task reward 1 and shaping 20·(0.9·1 − 0) = 18.
        let (body, t) = task();
        let r = t.reward(&body.arm.hanging(), &body.arm.handstand(), &[]);
        assert_eq!(r.task, 1.0);
        assert!((r.shaping - 18.0).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn the_straight_swing_up_is_penalised_and_memoised() {
        // HS.R3: under the default limit (25.5 m g l) the straight arm cannot swing up; the
        // outcome is memoised (one distinct move however often it is asked).
        let (mut body, _) = task();
        let (h, u) = (body.arm.hanging(), body.arm.handstand());
        assert_eq!(body.try_move(&h, &h, &u), MoveResult::Penalty);
        assert_eq!(body.try_move(&h, &h, &u), MoveResult::Penalty);
        assert_eq!((body.visited().len(), body.asked), (1, 2));
    }
}
