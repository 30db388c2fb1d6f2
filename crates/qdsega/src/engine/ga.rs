//! The structural dynamics of QDSEGA: selection and reproduction of actions (§4.6, §4.10).
//!
//! An individual's genotype is its phenotype — a vector of joint levels, one desired
//! interior state. The paper leaves the operators "conventional"; ours are tournament (or
//! roulette) selection with elitism over distinct phenotypes, uniform crossover and per-gene
//! mutation, all drawing from the one generator passed in.

use rand::Rng as _;

use super::body::Levels;
use super::params::{GaParams, InitialPopulation, Mutation, Selection};
use crate::rng::Rng;

/// The first population: `params.population` individuals of `n_joints` genes with levels
/// `0..levels`, drawn as [`InitialPopulation`] says around `initial`.
///
/// # Panics
/// If `levels` is 0 with a uniform draw, or a level of `initial` is not below `levels`
/// under a step mutation (`Qdsega::new` checks both before it calls this).
pub fn initial_population(params: &GaParams, initial: &[u8], levels: usize, rng: &mut Rng) -> Vec<Levels> {
    let uniform = |rng: &mut Rng| -> Levels { initial.iter().map(|_| rng.random_range(0..levels) as u8).collect() };
    let around = |gene_rate: f64, rng: &mut Rng| -> Levels {
        let mut g = initial.to_vec();
        for gene in &mut g {
            if rng.random_bool(gene_rate) {
                *gene = mutate_gene(*gene, levels, params.mutation, rng);
            }
        }
        g
    };
    match params.initial {
        InitialPopulation::Uniform => (0..params.population).map(|_| uniform(rng)).collect(),
        InitialPopulation::AroundInitial { gene_rate } => {
            (0..params.population).map(|_| around(gene_rate, rng)).collect()
        }
        InitialPopulation::Mixed {
            uniform: share,
            gene_rate,
        } => {
            let n_uniform = ((params.population as f64) * share).round() as usize;
            let n_around = params.population - n_uniform.min(params.population);
            let mut pop: Vec<Levels> = (0..n_around).map(|_| around(gene_rate, rng)).collect();
            pop.extend((n_around..params.population).map(|_| uniform(rng)));
            pop
        }
        InitialPopulation::Repeated { distinct } => {
            let drawn: Vec<Levels> = (0..distinct.min(params.population)).map(|_| uniform(rng)).collect();
            (0..params.population).map(|i| drawn[i % drawn.len()].clone()).collect()
        }
    }
}

/// One gene's mutation; the result always differs from `level` when `levels ≥ 2`.
///
/// # Panics
/// Under a step mutation, if `level` is not below `levels`.
pub fn mutate_gene(level: u8, levels: usize, mutation: Mutation, rng: &mut Rng) -> u8 {
    if levels < 2 {
        return level;
    }
    let top = (levels - 1) as i32;
    match mutation {
        Mutation::Uniform => {
            // A uniformly random level other than the current one.
            let r = rng.random_range(0..levels - 1) as u8;
            if r >= level {
                r + 1
            } else {
                r
            }
        }
        Mutation::Step { max } => {
            // A uniformly random other level at most `max` away, within the range.
            let l = i32::from(level);
            let (lo, hi) = ((l - i32::from(max)).max(0), (l + i32::from(max)).min(top));
            let r = rng.random_range(lo..hi);
            (if r >= l { r + 1 } else { r }) as u8
        }
    }
}

