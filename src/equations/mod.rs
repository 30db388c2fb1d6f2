//! The paper's equations (1)–(6), one module per equation group (§4.8–4.9).
//!
//! | module | equation | what |
//! |---|---|---|
//! | [`eq1_update`] | (1) | Q-learning, the upper agent's learning dynamics |
//! | [`eq23_normalise`] | (2)–(3) | regulation of the Q-table to $Q' \in [0, 1]$ |
//! | [`eq4_fit_q`] | (4) | fitness of Q-table, $fit_Q$, with weights $w_j$ |
//! | [`eq5_fit_u`] | (5) | fitness of frequency of use, $fit_u$ |
//! | [`eq6_fitness`] | (6) | the gene's fitness, $fit = fit_Q + k_f\, fit_u$ |
//!
//! [`fitness_of_table`] chains (2)–(6) the way the generation loop uses them. The
//! contract — symbols, domains, defaults, edge-case rules and the tests that check them —
//! is `spec/equations.md`.
//!
//! Functions on raw `f64` state their domain and check it with `debug_assert!`; ranges of
//! the constants ($\alpha$, $\gamma$, $p$, $k_f$, the blend weight) are validated once, in
//! the configuration, and NaN/∞ table entries are rejected by
//! [`QTable::from_rows`](crate::qtable::QTable::from_rows).

pub mod eq1_update;
pub mod eq23_normalise;
pub mod eq4_fit_q;
pub mod eq5_fit_u;
pub mod eq6_fitness;

use crate::qtable::QTable;

/// $fit(a_i)$ for every action of `table`: eq. (2)–(3) with `p`, eq. (4) with the weights
/// of `scheme`, eq. (5) from the usage `counts` of this generation, eq. (6) with `k_f`.
///
/// # Panics
///
/// If `counts.len()` differs from `table.n_actions()`.
pub fn fitness_of_table(table: &QTable, counts: &[u64], p: f64, scheme: eq4_fit_q::WeightScheme, k_f: f64) -> Vec<f64> {
    assert_eq!(
        counts.len(),
        table.n_actions(),
        "one usage count per action of the Q-table"
    );
    let q_norm = eq23_normalise::normalise(table, p);
    let w = eq4_fit_q::weights(scheme, table.n_states());
    let fit_q = eq4_fit_q::fit_q(&q_norm, &w);
    let fit_u = eq5_fit_u::fit_u(counts);
    eq6_fitness::fitness(&fit_q, &fit_u, k_f)
}

/// $(1 - t)\,a + t\,b$ for $t \in [0, 1]$, rounded so that it is exact at $t = 0$ ($a$),
/// at $t = 1$ ($b$) and when $a = b$, and never leaves $[\min(a, b), \max(a, b)]$.
///
/// This is the scheme of C++20 `std::lerp`. Both eq. (1) (a blend of old value and target)
/// and eq. (2)–(3) (a map onto $[p, 1]$ and $[0, p]$) are such interpolations, and their
/// properties — $\alpha = 1$ gives the target, a fixed point stays put, $V_{max}$ maps to
/// exactly 1 — would otherwise hold only up to an ulp.
pub(crate) fn lerp(a: f64, b: f64, t: f64) -> f64 {
    debug_assert!((0.0..=1.0).contains(&t), "lerp: t = {t} not in [0, 1]");
    if (a <= 0.0 && b >= 0.0) || (a >= 0.0 && b <= 0.0) {
        // Opposite signs: each product lies between 0 and its end point, so the sum lies
        // in [a, b], is exact at both ends, and b - a (which could overflow) is avoided.
        return t * b + (1.0 - t) * a;
    }
    if t == 1.0 {
        return b;
    }
    // Same sign: a + t (b - a) is exact for a = b and monotone in t; clamp at b against
    // rounding past it.
    let x = a + t * (b - a);
    if b > a {
        x.min(b)
    } else {
        x.max(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// EQ.R1: the interpolation is exact at both ends and for a = b, and stays within
    /// [a, b]. The naive (1 - t) a + t b fails the a = b case: with a = b = 0.1 and
    /// t = 0.3 it gives 0.7·0.1 + 0.3·0.1 = 0.09999999999999999.
    #[test]
    fn lerp_is_exact_at_the_ends_and_for_equal_ends() {
        let naive = |a: f64, b: f64, t: f64| (1.0 - t) * a + t * b;
        assert_ne!(naive(0.1, 0.1, 0.3), 0.1, "the case this helper exists for");
        assert_eq!(lerp(0.1, 0.1, 0.3), 0.1);
        for (a, b) in [(0.1, 0.7), (0.7, 0.1), (-3.0, 2.5), (2.5, -3.0), (-1.0, -0.2)] {
            assert_eq!(lerp(a, b, 0.0), a);
            assert_eq!(lerp(a, b, 1.0), b);
            for k in 0..=100 {
                let x = lerp(a, b, f64::from(k) / 100.0);
                assert!(a.min(b) <= x && x <= a.max(b), "lerp({a}, {b}) = {x}");
            }
        }
        // A midpoint, by hand: (1 - 0.5)·(-3) + 0.5·2.5 = -0.25.
        assert_eq!(lerp(-3.0, 2.5, 0.5), -0.25);
    }

    /// EQ.X1: the chained fitness on a 2 × 2 table, by hand.
    #[test]
    fn fitness_of_table_hand_example() {
        // Q = [[2, -1], [0, 4]], p = 0.5.
        // s0: V_max = 2, V_min = -1 → Q'(0,0) = 1, Q'(0,1) = 0.
        // s1: V_max = 4           → Q'(1,0) = 0.5, Q'(1,1) = 1.
        // Columns sorted high→low: a0: [1, 0.5], a1: [1, 0].
        // Blend{0.5}, N_s = 2: w = [0.5, 0.5];
        //   fit_Q(a0) = 0.5·1 + 0.5·(1.5/2) = 0.875; fit_Q(a1) = 0.5·1 + 0.5·(1/2) = 0.75.
        // counts [3, 1] → fit_u = [0.75, 0.25]; k_f = 2 → fit = [2.375, 1.25].
        let q = QTable::from_rows(&[vec![2.0, -1.0], vec![0.0, 4.0]]).expect("finite");
        let fit = fitness_of_table(&q, &[3, 1], 0.5, eq4_fit_q::WeightScheme::Blend { special: 0.5 }, 2.0);
        assert_eq!(fit, vec![2.375, 1.25]);
    }
}
