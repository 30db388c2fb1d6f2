//! An arm of the round-3 policy learners (spec/bodyimage.md, *Round 3*): ARS or CMA-ES with
//! its hyper-parameters and inputs, run on the round-2 snake of N links, and the flat row
//! one run gives.
//!
//! The snake, the torque limit τ_max(N), the control interval, the integration step and the
//! episode are the round-2 torque learners' ([`SnakeDevConfig::torque_env`]); the budget is
//! QDSEGA's learning in simulated seconds ([`SnakeSetup::qdsega_seconds`], 40 200 s on the
//! shipped snake) times the arm's `budget_factor` (1 for the verdicts, 10 for the ×10 arm).
//! A run succeeds when its judged progress reaches the config's `success_progress`.

use serde::{Deserialize, Serialize};

use super::ars::{Ars, ArsParams};
use super::cma::{default_population, Cma, CmaParams};
use super::policy::{Inputs, LinearPolicy};
use super::policy_run::{PolicyBudget, PolicyOutcome};
use super::snake::{SnakeDevConfig, SnakeLearnerError};
use crate::snake::setup::SnakeSetup;
use qdsega::config::{at_least, require, RangeError, Validate};

/// ARS's hyper-parameters of an arm (the budget and inputs are the arm's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArsArm {
    /// Step size α.
    pub step: f64,
    /// Exploration noise ν.
    pub noise: f64,
    /// Directions N per iteration.
    pub directions: usize,
    /// Directions b kept.
    pub top: usize,
}

/// CMA-ES's parameters of an arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmaArm {
    /// Initial step size σ₀.
    pub sigma0: f64,
    /// λ as a multiple of the crate's $4 + \lfloor 3\ln d\rfloor$ for the policy's $d$
    /// parameters (1: the crate's own).
    pub population_scale: usize,
}

/// Which learner an arm runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PolicyLearner {
    /// ARS V2-t ([`super::ars`]).
    Ars(ArsArm),
    /// CMA-ES ([`super::cma`]).
    Cma(CmaArm),
}

impl PolicyLearner {
    /// The learner's label in the CSV files: `ars` or `cma`.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Ars(_) => "ars",
            Self::Cma(_) => "cma",
        }
    }
}

/// One arm: a named learner with its parameters, its inputs and its budget factor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyArm {
    /// The arm's name (the `arm` column of the rows).
    pub name: String,
    /// The learner and its parameters.
    pub learner: PolicyLearner,
    /// What the policy observes.
    #[serde(default = "state")]
    pub inputs: Inputs,
    /// The budget as a multiple of QDSEGA's learning (1: the verdicts' budget).
    #[serde(default = "one")]
    pub budget_factor: f64,
}

fn state() -> Inputs {
    Inputs::State
}

fn one() -> f64 {
    1.0
}

impl Validate for PolicyArm {
    fn validate(&self) -> Result<(), RangeError> {
        require(!self.name.is_empty(), "name", &self.name, "a non-empty name")?;
        require(
            self.budget_factor.is_finite() && self.budget_factor > 0.0 && self.budget_factor <= 100.0,
            "budget_factor",
            self.budget_factor,
            "in (0, 100]",
        )?;
        match self.learner {
            PolicyLearner::Ars(a) => self.ars(a, PolicyBudget::default()).validate(),
            PolicyLearner::Cma(c) => {
                at_least("population_scale", c.population_scale, 1)?;
                require(
                    c.population_scale <= 100,
                    "population_scale",
                    c.population_scale,
                    "<= 100",
                )?;
                self.cma(c, 1, PolicyBudget::default()).validate()
            }
        }
    }
}

impl PolicyArm {
    fn ars(&self, a: ArsArm, budget: PolicyBudget) -> ArsParams {
        ArsParams {
            step: a.step,
            noise: a.noise,
            directions: a.directions,
            top: a.top,
            inputs: self.inputs,
            budget,
        }
    }

