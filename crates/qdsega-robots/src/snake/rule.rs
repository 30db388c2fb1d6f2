//! The snake body under any realisation rule of its lower agents (`lower::Realisation`),
//! and the judged continuous re-simulation under that rule.
//!
//! A learning move is executed in one of two ways ([`MoveExecution`]):
//!
//! * **Continuous**: from the physical state the previous move left, the reference starting
//!   where the previous move's reference ended under rule (c) and at the measured joint
//!   angles under (a) and (b) (as the judged re-simulation, [`rule_replay`]). Nothing is
//!   memoised: the state reached is a continuum, so every learning step is a simulation.
//! * **Reset** (`MoveExecution::RestToRest`, the learner's memoised model): from a canonical
//!   state fixed by a key of levels, carried to the actual pose by the rigid motion
//!   $g = (R(\bar\theta), p)$ (exact by the invariance SN.D8):
//!   - (a), (b): key (current, desired), start at rest at the current levels, reference
//!     from there: exactly `SnakeBody`'s rest-to-rest move (law RULE.B1);
//!   - (c): key (previous, current, desired), start with the joints on the via-point of the
//!     current levels moving at the reference's slope there,
//!     $\dot\phi = \sigma(\phi_{\mathrm{cur}} - \phi_{\mathrm{prev}})/T_s$ (under (c) the
//!     reference ends every move on its via-point, so its state at a via-point is a
//!     function of the last two desired states), the body's heading rate and
//!     centre-of-mass velocity zero.
//!
//!   The memo is exact for this model: the same key gives the same canonical start, hence
//!   the same move. What the model drops is the body's residual motion (and, under (a),
//!   (b), the joints' residuals): the continuous execution keeps it.
//!
//! [`RulePhysical`] carries, beside the snake's state, the reference's [`RefPoint`] and the
//! previous desired levels, so that both executions know where the next move starts.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::body::{transform, JointLevels, Locomotion, MoveExecution, SnakeBody, SnakePhysical};
use super::dynamics::{SnakeModel, SnakeState};
use super::lower::{execute_move_from, LowerAgentParams, LowerError, MoveTrace, Realisation, RefPoint};
use qdsega::engine::{Body, Levels, MoveResult, Reward, Task};

/// The physical state of a [`RuleBody`] during a trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RulePhysical {
    /// The snake.
    pub state: SnakeState,
    /// Where the lower agents' reference is (value and slope).
    pub reference: RefPoint,
    /// The desired levels before the current ones (the initial levels at the start).
    pub previous: Levels,
}

impl SnakePhysical for RulePhysical {
    fn snake(&self) -> &SnakeState {
        &self.state
    }
}

/// The snake driven by its lower agents under `lower.realisation`.
#[derive(Debug, Clone)]
pub struct RuleBody {
    /// The dynamic model.
    pub model: SnakeModel,
    /// The lower agents (their `realisation` is the rule).
    pub lower: LowerAgentParams,
    /// The upper agent's joint levels.
    pub levels: JointLevels,
    /// How a learning move starts (module docs).
    pub execution: MoveExecution,
    memo: BTreeMap<(Levels, Levels, Levels), Option<SnakeState>>,
    simulated: usize,
}

/// A state with joint angles `phi` and joint rates `phi_dot`, heading 0 and mean link rate
/// 0, centre of mass at rest at the origin.
pub fn moving_state(phi: &[f64], phi_dot: &[f64]) -> SnakeState {
    let mut s = SnakeState::at_rest(phi, 0.0, [0.0, 0.0]);
    // The map from (φ, heading) to θ is linear, so the same map takes (φ̇, 0) to θ̇.
    s.theta_dot = SnakeState::at_rest(phi_dot, 0.0, [0.0, 0.0]).theta;
    s
}

impl RuleBody {
    /// A body of `model` with lower agents `lower` and levels `levels`, executing learning
    /// moves as `execution` says.
    pub fn new(model: SnakeModel, lower: LowerAgentParams, levels: JointLevels, execution: MoveExecution) -> Self {
        Self {
            model,
            lower,
            levels,
            execution,
            memo: BTreeMap::new(),
            simulated: 0,
        }
    }

