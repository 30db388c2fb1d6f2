//! The critical limit: the smallest torque limit under which the handstand is realisable
//! (§6.1). A proven lower bound from below, the planner's bisection from above.
//!
//! # Lower bound
//!
//! Joint 1 goes from $-90°$ to $+90°$; along any move it changes by one level per unit step,
//! and within a unit step all moving joints reach their next level together. So every
//! behaviour passes through a *grid* configuration with $q_1 = 0°$ (the first link
//! horizontal), and that configuration must be held. Hence the critical limit is at least
//! $\tau_0 = \min \lbrace\max_i |\tau_i(c)| : c \text{ on the grid}, q_1(c) = 0°\rbrace$.
//! [`lower_bound`] proves a number below $\tau_0$ by dynamic programming from the tip over
//! (absolute angle of link $i$, interval of achievable $\tau_i$), with $\tau_i$ rounded
//! outward to buckets of width [`LB_BUCKET`]: the bucket sets over-approximate the
//! achievable torques, so "no bucket survives" proves that no configuration with
//! $q_1 = 0°$ is held under that limit. Bisection over the limit gives the bound.
//!
//! # Upper bound
//!
//! [`critical_upper_bound`] bisects the limit downward from the handstand's own limit to the
//! proven lower bound, calling the planner ([`super::planner`]) at each midpoint; the
//! smallest limit at which it finds a path is an upper bound. The planner is a heuristic
//! (not monotone in the limit), so every call is recorded.

use serde::{Deserialize, Serialize};

use super::arm::{Arm, LIMIT_REL_TOL};
use super::planner::{self, PlannerParams};
use super::work::{self, Work};
use qdsega::math;

/// Bucket width of the torque intervals in [`lower_bound`], m g l.
pub const LB_BUCKET: f64 = 1e-2;

/// Whether some grid configuration with $q_1 = 0°$ might be held under `limit`: `false`
/// proves that none is (module docs). Needs a level step that divides 360° (absolute angles
/// are then tracked modulo a turn); otherwise it answers `true` (no proof).
pub fn horizontal_first_link_may_hold(arm: &Arm, limit: f64) -> bool {
    may_hold(arm, limit, true)
}

/// [`horizontal_first_link_may_hold`]; with `unite`, the buckets of link k+1 reachable
/// from link k's angle are united over the joint angles before they are marked (a bucket's
/// marks depend on the bucket and link k's own torque, not on the joint angle between the
/// links), otherwise each joint angle's buckets are marked one by one: the same sets.
fn may_hold(arm: &Arm, limit: f64, unite: bool) -> bool {
    work::add(Work::BoundProbes, 1);
    let n = arm.n_links();
    let step = arm.params().step_deg;
    let per_turn = (360.0 / step).round();
    if n == 0 || !limit.is_finite() || limit < 0.0 || (per_turn * step - 360.0).abs() > 1e-9 {
        return true;
    }
    let per_turn = per_turn as i64;
    let Some(zero) = arm.level_of_deg(0.0) else {
        return true;
    };
    // No pose needs more than the straight horizontal arm's n²/2 m g l: every pose holds.
    if limit >= 0.5 * (n * n) as f64 * arm.mgl() {
        return true;
    }
    // Relative joint angles in level steps, and cos of every absolute angle modulo a turn.
    let rel: Vec<i64> = (0..arm.levels() as i64).map(|l| l - i64::from(zero)).collect();
    let cos: Vec<f64> = (0..per_turn)
        .map(|a| math::cos((a as f64 * step).to_radians()))
        .collect();
    let mgl = arm.mgl();
    let w = |k: usize| mgl * (n as f64 - k as f64 - 0.5);
    // Bucket b covers [-limit' + b·B, -limit' + (b+1)·B) with limit' the tolerant limit.
    let bound = limit * (1.0 + LIMIT_REL_TOL);
    let nb = (2.0 * bound / LB_BUCKET).ceil() as usize + 1;
    let origin = -bound;
    // Marks every bucket meeting [lo, hi] ∩ [-bound, bound]; `false` if none does.
    let mark = |set: &mut [bool], lo: f64, hi: f64| {
        if hi < -bound || lo > bound {
            return;
        }
        let b0 = ((lo - origin) / LB_BUCKET).floor().max(0.0) as usize;
        let b1 = (((hi - origin) / LB_BUCKET).floor().max(0.0) as usize).min(nb - 1);
        for s in &mut set[b0.min(nb - 1)..=b1] {
            *s = true;
        }
    };
    // sets[a][b]: some choice of links k..n with link k at absolute angle a (steps modulo a
    // turn) holds every joint k..n and has tau_k in bucket b. Rounding slack 1e-9 m g l on
    // every interval keeps the over-approximation sound.
    let eps = 1e-9 * mgl;
    let mut sets = vec![vec![false; nb]; per_turn as usize];
    for (a, set) in sets.iter_mut().enumerate() {
        let t = w(n - 1) * cos[a];
        mark(set, t - eps, t + eps);
    }
    let mut united = vec![false; nb];
    for k in (0..n - 1).rev() {
        let mut next = vec![vec![false; nb]; per_turn as usize];
        for (a, set) in next.iter_mut().enumerate() {
            // Only link 1 is pinned (absolute angle 0); other links take any angle.
            if k == 0 && a != 0 {
                continue;
            }
            let own = w(k) * cos[a];
            let mut mark_from = |from: &[bool]| {
                for (b, _) in from.iter().enumerate().filter(|(_, &on)| on) {
                    let lo = origin + b as f64 * LB_BUCKET + own;
                    mark(set, lo - eps, lo + LB_BUCKET + eps);
                }
            };
            let sources = rel.iter().map(|&r| (a as i64 + r).rem_euclid(per_turn) as usize);
            if unite {
                united.fill(false);
                for src in sources {
                    for (u, &on) in united.iter_mut().zip(&sets[src]) {
                        *u |= on;
                    }
                }
                mark_from(&united);
            } else {
                for src in sources {
                    mark_from(&sets[src]);
                }
            }
        }
        sets = next;
    }
    if n == 1 {
        return w(0).abs() <= bound;
    }
    sets[0].iter().any(|&on| on)
}

