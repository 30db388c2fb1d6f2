//! The snake robot as a QDSEGA body and its locomotion task (paper §7, MODEL.md §3).
//!
//! **Body.** An action is a vector of desired joint levels; level $k$ of a joint is the
//! angle $\phi_{\min} + k\thinspace\Delta\phi$. The lower agents ([`execute_move`]) track a ramp
//! from the current angles to the desired ones for one step time and report the move
//! realised (every joint within tolerance and at rest) or a penalty.
//!
//! During learning a move always starts from the rest state of its `from` levels: the
//! dynamics are invariant under rotation and translation of the plane (law SN.D8), so the
//! move is simulated once from a canonical pose (centre of mass at the origin, heading 0),
//! memoised, and carried to the actual pose by the rigid motion
//! $g = (R(\bar\theta), p)$ of the start. The residual error and motion a realised move
//! may leave (within the lower agents' tolerances) are dropped by this reset; the acquired
//! behaviour is then re-simulated continuously, without any reset, and judged on that
//! (`repro`).
//!
//! With [`MoveExecution::Continuous`] a move instead starts from the state the previous one
//! left (joint residuals, joint and body velocities kept), exactly as the judged
//! re-simulation executes it; nothing is memoised then (the state reached is a continuum),
//! so every learning step costs one simulation.
//!
//! **Task** (§7.1). Get closer to a far goal: the reward of a move is the decrease of the
//! distance from the centre of mass to the goal, in metres.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::dynamics::{SnakeModel, SnakeState};
use super::lower::{execute_move, LowerAgentParams, MoveOutcome};
use qdsega::config::{positive, require, RangeError, Validate};
use qdsega::engine::{Body, Levels, MoveResult, Reward, Task};
use qdsega::math;

/// The discrete desired joint angles of the upper agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointLevels {
    /// Levels per joint, in 2..=256. Default 7.
    pub levels: usize,
    /// Angle of level 0, degrees. Default −60.
    pub min_deg: f64,
    /// Angle between neighbouring levels, degrees (> 0). Default 20.
    pub step_deg: f64,
}

impl Default for JointLevels {
    fn default() -> Self {
        Self {
            levels: 7,
            min_deg: -60.0,
            step_deg: 20.0,
        }
    }
}

impl Validate for JointLevels {
    fn validate(&self) -> Result<(), RangeError> {
        require((2..=256).contains(&self.levels), "levels", self.levels, "in [2, 256]")?;
        require(self.min_deg.is_finite(), "min_deg", self.min_deg, "finite")?;
        positive("step_deg", self.step_deg)?;
        let max = self.min_deg + self.step_deg * (self.levels - 1) as f64;
        require(
            self.min_deg >= -180.0 && max <= 180.0,
            "step_deg",
            self.step_deg,
            "levels within [-180°, 180°]",
        )
    }
}

impl JointLevels {
    /// The angle of `level`, radians.
    pub fn angle(&self, level: u8) -> f64 {
        (self.min_deg + self.step_deg * f64::from(level)).to_radians()
    }

    /// The angles of a level vector, radians.
    pub fn angles(&self, levels: &[u8]) -> Vec<f64> {
        levels.iter().map(|&l| self.angle(l)).collect()
    }

    /// The level nearest to 0° (the straight body).
    pub fn straight(&self) -> u8 {
        let k = (-self.min_deg / self.step_deg).round();
        k.clamp(0.0, (self.levels - 1) as f64) as u8
    }
}

/// Where a move starts during learning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum MoveExecution {
    /// From the rest state of the current levels (joints exactly at their levels, nothing
    /// moving), carried by the rigid motion of the actual pose; memoised. Default.
    #[default]
    RestToRest,
    /// From the physical state the previous move left, the lower agents' reference
    /// starting at the measured joint angles (as in the judged re-simulation); not
    /// memoised.
    Continuous,
}

/// The snake driven by its lower agents.
#[derive(Debug, Clone)]
pub struct SnakeBody {
    /// The dynamic model.
    pub model: SnakeModel,
    /// The lower agents.
    pub lower: LowerAgentParams,
    /// The upper agent's joint levels.
    pub levels: JointLevels,
    /// Where a learning move starts.
    pub execution: MoveExecution,
    memo: BTreeMap<(Levels, Levels), Option<SnakeState>>,
    simulated: usize,
}

impl SnakeBody {
    /// A body of `model` with lower agents `lower` and levels `levels`, executing
    /// rest-to-rest.
    pub fn new(model: SnakeModel, lower: LowerAgentParams, levels: JointLevels) -> Self {
        Self {
            model,
            lower,
            levels,
            execution: MoveExecution::RestToRest,
            memo: BTreeMap::new(),
            simulated: 0,
        }
    }

