//! The handstand's lens: the closed subset of each generation checked with the arm's own
//! move test, on a memo of its own (engine::lens explains the diagnosis).

use super::arm::{Arm, MoveCheck};
use super::body::{Handstand, IntMap};
use crate::engine::lens::{closed_subset, Lens, MoveOracle, SubsetDiagnosis};
use crate::engine::{Behaviour, Space};
use crate::reachable::witness::pack;

/// Diagnoses every generation of a handstand run. Its memos persist across generations (the
/// subsets of consecutive generations share most states) and are used only for lookups. A
/// move into a configuration that cannot be held is blocked at its last sample, so the
/// target's holdability (O(n), memoised per configuration) settles it before the path is
/// walked; the verdict is the same as `check_move`'s.
pub struct ArmLens {
    arm: Arm,
    limit: f64,
    max_step_deg: f64,
    task: Handstand,
    memo: IntMap<u128, bool>,
    holds: IntMap<u64, bool>,
}

impl ArmLens {
    /// A lens for `arm` under `limit` at path resolution `max_step_deg`, with the goal of
    /// `task`.
    pub fn new(arm: Arm, limit: f64, max_step_deg: f64, task: Handstand) -> Self {
        Self {
            arm,
            limit,
            max_step_deg,
            task,
            memo: IntMap::default(),
            holds: IntMap::default(),
        }
    }
}

impl MoveOracle for ArmLens {
    fn realised(&mut self, from: &[u8], to: &[u8]) -> bool {
        let (a, b) = (pack(from), pack(to));
        let key = (u128::from(a) << 64) | u128::from(b);
        if let Some(&ok) = self.memo.get(&key) {
            return ok;
        }
        let (arm, limit) = (&self.arm, self.limit);
        let held = *self.holds.entry(b).or_insert_with(|| arm.holds(&arm.angles(to), limit));
        let ok = held && arm.check_move(from, to, limit, self.max_step_deg) == MoveCheck::Realised;
        self.memo.insert(key, ok);
        ok
    }

    fn is_goal(&self, levels: &[u8]) -> bool {
        self.task.reached(levels)
    }

    fn progress(&self, levels: &[u8]) -> f64 {
        self.task.tip_height(levels)
    }
}

impl Lens for ArmLens {
    fn diagnose(&mut self, space: &Space, _behaviour: &Behaviour) -> SubsetDiagnosis {
        closed_subset(space, self)
    }
}
