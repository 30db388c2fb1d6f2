//! One learning run of a policy learner without a body image ([`super::ars`],
//! [`super::cma`]): its budget in simulated seconds, its learning curve and what it returns.
//!
//! **Budget.** A learner spends at most $B$ simulated seconds of learning episodes (default
//! [`QDSEGA_SECONDS`] = 40 200 s, what QDSEGA's learning takes on the snake, its per-generation
//! greedy rollouts included: 10 × (200 × 20 + 20) moves of 1 s). It learns in whole iterations
//! (ARS: $2N$ episodes, CMA-ES: a generation of $\lambda$), each episode costing the
//! environment's `episode_time` $T$; it stops when the next iteration would exceed the
//! budget, $u + kT > B$ for $u$ the seconds used and $k$ the iteration's episodes, so up to
//! $kT$ seconds may stay unused.
//!
//! **Learning curve.** At the points $c_j = jB/K$, $j = 1..K$ ($K$ = `curve_points`, 10),
//! the current policy (ARS: $\theta$ with the current normalisation; CMA-ES: the mean) is run
//! for one episode: its progress is the curve's value at $c_j$, taken after the first
//! iteration with $u \ge c_j$. The points still ahead when learning stops are taken there, at
//! $u < c_j$, with the final policy. These evaluations and the judged behaviour are
//! **measurements, not counted in the budget**: they change nothing the learner does (ARS
//! pushes no evaluation state into its statistics). Round 2 counts the same way: the tabular
//! learner's greedy evaluations lie outside its budget, while a rollout a learner learns from
//! (QDSEGA's and the GA learner's per-generation greedy rollouts, which feed the next
//! generation) is inside it.
//!
//! **Judged behaviour.** The final policy's one episode from the initial state: its progress
//! toward the goal \[m\] and speed (progress over the episode's length, m/s), as round 2
//! judges a torque learner's last greedy rollout. The policies are deterministic, so it is the
//! last curve point's episode.

use serde::{Deserialize, Serialize};

use super::policy::{run_episode, Episode, Inputs, LinearPolicy};
use crate::snake::torque_env::TorqueSnake;
use qdsega::config::{at_least, require, RangeError, Validate};

/// QDSEGA's learning on the snake in simulated seconds: 10 × (200 × 20 + 20) moves of 1 s.
pub const QDSEGA_SECONDS: f64 = 40_200.0;

/// The budget of a policy learner and its learning curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyBudget {
    /// Learning budget $B$ in simulated seconds (> 0). Default [`QDSEGA_SECONDS`].
    pub seconds: f64,
    /// Points $K$ of the learning curve (≥ 1). Default 10.
    pub curve_points: usize,
}

impl Default for PolicyBudget {
    fn default() -> Self {
        Self {
            seconds: QDSEGA_SECONDS,
            curve_points: 10,
        }
    }
}

impl Validate for PolicyBudget {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            self.seconds.is_finite() && self.seconds > 0.0 && self.seconds <= 1e9,
            "seconds",
            self.seconds,
            "in (0, 1e9]",
        )?;
        at_least("curve_points", self.curve_points, 1)?;
        require(
            self.curve_points <= 10_000,
            "curve_points",
            self.curve_points,
            "<= 10000",
        )
    }
}

/// One point of a learning curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// The point $c_j = jB/K$ of the budget \[s\].
    pub target_s: f64,
    /// Learning seconds used when it was taken \[s\] (≥ `target_s` but for the points taken
    /// at the stop).
    pub used_s: f64,
    /// The current policy's progress toward the goal over one episode \[m\].
    pub progress_m: f64,
}

/// The judged behaviour: the final policy's episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Judged {
    /// Progress toward the goal over the episode \[m\].
    pub progress_m: f64,
    /// The same per second of the episode \[m/s\].
    pub speed_m_per_s: f64,
    /// The largest |torque| it applied \[N·m\] (≤ τ_max).
    pub max_torque_nm: f64,
    /// The largest |joint angle| at an interval's end \[deg\].
    pub max_angle_deg: f64,
    /// Intervals simulated.
    pub intervals: usize,
    /// Whether the state stayed finite and the policy acted at every interval.
    pub finite: bool,
}

/// What one run of a policy learner returns: everything a record of it needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyOutcome {
    /// Which learner: `"ars"` or `"cma-es"`.
    pub learner: String,
    /// What the policy observes.
    pub inputs: Inputs,
    /// Links $N$.
    pub n_links: usize,
    /// τ_max of every joint \[N·m\].
    pub torque_limit_nm: f64,
    /// The final policy.
    pub policy: LinearPolicy,
    /// Its judged episode.
    pub behaviour: Judged,
    /// The progress of the initial policy over one episode \[m\] (a measurement, like the
    /// curve).
    pub initial_progress_m: f64,
    /// The learning curve, `curve_points` points.
    pub curve: Vec<CurvePoint>,
    /// The largest |torque| applied during the whole run, learning and evaluations \[N·m\].
    pub max_torque_nm: f64,
    /// Learning seconds used (simulated intervals of learning episodes × Δt) \[s\].
    pub learning_s: f64,
    /// Learning episodes.
    pub learning_episodes: u64,
    /// Iterations (ARS) or generations (CMA-ES).
    pub iterations: u64,
    /// Learning episodes per iteration ($2N$, or $\lambda$).
    pub episodes_per_iteration: u64,
    /// Learning episodes that ended early (state not finite, or no torque).
    pub diverged_episodes: u64,
    /// ARS: iterations whose $2b$ returns were all equal ($\sigma_R = 0$), so no step was
    /// taken. CMA-ES: 0.
    pub flat_iterations: u64,
    /// CMA-ES: the crate's termination reasons if it stopped before the budget (empty when the
    /// budget ended the run). ARS: empty.
    pub terminated: Vec<String>,
    /// RK4 steps of the learning episodes.
    pub learning_rk4_steps: u64,
    /// RK4 steps of the measurements (initial policy, curve, judged episode).
    pub evaluation_rk4_steps: u64,
}

