//! The feasibility witness (§6.1: "the actuators are too weak to swing the straight arm up,
//! yet the handstand is possible"): a realisable path from hanging to the straight-up
//! handstand under a torque limit, found by a planner over unit steps, and the fewest
//! stepping-motor moves it merges into. Bounds on the critical limit (the smallest limit at
//! which a handstand is realisable) are in [`super::critical`].
//!
//! # Unit steps
//!
//! A *unit step* changes every joint by $-1$, $0$ or $+1$ level. Its samples are the start,
//! the end and $M - 1$ interior poses, all joints moving together ([`Arm::check_step`]); the
//! reverse step samples the same poses in reverse order (the interior poses of
//! $c \to c^\prime$ at $r$ are those of $c^\prime \to c$ at $M - r$), so unit-step feasibility is
//! symmetric and the unit-step graph is undirected (test `unit_steps_are_reversible`). A
//! stepping-motor move $a \to b$ is the chain of the unit steps through the grid
//! configurations at integer path parameter $s$ ([`Arm::move_samples`]); so it is realised iff
//! every one of those unit steps is, and any realisable behaviour is a path in the unit-step
//! graph. General moves are not reversible: $a \to b$ and $b \to a$ pass through different
//! configurations when the joints travel different distances.
//!
//! # Planner
//!
//! Best-first search on the unit-step graph from hanging, restricted to unit steps that move
//! at most [`PlannerParams::max_joints`] joints (every such path is a valid unit-step path),
//! ordered by tip height (highest first; ties by fewer steps, then by insertion order, so
//! the search is deterministic). The mirror $y \mapsto -y$ maps level $\ell$ to
//! $L - 1 - \ell$ on every joint; it negates every absolute link angle, leaves every
//! $\cos\theta_k$ and so every static torque unchanged, and maps hanging to the handstand.
//! Hence a path from hanging to the mirror image $\bar c$ of a visited configuration $c$,
//! mirrored and reversed, leads from $c$ to the handstand: the search stops as soon as it has
//! reached both some $c$ and $\bar c$ (or the handstand itself), and the joined path is
//! re-checked sample by sample with [`Arm::check_move`] (the mirror is only a search device;
//! floating-point rounding of mirrored samples never enters the verdict).
//!
//! # Merging into moves
//!
//! Along the path $c_0 \dots c_m$, a direct move $c_i \to c_j$ ($i < j$) is admissible when
//! [`Arm::check_move`] realises it; dynamic programming over $j$ gives the fewest admissible
//! moves from $c_0$ to $c_m$ (ties: the earliest predecessor). One-step moves are always
//! admissible, since each is a unit step of the path.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::arm::{Arm, MoveCheck};
use super::body::IntMap;
use super::work::{self, Work};

/// Most joints [`pack`] handles (5 bits each in a `u64`).
pub const MAX_PLANNER_LINKS: usize = 12;

/// Packs a configuration of at most [`MAX_PLANNER_LINKS`] joints with levels < 32 into a key.
pub fn pack(config: &[u8]) -> u64 {
    config.iter().fold(0u64, |acc, &l| (acc << 5) | u64::from(l & 31))
}

/// The inverse of [`pack`] for `n` joints.
pub fn unpack(key: u64, n: usize) -> Vec<u8> {
    (0..n).rev().map(|i| ((key >> (5 * i)) & 31) as u8).collect()
}

/// The mirror image $y \mapsto -y$ of a configuration: level $\ell \mapsto L - 1 - \ell$.
pub fn mirror(arm: &Arm, config: &[u8]) -> Vec<u8> {
    let top = (arm.levels() - 1) as u8;
    config.iter().map(|&l| top - l).collect()
}

/// Search limits of the planner.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    /// Most joints a unit step of the search moves, in 1..=3. Default 2.
    pub max_joints: usize,
    /// Most configurations expanded before the search gives up. Default 20 000.
    pub max_expansions: usize,
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            max_joints: 2,
            max_expansions: 20_000,
        }
    }
}

