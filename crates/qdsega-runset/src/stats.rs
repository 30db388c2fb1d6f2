//! Small statistics for multi-seed results: success rates with Wilson intervals, medians
//! and quartiles, and the chance control (a one-sided Fisher exact test against a random
//! reference).

use serde::{Deserialize, Serialize};

use qdsega::math;

/// A success rate over independent runs with its 95% Wilson score interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    /// Runs in which the event happened.
    pub successes: usize,
    /// Runs.
    pub runs: usize,
    /// successes / runs (0 when there are no runs).
    pub rate: f64,
    /// Lower end of the 95% interval.
    pub lo: f64,
    /// Upper end of the 95% interval.
    pub hi: f64,
}

impl Rate {
    /// The rate of `successes` in `runs`, with the Wilson score interval at z = 1.959964
    /// (better behaved than the normal interval at rates near 0 or 1 and small n).
    pub fn wilson(successes: usize, runs: usize) -> Self {
        if runs == 0 {
            return Self {
                successes,
                runs,
                rate: 0.0,
                lo: 0.0,
                hi: 1.0,
            };
        }
        let z = 1.959_963_984_540_054_f64;
        let n = runs as f64;
        let p = successes as f64 / n;
        let denom = 1.0 + z * z / n;
        let centre = (p + z * z / (2.0 * n)) / denom;
        let half = z * ((p * (1.0 - p) + z * z / (4.0 * n)) / n).sqrt() / denom;
        Self {
            successes,
            runs,
            rate: p,
            lo: (centre - half).max(0.0),
            hi: (centre + half).min(1.0),
        }
    }
}

impl std::fmt::Display for Rate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}/{} = {:.2} [95% CI {:.2}, {:.2}]",
            self.successes, self.runs, self.rate, self.lo, self.hi
        )
    }
}

/// The `q`-quantile (0 ≤ q ≤ 1) of `values` by linear interpolation between order
/// statistics; `None` for no values.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    Some(if i + 1 < v.len() {
        v[i] + frac * (v[i + 1] - v[i])
    } else {
        v[i]
    })
}

/// The significance level of the chance control: a learner beats chance where
/// [`fisher_greater`] against the chance reference is below it.
pub const CHANCE_P: f64 = 0.05;

/// One-sided p-value of Fisher's exact test that group `a`'s success rate exceeds group
/// `b`'s, each given as (successes, runs): with the margins fixed, the hypergeometric
/// probability that `a` has at least its successes,
/// $$ p = \sum_{x \ge k_a} \binom{K}{x}\binom{N-K}{n_a-x} \Big/ \binom{N}{n_a},
/// \quad N = n_a + n_b,\ K = k_a + k_b. $$
/// Computed from log-factorials with the crate's platform-independent `ln` and `exp`, so it
/// is the same number everywhere. 1 when either group has no runs.
///
/// # Panics
/// If a group has more successes than runs.
pub fn fisher_greater(a: (usize, usize), b: (usize, usize)) -> f64 {
    let ((ka, na), (kb, nb)) = (a, b);
    assert!(ka <= na && kb <= nb, "successes above runs: {a:?}, {b:?}");
    if na == 0 || nb == 0 {
        return 1.0;
    }
    let (n, k) = (na + nb, ka + kb);
    let ln_fact: Vec<f64> = std::iter::once(0.0)
        .chain((1..=n).scan(0.0, |acc, i| {
            *acc += math::ln(i as f64);
            Some(*acc)
        }))
        .collect();
    let ln_choose = |m: usize, r: usize| ln_fact[m] - ln_fact[r] - ln_fact[m - r];
    let total = ln_choose(n, na);
    let top = k.min(na);
    let p: f64 = (ka..=top)
        .filter(|&x| na - x <= n - k)
        .map(|x| math::exp(ln_choose(k, x) + ln_choose(n - k, na - x) - total))
        .sum();
    p.clamp(0.0, 1.0)
}

/// Whether `learner` (successes, runs) beats `chance` (the random reference at the same
/// setting): [`fisher_greater`] below [`CHANCE_P`].
pub fn beats_chance(learner: (usize, usize), chance: (usize, usize)) -> bool {
    fisher_greater(learner, chance) < CHANCE_P
}

/// Rounds to 1e-9 (what the output files keep of a float).
pub fn round9(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_a_hand_value() {
        // 8 of 10: centre = (0.8 + 1.92/10)/(1.384) = 0.7168; half = 1.96·sqrt((0.16 + 0.096)/10)/1.384
        // = 1.96·0.16/1.384 = 0.2266 → [0.490, 0.943] (the textbook Wilson interval).
        let r = Rate::wilson(8, 10);
        assert!((r.lo - 0.4902).abs() < 1e-3 && (r.hi - 0.9433).abs() < 1e-3, "{r:?}");
        let all = Rate::wilson(20, 20);
        assert_eq!(all.hi, 1.0);
        assert!(all.lo > 0.83 && all.lo < 0.84, "{all:?}");
    }

    #[test]
    fn fisher_matches_exact_hypergeometric_tails() {
        // ST.R2: exact tails summed over binomials in rational arithmetic: 10/20 against
        // 4/20 is 0.0479228 (below 0.05); 9/20 against 7/20 is 0.3737636; 3/20 against
        // 3/20 is 0.6692902; 20/20 against 3/20 is 1.28476e-8; 0/20 against 0/20 is 1.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.max(1e-12) + 1e-15;
        for (a, b, p) in [
            ((10, 20), (4, 20), 0.047_922_783_740_358_826),
            ((9, 20), (7, 20), 0.373_763_641_283_103_1),
            ((3, 20), (3, 20), 0.669_290_169_290_169_3),
            ((20, 20), (3, 20), 1.284_762_130_145_889_9e-8),
            ((0, 20), (0, 20), 1.0),
            ((1, 20), (3, 20), 0.946_985_446_985_447),
        ] {
            let got = fisher_greater(a, b);
            assert!(close(got, p), "{a:?} vs {b:?}: {got} against {p}");
        }
        assert!(beats_chance((10, 20), (4, 20)));
        assert!(!beats_chance((9, 20), (7, 20)));
        assert!(!beats_chance((3, 20), (3, 20)));
        assert_eq!(fisher_greater((0, 0), (3, 20)), 1.0);
    }

    #[test]
    fn quantiles_interpolate() {
        let v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(quantile(&v, 0.5), Some(2.5));
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 1.0), Some(4.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