    /// The same body executing moves as `execution` says.
    pub fn with_execution(mut self, execution: MoveExecution) -> Self {
        self.execution = execution;
        self
    }

    /// The move to `desired` from the physical state `physical`, simulated without reset or
    /// memo; `None` for a penalty.
    pub fn continuous_move(&mut self, physical: &SnakeState, desired: &[u8]) -> Option<SnakeState> {
        self.simulated += 1;
        let from = self.model.joint_angles(physical);
        let to = self.levels.angles(desired);
        let mut s = physical.clone();
        // As in `canonical_move`: inputs of a validated config cannot be rejected.
        match execute_move(&self.model, &self.lower, &mut s, &from, &to, 0.0, None) {
            Ok(MoveOutcome::Realised { .. }) => Some(s),
            _ => None,
        }
    }

    /// The state after the move `from` → `to` started at rest in the canonical pose, or
    /// `None` for a penalty (memoised).
    pub fn canonical_move(&mut self, from: &[u8], to: &[u8]) -> Option<SnakeState> {
        let key = (from.to_vec(), to.to_vec());
        if let Some(r) = self.memo.get(&key) {
            return r.clone();
        }
        let (a, b) = (self.levels.angles(from), self.levels.angles(to));
        let mut s = SnakeState::at_rest(&a, 0.0, [0.0, 0.0]);
        self.simulated += 1;
        // Inputs are finite levels of a validated config, so the lower agents cannot reject
        // them; an error would be a bug, and is treated as the move failing.
        let result = match execute_move(&self.model, &self.lower, &mut s, &a, &b, 0.0, None) {
            Ok(MoveOutcome::Realised { .. }) => Some(s),
            _ => None,
        };
        self.memo.insert(key, result.clone());
        result
    }

    /// The physical initial state (straight, at rest, at the origin, heading 0).
    pub fn initial_state(&self) -> SnakeState {
        self.initial().1
    }

    /// Moves simulated so far (rest-to-rest: the distinct moves; continuous: every move).
    pub fn distinct_moves(&self) -> usize {
        self.simulated
    }

    /// The memo of rest-to-rest moves and the count of simulated moves: what a checkpoint
    /// keeps of the body, so that a resumed run simulates (and counts) exactly the moves an
    /// uninterrupted one does.
    pub fn memo(&self) -> BodyMemo {
        BodyMemo {
            moves: self
                .memo
                .iter()
                .map(|((from, to), r)| (from.clone(), to.clone(), r.clone()))
                .collect(),
            simulated: self.simulated,
        }
    }

    /// The body with the memo `m` (of a body of the same config) restored.
    pub fn with_memo(mut self, m: BodyMemo) -> Self {
        self.memo = m.moves.into_iter().map(|(from, to, r)| ((from, to), r)).collect();
        self.simulated = m.simulated;
        self
    }
}

/// Gives the snake's state of a body's physical state (progress and rewards need it).
pub trait SnakePhysical {
    /// The snake's state.
    fn snake(&self) -> &SnakeState;
}

impl SnakePhysical for SnakeState {
    fn snake(&self) -> &SnakeState {
        self
    }
}

/// The saved memo of a [`SnakeBody`] ([`SnakeBody::memo`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyMemo {
    /// Every memoised move: from levels, to levels, the canonical end state (`None`: a
    /// penalty), in key order.
    pub moves: Vec<(Levels, Levels, Option<SnakeState>)>,
    /// Moves simulated so far.
    pub simulated: usize,
}

/// `s` moved by the rigid motion: rotation by `psi` about the origin, then translation by
/// `p`.
pub fn transform(s: &SnakeState, psi: f64, p: [f64; 2]) -> SnakeState {
    let (sn, cs) = math::sin_cos(psi);
    let rot = |v: [f64; 2]| [cs * v[0] - sn * v[1], sn * v[0] + cs * v[1]];
    let q = rot(s.p);
    SnakeState {
        theta: s.theta.iter().map(|t| t + psi).collect(),
        p: [q[0] + p[0], q[1] + p[1]],
        theta_dot: s.theta_dot.clone(),
        p_dot: rot(s.p_dot),
    }
}

impl Body for SnakeBody {
    type Physical = SnakeState;

    fn n_joints(&self) -> usize {
        self.model.n_joints()
    }

    fn levels(&self) -> usize {
        self.levels.levels
    }

    fn initial(&self) -> (Levels, SnakeState) {
        let l = vec![self.levels.straight(); self.model.n_joints()];
        let s = SnakeState::at_rest(&self.levels.angles(&l), 0.0, [0.0, 0.0]);
        (l, s)
    }

