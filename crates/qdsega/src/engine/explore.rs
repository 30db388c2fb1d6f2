//! The exploring choice of the learning episodes (§4.8): ε-greedy or Boltzmann over a
//! state's row of Q, drawn from the run's learning stream.

use rand::Rng as _;

use super::params::Exploration;
use crate::math;
use crate::rng::Rng;

/// The exploring choice of an action from a state's row of Q. Allocates nothing.
///
/// # Panics
/// If `row` is empty (a Q-table row has one entry per action, at least one).
pub fn choose(row: &[f64], exploration: Exploration, rng: &mut Rng) -> usize {
    match exploration {
        Exploration::EpsilonGreedy { epsilon } => {
            if rng.random_bool(epsilon) {
                rng.random_range(0..row.len())
            } else {
                // Greedy, ties broken uniformly at random (index order would favour the
                // lexicographically first actions). One pass finds the maximum (NaN
                // ignored, as by `f64::max`), its first index and how many tie with it.
                let (mut best, mut ties, mut first) = (f64::NEG_INFINITY, 0usize, 0usize);
                for (i, &v) in row.iter().enumerate() {
                    if v > best {
                        (best, ties, first) = (v, 1, i);
                    } else if v == best {
                        if ties == 0 {
                            first = i;
                        }
                        ties += 1;
                    }
                }
                let k = if ties > 1 { rng.random_range(0..ties) } else { 0 };
                if k == 0 {
                    return first;
                }
                if ties == row.len() {
                    // Every action ties (a fresh row): the k-th tie is action k.
                    return k;
                }
                row.iter()
                    .enumerate()
                    .filter(|(_, &v)| v == best)
                    .nth(k)
                    .map_or(0, |(i, _)| i)
            }
        }
        Exploration::Boltzmann { temperature } => {
            let best = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            // The weights are recomputed rather than stored: `exp` is deterministic, so
            // both passes see the same values.
            let weight = |v: f64| math::exp((v - best) / temperature);
            let total: f64 = row.iter().map(|&v| weight(v)).sum();
            let mut x = rng.random_range(0.0..total);
            for (i, &v) in row.iter().enumerate() {
                x -= weight(v);
                if x < 0.0 {
                    return i;
                }
            }
            row.len() - 1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng;

    #[test]
    fn choose_rules() {
        // ENG.R6: ε = 0 only ever picks maxima, each of the tied ones sometimes; ε = 1 picks
        // every action sometimes; Boltzmann with a tiny temperature is greedy.
        let mut rng = rng::stream(9, 0);
        let row = [0.5, 1.0, -1.0, 1.0];
        let mut seen = [0usize; 4];
        for _ in 0..400 {
            seen[choose(&row, Exploration::EpsilonGreedy { epsilon: 0.0 }, &mut rng)] += 1;
        }
        assert_eq!((seen[0], seen[2]), (0, 0));
        assert!(seen[1] > 100 && seen[3] > 100, "{seen:?}");
        let mut seen = [0usize; 4];
        for _ in 0..400 {
            seen[choose(&row, Exploration::EpsilonGreedy { epsilon: 1.0 }, &mut rng)] += 1;
        }
        assert!(seen.iter().all(|&n| n > 50), "{seen:?}");
        for _ in 0..50 {
            let a = choose(&[0.0, 2.0, 1.0], Exploration::Boltzmann { temperature: 1e-3 }, &mut rng);
            assert_eq!(a, 1);
        }
    }

    /// The exploring choice written out: three passes for ε-greedy, stored weights for
    /// Boltzmann.
    fn choose_as_written(row: &[f64], exploration: Exploration, rng: &mut Rng) -> usize {
        match exploration {
            Exploration::EpsilonGreedy { epsilon } => {
                if rng.random_bool(epsilon) {
                    rng.random_range(0..row.len())
                } else {
                    let best = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    let ties = row.iter().filter(|&&v| v == best).count();
                    let k = if ties > 1 { rng.random_range(0..ties) } else { 0 };
                    row.iter()
                        .enumerate()
                        .filter(|(_, &v)| v == best)
                        .nth(k)
                        .map_or(0, |(i, _)| i)
                }
            }
            Exploration::Boltzmann { temperature } => {
                let best = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let weights: Vec<f64> = row.iter().map(|v| math::exp((v - best) / temperature)).collect();
                let total: f64 = weights.iter().sum();
                let mut x = rng.random_range(0.0..total);
                for (i, w) in weights.iter().enumerate() {
                    x -= w;
                    if x < 0.0 {
                        return i;
                    }
                }
                row.len() - 1
            }
        }
    }

    #[test]
    fn choose_draws_as_written() {
        // ENG.R12: the one-pass, allocation-free `choose` picks the same action and leaves
        // the learning stream in the same state as the rule written out (three passes,
        // stored weights), on rows full of ties (small integers, −∞, all equal) and of one
        // length to 100, for ε-greedy and Boltzmann.
        let mut draws = rng::stream(5, 0);
        let mut a = rng::stream(6, 0);
        let mut b = a.clone();
        for case in 0..3000 {
            let len = draws.random_range(1..=100);
            // Every fifth row a fresh one (all zeros: every action ties).
            let row: Vec<f64> = (0..len)
                .map(|_| match draws.random_range(0..8) {
                    _ if case % 5 == 0 => 0.0,
                    0 => f64::NEG_INFINITY,
                    k => f64::from(k % 3),
                })
                .collect();
            let exploration = match case % 3 {
                0 => Exploration::EpsilonGreedy { epsilon: 0.0 },
                1 => Exploration::EpsilonGreedy { epsilon: 0.2 },
                _ => Exploration::Boltzmann { temperature: 0.5 },
            };
            if matches!(exploration, Exploration::Boltzmann { .. }) && row.iter().all(|v| v.is_infinite()) {
                continue;
            }
            assert_eq!(
                choose(&row, exploration, &mut a),
                choose_as_written(&row, exploration, &mut b)
            );
            assert_eq!(a, b, "streams diverged at case {case}");
        }
    }
}