/// The next population from `population` and the fitness of each individual (`fitness[i]`
/// belongs to `population[i]`).
///
/// The `protected` phenotypes come first, unchanged (distinct, at most the population
/// size; used for [`GaParams::keep_greedy`], empty otherwise). Elitism then keeps the
/// `params.elite` fittest further *distinct* phenotypes (ties: the first in population
/// order); the rest are children of selected parents, crossed over with probability
/// `params.crossover` and mutated per gene. Protection draws no random number, so an empty
/// `protected` gives exactly the populations of a GA without it.
///
/// # Panics
/// If `population` is empty or `fitness` is shorter than it.
pub fn next_population(
    params: &GaParams,
    population: &[Levels],
    fitness: &[f64],
    levels: usize,
    protected: &[Levels],
    initial: &[u8],
    rng: &mut Rng,
) -> Vec<Levels> {
    debug_assert_eq!(population.len(), fitness.len());
    let mut next: Vec<Levels> = Vec::with_capacity(params.population);
    for p in protected {
        if next.len() < params.population && !next.contains(p) {
            next.push(p.clone());
        }
    }
    let kept = next.len();
    let mut order: Vec<usize> = (0..population.len()).collect();
    order.sort_by(|&a, &b| fitness[b].total_cmp(&fitness[a]).then(a.cmp(&b)));
    for &i in &order {
        if next.len() >= (kept + params.elite).min(params.population) {
            break;
        }
        if !next.contains(&population[i]) {
            next.push(population[i].clone());
        }
    }
    let immigrants = ((params.population as f64) * params.immigrants).round() as usize;
    let children_end = params.population.saturating_sub(immigrants).max(next.len());
    while next.len() < children_end {
        let a = select(params.selection, fitness, rng);
        let mut child = population[a].clone();
        if rng.random_bool(params.crossover) {
            let b = select(params.selection, fitness, rng);
            for (gene, other) in child.iter_mut().zip(&population[b]) {
                if rng.random_bool(0.5) {
                    *gene = *other;
                }
            }
        }
        for gene in &mut child {
            if rng.random_bool(params.mutation_rate) {
                *gene = mutate_gene(*gene, levels, params.mutation, rng);
            }
        }
        next.push(child);
    }
    if next.len() < params.population {
        let fresh = GaParams {
            population: params.population - next.len(),
            initial: params.immigrant_initial.unwrap_or(params.initial),
            ..params.clone()
        };
        next.extend(initial_population(&fresh, initial, levels, rng));
    }
    next
}