impl qdsega::config::Validate for PlannerParams {
    fn validate(&self) -> Result<(), qdsega::config::RangeError> {
        qdsega::config::require(
            (1..=3).contains(&self.max_joints),
            "max_joints",
            self.max_joints,
            "in 1..=3",
        )?;
        qdsega::config::require(
            (1..=10_000_000).contains(&self.max_expansions),
            "max_expansions",
            self.max_expansions,
            "in 1..=10000000",
        )
    }
}

/// How [`find_witness`] searches: planner calls at fractions of the limit, each path merged
/// at the limit itself.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WitnessParams {
    /// Planner limits per call.
    pub planner: PlannerParams,
    /// Joints per unit step tried, in order (each in 1..=3). Default [2, 3].
    pub joints: Vec<usize>,
    /// Fractions of the limit the planner plans at, in (0, 1], in order. A path realised
    /// at a lower limit is realised at the limit, and its configurations sit further from
    /// it, so more of them merge into one move. Default [1.0, 0.8, 0.6, 0.4].
    pub margins: Vec<f64>,
}

impl Default for WitnessParams {
    fn default() -> Self {
        Self {
            planner: PlannerParams::default(),
            joints: vec![2, 3],
            margins: vec![1.0, 0.8, 0.6, 0.4],
        }
    }
}

impl qdsega::config::Validate for WitnessParams {
    fn validate(&self) -> Result<(), qdsega::config::RangeError> {
        self.planner.validate().map_err(|e| e.within("planner"))?;
        qdsega::config::require(
            !self.joints.is_empty() && self.joints.iter().all(|j| (1..=3).contains(j)),
            "joints",
            &self.joints,
            "a non-empty list of values in 1..=3",
        )?;
        qdsega::config::require(
            !self.margins.is_empty() && self.margins.iter().all(|m| m.is_finite() && *m > 0.0 && *m <= 1.0),
            "margins",
            &self.margins,
            "a non-empty list of values in (0, 1]",
        )
    }
}

/// A feasibility witness: a realisable path and the fewest moves it was merged into.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Witness {
    /// The limit it is realised under, m g l.
    pub limit: f64,
    /// The limit the planner planned the unit-step path at.
    pub planned_at: f64,
    /// Joints per unit step of that plan.
    pub joints: usize,
    /// The unit-step path, hanging first, handstand last.
    pub path: Vec<Vec<u8>>,
    /// The configurations of the merged behaviour (move 0 = hanging, last = handstand).
    pub moves: Vec<Vec<u8>>,
    /// Largest static torque over every sample of the merged behaviour.
    pub peak_torque: f64,
    /// Configurations the planner expanded over all calls.
    pub expansions: usize,
}

/// The witness with the fewest moves over the planner calls of `params` (ties: the first
/// found), skipping plan limits below `floor` (a proven lower bound: no path exists there).
pub fn find_witness(
    arm: &Arm,
    limit: f64,
    max_step_deg: f64,
    params: &WitnessParams,
    floor: f64,
) -> (Option<Witness>, usize) {
    let mut best: Option<Witness> = None;
    let mut expansions = 0;
    for &margin in &params.margins {
        let at = limit * margin;
        if at < floor {
            continue;
        }
        for &joints in &params.joints {
            let p = plan(
                arm,
                at,
                max_step_deg,
                &PlannerParams {
                    max_joints: joints,
                    ..params.planner
                },
            );
            expansions += p.expansions;
            let Some(path) = p.path else {
                continue;
            };
            let moves = merge(arm, &path, limit, max_step_deg);
            if best.as_ref().is_none_or(|b| moves.len() < b.moves.len()) {
                best = Some(Witness {
                    limit,
                    planned_at: at,
                    joints,
                    peak_torque: peak_torque(arm, &moves, max_step_deg),
                    path,
                    moves,
                    expansions: 0,
                });
            }
        }
    }
    if let Some(b) = best.as_mut() {
        b.expansions = expansions;
    }
    (best, expansions)
}