    fn cma(&self, c: CmaArm, joints: usize, budget: PolicyBudget) -> CmaParams {
        let d = LinearPolicy::parameter_count(joints, self.inputs);
        CmaParams {
            sigma0: c.sigma0,
            population: Some(default_population(d) * c.population_scale),
            inputs: self.inputs,
            budget,
        }
    }

    /// The budget of this arm on `setup`'s snake: QDSEGA's seconds × `budget_factor`.
    pub fn budget(&self, setup: &SnakeSetup) -> PolicyBudget {
        PolicyBudget {
            seconds: setup.qdsega_seconds() * self.budget_factor,
            ..PolicyBudget::default()
        }
    }
}

/// One run's row: the arm, the snake, the judged behaviour and the run's accounts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyRunRow {
    /// The arm's name.
    pub arm: String,
    /// `ars` or `cma`.
    pub learner: String,
    /// `state` or `state+clock`.
    pub inputs: String,
    /// Links N.
    pub n_links: usize,
    /// Seed.
    pub seed: u64,
    /// τ_max of every joint \[N·m\].
    pub torque_limit_nm: f64,
    /// Learning budget \[s\].
    pub budget_s: f64,
    /// Progress toward the goal of the judged episode \[m\].
    pub progress_m: f64,
    /// The same per second of the episode \[m/s\].
    pub speed_m_per_s: f64,
    /// Whether `progress_m` reaches the success threshold.
    pub success: bool,
    /// The initial policy's progress \[m\].
    pub initial_progress_m: f64,
    /// The learning curve's progress at 1/K … K/K of the budget, `;`-separated \[m\].
    pub curve: String,
    /// Learning seconds used \[s\].
    pub learning_s: f64,
    /// Learning episodes.
    pub learning_episodes: u64,
    /// Iterations (ARS) or generations (CMA-ES).
    pub iterations: u64,
    /// Episodes per iteration.
    pub episodes_per_iteration: u64,
    /// Learning episodes that ended early.
    pub diverged_episodes: u64,
    /// ARS iterations with all returns equal.
    pub flat_iterations: u64,
    /// CMA-ES's termination reasons before the budget, `;`-separated (empty: the budget).
    pub terminated: String,
    /// Largest |torque| of the whole run \[N·m\] (≤ τ_max).
    pub max_torque_nm: f64,
    /// Largest |joint angle| of the judged episode \[deg\].
    pub max_angle_deg: f64,
    /// RK4 steps of the learning episodes.
    pub learning_rk4_steps: u64,
    /// RK4 steps of the measurements.
    pub evaluation_rk4_steps: u64,
}

impl PolicyRunRow {
    fn of(arm: &PolicyArm, seed: u64, budget_s: f64, success_progress: f64, o: &PolicyOutcome) -> Self {
        Self {
            arm: arm.name.clone(),
            learner: arm.learner.label().to_owned(),
            inputs: o.inputs.label().to_owned(),
            n_links: o.n_links,
            seed,
            torque_limit_nm: o.torque_limit_nm,
            budget_s,
            progress_m: o.behaviour.progress_m,
            speed_m_per_s: o.behaviour.speed_m_per_s,
            success: o.behaviour.progress_m >= success_progress,
            initial_progress_m: o.initial_progress_m,
            curve: o
                .curve
                .iter()
                .map(|c| format!("{:.4}", c.progress_m))
                .collect::<Vec<_>>()
                .join(";"),
            learning_s: o.learning_s,
            learning_episodes: o.learning_episodes,
            iterations: o.iterations,
            episodes_per_iteration: o.episodes_per_iteration,
            diverged_episodes: o.diverged_episodes,
            flat_iterations: o.flat_iterations,
            terminated: o.terminated.join(";"),
            max_torque_nm: o.max_torque_nm,
            max_angle_deg: o.behaviour.max_angle_deg,
            learning_rk4_steps: o.learning_rk4_steps,
            evaluation_rk4_steps: o.evaluation_rk4_steps,
        }
    }
}