    /// The same body executing as `execution`, with an empty memo.
    pub fn with_execution(&self, execution: MoveExecution) -> Self {
        Self::new(self.model.clone(), self.lower.clone(), self.levels.clone(), execution)
    }

    /// The same body under another lower-agent parameter set (its rule included), with an
    /// empty memo.
    pub fn with_lower(&self, lower: LowerAgentParams) -> Self {
        Self::new(self.model.clone(), lower, self.levels.clone(), self.execution)
    }

    /// Moves simulated so far (reset: distinct moves; continuous: every move).
    pub fn simulated(&self) -> usize {
        self.simulated
    }

    /// The reference slope at the via-point `cur` reached from `prev` (rule (c); zero under
    /// (a) and (b)).
    fn via_slope(&self, prev: &[u8], cur: &[u8]) -> Vec<f64> {
        let (p, c) = (self.levels.angles(prev), self.levels.angles(cur));
        let start = RefPoint::at_rest(&p);
        self.lower.reference_end(&start, &c).slope
    }

    /// The memo key of a reset move (module docs).
    fn key(&self, prev: &[u8], cur: &[u8], to: &[u8]) -> (Levels, Levels, Levels) {
        let prev = match self.lower.realisation {
            Realisation::Streamed { .. } => prev,
            Realisation::Rest | Realisation::Converged => cur,
        };
        (prev.to_vec(), cur.to_vec(), to.to_vec())
    }

    /// The reset model's move `cur` → `to` after `prev` in the canonical pose (memoised);
    /// `None` for a penalty.
    pub fn canonical_move(&mut self, prev: &[u8], cur: &[u8], to: &[u8]) -> Option<SnakeState> {
        let key = self.key(prev, cur, to);
        if let Some(r) = self.memo.get(&key) {
            return r.clone();
        }
        let (a, b) = (self.levels.angles(cur), self.levels.angles(to));
        let slope = self.via_slope(&key.0, cur);
        let mut s = moving_state(&a, &slope);
        let start = RefPoint { value: a, slope };
        self.simulated += 1;
        // Inputs are finite levels of a validated config, so the lower agents cannot reject
        // them; an error would be a bug, and is treated as the move failing.
        let result = match execute_move_from(&self.model, &self.lower, &mut s, &start, &b, 0.0, None) {
            Ok(r) if r.outcome.is_realised() => Some(s),
            _ => None,
        };
        self.memo.insert(key, result.clone());
        result
    }

    /// Where the reference of a continuous move from `physical` starts: the carried
    /// reference under (c), the measured joint angles at rest under (a) and (b).
    pub fn continuous_start(&self, physical: &RulePhysical) -> RefPoint {
        match self.lower.realisation {
            Realisation::Streamed { .. } => physical.reference.clone(),
            Realisation::Rest | Realisation::Converged => RefPoint::at_rest(&self.model.joint_angles(&physical.state)),
        }
    }
}

impl Body for RuleBody {
    type Physical = RulePhysical;

    fn n_joints(&self) -> usize {
        self.model.n_joints()
    }

    fn levels(&self) -> usize {
        self.levels.levels
    }

    fn initial(&self) -> (Levels, RulePhysical) {
        let l = vec![self.levels.straight(); self.model.n_joints()];
        let a = self.levels.angles(&l);
        let p = RulePhysical {
            state: SnakeState::at_rest(&a, 0.0, [0.0, 0.0]),
            reference: RefPoint::at_rest(&a),
            previous: l.clone(),
        };
        (l, p)
    }

    fn try_move(&mut self, current: &[u8], physical: &RulePhysical, desired: &[u8]) -> MoveResult<RulePhysical> {
        let to = self.levels.angles(desired);
        let next = match self.execution {
            MoveExecution::RestToRest => self.canonical_move(&physical.previous, current, desired).map(|c| {
                let s = &physical.state;
                let start = RefPoint {
                    value: self.levels.angles(current),
                    slope: self.via_slope(&physical.previous, current),
                };
                (transform(&c, s.heading(), s.p), self.lower.reference_end(&start, &to))
            }),
            MoveExecution::Continuous => {
                self.simulated += 1;
                let start = self.continuous_start(physical);
                let mut s = physical.state.clone();
                match execute_move_from(&self.model, &self.lower, &mut s, &start, &to, 0.0, None) {
                    Ok(r) if r.outcome.is_realised() => Some((s, r.end)),
                    _ => None,
                }
            }
        };
        match next {
            Some((state, reference)) => MoveResult::Realised(RulePhysical {
                state,
                reference,
                previous: current.to_vec(),
            }),
            None => MoveResult::Penalty,
        }
    }
}

