//! The arms of the body-image run set and their torque limit.
//!
//! # The rule
//!
//! An $n$-link arm of the handstand's statics and stepping motors ([`Arm`], [`ArmBody`]) gets
//! the torque limit
//!
//! $$ \tau_{\max}(n) = s \cdot \tfrac12 n^2\thinspace m g l , $$
//!
//! the same share $s$ of the straight swing-up's peak torque (the straight horizontal arm
//! needs $\tau_1 = \tfrac12 n^2\thinspace m g l$) for every $n$. With $s < 1$ the straight swing-up is
//! impossible on every arm. The shipped share $s = 0.8$ is the smallest share with one
//! decimal that keeps the 2-link handstand solvable: its threshold is
//! $\sqrt{2.5} \approx 1.581\thinspace m g l$ of the peak $2\thinspace m g l$, a share of 0.79
//! ([`crate::handstand::graph::solvable_threshold`]; test
//! `bodyimage::the_limit_rule_keeps_every_arm_weak_and_the_two_link_arm_solvable`).
//!
//! This is not the 10-link handstand reproduction's limit (25.5 m g l, a share of 0.51):
//! that share leaves the 2-link task unsolvable (1.02 < 1.58), so one rule for every $n$
//! has to be weaker than the paper's reading at $n = 10$ (40 m g l). The departure is an
//! audit item of REPORT.md.

use crate::handstand::arm::{Arm, ArmParams, MoveCheck};
use crate::handstand::body::ArmBody;
use crate::handstand::work;

/// The arm of `n` links with the handstand's geometry and levels.
pub fn arm(n: usize) -> Arm {
    Arm::new(&ArmParams::with_links(n))
}

/// The torque limit of `arm` under the share rule: `share` × ½ n² m g l.
pub fn limit(arm: &Arm, share: f64) -> f64 {
    let n = arm.n_links() as f64;
    share * 0.5 * n * n * arm.mgl()
}

/// The body of `n` links under the share rule, moves sampled `max_step_deg` apart.
pub fn body(n: usize, share: f64, max_step_deg: f64) -> ArmBody {
    let a = arm(n);
    let l = limit(&a, share);
    ArmBody::new(a, l, max_step_deg)
}

/// Whether the straight swing-up (hanging → handstand in one move) is blocked.
pub fn straight_swing_up_blocked(arm: &Arm, limit: f64, max_step_deg: f64) -> bool {
    work::check_move(arm, &arm.hanging(), &arm.handstand(), limit, max_step_deg) != MoveCheck::Realised
}