/// One run of `arm` with `seed` on the `n`-link snake of `cfg` (its base, torque settings and
/// success threshold; its learners, links and seeds are not read).
///
/// # Errors
/// [`SnakeLearnerError`] when the config or the arm is out of range.
pub fn run_policy(
    cfg: &SnakeDevConfig,
    n: usize,
    arm: &PolicyArm,
    seed: u64,
) -> Result<PolicyRunRow, SnakeLearnerError> {
    cfg.validate()?;
    arm.validate().map_err(|e| e.within(&format!("arm {}", arm.name)))?;
    let setup = SnakeSetup::for_links(&cfg.base()?, n)?;
    let mut env = cfg.torque_env(&setup)?;
    let budget = arm.budget(&setup);
    let out = match arm.learner {
        PolicyLearner::Ars(a) => Ars {
            params: arm.ars(a, budget),
        }
        .learn_seeded(&mut env, seed)?,
        PolicyLearner::Cma(c) => Cma {
            params: arm.cma(c, env.n_joints(), budget),
        }
        .learn_seeded(&mut env, seed)?,
    };
    Ok(PolicyRunRow::of(arm, seed, budget.seconds, cfg.success_progress, &out))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> (SnakeDevConfig, PolicyArm, PolicyArm) {
        let cfg = SnakeDevConfig {
            base: Some(SnakeSetup::default()),
            success_progress: 0.1,
            ..SnakeDevConfig::default()
        };
        let ars = PolicyArm {
            name: "a".into(),
            learner: PolicyLearner::Ars(ArsArm {
                step: 0.02,
                noise: 0.01,
                directions: 2,
                top: 1,
            }),
            inputs: Inputs::State,
            budget_factor: 0.005,
        };
        let cma = PolicyArm {
            name: "c".into(),
            learner: PolicyLearner::Cma(CmaArm {
                sigma0: 0.5,
                population_scale: 2,
            }),
            inputs: Inputs::StateAndClock,
            budget_factor: 0.005,
        };
        (cfg, ars, cma)
    }

    #[test]
    fn an_arm_runs_its_learner_under_its_budget_and_the_limit() {
        // BI.R38: a run's row is its learner's, within the arm's budget (QDSEGA's seconds ×
        // the factor), under τ_max(N); CMA-ES's λ is the crate's times the scale; the same
        // seed gives the same row.
        let (cfg, ars, cma) = tiny();
        let a = run_policy(&cfg, 3, &ars, 100).unwrap();
        assert_eq!((a.learner.as_str(), a.inputs.as_str(), a.n_links), ("ars", "state", 3));
        assert_eq!(a.budget_s, 40_200.0 * 0.005);
        assert!(a.learning_s <= a.budget_s && a.learning_episodes > 0);
        assert_eq!(a.episodes_per_iteration, 4);
        assert!(a.max_torque_nm <= a.torque_limit_nm);
        assert_eq!(a.curve.split(';').count(), 10);
        assert_eq!(a, run_policy(&cfg, 3, &ars, 100).unwrap());
        let c = run_policy(&cfg, 3, &cma, 100).unwrap();
        let d = LinearPolicy::parameter_count(2, Inputs::StateAndClock);
        assert_eq!(c.episodes_per_iteration as usize, 2 * default_population(d));
        assert_eq!((c.learner.as_str(), c.inputs.as_str()), ("cma", "state+clock"));
        assert!(c.max_torque_nm <= c.torque_limit_nm);
    }

    #[test]
    fn a_bad_arm_is_refused_naming_its_field() {
        let (cfg, mut ars, mut cma) = tiny();
        ars.budget_factor = 0.0;
        let e = run_policy(&cfg, 3, &ars, 100).unwrap_err().to_string();
        assert!(e.contains("budget_factor"), "{e}");
        if let PolicyLearner::Cma(c) = &mut cma.learner {
            c.population_scale = 0;
        }
        let e = run_policy(&cfg, 3, &cma, 100).unwrap_err().to_string();
        assert!(e.contains("population_scale"), "{e}");
    }
}
