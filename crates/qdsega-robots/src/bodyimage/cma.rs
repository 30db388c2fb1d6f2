//! CMA-ES (N. Hansen & A. Ostermeier, "Completely derandomized self-adaptation in evolution
//! strategies", Evolutionary Computation 9(2), 2001; the `cmaes` crate's implementation,
//! which follows Hansen's tutorial and pycma): a learner without a body image that searches
//! the parameters of the linear torque policy of [`super::policy`] directly.
//!
//! Each generation $g$ samples $\lambda$ candidates
//! $$ x_k = m_g + \sigma_g\, y_k, \qquad y_k \sim \mathcal N(0, C_g), \quad k = 1..\lambda, $$
//! evaluates each by one episode (20 s from the standard start) of the policy $\theta = x_k$
//! (no normalisation: the observation in SI units), ranks them by
//! $f(x) = -\text{progress}$ (m; CMA-ES minimises), and moves the mean to the weighted
//! recombination of the best $\mu = \lfloor\lambda/2\rfloor$,
//! $$ m_{g+1} = m_g + c_m\,\sigma_g \sum_{i=1}^{\mu} w_i\, y_{i:\lambda}, $$
//! then adapts $\sigma$ by cumulative step-size adaptation and $C$ by the rank-one and
//! rank-$\mu$ updates (the crate's defaults: $c_m = 1$, negative weights for the worst
//! candidates, i.e. active CMA; $\lambda = 4 + \lfloor 3\ln n\rfloor$ for $n$ parameters
//! unless [`CmaParams::population`] says otherwise). $m_0 = 0$ (zero torque), $C_0 = I$,
//! $\sigma_0$ = [`CmaParams::sigma0`].
//!
//! The budget, the learning curve and the judged behaviour are [`super::policy_run`]'s; a
//! generation is $\lambda$ learning episodes, and the current policy is the mean $m_g$. If
//! one of the crate's own termination criteria fires (e.g. `TolFun`, `TolX`, on a flat or
//! converged search) the run stops there, before the budget, with the reasons recorded in
//! [`PolicyOutcome::terminated`]; there are no restarts.
//!
//! **Interface.** The crate (0.2.2) has no ask/tell pair: [`CMAES::next`](cmaes::CMAES::next)
//! samples a generation, evaluates it through the objective function it owns and updates the
//! distribution. [`CmaSearch`] wraps it one generation at a time (ask, evaluate and tell in
//! one call); the learner checks the budget between generations.
//!
//! **Determinism.** The crate draws from its own ChaCha12 generator, seeded with one `u64`
//! taken from the run's ChaCha stream ([`qdsega::rng`]); its state update runs serially
//! (`parallel_update` off). The same seed gives the same run. The crate computes with `std`'s
//! floating-point functions (`exp`, `ln`, `powf`) rather than [`qdsega::math`], so the last
//! bits of a run may differ between platforms, as for the Clarabel cross-check.

use std::cell::RefCell;

use cmaes::{CMAESOptions, DVector, ObjectiveFunction, CMAES};
use rand::RngCore as _;
use serde::{Deserialize, Serialize};

use super::policy::{run_episode, Episode, Inputs, LinearPolicy};
use super::policy_run::{Ledger, PolicyBudget, PolicyOutcome};
use crate::snake::torque_env::TorqueSnake;
use qdsega::config::{require, RangeError, Validate};
use qdsega::rng::{self, Rng};

/// The RNG stream of CMA-ES (after ARS's).
pub const STREAM_CMA: u64 = 11;

/// CMA-ES's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CmaParams {
    /// Initial step size σ₀ (> 0), in the units of θ (τ_max per SI unit of observation).
    /// Default 0.5 (ours): a first policy of this spread gives torques of about half τ_max
    /// at the start and saturates some joints as the body moves.
    pub sigma0: f64,
    /// Population λ (≥ 2); `None`: the crate's $4 + \lfloor 3\ln n\rfloor$.
    pub population: Option<usize>,
    /// What the policy observes.
    pub inputs: Inputs,
    /// The budget and the learning curve.
    pub budget: PolicyBudget,
}

impl Default for CmaParams {
    fn default() -> Self {
        Self {
            sigma0: 0.5,
            population: None,
            inputs: Inputs::State,
            budget: PolicyBudget::default(),
        }
    }
}

impl Validate for CmaParams {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            self.sigma0.is_finite() && self.sigma0 > 0.0 && self.sigma0 <= 1e6,
            "sigma0",
            self.sigma0,
            "in (0, 1e6]",
        )?;
        if let Some(l) = self.population {
            require((2..=100_000).contains(&l), "population", l, "in [2, 100000]")?;
        }
        self.budget.validate().map_err(|e| e.within("budget"))
    }
}

/// The crate's population for `n` parameters, $4 + \lfloor 3\ln n\rfloor$.
pub fn default_population(n: usize) -> usize {
    CMAESOptions::new(vec![0.0; n.max(1)], 1.0).population_size
}

/// An objective on slices as the crate's [`ObjectiveFunction`].
struct Objective<F>(F);

impl<F: FnMut(&[f64]) -> f64> ObjectiveFunction for Objective<F> {
    fn evaluate(&mut self, x: &DVector<f64>) -> f64 {
        (self.0)(x.as_slice())
    }
}

/// A CMA-ES search minimising `f`, one generation at a time (module docs).
pub struct CmaSearch<F: FnMut(&[f64]) -> f64> {
    inner: CMAES<Objective<F>>,
}

impl<F: FnMut(&[f64]) -> f64> std::fmt::Debug for CmaSearch<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CmaSearch")
            .field("generation", &self.inner.generation())
            .field("evaluations", &self.inner.function_evals())
            .field("sigma", &self.inner.sigma())
            .finish()
    }
}