/// The locomotion task of a [`RuleBody`]: the same reward as `Locomotion`'s, the decrease of
/// the distance to the far goal (a wrapper, so that `Locomotion` keeps one task impl and
/// its callers need no annotations).
#[derive(Debug, Clone)]
pub struct RuleLocomotion(pub Locomotion);

impl Task<RuleBody> for RuleLocomotion {
    fn reward(&self, from: &RulePhysical, to: &RulePhysical, _l: &[u8]) -> Reward {
        Reward {
            task: self.0.distance(&from.state) - self.0.distance(&to.state),
            shaping: 0.0,
        }
    }

    fn is_goal(&self, _levels: &[u8], _s: &RulePhysical) -> bool {
        false
    }
}

/// The rule body equivalent to `body` (same model, lower agents, levels and execution).
pub fn rule_body_of(body: &SnakeBody) -> RuleBody {
    RuleBody::new(
        body.model.clone(),
        body.lower.clone(),
        body.levels.clone(),
        body.execution,
    )
}

/// The continuous re-simulation of a behaviour under a rule (what S1–S3 are judged on).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleReplay {
    /// Desired joint angles of each move, degrees.
    pub desired_deg: Vec<Vec<f64>>,
    /// Whether each move was realised under the rule.
    pub realised: Vec<bool>,
    /// Largest |joint error| at the end of each move, degrees.
    pub end_error_deg: Vec<f64>,
    /// Largest |reference − joint| over every sample of each move, degrees.
    pub max_tracking_deg: Vec<f64>,
    /// Centre of mass at the start of each move and at the end, m.
    pub com: Vec<[f64; 2]>,
    /// Progress toward the goal over the whole behaviour, m.
    pub progress: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Sign changes of each joint's desired angle over the behaviour (zeros skipped).
    pub sign_changes: Vec<usize>,
}

impl RuleReplay {
    /// Speed toward the goal, m/s.
    pub fn speed(&self) -> f64 {
        self.progress / self.duration.max(f64::MIN_POSITIVE)
    }

    /// The fewest sign changes of a joint (0 without joints).
    pub fn fewest_sign_changes(&self) -> usize {
        self.sign_changes.iter().copied().min().unwrap_or(0)
    }
}

/// Sign changes of each joint's sequence of desired angles (degrees), zeros skipped (S2's
/// count).
pub fn sign_changes(desired_deg: &[Vec<f64>], n_joints: usize) -> Vec<usize> {
    (0..n_joints)
        .map(|j| {
            let signs: Vec<f64> = desired_deg
                .iter()
                .map(|d| d[j])
                .filter(|v| *v != 0.0)
                .map(f64::signum)
                .collect();
            signs.windows(2).filter(|w| w[0] != w[1]).count()
        })
        .collect()
}

