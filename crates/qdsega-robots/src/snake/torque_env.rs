//! The snake driven directly by joint torques: no lower agents, no body image, no penalty.
//!
//! The learner of [`crate::bodyimage::torque`] acts on the robot of
//! [`super::dynamics`] itself. An **action** is one torque level per joint,
//! $$ u_i \in \{0, -\tau_{\max}, +\tau_{\max}\} \quad (\text{level } 0, 1, 2), $$
//! $3^{N-1}$ actions, held for one **control interval** $\Delta t$ (zero-order hold, as the
//! PD agents' torque is held over each of their integration steps). $\tau_{\max}$ is the
//! PD lower agents' torque limit, so both learners drive the same motors. Level 0 is zero
//! torque so that the lowest action index — the evaluated policy's tie-break, which decides
//! the action at a state never visited — relaxes every joint.
//!
//! The **state** the learner sees is the discretised joint angles and joint rates,
//! $$ s = \big(b_\phi(\phi_1), b_{\dot\phi}(\dot\phi_1), \dots, b_\phi(\phi_{N-1}),
//!    b_{\dot\phi}(\dot\phi_{N-1})\big), $$
//! with equal-width bins over $[-\phi_{\lim}, \phi_{\lim}]$ and
//! $[-\dot\phi_{\lim}, \dot\phi_{\lim}]$, values outside falling into the end bins
//! ([`Bins`]); its code is the mixed-radix number of those digits, joint 1 most
//! significant ([`TorqueSnake::state_code`]). Without the rates the body is not
//! controllable from the state: the same angles are reached swinging either way.
//!
//! The **reward** of an interval is QDSEGA's snake reward: the decrease of the distance from
//! the centre of mass to the far goal over the interval ([`Locomotion`]). An episode starts
//! from QDSEGA's initial state (straight, at rest, at the origin, heading 0) and lasts
//! `episode_time` seconds; nothing ends it early.
//!
//! **Integration.** Classical RK4 ([`SnakeModel::rk4_step_in`]) with
//! $n = \lceil \Delta t / h_{\max} \rceil$ steps of $h = \Delta t / n$ per interval, so that
//! torque switches fall on step boundaries. Without the PD loop the stiffest modes are the
//! body's own (friction over link inertia), so $h_{\max}$ may exceed the PD agents' 1 ms; its
//! error against 1 ms is measured in `spec/bodyimage.md` (section *Round 2*).
//!
//! The model has no joint limits (nor do the PD agents need any: their levels span ±60°);
//! the largest $|\phi|$ a run reaches is recorded ([`TorqueSnake::max_abs_angle`]).

use serde::{Deserialize, Serialize};

use super::body::{GoalParams, Locomotion};
use super::dynamics::{SnakeModel, SnakeState, Workspace};
use qdsega::config::{at_least, positive, require, RangeError, Validate};

/// Torque levels per joint: 0, −τ_max, +τ_max.
pub const TORQUE_LEVELS: usize = 3;

/// Equal-width bins over $[-\mathit{limit}, \mathit{limit}]$; a value beyond either end falls
/// into the end bin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bins {
    /// Number of bins, ≥ 1 (an odd count has a bin centred on 0).
    pub count: usize,
    /// Half-width of the binned range (> 0), in the unit of the binned quantity.
    pub limit: f64,
}

impl Bins {
    /// The bin of `x`: `floor((x + limit) / (2 limit / count))`, clamped to `0..count`. NaN
    /// falls into bin 0.
    pub fn index(&self, x: f64) -> u64 {
        let width = 2.0 * self.limit / self.count as f64;
        let k = ((x + self.limit) / width).floor();
        if k.is_nan() || k < 0.0 {
            0
        } else {
            (k as u64).min(self.count as u64 - 1)
        }
    }

    fn validate(&self) -> Result<(), RangeError> {
        at_least("count", self.count, 1)?;
        require(self.count <= 255, "count", self.count, "<= 255")?;
        positive("limit", self.limit)
    }
}