/// The run's accounts: seconds, episodes, curve (module docs).
#[derive(Debug)]
pub(crate) struct Ledger {
    budget: PolicyBudget,
    episode_s: f64,
    steps_per_interval: u64,
    interval_s: f64,
    learning_intervals: u64,
    pub(crate) episodes: u64,
    pub(crate) diverged: u64,
    pub(crate) iterations: u64,
    evaluation_intervals: u64,
    pub(crate) curve: Vec<CurvePoint>,
    last: Option<Episode>,
}

impl Ledger {
    pub(crate) fn new(budget: PolicyBudget, env: &TorqueSnake) -> Self {
        let p = env.params();
        Self {
            budget,
            episode_s: p.intervals_per_episode() as f64 * p.interval,
            steps_per_interval: p.steps_per_interval() as u64,
            interval_s: p.interval,
            learning_intervals: 0,
            episodes: 0,
            diverged: 0,
            iterations: 0,
            evaluation_intervals: 0,
            curve: Vec::with_capacity(budget.curve_points),
            last: None,
        }
    }

    /// Learning seconds used.
    pub(crate) fn used_s(&self) -> f64 {
        self.learning_intervals as f64 * self.interval_s
    }

    /// Whether `episodes` more learning episodes fit in the budget (whole episodes counted).
    pub(crate) fn affords(&self, episodes: u64) -> bool {
        let need = (self.episodes + episodes) as f64 * self.episode_s;
        need <= self.budget.seconds * (1.0 + 1e-12)
    }

    /// Books one learning episode.
    pub(crate) fn learned(&mut self, e: &Episode) {
        self.episodes += 1;
        self.learning_intervals += e.intervals as u64;
        self.diverged += u64::from(!e.finite);
    }

    fn target(&self, j: usize) -> f64 {
        self.budget.seconds * j as f64 / self.budget.curve_points as f64
    }

    /// Whether the next curve point is due (its target reached, whole episodes counted so an
    /// early-ended episode does not delay it).
    pub(crate) fn point_due(&self) -> bool {
        let j = self.curve.len() + 1;
        j <= self.budget.curve_points && self.episodes as f64 * self.episode_s >= self.target(j) * (1.0 - 1e-12)
    }

    /// Runs `policy` for one measured episode (not counted in the budget).
    pub(crate) fn measure(&mut self, env: &mut TorqueSnake, policy: &LinearPolicy) -> Episode {
        let e = run_episode(env, policy, None);
        self.evaluation_intervals += e.intervals as u64;
        e
    }

    /// Takes every due curve point with `policy` (one episode for all of them).
    pub(crate) fn take_due_points(&mut self, env: &mut TorqueSnake, policy: &LinearPolicy) {
        if !self.point_due() {
            return;
        }
        let e = self.measure(env, policy);
        while self.point_due() {
            self.push_point(e.progress);
        }
        self.last = Some(e);
    }

    fn push_point(&mut self, progress: f64) {
        let j = self.curve.len() + 1;
        self.curve.push(CurvePoint {
            target_s: self.target(j),
            used_s: self.used_s(),
            progress_m: progress,
        });
    }

    /// Completes the run with the final `policy`: the curve points still ahead and the judged
    /// episode.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn finish(
        mut self,
        env: &mut TorqueSnake,
        learner: &str,
        policy: LinearPolicy,
        initial_progress_m: f64,
        episodes_per_iteration: u64,
        flat_iterations: u64,
        terminated: Vec<String>,
    ) -> PolicyOutcome {
        // The last curve point's episode is the final policy's unless points remain.
        let e = match self.last.take() {
            Some(e) if self.curve.len() == self.budget.curve_points => e,
            _ => {
                let e = self.measure(env, &policy);
                while self.curve.len() < self.budget.curve_points {
                    self.push_point(e.progress);
                }
                e
            }
        };
        let p = env.params();
        PolicyOutcome {
            learner: learner.to_owned(),
            inputs: policy.inputs,
            n_links: env.n_joints() + 1,
            torque_limit_nm: p.torque_limit,
            behaviour: Judged {
                progress_m: e.progress,
                speed_m_per_s: e.progress / self.episode_s,
                max_torque_nm: e.max_torque,
                max_angle_deg: e.max_angle_deg,
                intervals: e.intervals,
                finite: e.finite,
            },
            policy,
            initial_progress_m,
            curve: self.curve,
            max_torque_nm: env.max_torque_applied(),
            learning_s: self.learning_intervals as f64 * self.interval_s,
            learning_episodes: self.episodes,
            iterations: self.iterations,
            episodes_per_iteration,
            diverged_episodes: self.diverged,
            flat_iterations,
            terminated,
            learning_rk4_steps: self.learning_intervals * self.steps_per_interval,
            evaluation_rk4_steps: self.evaluation_intervals * self.steps_per_interval,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budget_validation_names_the_field() {
        // Out-of-range budgets are refused naming the field.
        let bad = |f: fn(&mut PolicyBudget)| {
            let mut b = PolicyBudget::default();
            f(&mut b);
            b.validate().unwrap_err().field
        };
        assert_eq!(bad(|b| b.seconds = 0.0), "seconds");
        assert_eq!(bad(|b| b.seconds = f64::NAN), "seconds");
        assert_eq!(bad(|b| b.curve_points = 0), "curve_points");
        PolicyBudget::default().validate().unwrap();
    }
}