/// Re-simulates `levels` (the initial state first) continuously under `body`'s rule: no
/// reset, the reference carried from move to move (rule (c)) or started at the measured
/// joint angles ((a), (b)); a penalised move is recorded and the re-simulation goes on, as
/// a real robot would. `trace`, when given, records every sample.
///
/// # Errors
/// A [`LowerError`] when the lower agents reject the input (a bug for levels of a valid
/// config).
pub fn rule_replay(
    body: &RuleBody,
    task: &Locomotion,
    levels: &[Levels],
    mut trace: Option<&mut MoveTrace>,
) -> Result<RuleReplay, LowerError> {
    let model = &body.model;
    let lp = &body.lower;
    let (_, mut p) = body.initial();
    let start_distance = task.distance(&p.state);
    let mut r = RuleReplay {
        desired_deg: Vec::new(),
        realised: Vec::new(),
        end_error_deg: Vec::new(),
        max_tracking_deg: Vec::new(),
        com: vec![p.state.p],
        progress: 0.0,
        duration: 0.0,
        sign_changes: Vec::new(),
    };
    let mut t = 0.0;
    for w in levels.windows(2) {
        let to = body.levels.angles(&w[1]);
        let start = body.continuous_start(&p);
        let rep = execute_move_from(model, lp, &mut p.state, &start, &to, t, trace.as_deref_mut())?;
        let phi = model.joint_angles(&p.state);
        // As the judged re-simulation measures it (`runs::snake::replay`).
        let end_error = phi.iter().zip(&to).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        t += lp.step_time;
        r.end_error_deg.push(end_error.to_degrees());
        r.max_tracking_deg.push(rep.max_tracking.to_degrees());
        r.realised.push(rep.outcome.is_realised());
        let end = rep.end;
        r.desired_deg.push(to.iter().map(|x| x.to_degrees()).collect());
        r.com.push(p.state.p);
        p.reference = end;
        p.previous = w[0].clone();
    }
    r.progress = start_distance - task.distance(&p.state);
    r.duration = t;
    r.sign_changes = sign_changes(&r.desired_deg, model.n_joints());
    Ok(r)
}

/// How much a move's outcome depends on the history beyond the levels: random walks over a
/// pool of actions, executed by `body`, grouped by (current, desired) levels and by
/// (previous, current, desired) ([`history_dependence`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryDependence {
    /// Moves executed (realised or not).
    pub moves: usize,
    /// Groups by (current, desired) seen at least twice.
    pub pair_groups: usize,
    /// Of them, groups holding both a realised and a penalised move.
    pub pair_mixed_verdicts: usize,
    /// Root mean square deviation of a realised move's reward from its (current, desired)
    /// group's mean, m (groups seen at least twice).
    pub pair_reward_rms: f64,
    /// Groups by (previous, current, desired) seen at least twice.
    pub triple_groups: usize,
    /// Of them, groups holding both verdicts.
    pub triple_mixed_verdicts: usize,
    /// The same deviation within (previous, current, desired) groups, m.
    pub triple_reward_rms: f64,
    /// Root mean square of the realised rewards, m (the scale of the deviations).
    pub reward_rms: f64,
}

