//! Augmented Random Search, V2-t (H. Mania, A. Guy, B. Recht, "Simple random search provides
//! a competitive approach to reinforcement learning", NeurIPS 2018, Algorithm 2): a learner
//! without a body image that is known to learn static linear policies for MuJoCo's Swimmer,
//! an N-link swimmer in a viscous medium, from the reward alone.
//!
//! It learns the linear torque policy of [`super::policy`] on states normalised by their
//! running statistics. With $\theta_j$ the parameters, $\mu_j$, $\sigma_j$ the mean and
//! standard deviation of every state observed in learning episodes before iteration $j$
//! (Welford's running statistics, [`RunningStats`]; $\theta_0 = 0$, $\mu_0 = 0$,
//! $\sigma_0 = 1$), iteration $j$:
//!
//! 1. draws $N$ directions $\delta_1, \dots, \delta_N \sim \mathcal N(0, I)$ of the dimension
//!    of $\theta$;
//! 2. runs one episode (20 s from the standard start) of each policy $\theta_j + \nu\delta_k$
//!    and $\theta_j - \nu\delta_k$, normalised by $(\mu_j, \sigma_j)$, for the returns
//!    $r_+^{(k)}$, $r_-^{(k)}$ (progress toward the goal, m);
//! 3. keeps the $b$ directions with the largest $\max(r_+^{(k)}, r_-^{(k)})$ (ties: the
//!    earlier draw);
//! 4. steps
//!    $$ \theta_{j+1} = \theta_j + \frac{\alpha}{b\,\sigma_R}
//!    \sum_{k \in \text{top } b} \big(r_+^{(k)} - r_-^{(k)}\big)\,\delta_k, $$
//!    $\sigma_R$ the standard deviation of the $2b$ returns kept (population form, as the
//!    authors' code: `np.std`). If they are all equal ($\sigma_R = 0$) every difference is 0
//!    and no step is taken (counted in [`PolicyOutcome::flat_iterations`]);
//! 5. sets $(\mu_{j+1}, \sigma_{j+1})$ to the statistics of every state of every learning
//!    episode so far. A component whose $\sigma < 10^{-7}$ is normalised to 0 (the authors'
//!    code); the statistics stay fixed within an iteration, as there.
//!
//! Episodes are whole 20-s episodes; nothing ends one early (the task has no terminal state).
//! The budget, the learning curve and the judged behaviour are [`super::policy_run`]'s: $\theta$
//! with the current statistics is the current policy, and no measured episode adds to the
//! statistics (the authors' evaluation rollouts do not update them either).
//!
//! Directions are drawn from the run's own ChaCha stream ([`qdsega::rng`]) by the Box–Muller
//! transform with [`qdsega::math`]'s functions, so they are the same on every platform.

use rand::Rng as _;
use serde::{Deserialize, Serialize};

use super::policy::{run_episode, Inputs, LinearPolicy, RunningStats};
use super::policy_run::{Ledger, PolicyBudget, PolicyOutcome};
use crate::snake::torque_env::TorqueSnake;
use qdsega::config::{at_least, require, RangeError, Validate};
use qdsega::math;
use qdsega::rng::{self, Rng};

/// The RNG stream of ARS (after the round-2 snake learners' 5–9).
pub const STREAM_ARS: u64 = 10;

/// ARS's hyper-parameters.
///
/// Defaults: α 0.02, ν 0.01, N 1, b 1, the values given for Swimmer-v1 in the paper's
/// hyper-parameter table as we know it; that table was not checked against the paper's text
/// here, so they stand as ours until it is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArsParams {
    /// Step size α (> 0).
    pub step: f64,
    /// Exploration noise ν (> 0), in the units of θ (τ_max per normalised unit).
    pub noise: f64,
    /// Directions N per iteration (≥ 1).
    pub directions: usize,
    /// Directions b kept for the step (1 ≤ b ≤ N).
    pub top: usize,
    /// What the policy observes.
    pub inputs: Inputs,
    /// The budget and the learning curve.
    pub budget: PolicyBudget,
}

impl Default for ArsParams {
    fn default() -> Self {
        Self {
            step: 0.02,
            noise: 0.01,
            directions: 1,
            top: 1,
            inputs: Inputs::State,
            budget: PolicyBudget::default(),
        }
    }
}

