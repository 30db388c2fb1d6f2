//! The handstand's lens: the closed subset of each generation checked with the arm's own
//! move test, on a memo of its own (engine::lens explains the diagnosis).

use std::collections::HashMap;

use super::arm::{Arm, MoveCheck};
use super::body::Handstand;
use crate::engine::lens::{closed_subset, Lens, MoveOracle, SubsetDiagnosis};
use crate::engine::{Behaviour, Space};
use crate::reachable::witness::pack;

/// Diagnoses every generation of a handstand run. Its memo persists across generations (the
/// subsets of consecutive generations share most states) and is used only for lookups.
pub struct ArmLens {
    arm: Arm,
    limit: f64,
    max_step_deg: f64,
    task: Handstand,
    memo: HashMap<u128, bool>,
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
            memo: HashMap::new(),
        }
    }
}

impl MoveOracle for ArmLens {
    fn realised(&mut self, from: &[u8], to: &[u8]) -> bool {
        let key = (u128::from(pack(from)) << 64) | u128::from(pack(to));
        if let Some(&ok) = self.memo.get(&key) {
            return ok;
        }
        let ok = self.arm.check_move(from, to, self.limit, self.max_step_deg) == MoveCheck::Realised;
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