/// What one planner call found.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlannerSearch {
    /// The unit-step path from hanging to the handstand, if found (re-checked by
    /// [`Arm::check_move`] step by step).
    pub path: Option<Vec<Vec<u8>>>,
    /// Configurations expanded.
    pub expansions: usize,
    /// Unit steps tested.
    pub steps_tested: u64,
}

/// A heap entry: higher tip first, then fewer steps, then earlier insertion.
#[derive(Debug, PartialEq)]
struct Entry {
    tip: f64,
    steps: u32,
    order: u64,
    key: u64,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        self.tip
            .total_cmp(&other.tip)
            .then(other.steps.cmp(&self.steps))
            .then(other.order.cmp(&self.order))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Direction vectors of the unit steps that move 1..=`max_joints` of `n` joints, in a fixed
/// order.
fn step_directions(n: usize, max_joints: usize) -> Vec<Vec<i8>> {
    let mut out = Vec::new();
    let mut dir = vec![0i8; n];
    fn rec(i: usize, moved: usize, max: usize, dir: &mut Vec<i8>, out: &mut Vec<Vec<i8>>) {
        if i == dir.len() {
            if moved > 0 {
                out.push(dir.clone());
            }
            return;
        }
        for d in [0i8, 1, -1] {
            if d != 0 && moved == max {
                continue;
            }
            dir[i] = d;
            rec(i + 1, moved + usize::from(d != 0), max, dir, out);
        }
        dir[i] = 0;
    }
    rec(0, 0, max_joints, &mut dir, &mut out);
    out
}

/// `true` iff the unit step from `from` by `dir` stays on the grid, ends in a held pose and
/// passes every interior sample.
fn unit_step_ok(arm: &Arm, from: &[u8], dir: &[i8], to: &mut [u8], limit: f64, h: f64) -> bool {
    let top = arm.levels() as i16 - 1;
    for ((t, &f), &d) in to.iter_mut().zip(from).zip(dir) {
        let v = i16::from(f) + i16::from(d);
        if !(0..=top).contains(&v) {
            return false;
        }
        *t = v as u8;
    }
    arm.holds(&arm.angles(to), limit) && arm.check_step(from, dir, limit, h).is_none()
}

/// Finds a unit-step path from hanging to the straight-up handstand under `limit` (module
/// docs), or gives up after `params.max_expansions` expansions.
pub fn plan(arm: &Arm, limit: f64, max_step_deg: f64, params: &PlannerParams) -> PlannerSearch {
    let n = arm.n_links();
    let mut out = PlannerSearch {
        path: None,
        expansions: 0,
        steps_tested: 0,
    };
    if n == 0 || n > MAX_PLANNER_LINKS || arm.levels() > 32 {
        return out;
    }
    let start = arm.hanging();
    let goal = arm.handstand();
    if !arm.holds(&arm.angles(&start), limit) {
        return out;
    }
    let dirs = step_directions(n, params.max_joints.clamp(1, 3));
    let tip = |c: &[u8]| arm.tip(&arm.angles(c))[1];
    // key -> (parent key, steps); the start is its own parent.
    let mut seen: IntMap<u64, (u64, u32)> = IntMap::default();
    let mut heap = BinaryHeap::new();
    let mut order = 0u64;
    let start_key = pack(&start);
    seen.insert(start_key, (start_key, 0));
    heap.push(Entry {
        tip: tip(&start),
        steps: 0,
        order,
        key: start_key,
    });
    let chain = |seen: &IntMap<u64, (u64, u32)>, mut key: u64| -> Vec<Vec<u8>> {
        let mut p = vec![unpack(key, n)];
        while let Some(&(parent, _)) = seen.get(&key) {
            if parent == key {
                break;
            }
            key = parent;
            p.push(unpack(key, n));
        }
        p.reverse();
        p
    };
    let mut to = vec![0u8; n];
    let mut meet: Option<(u64, u64)> = None;
    'search: while let Some(e) = heap.pop() {
        if out.expansions >= params.max_expansions {
            break;
        }
        out.expansions += 1;
        let from = unpack(e.key, n);
        for dir in &dirs {
            out.steps_tested += 1;
            if !unit_step_ok(arm, &from, dir, &mut to, limit, max_step_deg) {
                continue;
            }
            let key = pack(&to);
            if seen.contains_key(&key) {
                continue;
            }
            seen.insert(key, (e.key, e.steps + 1));
            if to == goal.as_slice() {
                meet = Some((key, key));
                break 'search;
            }
            let m = pack(&mirror(arm, &to));
            if seen.contains_key(&m) {
                meet = Some((key, m));
                break 'search;
            }
            order += 1;
            heap.push(Entry {
                tip: tip(&to),
                steps: e.steps + 1,
                order,
                key,
            });
        }
    }
    work::add(Work::PlannerExpansions, out.expansions as u64);
    let Some((a, b)) = meet else {
        return out;
    };
    let mut path = chain(&seen, a);
    if a != b {
        // hanging → b mirrored is handstand → a; reversed, a → handstand.
        let mut back: Vec<Vec<u8>> = chain(&seen, b).iter().map(|c| mirror(arm, c)).collect();
        back.reverse();
        path.extend(back.into_iter().skip(1));
    }
    // Re-check every unit step exactly; a mirrored step that rounds differently is rejected.
    let ok = path
        .windows(2)
        .all(|w| work::check_move(arm, &w[0], &w[1], limit, max_step_deg) == MoveCheck::Realised);
    if ok {
        out.path = Some(path);
    }
    out
}