    fn try_move(&mut self, current: &[u8], physical: &SnakeState, desired: &[u8]) -> MoveResult<SnakeState> {
        let next = match self.execution {
            MoveExecution::RestToRest => self
                .canonical_move(current, desired)
                .map(|c| transform(&c, physical.heading(), physical.p)),
            MoveExecution::Continuous => self.continuous_move(physical, desired),
        };
        next.map_or(MoveResult::Penalty, MoveResult::Realised)
    }
}

/// Parameters of the locomotion task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GoalParams {
    /// Distance of the goal from the start, m (> 0), along the initial heading rotated by
    /// `direction_deg`. Default 100 m: "far enough from the start" (§7.1) that no run of
    /// our length gets near it.
    pub distance: f64,
    /// Direction of the goal from the initial heading, degrees. Default 0 (straight ahead).
    pub direction_deg: f64,
}

impl Default for GoalParams {
    fn default() -> Self {
        Self {
            distance: 100.0,
            direction_deg: 0.0,
        }
    }
}

impl Validate for GoalParams {
    fn validate(&self) -> Result<(), RangeError> {
        positive("distance", self.distance)?;
        require(
            self.direction_deg.is_finite(),
            "direction_deg",
            self.direction_deg,
            "finite",
        )
    }
}

impl GoalParams {
    /// The goal's position, m.
    pub fn position(&self) -> [f64; 2] {
        let (s, c) = math::sin_cos(self.direction_deg.to_radians());
        [self.distance * c, self.distance * s]
    }
}

/// Get closer to the far goal.
#[derive(Debug, Clone)]
pub struct Locomotion {
    goal: [f64; 2],
}

impl Locomotion {
    /// The task for `params`.
    pub fn new(params: &GoalParams) -> Self {
        Self {
            goal: params.position(),
        }
    }

    /// Distance of the centre of mass from the goal, m.
    pub fn distance(&self, s: &SnakeState) -> f64 {
        math::hypot(self.goal[0] - s.p[0], self.goal[1] - s.p[1])
    }
}

impl Task<SnakeBody> for Locomotion {
    fn reward(&self, from: &SnakeState, to: &SnakeState, _l: &[u8]) -> Reward {
        Reward {
            task: self.distance(from) - self.distance(to),
            shaping: 0.0,
        }
    }

    fn is_goal(&self, _levels: &[u8], _s: &SnakeState) -> bool {
        // The goal is far: the task is to keep getting closer, never "arrived".
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::snake::dynamics::SnakeParams;

    #[test]
    fn memoised_moves_equal_direct_simulation_from_any_pose() {
        // SNT.R1: a move started at rest from a rotated and translated pose equals the
        // canonical move carried by the same rigid motion (to 1e-9).
        let model = SnakeModel::new(&SnakeParams::default()).unwrap();
        let mut body = SnakeBody::new(model.clone(), LowerAgentParams::default(), JointLevels::default());
        let (from, to) = (vec![3u8, 4, 3, 2], vec![4u8, 3, 2, 3]);
        let a = body.levels.angles(&from);
        let (psi, p) = (0.7, [1.5, -2.0]);
        let start = SnakeState::at_rest(&a, psi, p);
        let MoveResult::Realised(via_memo) = body.try_move(&from, &start, &to) else {
            panic!("penalised")
        };
        let mut direct = start.clone();
        let out = execute_move(
            &model,
            &body.lower,
            &mut direct,
            &a,
            &body.levels.angles(&to),
            0.0,
            None,
        )
        .unwrap();
        assert!(out.is_realised());
        for (x, y) in via_memo.theta.iter().zip(&direct.theta) {
            assert!((x - y).abs() < 1e-9);
        }
        assert!((via_memo.p[0] - direct.p[0]).abs() < 1e-9 && (via_memo.p[1] - direct.p[1]).abs() < 1e-9);
    }

    #[test]
    fn reward_is_the_decrease_of_distance() {
        // SNT.R2: moving 0.1 m toward a goal 100 m ahead earns 0.1.
        let task = Locomotion::new(&GoalParams::default());
        let a = SnakeState::at_rest(&[0.0; 4], 0.0, [0.0, 0.0]);
        let b = SnakeState::at_rest(&[0.0; 4], 0.0, [0.1, 0.0]);
        let r = task.reward(&a, &b, &[]);
        assert!((r.task - 0.1).abs() < 1e-12 && r.shaping == 0.0);
    }

    #[test]
    fn straight_level_is_zero_degrees() {
        // SNT.R4
        assert_eq!(JointLevels::default().straight(), 3);
        assert_eq!(JointLevels::default().angle(3), 0.0);
    }
}
