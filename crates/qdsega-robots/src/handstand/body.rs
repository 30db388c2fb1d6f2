//! The handstand arm as a QDSEGA body and task (paper §6, MODEL.md §2).
//!
//! **Body.** The lower agents are stepping motors: from the current configuration every
//! joint moves toward its desired level at one constant speed and stops there. The move is
//! realised iff the static torque of every joint stays within the limit along the whole
//! path ([`Arm::check_move`]); otherwise the upper agent is penalised. The arm is
//! quasi-static, so the physical state is the configuration itself and a move's outcome
//! depends only on (from, to): outcomes are memoised. The memo is a hash map keyed by the
//! two configurations packed into one integer; it is only ever looked up, never iterated,
//! and [`ArmBody::visited`] lists its moves in lexicographic order.
//!
//! **Task.** Reach the handstand: the goal is any configuration whose tip height is at least
//! `goal_height` times the arm's length. The task reward is `goal_reward` on reaching it,
//! 0 otherwise; the learner also receives the potential-based shaping
//! $F = k_\Phi\thinspace(\gamma\thinspace\Phi(s^\prime) - \Phi(s))$ with $\Phi = (y_\mathrm{tip} + L)/(2L) \in [0, 1]$
//! (Ng, Harada & Russell 1999: it leaves the optimal policy unchanged), which the gain does
//! not count. Tip heights are memoised per configuration (the same formula, computed once).

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::hash::{BuildHasherDefault, Hasher};

use serde::{Deserialize, Serialize};

use super::arm::{Arm, MoveCheck};
use super::work;
use qdsega::config::{non_negative, positive, require, RangeError, Validate};
use qdsega::engine::{Body, Levels, MoveResult, Reward, Task};

/// Packs a configuration of `n` levels into a `u64`, `bits` per level, joint 1 most
/// significant (so for one length, integer order is lexicographic order).
#[derive(Debug, Clone, Copy)]
struct Packer {
    n: usize,
    bits: u32,
}

impl Packer {
    /// A packer for `n` joints of `levels` levels, if `n` of them fit in 64 bits.
    fn new(n: usize, levels: usize) -> Option<Self> {
        // Levels are u8, so 8 bits always suffice.
        let bits = (usize::BITS - levels.saturating_sub(1).leading_zeros()).clamp(1, 8);
        (n.checked_mul(bits as usize)? <= 64).then_some(Self { n, bits })
    }

    /// The key of `c`; `None` if it has another length or a level needs more bits.
    #[inline]
    fn pack(self, c: &[u8]) -> Option<u64> {
        if c.len() != self.n {
            return None;
        }
        let mut key = 0u64;
        for &l in c {
            if u32::from(l) >> self.bits != 0 {
                return None;
            }
            // n * bits <= 64, so no bit is shifted out.
            key = (key << self.bits) | u64::from(l);
        }
        Some(key)
    }

    /// The configuration of `key` (inverse of [`Packer::pack`]).
    fn unpack(self, mut key: u64) -> Levels {
        let mask = u64::MAX >> (64 - self.bits);
        let mut c = vec![0u8; self.n];
        for l in c.iter_mut().rev() {
            // mask < 2^8 since levels <= 256.
            *l = u8::try_from(key & mask).unwrap_or(u8::MAX);
            key >>= self.bits;
        }
        c
    }
}

/// A fixed, seedless hasher for integer keys (folded 64×64 → 128-bit multiply). The memos
/// are only looked up, so the hash never reaches a result; it is fixed so that nothing
/// depends on the OS either.
#[derive(Debug, Clone, Copy, Default)]
pub struct IntHasher(u64);

impl IntHasher {
    #[inline]
    fn mix(&mut self, x: u64) {
        let p = u128::from(self.0 ^ x ^ 0x243f_6a88_85a3_08d3) * 0x9e37_79b9_7f4a_7c15;
        self.0 = (p as u64) ^ ((p >> 64) as u64);
    }
}

