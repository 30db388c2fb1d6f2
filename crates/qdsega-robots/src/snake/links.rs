//! The snake at any number of links: one rule fixes the per-N parameters.
//!
//! The shipped snake (paper §7) has N = 5 links and a torque limit of 0.5 N·m, the smallest
//! round value under which the lower agents track the reference undulation of MODEL.md §3
//! (α 30°, ω 3 rad/s, δ 60°, started from rest): `spec/snake.md` §3. A longer snake swings
//! more body through the viscous ground and needs more torque for the same wave, so the
//! **rule** keeps that headroom at every N:
//! $$ \tau_{\max}(N) = 0.5\ \mathrm{N\,m} \cdot \frac{\tau_c(N)}{\tau_c(5)}, $$
//! with $\tau_c(N)$ the smallest torque limit under which the PD lower agents (shipped gains,
//! 1-ms step) track the reference undulation on N links: largest joint error after the 5-s
//! start-up of a 20-s run at most [`TRACKED_DEG`] ([`tracking_threshold`], found by
//! bisection). The binding part is the start-up from rest, whose torque is several times the
//! steady wave's. This is the snake's analogue of the arm's 0.8 × ½ n² m g l (the same share
//! of the straight swing-up's peak on every arm). Everything else — link length, mass,
//! friction, PD gains, the move and ramp times, the tolerances, the 7 levels of −60°…+60°,
//! the goal, QDSEGA's parameters — is the shipped snake's at every N
//! ([`SnakeSetup::for_links`]); N = 5 gives exactly the shipped set-up (x / x = 1).

use std::sync::OnceLock;

use super::dynamics::{SnakeModel, SnakeParams};
use super::gait::{simulate_gait, GaitParams};
use super::lower::LowerAgentParams;
use super::setup::SnakeSetup;
use qdsega::config::{RangeError, Validate};

/// The number of links the shipped snake has, and whose torque limit the rule scales.
pub const REFERENCE_LINKS: usize = 5;

/// The shipped snake's torque limit \[N·m\] (`reproductions/snake/config.ron`).
pub const REFERENCE_LIMIT: f64 = 0.5;

/// The reference undulation counts as tracked when no joint is farther than this from its
/// reference after the start-up \[deg\] (with no limit the error is 0.9°–1.5° for 3–10 links).
pub const TRACKED_DEG: f64 = 2.0;

/// Most links the rule is computed for.
pub const MAX_LINKS: usize = 12;

/// The largest joint error \[deg\] (after the 5-s start-up of a 20-s run) and the largest
/// torque \[N·m\] of the reference undulation on `n_links` links under `limit`.
pub fn reference_tracking(n_links: usize, limit: f64) -> Result<(f64, f64), RangeError> {
    let model = SnakeModel::new(&SnakeParams {
        n_links,
        ..SnakeParams::default()
    })?;
    let lp = LowerAgentParams {
        torque_limit: limit,
        ..LowerAgentParams::default()
    };
    let r = simulate_gait(&model, &lp, &GaitParams::default())
        .map_err(|e| RangeError::new("torque_limit", limit, e.to_string()))?;
    Ok((r.max_tracking_error.to_degrees(), r.max_torque))
}

fn tracked(n_links: usize, limit: f64) -> Result<bool, RangeError> {
    // NaN (a diverged run) is not tracked.
    Ok(reference_tracking(n_links, limit)?.0 <= TRACKED_DEG)
}

/// τ_c(N): the smallest torque limit \[N·m\] under which the reference undulation is tracked
/// on `n_links` links, by bisection on [0.01, 100] N·m to a relative width of 10⁻³ (the upper
/// end is returned). Computed once per N and cached.
///
/// # Errors
/// A [`RangeError`] when `n_links` is not in [2, [`MAX_LINKS`]], or when the undulation is
/// tracked already at 0.01 N·m or not even at 100 N·m.
pub fn tracking_threshold(n_links: usize) -> Result<f64, RangeError> {
    Ok(threshold_bracket(n_links)?.1)
}

/// The bisection's last bracket (lo, hi) of [`tracking_threshold`]: not tracked at `lo`,
/// tracked at `hi`, hi / lo ≤ 1.001.
///
/// # Errors
/// As [`tracking_threshold`].
pub fn threshold_bracket(n_links: usize) -> Result<(f64, f64), RangeError> {
    static CACHE: [OnceLock<Result<(f64, f64), RangeError>>; MAX_LINKS + 1] =
        [const { OnceLock::new() }; MAX_LINKS + 1];
    if !(2..=MAX_LINKS).contains(&n_links) {
        return Err(RangeError::new("n_links", n_links, format!("in [2, {MAX_LINKS}]")));
    }
    CACHE[n_links]
        .get_or_init(|| {
            let (mut lo, mut hi) = (0.01, 100.0);
            if tracked(n_links, lo)? || !tracked(n_links, hi)? {
                return Err(RangeError::new(
                    "n_links",
                    n_links,
                    "a snake whose reference undulation is tracked between 0.01 and 100 N·m",
                ));
            }
            while hi / lo > 1.001 {
                let mid = (lo * hi).sqrt();
                if tracked(n_links, mid)? {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            Ok((lo, hi))
        })
        .clone()
}

/// The rule's torque limit on `n_links` links \[N·m\] (module docs).
///
/// # Errors
/// As [`tracking_threshold`].
pub fn torque_limit(n_links: usize) -> Result<f64, RangeError> {
    Ok(REFERENCE_LIMIT * tracking_threshold(n_links)? / tracking_threshold(REFERENCE_LINKS)?)
}

impl SnakeSetup {
    /// The shipped snake's set-up (`base`: its robot, lower agents, levels, execution, goal
    /// and upper agent) on `n_links` links with the rule's torque limit.
    ///
    /// # Errors
    /// A [`RangeError`] when `n_links` < 2 or the result is out of range.
    pub fn for_links(base: &SnakeSetup, n_links: usize) -> Result<Self, RangeError> {
        let mut s = base.clone();
        s.robot.n_links = n_links;
        s.lower.torque_limit = torque_limit(n_links)?;
        s.validate()?;
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_limit_is_the_shipped_one_and_the_rule_grows_with_n() {
        // BI.R18: at 5 links the rule gives the shipped 0.5 N·m exactly (x / x = 1); the
        // threshold lies below it (the shipped limit tracks); for 3 and 5 links the
        // undulation is tracked at the rule's limit and at the bracket's upper end, not at its
        // lower end; bad N is refused.
        assert_eq!(torque_limit(5).unwrap(), 0.5);
        for n in [3, 5] {
            let (lo, hi) = threshold_bracket(n).unwrap();
            assert_eq!(tracking_threshold(n).unwrap(), hi);
            assert!(tracked(n, torque_limit(n).unwrap()).unwrap());
            assert!(
                tracked(n, hi).unwrap() && !tracked(n, lo).unwrap() && hi / lo <= 1.001,
                "{n}: {lo} {hi}"
            );
        }
        assert!(tracking_threshold(5).unwrap() < 0.5);
        assert!(torque_limit(3).unwrap() < 0.5);
        assert!(torque_limit(1).is_err() && torque_limit(MAX_LINKS + 1).is_err());
    }
}