impl Validate for ArsParams {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            self.step.is_finite() && self.step > 0.0 && self.step <= 1e6,
            "step",
            self.step,
            "in (0, 1e6]",
        )?;
        require(
            self.noise.is_finite() && self.noise > 0.0 && self.noise <= 1e6,
            "noise",
            self.noise,
            "in (0, 1e6]",
        )?;
        at_least("directions", self.directions, 1)?;
        require(self.directions <= 10_000, "directions", self.directions, "<= 10000")?;
        at_least("top", self.top, 1)?;
        require(self.top <= self.directions, "top", self.top, "<= directions")?;
        self.budget.validate().map_err(|e| e.within("budget"))
    }
}

/// One direction of an iteration and its two returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Direction {
    /// $\delta_k$.
    pub delta: Vec<f64>,
    /// $r_+^{(k)}$, the return of $\theta + \nu\delta_k$.
    pub plus: f64,
    /// $r_-^{(k)}$, the return of $\theta - \nu\delta_k$.
    pub minus: f64,
}

/// What one update did.
#[derive(Debug, Clone, PartialEq)]
pub struct ArsStep {
    /// The directions kept, best first (indices into the iteration's directions).
    pub kept: Vec<usize>,
    /// $\sigma_R$ of the $2b$ returns kept.
    pub sigma_r: f64,
    /// Whether θ moved (false when $\sigma_R = 0$).
    pub applied: bool,
}

/// Steps 3–4 of the module docs: keeps the `top` best of `dirs` and moves `theta` by
/// $\frac{\alpha}{b\sigma_R}\sum (r_+ - r_-)\delta$ with α = `step`.
///
/// # Panics
/// If `top` is 0 or exceeds `dirs.len()`, or a direction's length differs from `theta`'s.
pub fn ars_update(theta: &mut [f64], dirs: &[Direction], top: usize, step: f64) -> ArsStep {
    assert!(top >= 1 && top <= dirs.len(), "1 <= top <= directions");
    let mut order: Vec<usize> = (0..dirs.len()).collect();
    // Stable: equal maxima keep the order of the draws.
    order.sort_by(|&a, &b| {
        let (ma, mb) = (dirs[a].plus.max(dirs[a].minus), dirs[b].plus.max(dirs[b].minus));
        mb.total_cmp(&ma)
    });
    order.truncate(top);
    let returns: Vec<f64> = order.iter().flat_map(|&k| [dirs[k].plus, dirs[k].minus]).collect();
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    let var = returns.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / returns.len() as f64;
    let sigma_r = var.sqrt();
    let applied = sigma_r > 0.0 && sigma_r.is_finite();
    if applied {
        let c = step / (top as f64 * sigma_r);
        for &k in &order {
            let d = &dirs[k];
            assert_eq!(d.delta.len(), theta.len(), "direction dimension");
            let w = c * (d.plus - d.minus);
            for (t, x) in theta.iter_mut().zip(&d.delta) {
                *t += w * x;
            }
        }
    }
    ArsStep {
        kept: order,
        sigma_r,
        applied,
    }
}

/// Fills `out` with independent standard normal draws from `rng` (Box–Muller on
/// $u_1 \in (0, 1]$, $u_2 \in [0, 1)$: $\sqrt{-2\ln u_1}\,(\cos 2\pi u_2, \sin 2\pi u_2)$).
pub fn fill_standard_normal(rng: &mut Rng, out: &mut [f64]) {
    for pair in out.chunks_mut(2) {
        let u1 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random();
        let r = (-2.0 * math::ln(u1)).sqrt();
        let (s, c) = math::sin_cos(std::f64::consts::TAU * u2);
        pair[0] = r * c;
        if pair.len() > 1 {
            pair[1] = r * s;
        }
    }
}

/// ARS V2-t (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ars {
    /// Its hyper-parameters.
    pub params: ArsParams,
}

impl Ars {
    /// Learns on `env` with the stream [`STREAM_ARS`] of `seed`.
    ///
    /// # Errors
    /// As [`Self::learn`].
    pub fn learn_seeded(&self, env: &mut TorqueSnake, seed: u64) -> Result<PolicyOutcome, RangeError> {
        self.learn(env, &mut rng::stream(seed, STREAM_ARS))
    }

