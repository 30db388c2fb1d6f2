//! The handstand's closed-subset check (§4.4; the lens of [`qdsega::engine::lens`], which
//! explains the diagnosis): the closed subset of each generation checked with the arm's own
//! move test, on a memo of its own.

use super::arm::{Arm, MoveCheck};
use super::body::{Handstand, IntMap};
use super::work;
use crate::handstand::planner::pack;
use qdsega::engine::lens::{closed_subset, Lens, MoveOracle, SubsetDiagnosis};
use qdsega::engine::{Behaviour, Space};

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
    /// Moves of arms whose configurations do not pack into 5 bits a joint, 12 joints.
    memo_other: std::collections::BTreeMap<(Vec<u8>, Vec<u8>), bool>,
    packs: bool,
}

impl ArmLens {
    /// A lens for `arm` under `limit` at path resolution `max_step_deg`, with the goal of
    /// `task`.
    pub fn new(arm: Arm, limit: f64, max_step_deg: f64, task: Handstand) -> Self {
        Self {
            packs: arm.n_links() <= crate::handstand::planner::MAX_PLANNER_LINKS && arm.levels() <= 32,
            arm,
            limit,
            max_step_deg,
            task,
            memo: IntMap::default(),
            holds: IntMap::default(),
            memo_other: std::collections::BTreeMap::new(),
        }
    }
}

impl MoveOracle for ArmLens {
    fn realised(&mut self, from: &[u8], to: &[u8]) -> bool {
        if !self.packs || from.len() != to.len() || from.len() != self.arm.n_links() {
            let (arm, limit, h) = (&self.arm, self.limit, self.max_step_deg);
            return *self
                .memo_other
                .entry((from.to_vec(), to.to_vec()))
                .or_insert_with(|| work::check_move(arm, from, to, limit, h) == MoveCheck::Realised);
        }
        let (a, b) = (pack(from), pack(to));
        let key = (u128::from(a) << 64) | u128::from(b);
        if let Some(&ok) = self.memo.get(&key) {
            return ok;
        }
        let (arm, limit) = (&self.arm, self.limit);
        let held = *self.holds.entry(b).or_insert_with(|| arm.holds(&arm.angles(to), limit));
        let ok = held && work::check_move(arm, from, to, limit, self.max_step_deg) == MoveCheck::Realised;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handstand::arm::ArmParams;
    use crate::handstand::body::TaskParams;
    use rand::Rng as _;

    fn lens(n: usize, limit: f64) -> ArmLens {
        let arm = Arm::new(&ArmParams::with_links(n));
        let task = Handstand::new(arm.clone(), TaskParams::default(), 0.9);
        ArmLens::new(arm, limit, 1.0, task)
    }

    #[test]
    fn the_lens_answers_what_check_move_answers() {
        // HS.R13: the lens's holdability shortcut and its memos (packed, and the ordered one
        // for arms that do not pack) give exactly `check_move`'s verdict, asked once or twice.
        let mut rng = qdsega::rng::stream(11, 0);
        for (n, limit) in [(4, 3.0), (4, 6.0), (13, 40.0)] {
            let mut l = lens(n, limit);
            let (mut realised, mut refused) = (0, 0);
            for _ in 0..400 {
                let a: Vec<u8> = (0..n).map(|_| rng.random_range(0..19u8)).collect();
                let mut b = a.clone();
                for x in &mut b {
                    *x = (i16::from(*x) + rng.random_range(-3i16..=3)).clamp(0, 18) as u8;
                }
                let want = l.arm.check_move(&a, &b, limit, 1.0) == MoveCheck::Realised;
                assert_eq!(l.realised(&a, &b), want, "{n} links, {a:?} -> {b:?}");
                assert_eq!(l.realised(&a, &b), want, "memo, {n} links, {a:?} -> {b:?}");
                if want {
                    realised += 1;
                } else {
                    refused += 1;
                }
            }
            assert!(
                realised > 20 && refused > 20,
                "{n} links: {realised} realised, {refused} refused"
            );
        }
    }
}