/// Parameters of the torque-driven snake (SI units, angles of the bins in degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TorqueEnvParams {
    /// τ_max of every joint \[N·m\] (> 0): the PD lower agents' torque limit.
    pub torque_limit: f64,
    /// Control interval Δt \[s\] (> 0): how long one action's torques are held.
    pub interval: f64,
    /// Largest integration step h_max \[s\], in (0, interval].
    pub dt: f64,
    /// Bins of every joint angle; `limit` in degrees.
    pub angle_bins: Bins,
    /// Bins of every joint rate; `limit` in rad/s.
    pub rate_bins: Bins,
    /// Length of an episode \[s\] (≥ interval): QDSEGA's 20 moves of 1 s.
    pub episode_time: f64,
}

impl Default for TorqueEnvParams {
    fn default() -> Self {
        Self {
            torque_limit: 0.5,
            interval: 0.1,
            dt: 0.005,
            angle_bins: Bins { count: 5, limit: 60.0 },
            rate_bins: Bins { count: 3, limit: 3.0 },
            episode_time: 20.0,
        }
    }
}

impl Validate for TorqueEnvParams {
    fn validate(&self) -> Result<(), RangeError> {
        positive("torque_limit", self.torque_limit)?;
        positive("interval", self.interval)?;
        require(
            self.dt.is_finite() && self.dt > 0.0 && self.dt <= self.interval && self.interval / self.dt <= 1e7,
            "dt",
            self.dt,
            "in (0, interval], at most 1e7 steps per interval",
        )?;
        self.angle_bins.validate().map_err(|e| e.within("angle_bins"))?;
        self.rate_bins.validate().map_err(|e| e.within("rate_bins"))?;
        require(
            self.episode_time.is_finite() && self.episode_time >= self.interval,
            "episode_time",
            self.episode_time,
            ">= interval",
        )?;
        require(
            self.episode_time / self.interval <= 1e9,
            "episode_time",
            self.episode_time,
            "at most 1e9 intervals",
        )
    }
}

impl TorqueEnvParams {
    /// Integration steps per interval, $\lceil \Delta t / h_{\max} \rceil$ (the slack of
    /// [`super::lower::LowerAgentParams::n_steps`]: 0.1 / 0.005 is 20 steps, not 21).
    pub fn steps_per_interval(&self) -> usize {
        ((self.interval / self.dt) * (1.0 - 1e-12)).ceil().max(1.0) as usize
    }

    /// Intervals per episode, $\lfloor T_{\mathrm{ep}} / \Delta t \rceil$ (rounded).
    pub fn intervals_per_episode(&self) -> usize {
        (self.episode_time / self.interval).round().max(1.0) as usize
    }

    /// Discrete states of one joint (angle bins × rate bins).
    pub fn states_per_joint(&self) -> u64 {
        (self.angle_bins.count * self.rate_bins.count) as u64
    }
}

/// The torque of level `level` as a multiple of τ_max: 0, −1, +1.
pub fn level_sign(level: u8) -> f64 {
    match level {
        0 => 0.0,
        1 => -1.0,
        2 => 1.0,
        _ => panic!("torque level {level} is not one of 0, 1, 2"),
    }
}

/// The snake, its goal and the torque-driven interval step.
pub struct TorqueSnake {
    model: SnakeModel,
    params: TorqueEnvParams,
    goal: Locomotion,
    ws: Workspace,
    u: Vec<f64>,
    max_torque: f64,
    max_angle: f64,
    intervals: u64,
}

impl std::fmt::Debug for TorqueSnake {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TorqueSnake")
            .field("params", &self.params)
            .field("intervals", &self.intervals)
            .finish()
    }
}