    /// Learns on `env`, every direction drawn from `rng`.
    ///
    /// # Errors
    /// A [`RangeError`] naming the field when the parameters are out of range.
    pub fn learn(&self, env: &mut TorqueSnake, rng: &mut Rng) -> Result<PolicyOutcome, RangeError> {
        let p = self.params;
        p.validate()?;
        let joints = env.n_joints();
        let d = p.inputs.len(joints);
        let dim = LinearPolicy::parameter_count(joints, p.inputs);
        let mut ledger = Ledger::new(p.budget, env);
        let mut stats = RunningStats::new(d);
        let mut theta = vec![0.0; dim];
        let (mut shift, mut scale) = stats.normalisation();
        let policy = |theta: &[f64], shift: &[f64], scale: &[f64]| {
            LinearPolicy::new(joints, p.inputs, theta.to_vec(), shift.to_vec(), scale.to_vec())
        };
        let initial = ledger.measure(env, &policy(&theta, &shift, &scale)?).progress;
        let per_iteration = 2 * p.directions as u64;
        let mut flat = 0u64;
        let mut dirs: Vec<Direction> = Vec::with_capacity(p.directions);
        let mut perturbed = vec![0.0; dim];
        while ledger.affords(per_iteration) {
            dirs.clear();
            for _ in 0..p.directions {
                let mut delta = vec![0.0; dim];
                fill_standard_normal(rng, &mut delta);
                let mut r = [0.0; 2];
                for (sign, ret) in [1.0, -1.0].into_iter().zip(&mut r) {
                    for ((q, t), x) in perturbed.iter_mut().zip(&theta).zip(&delta) {
                        *q = t + sign * p.noise * x;
                    }
                    let e = run_episode(env, &policy(&perturbed, &shift, &scale)?, Some(&mut stats));
                    ledger.learned(&e);
                    *ret = e.progress;
                }
                dirs.push(Direction {
                    delta,
                    plus: r[0],
                    minus: r[1],
                });
            }
            let step = ars_update(&mut theta, &dirs, p.top, p.step);
            flat += u64::from(!step.applied);
            (shift, scale) = stats.normalisation();
            ledger.iterations += 1;
            ledger.take_due_points(env, &policy(&theta, &shift, &scale)?);
        }
        let last = policy(&theta, &shift, &scale)?;
        Ok(ledger.finish(env, "ars", last, initial, per_iteration, flat, Vec::new()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_field() {
        // Out-of-range hyper-parameters are refused naming the field.
        let bad = |f: fn(&mut ArsParams)| {
            let mut p = ArsParams::default();
            f(&mut p);
            p.validate().unwrap_err().field
        };
        assert_eq!(bad(|p| p.step = 0.0), "step");
        assert_eq!(bad(|p| p.noise = f64::INFINITY), "noise");
        assert_eq!(bad(|p| p.directions = 0), "directions");
        assert_eq!(bad(|p| p.top = 2), "top");
        assert_eq!(bad(|p| p.budget.curve_points = 0), "budget.curve_points");
        ArsParams::default().validate().unwrap();
    }

    #[test]
    fn normal_draws_have_unit_moments() {
        // 20 000 Box–Muller draws (an odd count, so the last pair is cut): mean within 0.03
        // and variance within 0.05 of N(0, 1) (5 and 4 standard errors), fourth moment near 3.
        let mut rng = rng::stream(3, STREAM_ARS);
        let mut x = vec![0.0; 20_001];
        fill_standard_normal(&mut rng, &mut x);
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / n;
        let k = x.iter().map(|a| (a - m) * (a - m) * (a - m) * (a - m)).sum::<f64>() / n / (v * v);
        assert!(
            m.abs() < 0.03 && (v - 1.0).abs() < 0.05 && (k - 3.0).abs() < 0.2,
            "{m} {v} {k}"
        );
        assert!(x.iter().all(|a| a.is_finite()));
    }

    #[test]
    fn ties_keep_the_earlier_direction_and_flat_returns_take_no_step() {
        // Two directions of equal best return: the first drawn is kept. All kept returns
        // equal: σ_R = 0, θ unchanged.
        let dirs = vec![
            Direction {
                delta: vec![1.0],
                plus: 1.0,
                minus: 0.0,
            },
            Direction {
                delta: vec![2.0],
                plus: 0.5,
                minus: 1.0,
            },
        ];
        let mut theta = [0.0];
        assert_eq!(ars_update(&mut theta, &dirs, 1, 0.1).kept, vec![0]);
        let flat = vec![Direction {
            delta: vec![1.0],
            plus: 0.3,
            minus: 0.3,
        }];
        let mut theta = [0.7];
        let s = ars_update(&mut theta, &flat, 1, 0.1);
        assert!(!s.applied && s.sigma_r == 0.0 && theta == [0.7]);
    }
}
