//! Successive halving over seeds (spec/tune.md, TUNE.R4).
//!
//! Every trial runs at rung 0; rung `r` runs a trial on the first `rungs[r]` development
//! seeds, so a promoted trial keeps its runs of the rungs below and adds only the new seeds.
//! After each batch, for every rung `r` below the top: of the `F` trials that have finished
//! rung `r`, the quota is `⌊F · p / q⌋` (`keep = (p, q)`); a trial not yet promoted from `r`
//! is promoted when it ranks among the best `quota` of those `F` and fewer than `quota` have
//! been promoted from `r` so far, taken in rank order. Ranking: the larger objective, then the
//! larger measure, then the smaller trial id. A promoted trial runs its next rung in the
//! next batch.

use std::cmp::Ordering;

/// A trial's standing at a rung.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Standing {
    /// The trial's id.
    pub trial: usize,
    /// Its objective at the rung.
    pub objective: f64,
    /// Its mean measure at the rung.
    pub measure: f64,
}

/// The ranking of the module docs: `Less` when `a` ranks before (better than) `b`.
pub fn rank(a: &Standing, b: &Standing) -> Ordering {
    b.objective
        .total_cmp(&a.objective)
        .then(b.measure.total_cmp(&a.measure))
        .then(a.trial.cmp(&b.trial))
}

/// How many of `finished` trials may have gone on from a rung: `⌊finished · p / q⌋`.
pub fn quota(finished: usize, keep: (usize, usize)) -> usize {
    finished * keep.0 / keep.1
}

/// The trials to promote now from a rung whose finished trials are `finished`, of which
/// those in `promoted` have gone on already (module docs); in rank order.
pub fn promote(finished: &[Standing], promoted: &[usize], keep: (usize, usize)) -> Vec<usize> {
    let quota = quota(finished.len(), keep);
    let mut ranked: Vec<&Standing> = finished.iter().collect();
    ranked.sort_by(|a, b| rank(a, b));
    let mut room = quota.saturating_sub(promoted.len());
    let mut out = Vec::new();
    for s in ranked.into_iter().take(quota) {
        if room == 0 {
            break;
        }
        if !promoted.contains(&s.trial) {
            out.push(s.trial);
            room -= 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(trial: usize, objective: f64, measure: f64) -> Standing {
        Standing {
            trial,
            objective,
            measure,
        }
    }

    #[test]
    fn the_best_fraction_goes_on_ties_by_measure_then_trial() {
        // TUNE.R4: of six finished trials with keep 1/3, the best two go on; equal
        // objectives are ranked by the measure, then by the smaller id; a trial promoted
        // already counts against the quota; one that has fallen out of the best is not
        // promoted when the quota grows.
        let six = [
            st(0, 0.2, 0.0),
            st(1, 0.5, 1.0),
            st(2, 0.5, 2.0),
            st(3, 0.1, 9.0),
            st(4, 0.5, 2.0),
            st(5, 0.0, 0.0),
        ];
        assert_eq!(promote(&six, &[], (1, 3)), vec![2, 4]);
        assert_eq!(promote(&six, &[2], (1, 3)), vec![4]);
        assert_eq!(promote(&six, &[2, 4], (1, 3)), Vec::<usize>::new());
        assert_eq!(promote(&six[..2], &[], (1, 3)), Vec::<usize>::new(), "⌊2/3⌋ = 0");
        // Three more finish: the quota is 3; trial 0 (promoted earlier, now outside the best
        // three) still counts, so only one more goes on: the best not yet promoted.
        let nine: Vec<Standing> = six
            .iter()
            .copied()
            .chain([st(6, 0.9, 0.0), st(7, 0.0, 0.0), st(8, 0.0, 0.0)])
            .collect();
        assert_eq!(promote(&nine, &[0, 2], (1, 3)), vec![6]);
        assert_eq!(quota(9, (1, 2)), 4);
    }
}