/// Index of one selected parent.
///
/// # Panics
/// If `fitness` is empty.
pub fn select(selection: Selection, fitness: &[f64], rng: &mut Rng) -> usize {
    let n = fitness.len();
    match selection {
        Selection::Tournament { size } => {
            let mut best = rng.random_range(0..n);
            for _ in 1..size {
                let c = rng.random_range(0..n);
                if fitness[c] > fitness[best] {
                    best = c;
                }
            }
            best
        }
        Selection::Roulette => {
            let total: f64 = fitness.iter().map(|f| f.max(0.0)).sum();
            if total <= 0.0 || !total.is_finite() {
                return rng.random_range(0..n);
            }
            let mut x = rng.random_range(0.0..total);
            for (i, f) in fitness.iter().enumerate() {
                x -= f.max(0.0);
                if x < 0.0 {
                    return i;
                }
            }
            n - 1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Validate as _;
    use crate::rng::stream;

    #[test]
    fn mutation_changes_the_gene_and_keeps_the_range() {
        // GA.R1: a mutated gene differs from the old one and stays in 0..levels.
        let mut rng = stream(1, 0);
        for &m in &[Mutation::Uniform, Mutation::Step { max: 3 }] {
            for level in 0..19u8 {
                for _ in 0..50 {
                    let v = mutate_gene(level, 19, m, &mut rng);
                    assert!(v < 19 && v != level, "{m:?}: {level} -> {v}");
                }
            }
        }
    }

    #[test]
    fn elites_are_the_fittest_distinct_phenotypes() {
        // GA.R2: with elite 2, the two fittest distinct phenotypes survive unchanged.
        let params = GaParams {
            population: 4,
            elite: 2,
            ..Default::default()
        };
        let pop = vec![vec![0u8, 0], vec![1, 1], vec![1, 1], vec![2, 2]];
        let fit = [0.1, 0.9, 0.9, 0.5];
        let next = next_population(&params, &pop, &fit, 3, &[], &[0, 0], &mut stream(3, 0));
        assert_eq!(next.len(), 4);
        assert_eq!(next[0], vec![1, 1]);
        assert_eq!(next[1], vec![2, 2]);
    }

    #[test]
    fn protected_phenotypes_come_first_and_draw_nothing() {
        // GA.R5: protected phenotypes lead the next population unchanged (distinct), before
        // the elites; protection draws no random number: after k protected individuals come
        // exactly the individuals an unprotected GA of population P − k draws from the same
        // stream.
        let params = GaParams {
            population: 6,
            elite: 1,
            ..Default::default()
        };
        let pop = vec![vec![0u8, 0], vec![1, 1], vec![2, 2]];
        let fit = [0.1, 0.9, 0.5];
        let protected = vec![vec![2u8, 0], vec![2, 0], vec![0, 2]];
        let next = next_population(&params, &pop, &fit, 3, &protected, &[0, 0], &mut stream(4, 0));
        assert_eq!(&next[..3], &[vec![2u8, 0], vec![0, 2], vec![1, 1]]);
        let no_elite = GaParams {
            elite: 0,
            ..params.clone()
        };
        let (mut r1, mut r2) = (stream(4, 0), stream(4, 0));
        let with = next_population(&no_elite, &pop, &fit, 3, &protected, &[0, 0], &mut r1);
        let smaller = GaParams {
            population: 4,
            ..no_elite
        };
        let without = next_population(&smaller, &pop, &fit, 3, &[], &[0, 0], &mut r2);
        assert_eq!(&with[2..], &without[..]);
        assert_eq!(r1, r2, "protection drew from the stream");
    }

    #[test]
    fn immigrants_may_be_drawn_otherwise() {
        // GA.R7: `immigrant_initial` draws the immigrants as it says (here around the initial
        // state with gene rate 0: copies of it) while the first population stays uniform;
        // `None` is GA.R6.
        let params = GaParams {
            population: 10,
            elite: 1,
            immigrants: 0.3,
            initial: InitialPopulation::Uniform,
            immigrant_initial: Some(InitialPopulation::AroundInitial { gene_rate: 0.0 }),
            ..Default::default()
        };
        let pop = vec![vec![1u8, 1]; 4];
        let next = next_population(&params, &pop, &[1.0; 4], 3, &[], &[2, 0], &mut stream(9, 0));
        assert!(next[7..].iter().all(|g| g == &vec![2u8, 0]), "{next:?}");
        let first = initial_population(&params, &[2, 0], 3, &mut stream(9, 1));
        assert!(
            first.iter().any(|g| g != &vec![2u8, 0]),
            "the first population is uniform"
        );
        let same = GaParams {
            immigrant_initial: Some(InitialPopulation::Uniform),
            ..params.clone()
        };
        let as_first = GaParams {
            immigrant_initial: None,
            ..same.clone()
        };
        let a = next_population(&same, &pop, &[1.0; 4], 3, &[], &[2, 0], &mut stream(9, 0));
        let b = next_population(&as_first, &pop, &[1.0; 4], 3, &[], &[2, 0], &mut stream(9, 0));
        assert_eq!(a, b);
    }

    #[test]
    fn a_repeated_first_population_holds_a_few_random_individuals_in_turn() {
        // GA.R9: min(d, P) uniform draws, repeated in turn; the draws are the uniform
        // population's first min(d, P); d = 0 is refused.
        let params = GaParams {
            population: 7,
            initial: InitialPopulation::Repeated { distinct: 3 },
            ..Default::default()
        };
        let pop = initial_population(&params, &[5; 6], 19, &mut stream(4, 0));
        let uniform = GaParams {
            initial: InitialPopulation::Uniform,
            ..params.clone()
        };
        let drawn = initial_population(&uniform, &[5; 6], 19, &mut stream(4, 0));
        assert_eq!(pop.len(), 7);
        for (i, g) in pop.iter().enumerate() {
            assert_eq!(g, &drawn[i % 3], "individual {i}");
        }
        assert_ne!(pop[0], pop[1]);
        let more = GaParams {
            population: 2,
            initial: InitialPopulation::Repeated { distinct: 5 },
            ..Default::default()
        };
        assert_eq!(initial_population(&more, &[5; 6], 19, &mut stream(4, 0)), drawn[..2]);
        let zero = GaParams {
            initial: InitialPopulation::Repeated { distinct: 0 },
            ..Default::default()
        };
        let err = zero.validate().unwrap_err().to_string();
        assert!(err.contains("initial.distinct"), "{err}");
    }

    #[test]
    fn immigrants_are_drawn_as_the_first_population() {
        // GA.R6: with `immigrants` u, the last round(u · P) individuals of the next population
        // are a fresh first population (here: copies of the initial state, gene rate 0); with
        // u = 0 none are.
        let params = GaParams {
            population: 10,
            elite: 1,
            immigrants: 0.3,
            initial: InitialPopulation::AroundInitial { gene_rate: 0.0 },
            mutation_rate: 1.0,
            ..Default::default()
        };
        let pop = vec![vec![1u8, 1]; 4];
        let next = next_population(&params, &pop, &[1.0; 4], 3, &[], &[0, 0], &mut stream(8, 0));
        assert_eq!(next.len(), 10);
        assert!(next[7..].iter().all(|g| g == &vec![0u8, 0]), "{next:?}");
        // Without immigrants the initial state plays no part: two different ones give the
        // same next population.
        let no = GaParams {
            immigrants: 0.0,
            ..params.clone()
        };
        let a = next_population(&no, &pop, &[1.0; 4], 3, &[], &[0, 0], &mut stream(8, 0));
        let b = next_population(&no, &pop, &[1.0; 4], 3, &[], &[2, 2], &mut stream(8, 0));
        assert_eq!(a, b);
    }

    #[test]
    fn a_mixed_first_population_splits_by_share() {
        // GA.R8: `Mixed { uniform: u, gene_rate }` draws P − round(u · P) individuals around the
        // initial state, then round(u · P) uniformly.
        let params = GaParams {
            population: 10,
            initial: InitialPopulation::Mixed {
                uniform: 0.3,
                gene_rate: 0.0,
            },
            ..Default::default()
        };
        let pop = initial_population(&params, &[5, 5, 5, 5, 5, 5, 5, 5], 19, &mut stream(2, 0));
        assert_eq!(pop.len(), 10);
        assert!(pop[..7].iter().all(|g| g == &vec![5u8; 8]));
        assert!(pop[7..].iter().all(|g| g != &vec![5u8; 8]), "{pop:?}");
    }

    #[test]
    fn tournament_prefers_the_fitter() {
        // GA.R3: a tournament of size 4 over fitness [0, 1] picks index 1 with probability
        // 1 − (1/2)^4 = 15/16.
        let mut rng = stream(5, 0);
        let n = 16_000;
        let wins = (0..n)
            .filter(|_| select(Selection::Tournament { size: 4 }, &[0.0, 1.0], &mut rng) == 1)
            .count();
        let rate = wins as f64 / n as f64;
        assert!((rate - 15.0 / 16.0).abs() < 0.01, "rate {rate}");
    }

    #[test]
    fn around_initial_with_rate_zero_is_all_initial() {
        // GA.R4: no mutation → every individual is the initial state.
        let params = GaParams {
            initial: InitialPopulation::AroundInitial { gene_rate: 0.0 },
            population: 5,
            ..Default::default()
        };
        let pop = initial_population(&params, &[3, 4], 19, &mut stream(0, 0));
        assert!(pop.iter().all(|g| g == &vec![3u8, 4]));
    }
}