/// The fewest moves between configurations of `path` (module docs): the configurations the
/// merged behaviour visits, `path[0]` first and the last configuration last.
pub fn merge(arm: &Arm, path: &[Vec<u8>], limit: f64, max_step_deg: f64) -> Vec<Vec<u8>> {
    let m = path.len();
    if m < 2 {
        return path.to_vec();
    }
    let mut best = vec![usize::MAX; m];
    let mut pred = vec![0usize; m];
    best[0] = 0;
    for j in 1..m {
        for i in 0..j {
            if best[i] == usize::MAX || best[i] + 1 >= best[j] {
                continue;
            }
            let ok =
                j == i + 1 || work::check_move(arm, &path[i], &path[j], limit, max_step_deg) == MoveCheck::Realised;
            if ok {
                best[j] = best[i] + 1;
                pred[j] = i;
            }
        }
    }
    let mut out = vec![path[m - 1].clone()];
    let mut j = m - 1;
    while j > 0 {
        j = pred[j];
        out.push(path[j].clone());
    }
    out.reverse();
    out
}

/// Largest static torque along the whole behaviour `moves` (every sample of every move).
pub fn peak_torque(arm: &Arm, moves: &[Vec<u8>], max_step_deg: f64) -> f64 {
    moves
        .windows(2)
        .flat_map(|w| arm.move_samples(&w[0], &w[1], max_step_deg))
        .map(|q| arm.max_abs_torque(&q))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handstand::arm::ArmParams;

    // WIT.R8: packing and the enumeration of unit-step directions.
    #[test]
    fn pack_round_trips() {
        let c = vec![0u8, 18, 9, 3, 17, 1, 2, 5, 9, 12];
        assert_eq!(unpack(pack(&c), 10), c);
    }

    #[test]
    fn directions_count() {
        // 10 joints, at most 2 moving: 2·10 + 4·45 = 200.
        assert_eq!(step_directions(10, 2).len(), 200);
        assert_eq!(step_directions(3, 3).len(), 26);
    }

    #[test]
    fn three_link_plan_is_found_and_realised() {
        let arm = Arm::new(&ArmParams::with_links(3));
        let p = plan(&arm, 2.5, 1.0, &PlannerParams::default());
        let path = p.path.expect("a path at 2.5");
        assert_eq!(path.first(), Some(&arm.hanging()));
        assert_eq!(path.last(), Some(&arm.handstand()));
    }
}