impl<F: FnMut(&[f64]) -> f64> CmaSearch<F> {
    /// A search from the mean `x0` with step size `sigma0` and population `population`
    /// (`None`: the crate's), its generator seeded with `seed`.
    ///
    /// # Errors
    /// A [`RangeError`] when the crate refuses the options (empty `x0`, population < 2,
    /// σ₀ not positive and finite).
    pub fn new(x0: Vec<f64>, sigma0: f64, population: Option<usize>, seed: u64, f: F) -> Result<Self, RangeError> {
        let mut o = CMAESOptions::new(x0, sigma0).seed(seed);
        if let Some(l) = population {
            o = o.population_size(l);
        }
        let inner = o
            .build(Objective(f))
            .map_err(|e| RangeError::new("cma", format!("{e:?}"), "options the cmaes crate accepts"))?;
        Ok(Self { inner })
    }

    /// Samples, evaluates and ranks one generation and updates the distribution; returns the
    /// crate's termination reasons when one of its criteria fired.
    pub fn generation(&mut self) -> Option<Vec<String>> {
        self.inner
            .next()
            .map(|t| t.reasons.iter().map(|r| r.to_string()).collect())
    }

    /// The population λ.
    pub fn population(&self) -> usize {
        self.inner.parameters().lambda()
    }

    /// The current mean $m_g$.
    pub fn mean(&self) -> Vec<f64> {
        self.inner.mean().as_slice().to_vec()
    }

    /// The current step size $\sigma_g$.
    pub fn sigma(&self) -> f64 {
        self.inner.sigma()
    }

    /// Objective evaluations so far.
    pub fn evaluations(&self) -> usize {
        self.inner.function_evals()
    }

    /// Generations so far.
    pub fn generations(&self) -> usize {
        self.inner.generation()
    }

    /// The best candidate evaluated so far and its value.
    pub fn best(&self) -> Option<(Vec<f64>, f64)> {
        self.inner
            .overall_best_individual()
            .map(|i| (i.point.as_slice().to_vec(), i.value))
    }
}

/// The snake and the accounts the objective shares with the loop between generations.
struct Shared<'e> {
    env: &'e mut TorqueSnake,
    ledger: Ledger,
}

/// CMA-ES on the linear torque policy (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cma {
    /// Its parameters.
    pub params: CmaParams,
}

impl Cma {
    /// Learns on `env` with the stream [`STREAM_CMA`] of `seed`.
    ///
    /// # Errors
    /// As [`Self::learn`].
    pub fn learn_seeded(&self, env: &mut TorqueSnake, seed: u64) -> Result<PolicyOutcome, RangeError> {
        self.learn(env, &mut rng::stream(seed, STREAM_CMA))
    }

    /// Learns on `env`, the crate's generator seeded from `rng`.
    ///
    /// # Errors
    /// A [`RangeError`] naming the field when the parameters are out of range.
    pub fn learn(&self, env: &mut TorqueSnake, rng: &mut Rng) -> Result<PolicyOutcome, RangeError> {
        let p = self.params;
        p.validate()?;
        let joints = env.n_joints();
        let dim = LinearPolicy::parameter_count(joints, p.inputs);
        let policy = |x: &[f64]| LinearPolicy::unnormalised(joints, p.inputs, x.to_vec());
        let mut ledger = Ledger::new(p.budget, env);
        let initial = ledger.measure(env, &policy(&vec![0.0; dim])?).progress;
        let shared = RefCell::new(Shared { env, ledger });
        let objective = |x: &[f64]| {
            let mut guard = shared.borrow_mut();
            let s = &mut *guard;
            match policy(x) {
                Ok(pol) => {
                    let e = run_episode(s.env, &pol, None);
                    s.ledger.learned(&e);
                    -e.progress
                }
                // A candidate with a non-finite parameter is not simulated: it ranks last.
                Err(_) => {
                    s.ledger.learned(&Episode {
                        progress: 0.0,
                        intervals: 0,
                        finite: false,
                        max_torque: 0.0,
                        max_angle_deg: 0.0,
                    });
                    f64::INFINITY
                }
            }
        };
        let mut search = CmaSearch::new(vec![0.0; dim], p.sigma0, p.population, rng.next_u64(), objective)?;
        let lambda = search.population() as u64;
        let mut terminated = Vec::new();
        while shared.borrow().ledger.affords(lambda) {
            let reasons = search.generation();
            let mean = policy(&search.mean())?;
            let mut guard = shared.borrow_mut();
            let s = &mut *guard;
            s.ledger.iterations += 1;
            s.ledger.take_due_points(s.env, &mean);
            if let Some(r) = reasons {
                terminated = r;
                break;
            }
        }
        let last = policy(&search.mean())?;
        drop(search);
        let Shared { env, ledger } = shared.into_inner();
        Ok(ledger.finish(env, "cma-es", last, initial, lambda, 0, terminated))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_field() {
        // Out-of-range parameters are refused naming the field.
        let bad = |f: fn(&mut CmaParams)| {
            let mut p = CmaParams::default();
            f(&mut p);
            p.validate().unwrap_err().field
        };
        assert_eq!(bad(|p| p.sigma0 = 0.0), "sigma0");
        assert_eq!(bad(|p| p.population = Some(1)), "population");
        assert_eq!(bad(|p| p.budget.seconds = -1.0), "budget.seconds");
        CmaParams::default().validate().unwrap();
    }

    #[test]
    fn the_default_population_is_the_crates_formula() {
        // λ = 4 + ⌊3 ln n⌋: 52 parameters (5 links) → 15, 168 (9 links) → 19.
        assert_eq!(default_population(52), 15);
        assert_eq!(default_population(168), 19);
        assert_eq!(default_population(10), 10);
    }
}