impl Hasher for IntHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..chunk.len()].copy_from_slice(chunk);
            self.mix(u64::from_le_bytes(b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.mix(x);
    }
    fn write_u128(&mut self, x: u128) {
        self.mix(x as u64);
        self.mix((x >> 64) as u64);
    }
}

/// A hash map with [`IntHasher`], for lookups only.
pub(crate) type IntMap<K, V> = HashMap<K, V, BuildHasherDefault<IntHasher>>;

/// The quasi-static arm driven by stepping motors.
#[derive(Debug, Clone)]
pub struct ArmBody {
    /// The arm model.
    pub arm: Arm,
    /// Torque limit of every joint, m g l.
    pub limit: f64,
    /// Largest angle between two checked samples of a move, degrees.
    pub max_step_deg: f64,
    packer: Option<Packer>,
    /// Memo of moves whose configurations pack: key `from << 64 | to`.
    memo: IntMap<u128, MoveCheck>,
    /// Memo of the other moves (arms too large to pack, odd-length configurations).
    memo_other: BTreeMap<(Levels, Levels), MoveCheck>,
    /// Move checks asked for (including memo hits).
    pub asked: u64,
}

impl ArmBody {
    /// A body for `arm` with torque limit `limit` (m g l) and path resolution `max_step_deg`.
    pub fn new(arm: Arm, limit: f64, max_step_deg: f64) -> Self {
        arm.prepare(max_step_deg);
        Self {
            packer: Packer::new(arm.n_links(), arm.levels()),
            arm,
            limit,
            max_step_deg,
            memo: IntMap::default(),
            memo_other: BTreeMap::new(),
            asked: 0,
        }
    }

    /// The outcome of the move `from` → `to`, memoised.
    pub fn check(&mut self, from: &[u8], to: &[u8]) -> MoveCheck {
        self.asked += 1;
        let (arm, limit, h) = (&self.arm, self.limit, self.max_step_deg);
        if let Some(p) = self.packer {
            if let (Some(a), Some(b)) = (p.pack(from), p.pack(to)) {
                let key = (u128::from(a) << 64) | u128::from(b);
                return *self
                    .memo
                    .entry(key)
                    .or_insert_with(|| work::check_move(arm, from, to, limit, h));
            }
        }
        *self
            .memo_other
            .entry((from.to_vec(), to.to_vec()))
            .or_insert_with(|| work::check_move(arm, from, to, limit, h))
    }

    /// Number of distinct moves checked so far.
    pub fn distinct_moves(&self) -> usize {
        self.memo.len() + self.memo_other.len()
    }

    /// Every distinct move checked so far with its outcome, in lexicographic order (built
    /// on each call).
    pub fn visited(&self) -> BTreeMap<(Levels, Levels), MoveCheck> {
        let mut out = self.memo_other.clone();
        if let Some(p) = self.packer {
            out.extend(
                self.memo
                    .iter()
                    .map(|(&key, &c)| ((p.unpack((key >> 64) as u64), p.unpack(key as u64)), c)),
            );
        }
        out
    }
}

/// Joints a [`Pose`] holds without allocating.
const INLINE_JOINTS: usize = 32;

/// The arm's physical state: its configuration, held inline for up to 32 joints so that a
/// realised move allocates nothing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pose(PoseRepr);

#[derive(Debug, Clone, PartialEq, Eq)]
enum PoseRepr {
    Inline { len: u8, levels: [u8; INLINE_JOINTS] },
    Heap(Vec<u8>),
}

impl Pose {
    /// The pose of configuration `levels`.
    pub fn new(levels: &[u8]) -> Self {
        match u8::try_from(levels.len()) {
            Ok(len) if levels.len() <= INLINE_JOINTS => {
                let mut inline = [0u8; INLINE_JOINTS];
                inline[..levels.len()].copy_from_slice(levels);
                Pose(PoseRepr::Inline { len, levels: inline })
            }
            _ => Pose(PoseRepr::Heap(levels.to_vec())),
        }
    }