/// A proven lower bound on the critical limit (module docs), to absolute width `tol`: the
/// largest limit found at which no grid configuration with $q_1 = 0°$ can be held.
pub fn lower_bound(arm: &Arm, hi: f64, tol: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, hi);
    if horizontal_first_link_may_hold(arm, lo) {
        return 0.0;
    }
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        // A tolerance below the float spacing would never close the bracket.
        if mid <= lo || mid >= hi {
            break;
        }
        if horizontal_first_link_may_hold(arm, mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}

/// Bisection of the smallest limit at which the planner still finds a handstand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Bisect {
    /// Planner limits of each call.
    pub planner: PlannerParams,
    /// Joints per unit step tried at each limit (found if any finds a path).
    pub joints: Vec<usize>,
    /// Absolute width of the final bracket, m g l, > 0.
    pub tolerance: f64,
}

impl Default for Bisect {
    fn default() -> Self {
        Self {
            planner: PlannerParams::default(),
            joints: vec![2, 3],
            tolerance: 0.05,
        }
    }
}

/// The bisection's calls: (limit, path found), in order; and the bracket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BisectRecord {
    /// Every limit tried and whether the planner found a path.
    pub calls: Vec<(f64, bool)>,
    /// The smallest limit at which a path was found (an upper bound on the critical limit).
    pub upper_bound: Option<f64>,
    /// Its witness's moves (merged at that limit).
    pub upper_bound_moves: Option<usize>,
}

/// Bisects from `limit` down to `lower` (a proven lower bound) for the smallest limit at
/// which the planner finds a handstand: an upper bound on the critical limit. The planner
/// is a heuristic (not monotone in the limit), so every call is recorded and the bound is
/// the smallest limit found.
pub fn critical_upper_bound(arm: &Arm, limit: f64, lower: f64, max_step_deg: f64, b: &Bisect) -> BisectRecord {
    let found = |at: f64| {
        b.joints.iter().find_map(|&joints| {
            let p = planner::plan(
                arm,
                at,
                max_step_deg,
                &PlannerParams {
                    max_joints: joints,
                    ..b.planner
                },
            );
            p.path
                .map(|path| planner::merge(arm, &path, at, max_step_deg).len() - 1)
        })
    };
    let mut calls = Vec::new();
    let (mut lo, mut hi) = (lower, limit);
    let mut best = found(hi).map(|m| (hi, m));
    calls.push((hi, best.is_some()));
    if best.is_some() {
        while hi - lo > b.tolerance {
            let mid = 0.5 * (lo + hi);
            // A tolerance below the float spacing would never close the bracket.
            if mid <= lo || mid >= hi {
                break;
            }
            let f = found(mid);
            calls.push((mid, f.is_some()));
            match f {
                Some(m) => {
                    hi = mid;
                    best = Some((mid, m));
                }
                None => lo = mid,
            }
        }
    }
    BisectRecord {
        calls,
        upper_bound: best.map(|b| b.0),
        upper_bound_moves: best.map(|b| b.1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handstand::arm::ArmParams;

    #[test]
    fn united_sources_give_the_per_angle_answer() {
        // WIT.R9: uniting link k+1's buckets over the joint angles before marking answers
        // exactly as marking them angle by angle, on 1-10 links at limits from 0 to beyond
        // every pose's need (the answer changes from false to true inside the range).
        for n in 1..=10 {
            let arm = Arm::new(&ArmParams::with_links(n));
            let top = 0.5 * (n * n) as f64 * arm.mgl();
            let mut answers = Vec::new();
            for i in 0..=20 {
                let limit = top * f64::from(i) / 20.0 * 1.05;
                let fast = may_hold(&arm, limit, true);
                assert_eq!(fast, may_hold(&arm, limit, false), "{n} links at {limit}");
                answers.push(fast);
            }
            assert!(answers.contains(&true), "{n} links: never held");
            if n >= 2 {
                assert!(answers.contains(&false), "{n} links: always held");
            }
        }
    }
}