/// Executes `walks` random walks of `length` moves over `pool` with `body` (each walk from
/// the initial state; a penalised move ends its walk, as a penalty ends a trial), actions
/// drawn uniformly from `rng`, and measures how much a move's verdict and reward vary
/// within groups of equal (current, desired) levels and of equal (previous, current,
/// desired) levels. Under the reset model no group of its key mixes verdicts (the key fixes
/// the move); rewards still vary there with the heading a move starts from (the goal lies
/// in a fixed direction), which sets the floor the continuous execution is compared with.
pub fn history_dependence(
    body: &mut RuleBody,
    task: &Locomotion,
    pool: &[Levels],
    walks: usize,
    length: usize,
    rng: &mut qdsega::rng::Rng,
) -> HistoryDependence {
    use rand::Rng as _;
    type Key = Vec<Levels>;
    let mut pairs: BTreeMap<Key, Vec<Option<f64>>> = BTreeMap::new();
    let mut triples: BTreeMap<Key, Vec<Option<f64>>> = BTreeMap::new();
    let mut moves = 0;
    for _ in 0..walks {
        let (mut cur, mut p) = body.initial();
        let mut prev = cur.clone();
        for _ in 0..length {
            let a = pool[rng.random_range(0..pool.len())].clone();
            moves += 1;
            let result = body.try_move(&cur, &p, &a);
            let reward = match &result {
                MoveResult::Realised(n) => Some(task.distance(&p.state) - task.distance(&n.state)),
                MoveResult::Penalty => None,
            };
            pairs.entry(vec![cur.clone(), a.clone()]).or_default().push(reward);
            triples
                .entry(vec![prev.clone(), cur.clone(), a.clone()])
                .or_default()
                .push(reward);
            match result {
                MoveResult::Realised(n) => {
                    p = n;
                    prev = std::mem::replace(&mut cur, a);
                }
                MoveResult::Penalty => break,
            }
        }
    }
    let spread = |groups: &BTreeMap<Key, Vec<Option<f64>>>| {
        let (mut n, mut mixed, mut sq, mut count) = (0, 0, 0.0, 0usize);
        for g in groups.values().filter(|g| g.len() >= 2) {
            n += 1;
            let r: Vec<f64> = g.iter().flatten().copied().collect();
            mixed += usize::from(!r.is_empty() && r.len() < g.len());
            if r.len() >= 2 {
                let mean = r.iter().sum::<f64>() / r.len() as f64;
                sq += r.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>();
                count += r.len();
            }
        }
        (n, mixed, if count > 0 { (sq / count as f64).sqrt() } else { 0.0 })
    };
    let (pair_groups, pair_mixed_verdicts, pair_reward_rms) = spread(&pairs);
    let (triple_groups, triple_mixed_verdicts, triple_reward_rms) = spread(&triples);
    let all: Vec<f64> = pairs.values().flatten().flatten().copied().collect();
    let reward_rms = (all.iter().map(|x| x * x).sum::<f64>() / all.len().max(1) as f64).sqrt();
    HistoryDependence {
        moves,
        pair_groups,
        pair_mixed_verdicts,
        pair_reward_rms,
        triple_groups,
        triple_mixed_verdicts,
        triple_reward_rms,
        reward_rms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::snake::body::GoalParams;
    use crate::snake::dynamics::SnakeParams;

    #[test]
    fn the_reset_model_never_mixes_verdicts_of_its_key() {
        // RULE.B8: random walks on the reset model: under rule (a) no (current, desired)
        // group and under rule (c) no (previous, current, desired) group holds both a
        // realised and a penalised move; the counts add up.
        let model = SnakeModel::new(&SnakeParams::default()).unwrap();
        let task = Locomotion::new(&GoalParams::default());
        let pool: Vec<Levels> = vec![
            vec![3, 5, 3, 1],
            vec![5, 3, 1, 3],
            vec![0, 6, 0, 6],
            vec![6, 6, 6, 6],
            vec![3, 3, 3, 3],
        ];
        for realisation in [
            Realisation::Rest,
            Realisation::Streamed {
                tracking_tolerance: 1f64.to_radians(),
                via_slope: 0.5,
            },
        ] {
            let lower = LowerAgentParams {
                realisation,
                ..Default::default()
            };
            let mut body = RuleBody::new(model.clone(), lower, JointLevels::default(), MoveExecution::RestToRest);
            let mut rng = qdsega::rng::stream(100, 7);
            let h = history_dependence(&mut body, &task, &pool, 30, 6, &mut rng);
            assert!(h.moves > 30 && h.triple_groups >= h.pair_groups.min(1));
            match realisation {
                Realisation::Rest => assert_eq!(h.pair_mixed_verdicts, 0, "{h:?}"),
                _ => assert_eq!(h.triple_mixed_verdicts, 0, "{h:?}"),
            }
            assert!(h.pair_groups > 0 && h.reward_rms > 0.0);
        }
    }

    #[test]
    fn moving_state_has_the_joint_rates_and_no_body_motion() {
        // RULE.B2: the canonical streamed start has the asked joint angles and rates, heading
        // 0, zero mean link rate and a centre of mass at rest at the origin.
        let model = SnakeModel::new(&SnakeParams::default()).unwrap();
        let (phi, rate) = ([0.3, -0.2, 0.5, 0.1], [1.0, -0.5, 0.25, 2.0]);
        let s = moving_state(&phi, &rate);
        for (a, b) in model.joint_angles(&s).iter().zip(phi) {
            assert!((a - b).abs() < 1e-14);
        }
        for (a, b) in model.joint_velocities(&s).iter().zip(rate) {
            assert!((a - b).abs() < 1e-14);
        }
        assert!(s.heading().abs() < 1e-15);
        assert!(s.theta_dot.iter().sum::<f64>().abs() < 1e-14);
        assert_eq!((s.p, s.p_dot), ([0.0; 2], [0.0; 2]));
    }
}