    /// Its configuration.
    pub fn levels(&self) -> &[u8] {
        match &self.0 {
            PoseRepr::Inline { len, levels } => &levels[..usize::from(*len)],
            PoseRepr::Heap(v) => v,
        }
    }
}

impl Body for ArmBody {
    type Physical = Pose;

    fn n_joints(&self) -> usize {
        self.arm.n_links()
    }

    fn levels(&self) -> usize {
        self.arm.levels()
    }

    fn initial(&self) -> (Levels, Pose) {
        let h = self.arm.hanging();
        let pose = Pose::new(&h);
        (h, pose)
    }

    fn try_move(&mut self, current: &[u8], _physical: &Pose, desired: &[u8]) -> MoveResult<Pose> {
        match self.check(current, desired) {
            MoveCheck::Realised => MoveResult::Realised(Pose::new(desired)),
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
    packer: Option<Packer>,
    /// Tip heights of packed configurations, computed once each.
    tips: RefCell<IntMap<u64, f64>>,
}

impl Handstand {
    /// The task for `arm`; `gamma` is the learner's discount (for the shaping term).
    pub fn new(arm: Arm, params: TaskParams, gamma: f64) -> Self {
        let length = arm.n_links() as f64 * arm.params().link_length;
        Self {
            packer: Packer::new(arm.n_links(), arm.levels()),
            arm,
            params,
            gamma,
            length,
            tips: RefCell::default(),
        }
    }

    /// Tip height of a configuration, in link lengths.
    pub fn tip_height(&self, levels: &[u8]) -> f64 {
        let compute = || self.arm.tip(&self.arm.angles(levels))[1];
        match self.packer.and_then(|p| p.pack(levels)) {
            Some(key) => *self.tips.borrow_mut().entry(key).or_insert_with(compute),
            None => compute(),
        }
    }

    /// The smallest tip height that counts as the goal. A small slack so that exactly
    /// 0.95·L is not lost to rounding of sin/cos sums.
    fn goal_tip(&self) -> f64 {
        self.params.goal_height * self.length - 1e-9
    }

    /// Whether `levels` is in the goal region (tip height ≥ `goal_height` × arm length).
    pub fn reached(&self, levels: &[u8]) -> bool {
        self.tip_height(levels) >= self.goal_tip()
    }

    /// The shaping potential Φ ∈ [0, 1] (0 hanging, 1 straight up).
    pub fn potential(&self, levels: &[u8]) -> f64 {
        (self.tip_height(levels) + self.length) / (2.0 * self.length)
    }
}

impl Task<ArmBody> for Handstand {
    fn reward(&self, from: &Pose, to: &Pose, _to_levels: &[u8]) -> Reward {
        let (from, to) = (from.levels(), to.levels());
        let task = if self.tip_height(to) >= self.goal_tip() {
            self.params.goal_reward
        } else {
            0.0
        };
        let shaping = self.params.shaping * (self.gamma * self.potential(to) - self.potential(from));
        Reward { task, shaping }
    }

    fn is_goal(&self, levels: &[u8], _physical: &Pose) -> bool {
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
        assert!(t.is_goal(&c, &Pose::new(&c)));
        c[0] -= 1;
        assert!(!t.is_goal(&c, &Pose::new(&c)));
    }

    #[test]
    fn reward_splits_task_and_shaping() {
        // HS.R2: hanging → handstand earns task reward 1 and shaping 20·(0.9·1 − 0) = 18.
        let (body, t) = task();
        let r = t.reward(&Pose::new(&body.arm.hanging()), &Pose::new(&body.arm.handstand()), &[]);
        assert_eq!(r.task, 1.0);
        assert!((r.shaping - 18.0).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn the_straight_swing_up_is_penalised_and_memoised() {
        // HS.R3: under the default limit (25.5 m g l) the straight arm cannot swing up; the
        // outcome is memoised (one distinct move however often it is asked).
        let (mut body, _) = task();
        let (h, u) = (body.arm.hanging(), body.arm.handstand());
        let pose = Pose::new(&h);
        assert_eq!(body.try_move(&h, &pose, &u), MoveResult::Penalty);
        assert_eq!(body.try_move(&h, &pose, &u), MoveResult::Penalty);
        assert_eq!((body.visited().len(), body.distinct_moves(), body.asked), (1, 1, 2));
    }

    #[test]
    fn memo_is_exact_and_visited_is_ordered() {
        // HS.R10: the packed memo gives check_move's outcomes; `visited` lists every distinct
        // move once, in lexicographic order; moves that do not pack (a 30-link arm: 150 bits,
        // or a short configuration) go to the ordered memo with the same outcomes; tip
        // heights from the memo equal the direct formula.
        let (mut body, t) = task();
        let mut rng = qdsega::rng::stream(3, 0);
        let mut draw = || -> Levels { (0..10).map(|_| rand::Rng::random_range(&mut rng, 0..19u8)).collect() };
        let mut moves: Vec<(Levels, Levels)> = (0..300).map(|_| (draw(), draw())).collect();
        moves.extend(moves.clone().into_iter().take(50));
        moves.push((vec![9], vec![0, 9]));
        for (a, b) in &moves {
            assert_eq!(body.check(a, b), body.arm.check_move(a, b, body.limit, 1.0));
        }
        let visited = body.visited();
        let mut want: Vec<(Levels, Levels)> = moves.clone();
        want.sort();
        want.dedup();
        assert_eq!(visited.keys().cloned().collect::<Vec<_>>(), want);
        assert_eq!((body.distinct_moves(), body.asked), (want.len(), moves.len() as u64));
        for ((a, b), c) in &visited {
            assert_eq!(*c, body.arm.check_move(a, b, body.limit, 1.0));
        }
        for (a, _) in moves.iter().take(20) {
            let direct = body.arm.tip(&body.arm.angles(a))[1];
            assert_eq!((t.tip_height(a), t.tip_height(a)), (direct, direct));
        }
        let long = Arm::new(&ArmParams::with_links(30));
        let limit = long.torque_limit(&ReferencePose::FirstKHorizontal { k: 9 });
        let mut body = ArmBody::new(long.clone(), limit, 1.0);
        let (h, u) = (long.hanging(), long.handstand());
        assert_eq!(body.check(&h, &u), long.check_move(&h, &u, limit, 1.0));
        assert_eq!(body.check(&h, &u), long.check_move(&h, &u, limit, 1.0));
        assert_eq!(body.visited().keys().collect::<Vec<_>>(), [&(h, u)]);
    }

    #[test]
    fn packing_and_poses_round_trip() {
        // HS.R11: a configuration packs into ⌈log2 levels⌉ bits a joint, joint 1 most
        // significant (integer order = lexicographic order), and unpacks to itself; it does
        // not pack when it has another length or too many bits; poses hold any length.
        let p = Packer::new(10, 19).expect("50 bits");
        assert_eq!(p.bits, 5);
        let c = [18u8, 0, 9, 9, 1, 2, 3, 17, 18, 0];
        let key = p.pack(&c).expect("packs");
        assert_eq!(p.unpack(key), c);
        assert!(p.pack(&[18, 0, 9, 9, 1, 2, 3, 17, 18, 1]).expect("packs") > key);
        assert!(p.pack(&[18, 0, 9, 9, 1, 2, 3, 17, 17, 31]).expect("packs") < key);
        assert_eq!(p.pack(&c[..9]), None);
        assert_eq!(p.pack(&[32, 0, 0, 0, 0, 0, 0, 0, 0, 0]), None);
        assert_eq!(Packer::new(13, 19).map(|p| p.bits), None);
        assert_eq!(Packer::new(8, 256).map(|p| p.bits), Some(8));
        assert_eq!(Packer::new(64, 2).map(|p| p.bits), Some(1));
        for len in [0usize, 3, 32, 33, 40] {
            let levels: Levels = (0..len).map(|i| (i % 19) as u8).collect();
            assert_eq!(Pose::new(&levels).levels(), levels.as_slice());
        }
    }
}