impl TorqueSnake {
    /// The robot `model` driven by torques as `params` say, toward the goal of `goal`.
    ///
    /// # Errors
    /// A [`RangeError`] naming the field when `params` or `goal` is out of range, or when the
    /// state code of `model`'s joints would not fit in 64 bits.
    pub fn new(model: SnakeModel, params: TorqueEnvParams, goal: &GoalParams) -> Result<Self, RangeError> {
        params.validate()?;
        goal.validate().map_err(|e| e.within("goal"))?;
        let nj = model.n_joints();
        let fits = (0..nj).try_fold(1u64, |acc, _| acc.checked_mul(params.states_per_joint()));
        require(
            fits.is_some(),
            "angle_bins",
            params.angle_bins.count,
            "(angle bins × rate bins)^(joints) < 2^64",
        )?;
        let ws = model.workspace();
        Ok(Self {
            goal: Locomotion::new(goal),
            u: vec![0.0; nj],
            model,
            params,
            ws,
            max_torque: 0.0,
            max_angle: 0.0,
            intervals: 0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &TorqueEnvParams {
        &self.params
    }

    /// The dynamic model.
    pub fn model(&self) -> &SnakeModel {
        &self.model
    }

    /// Joints $N - 1$.
    pub fn n_joints(&self) -> usize {
        self.model.n_joints()
    }

    /// Actions $3^{N-1}$.
    pub fn actions(&self) -> u64 {
        (0..self.n_joints()).fold(1u64, |acc, _| acc.saturating_mul(TORQUE_LEVELS as u64))
    }

    /// QDSEGA's initial state: straight, at rest, at the origin, heading 0.
    pub fn initial(&self) -> SnakeState {
        SnakeState::at_rest(&vec![0.0; self.n_joints()], 0.0, [0.0, 0.0])
    }

    /// The distance from the centre of mass of `s` to the goal \[m\].
    pub fn distance(&self, s: &SnakeState) -> f64 {
        self.goal.distance(s)
    }

    /// The discrete state of `s` (see the module docs).
    pub fn state_code(&self, s: &SnakeState) -> u64 {
        let (a, r) = (&self.params.angle_bins, &self.params.rate_bins);
        let base = self.params.states_per_joint();
        let mut code = 0u64;
        for i in 0..self.n_joints() {
            let phi = (s.theta[i] - s.theta[i + 1]).to_degrees();
            let rate = s.theta_dot[i] - s.theta_dot[i + 1];
            code = code * base + a.index(phi) * r.count as u64 + r.index(rate);
        }
        code
    }

    /// Holds the torque levels `levels` (one per joint: 0, −τ_max, +τ_max) for one
    /// interval from `s`; returns the reward (decrease of the distance to the goal), or
    /// `None` if the state became non-finite.
    ///
    /// # Panics
    /// If `levels` has not one entry per joint or holds a level other than 0, 1, 2.
    pub fn step(&mut self, s: &mut SnakeState, levels: &[u8]) -> Option<f64> {
        assert_eq!(levels.len(), self.n_joints(), "one torque level per joint");
        let tau = self.params.torque_limit;
        for (u, &l) in self.u.iter_mut().zip(levels) {
            *u = tau * level_sign(l);
            self.max_torque = self.max_torque.max(u.abs());
        }
        self.hold(s)
    }

    /// Holds the joint torques `torques` \[N·m\] (one per joint, each clamped to ±τ_max) for
    /// one interval from `s`, integrated as [`Self::step`] integrates its levels. As
    /// [`Self::step`].
    ///
    /// # Panics
    /// If `torques` has not one entry per joint or holds NaN.
    pub fn step_torques(&mut self, s: &mut SnakeState, torques: &[f64]) -> Option<f64> {
        assert_eq!(torques.len(), self.n_joints(), "one torque per joint");
        let tau = self.params.torque_limit;
        for (u, &t) in self.u.iter_mut().zip(torques) {
            assert!(!t.is_nan(), "a joint torque is NaN");
            *u = t.clamp(-tau, tau);
            self.max_torque = self.max_torque.max(u.abs());
        }
        self.hold(s)
    }

    /// Integrates the held torques `self.u` over one interval from `s`.
    fn hold(&mut self, s: &mut SnakeState) -> Option<f64> {
        crate::work::add(crate::work::Work::SnakeUnits, 1);
        let before = self.goal.distance(s);
        let n = self.params.steps_per_interval();
        let h = self.params.interval / n as f64;
        for _ in 0..n {
            self.model.rk4_step_in(&mut self.ws, s, &self.u, h);
        }
        self.intervals += 1;
        if !s.is_finite() {
            return None;
        }
        for w in s.theta.windows(2) {
            self.max_angle = self.max_angle.max((w[0] - w[1]).abs());
        }
        Some(before - self.goal.distance(s))
    }

    /// Holds the action of code `action` (base-3 digits, joint 1 most significant) for one
    /// interval; `levels` is scratch space. As [`Self::step`].
    pub fn step_action(&mut self, s: &mut SnakeState, action: u64, levels: &mut Vec<u8>) -> Option<f64> {
        crate::codes::decode(action, TORQUE_LEVELS as u64, self.n_joints(), levels);
        self.step(s, levels)
    }

    /// The largest |torque| applied to any joint so far \[N·m\].
    pub fn max_torque_applied(&self) -> f64 {
        self.max_torque
    }

    /// The largest |joint angle| reached at the end of any interval so far \[rad\].
    pub fn max_abs_angle(&self) -> f64 {
        self.max_angle
    }

    /// Intervals simulated so far.
    pub fn intervals(&self) -> u64 {
        self.intervals
    }

    /// Simulated time so far \[s\].
    pub fn simulated_seconds(&self) -> f64 {
        self.intervals as f64 * self.params.interval
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::snake::dynamics::SnakeParams;

    fn snake(n: usize) -> TorqueSnake {
        let model = SnakeModel::new(&SnakeParams {
            n_links: n,
            ..SnakeParams::default()
        })
        .unwrap();
        TorqueSnake::new(model, TorqueEnvParams::default(), &GoalParams::default()).unwrap()
    }

    #[test]
    fn bins_clamp_and_centre() {
        // BI.R16: five bins over ±60: edges at −36, −12, 12, 36; beyond the range the end
        // bins; 0 in the centre bin; NaN in bin 0.
        let b = Bins { count: 5, limit: 60.0 };
        let idx: Vec<u64> = [
            -1e9,
            -60.0,
            -36.1,
            -35.9,
            -12.1,
            0.0,
            11.9,
            12.1,
            36.1,
            60.0,
            1e9,
            f64::NAN,
        ]
        .iter()
        .map(|&x| b.index(x))
        .collect();
        assert_eq!(idx, vec![0, 0, 0, 1, 1, 2, 2, 3, 4, 4, 4, 0]);
        assert_eq!(Bins { count: 1, limit: 1.0 }.index(0.3), 0);
    }

    #[test]
    fn state_code_is_mixed_radix_of_the_joint_bins() {
        // BI.R16: a 3-link snake (2 joints), 5 angle × 3 rate bins: joint 1 at +20° and
        // −5 rad/s (bins 3, 0), joint 2 at −50° at rest (bins 0, 1): code (3·3 + 0)·15 +
        // (0·3 + 1) = 136. The straight snake at rest is (2·3 + 1)·15 + 7 = 112.
        let env = snake(3);
        let mut s = SnakeState::at_rest(&[20f64.to_radians(), -50f64.to_radians()], 0.3, [1.0, 2.0]);
        s.theta_dot = vec![-5.0, 0.0, 0.0];
        assert_eq!(env.state_code(&s), 136);
        assert_eq!(env.state_code(&env.initial()), 112);
    }

    #[test]
    fn levels_map_to_zero_and_the_limit() {
        // BI.R15: level 0 is no torque, 1 is −τ_max, 2 is +τ_max.
        assert_eq!([0u8, 1, 2].map(level_sign), [0.0, -1.0, 1.0]);
        let mut env = snake(3);
        let mut s = env.initial();
        // Zero torque from rest: nothing moves, the reward is 0.
        assert_eq!(env.step(&mut s, &[0, 0]), Some(0.0));
        assert_eq!(s, env.initial());
        assert_eq!(env.max_torque_applied(), 0.0);
        env.step(&mut s, &[2, 1]);
        assert_eq!(env.max_torque_applied(), 0.5);
        assert_eq!(env.actions(), 9);
    }

    #[test]
    fn validation_names_the_field() {
        // BI.R16: out-of-range parameters are refused, naming the field.
        let bad = |f: fn(&mut TorqueEnvParams)| {
            let mut p = TorqueEnvParams::default();
            f(&mut p);
            p.validate().unwrap_err().field
        };
        assert_eq!(bad(|p| p.torque_limit = 0.0), "torque_limit");
        assert_eq!(bad(|p| p.dt = 0.2), "dt");
        assert_eq!(bad(|p| p.angle_bins.count = 0), "angle_bins.count");
        assert_eq!(bad(|p| p.rate_bins.limit = f64::NAN), "rate_bins.limit");
        assert_eq!(bad(|p| p.episode_time = 0.01), "episode_time");
        assert_eq!(TorqueEnvParams::default().steps_per_interval(), 20);
        assert_eq!(TorqueEnvParams::default().intervals_per_episode(), 200);
    }
}
