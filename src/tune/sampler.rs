//! The sampler: TPE (the `tpe` crate), one optimizer per parameter, driven by a seeded
//! ChaCha stream (spec/tune.md, TUNE.R3).
//!
//! Batch `b` draws from `qdsega::rng::stream(space.seed, b)` and from nothing else: the
//! trials of a batch are a function of the space, the batch's index and what was told
//! before it, so a resumed or re-derived tune asks the same trials. The trials of a batch
//! are all asked before any is told. Trials with an id below `random_trials` are drawn
//! uniformly in their coordinates ([`super::space::Kind::interval`]); the others by TPE,
//! told (before the batch) every trial that has finished a rung, with the objective of its
//! highest rung so far, in the rank order of [`super::halving::rank`] at that rung: TPE
//! sorts what it is told by value, stably, so among trials of equal objective (a rate of 0
//! is common) the measure decides which are the good ones. TPE minimises, so it is told
//! the objective's negative. Numeric parameters get a Parzen estimator over their coordinate, categorical
//! ones a histogram over `categorical_range(n)`; `tpe`'s defaults otherwise (the best 10%
//! of the told trials against the rest, 24 candidates a draw).
//!
//! `tpe` draws through rand 0.10's `Rng`; [`Stream`] lends it our rand 0.9 ChaCha stream, so
//! no second generator is involved. Its own arithmetic (Box–Muller, the Parzen densities)
//! uses the platform's `ln`, `exp` and `cos`, so its proposals are exact on one platform but
//! may differ in their last bits on another.

use rand::Rng as _;
use tpe::{categorical_range, histogram_estimator, parzen_estimator, range, TpeOptimizer};

use super::space::SearchSpace;
use qdsega_runset::ReproError;

/// Our stream as rand 0.10's generator (for `tpe`).
pub struct Stream<'a>(pub &'a mut qdsega::rng::Rng);

impl tpe_rand_core::TryRng for Stream<'_> {
    type Error = std::convert::Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        Ok(rand::RngCore::next_u32(self.0))
    }

    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        Ok(rand::RngCore::next_u64(self.0))
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
        rand::RngCore::fill_bytes(self.0, dst);
        Ok(())
    }
}

fn sampler_error(e: impl std::fmt::Display) -> ReproError {
    ReproError::Other(format!("the sampler: {e}"))
}

/// TPE over a space's parameters (module docs).
pub struct Sampler {
    optimizers: Vec<TpeOptimizer>,
    intervals: Vec<(f64, f64)>,
    random_trials: usize,
    seed: u64,
}

impl Sampler {
    /// A sampler told nothing yet.
    pub fn new(space: &SearchSpace) -> Result<Self, ReproError> {
        let mut optimizers = Vec::new();
        let mut intervals = Vec::new();
        for p in &space.parameters {
            let (a, b) = p.kind.interval();
            let opt = if p.kind.categorical() {
                TpeOptimizer::new(
                    histogram_estimator(),
                    categorical_range(b as usize).map_err(sampler_error)?,
                )
            } else {
                TpeOptimizer::new(parzen_estimator(), range(a, b).map_err(sampler_error)?)
            };
            optimizers.push(opt);
            intervals.push((a, b));
        }
        Ok(Self {
            optimizers,
            intervals,
            random_trials: space.random_trials,
            seed: space.seed,
        })
    }

    /// Tells the sampler that the trial at `point` has `objective` (larger is better).
    pub fn tell(&mut self, point: &[f64], objective: f64) -> Result<(), ReproError> {
        for (opt, &x) in self.optimizers.iter_mut().zip(point) {
            opt.tell(x, -objective).map_err(sampler_error)?;
        }
        Ok(())
    }

    /// The points of trials `first..first + n`, asked in batch `batch` (module docs).
    pub fn ask(&mut self, batch: usize, first: usize, n: usize) -> Result<Vec<Vec<f64>>, ReproError> {
        let mut rng = qdsega::rng::stream(self.seed, batch as u64);
        let mut points = Vec::with_capacity(n);
        for id in first..first + n {
            let mut point = Vec::with_capacity(self.optimizers.len());
            for (opt, &(a, b)) in self.optimizers.iter_mut().zip(&self.intervals) {
                let x = if id < self.random_trials {
                    rng.random_range(a..b)
                } else {
                    opt.ask(&mut Stream(&mut rng)).map_err(sampler_error)?
                };
                point.push(x);
            }
            points.push(point);
        }
        Ok(points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tune::space::{Kind, Parameter};
    use qdsega_runset::config::SeedRange;

    fn space(random_trials: usize) -> SearchSpace {
        let p = |name: &str, kind| Parameter {
            name: name.into(),
            kind,
            why: "a test".into(),
        };
        SearchSpace {
            objective: "o".into(),
            base: "()".into(),
            seed: 5,
            trials: 100,
            batch: 10,
            random_trials,
            rungs: vec![1],
            keep: (1, 2),
            seeds: SeedRange { first: 100, count: 1 },
            parameters: vec![
                p("x", Kind::Float { low: -5.0, high: 5.0 }),
                p("c", Kind::Categorical(vec!["A".into(), "B".into(), "C".into()])),
            ],
        }
    }

    #[test]
    fn draws_are_seeded_by_batch_and_tpe_follows_what_it_is_told() {
        // TUNE.R3: the same space, batch and tells give the same points; another batch
        // other points; random trials lie in their intervals; after being told that x near 2
        // and category C are good, TPE's proposals concentrate there.
        let s = space(10);
        let a = Sampler::new(&s).unwrap().ask(0, 0, 10).unwrap();
        assert_eq!(a, Sampler::new(&s).unwrap().ask(0, 0, 10).unwrap());
        assert_ne!(a, Sampler::new(&s).unwrap().ask(1, 0, 10).unwrap());
        assert!(a
            .iter()
            .all(|p| (-5.0..5.0).contains(&p[0]) && (0.0..3.0).contains(&p[1])));

        let mut t = Sampler::new(&s).unwrap();
        let mut rng = qdsega::rng::stream(9, 0);
        for _ in 0..60 {
            let (x, c) = (rng.random_range(-5.0..5.0), rng.random_range(0..3) as f64);
            let good = -(x - 2.0_f64).abs() + if c == 2.0 { 1.0 } else { 0.0 };
            t.tell(&[x, c], good).unwrap();
        }
        let asked = t.ask(3, 20, 40).unwrap();
        let near = asked.iter().filter(|p| (p[0] - 2.0).abs() < 1.5).count();
        let c = asked.iter().filter(|p| p[1] == 2.0).count();
        assert!(near > 25 && c > 20, "{near} of 40 near x = 2, {c} of 40 in C");
    }
}
