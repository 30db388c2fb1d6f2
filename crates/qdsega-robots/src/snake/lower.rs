//! The snake's lower agents: one saturated PD controller per joint (paper §4.3, Fig. 9).
//!
//! The upper agent hands the lower agents a desired joint vector $\phi^{\mathrm{to}}$; they
//! start from the previous desired vector $\phi^{\mathrm{from}}$ (where the robot rests) and
//! follow a **reference** that moves from one to the other over the ramp time $T_r$ (the
//! paper's dotted line in Fig. 9):
//! $$ \phi^{\mathrm{ref}}(\tau) = \phi^{\mathrm{from}} + \big(\phi^{\mathrm{to}} -
//!    \phi^{\mathrm{from}}\big)\thinspace r(\tau / T_r), $$
//! with $r(s) = \tfrac12\big(1 - \cos(\pi s)\big)$ for the cosine ramp (default) or
//! $r(s) = s$ for the linear one, $s$ clamped to $[0, 1]$ ($T_r = 0$: a step),
//! and $\tau$ the time since the start of the move. Each joint $i$ is driven by
//! $$ u_i = \operatorname{sat}\_{u_{\max}}\negthinspace\big(k_p(\phi^{\mathrm{ref}}\_i - \phi_i) - k_d
//!    \dot\phi_i\big), \qquad \operatorname{sat}\_{u_{\max}}(x) = \max(-u_{\max},
//!    \min(u_{\max}, x)), $$
//! a PD law on the measured joint velocity, **without** reference-velocity feed-forward
//! (our choice: it is the law whose tracking MODEL.md §3 quotes, and the damping then
//! acts on the absolute joint motion). The torque is computed at the start of every
//! integration step $h$ and held over it (a sampled controller at $1/h$, zero-order hold).
//!
//! # Verdict: the realisation rule
//!
//! The move lasts exactly `step_time` $T_s$, simulated in $n = \lceil T_s / h_{\max}\rceil$
//! steps of $h = T_s / n \le$ `dt`. When it counts as **realised** is a named choice
//! ([`Realisation`]; the paper says only that each lower agent "controls each joint angle so
//! that it becomes the desired state", §4.3):
//!
//! * (a) [`Realisation::Rest`] (default): at the end of the step ($\tau = T_s$) every joint
//!   is within `angle_tolerance` of its target, $|\phi_i - \phi^{\mathrm{to}}\_i| \le
//!   \varepsilon_\phi$, and at rest, $|\dot\phi_i| \le \varepsilon_{\dot\phi}$. Its `duration`
//!   is then the settling time: the start of the last unbroken run of samples
//!   ($\tau = 0, h, \dots, T_s$) at which that criterion holds.
//! * (b) [`Realisation::Converged`]: the same without the velocity bound: every joint within
//!   `angle_tolerance` at $\tau = T_s$ (duration: the start of the last unbroken run of
//!   samples within it). The reference is the same ramp.
//! * (c) [`Realisation::Streamed`]: each desired state is a **via-point** of one continuous
//!   reference. The move's reference is the cubic Hermite segment over the whole step from
//!   where the reference is now, value $r_0$ and slope $v_0$ ([`RefPoint`], left by the
//!   previous move), to the via-point $\phi^{\mathrm{to}}$ reached at $\tau = T_s$ with slope
//!   $v_1 = \sigma\,(\phi^{\mathrm{to}} - r_0)/T_s$ (`via_slope` $\sigma \in [0, 1]$, a share
//!   of the segment's chord slope, known when the move starts); with $s = \tau/T_s$,
//!   $\phi^{\mathrm{ref}}(\tau) = h_{00}(s)\,r_0 + h_{10}(s)\,T_s v_0 + h_{01}(s)\,
//!   \phi^{\mathrm{to}} + h_{11}(s)\,T_s v_1$ with
//!   $h_{00} = 2s^3 - 3s^2 + 1$, $h_{10} = s^3 - 2s^2 + s$, $h_{01} = 3s^2 - 2s^3$,
//!   $h_{11} = s^3 - s^2$, so consecutive moves make one reference continuous in value and
//!   slope. The ramp time and shape do not apply. The move is realised iff the tracking
//!   error $|\phi^{\mathrm{ref}}\_i - \phi_i|$ of every joint stays within
//!   `tracking_tolerance` at every sample $\tau = 0, h, \dots, T_s$; its duration is $T_s$.
//!
//! Otherwise the lower agents return a **penalty** (the incomplete body image):
//! [`PenaltyReason::NotConverged`] names the joint farthest from its target if any is
//! outside the tolerance, else (rule (a)) [`PenaltyReason::NotAtRest`] names the fastest
//! one; under (c) [`PenaltyReason::LostTrack`] names the first sample and joint beyond the
//! bound; [`PenaltyReason::Diverged`] reports a state that became non-finite.
//!
//! Under (a) and (b) the reference starts from `from` with zero slope and ends at rest at
//! the target, so [`execute_move`] (which takes `from`) is the whole law; under (c) the
//! reference carries its slope from move to move, so a sequence of moves goes through
//! [`execute_move_from`], which takes and returns the reference's [`RefPoint`].
//!
//! Bad input (wrong lengths, non-finite `from`/`to`/state/`t0`, invalid parameters) is an
//! error ([`LowerError`]), never a penalty, and leaves the state untouched.

use qdsega::config::{in_closed, positive, RangeError, Validate};
use qdsega::math;

use super::dynamics::{SnakeModel, SnakeState};

/// Shape of the reference's move from the previous desired angle to the new one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Ramp {
    /// $r(s) = s$: constant reference velocity, a jump in it at both ends.
    Linear,
    /// $r(s) = (1 - \cos \pi s)/2$: reference velocity zero at both ends.
    Cosine,
}

/// When the lower agents count a move as realised (module docs, spec/snake.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum Realisation {
    /// (a) Within `angle_tolerance` and slower than `rest_tolerance` at the end of the step.
    /// Default (our choice, MODEL.md §3).
    #[default]
    Rest,
    /// (b) Within `angle_tolerance` at the end of the step, no velocity bound.
    Converged,
    /// (c) Each desired state is a via-point of one continuous reference; realised iff
    /// every joint tracks it within `tracking_tolerance` at every sample of the step.
    Streamed {
        /// Bound on $|\phi^{\mathrm{ref}}\_i - \phi_i|$ at every sample \[rad\] (> 0).
        tracking_tolerance: f64,
        /// $\sigma \in [0, 1]$: the reference's slope at a via-point as a share of the
        /// segment's chord slope (0: it stops at every via-point).
        via_slope: f64,
    },
}

impl Realisation {
    /// Whether this is the default rule (a) (a config that does not name a rule serialises
    /// without the field).
    pub fn is_rest(&self) -> bool {
        matches!(self, Self::Rest)
    }

    /// A short name for tables and CSV files: `rest`, `converged`, `streamed`.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Rest => "rest",
            Self::Converged => "converged",
            Self::Streamed { .. } => "streamed",
        }
    }
}

/// Where a move's reference starts (and the previous one ended): its value and slope per
/// joint (rad, rad/s).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RefPoint {
    /// Reference joint angles \[rad\].
    pub value: Vec<f64>,
    /// Reference joint rates \[rad/s\].
    pub slope: Vec<f64>,
}

impl RefPoint {
    /// A reference resting at `value`.
    pub fn at_rest(value: &[f64]) -> Self {
        Self {
            value: value.to_vec(),
            slope: vec![0.0; value.len()],
        }
    }
}

/// Parameters of the lower agents (SI units).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LowerAgentParams {
    /// Proportional gain $k_p$ \[N·m/rad\] (> 0). Default 100 (MODEL.md §3).
    pub k_p: f64,
    /// Derivative gain $k_d$ \[N·m·s/rad\] (≥ 0). Default 1 (MODEL.md §3).
    pub k_d: f64,
    /// Torque limit $u_{\max}$ of every joint \[N·m\] (> 0). Default 0.5 (our choice: the
    /// reference undulation of MODEL.md §3 needs at most 0.44 N·m, so it runs unsaturated,
    /// while curling moves of 30° per joint and more cannot settle within the default step;
    /// the measurements are in `spec/snake.md`).
    pub torque_limit: f64,
    /// Duration of one move $T_s$ \[s\] (> 0). Default 1 s (our choice).
    pub step_time: f64,
    /// Duration of the reference ramp $T_r$ \[s\], in $[0, T_s]$. Default 0.8 s (our choice:
    /// slow enough not to ring the lightly damped lowest bending mode, ≈ 5 Hz).
    pub ramp_time: f64,
    /// Shape of the ramp. Default [`Ramp::Cosine`].
    pub ramp: Ramp,
    /// Convergence tolerance $\varepsilon_\phi$ on every joint angle \[rad\] (> 0).
    /// Default 1° = π/180.
    pub angle_tolerance: f64,
    /// Rest tolerance $\varepsilon_{\dot\phi}$ on every joint velocity \[rad/s\] (> 0).
    /// Default 0.1 rad/s (≈ 6°/s; at the ≈ 31 rad/s of the lowest bending mode this is a
    /// residual ringing of ≈ 0.2°).
    pub rest_tolerance: f64,
    /// Largest integration (and control) step $h_{\max}$ \[s\] (> 0, ≤ `step_time`).
    /// Default 1 ms (see `spec/snake.md` for why it is safe).
    pub dt: f64,
    /// When a move counts as realised. Default [`Realisation::Rest`] (left out of the
    /// serialised config when default, so existing configs and manifests are unchanged).
    #[serde(skip_serializing_if = "Realisation::is_rest")]
    pub realisation: Realisation,
}

impl Default for LowerAgentParams {
    fn default() -> Self {
        Self {
            k_p: 100.0,
            k_d: 1.0,
            torque_limit: 0.5,
            step_time: 1.0,
            ramp_time: 0.8,
            ramp: Ramp::Cosine,
            angle_tolerance: std::f64::consts::PI / 180.0,
            rest_tolerance: 0.1,
            dt: 1e-3,
            realisation: Realisation::Rest,
        }
    }
}

/// Most integration steps one move may take (guards against absurd `step_time / dt`).
pub const MAX_STEPS_PER_MOVE: f64 = 1e8;

impl Validate for LowerAgentParams {
    fn validate(&self) -> Result<(), RangeError> {
        positive("k_p", self.k_p)?;
        qdsega::config::non_negative("k_d", self.k_d)?;
        positive("torque_limit", self.torque_limit)?;
        positive("step_time", self.step_time)?;
        in_closed("ramp_time", self.ramp_time, 0.0, self.step_time)?;
        positive("angle_tolerance", self.angle_tolerance)?;
        positive("rest_tolerance", self.rest_tolerance)?;
        positive("dt", self.dt)?;
        in_closed("dt", self.dt, self.step_time / MAX_STEPS_PER_MOVE, self.step_time)?;
        if let Realisation::Streamed {
            tracking_tolerance,
            via_slope,
        } = self.realisation
        {
            positive("realisation.tracking_tolerance", tracking_tolerance)?;
            in_closed("realisation.via_slope", via_slope, 0.0, 1.0)?;
        }
        Ok(())
    }
}

impl LowerAgentParams {
    /// Number of integration steps $n = \lceil T_s/h_{\max} \rceil$ of one move.
    pub fn n_steps(&self) -> usize {
        // `validate` bounds the ratio by MAX_STEPS_PER_MOVE; the tiny slack keeps a ratio
        // that is an integer up to rounding at that integer (1.1 / 0.1 = 11.000000000000002
        // gives 11 steps, not 12).
        ((self.step_time / self.dt) * (1.0 - 1e-12)).ceil().max(1.0) as usize
    }

    /// The step $h = T_s / n$ actually used \[s\].
    pub fn step(&self) -> f64 {
        self.step_time / self.n_steps() as f64
    }

    /// The ramp fraction $r(\tau / T_r) \in [0, 1]$ at time `tau` since the start of a move.
    pub fn ramp_fraction(&self, tau: f64) -> f64 {
        if self.ramp_time <= 0.0 {
            return 1.0;
        }
        let s = (tau / self.ramp_time).clamp(0.0, 1.0);
        match self.ramp {
            Ramp::Linear => s,
            Ramp::Cosine => 0.5 * (1.0 - math::cos(std::f64::consts::PI * s)),
        }
    }

    /// The reference of one joint at time `tau` of a move from `r0` (slope `v0`) to `to`
    /// (module docs: the ramp under (a) and (b), the Hermite segment under (c)).
    pub fn reference(&self, r0: f64, v0: f64, to: f64, tau: f64) -> f64 {
        match self.realisation {
            Realisation::Rest | Realisation::Converged => r0 + (to - r0) * self.ramp_fraction(tau),
            Realisation::Streamed { via_slope, .. } => {
                let t = self.step_time;
                let s = (tau / t).clamp(0.0, 1.0);
                if s >= 1.0 {
                    return to;
                }
                let (s2, s3) = (s * s, s * s * s);
                let v1 = via_slope * (to - r0) / t;
                (2.0 * s3 - 3.0 * s2 + 1.0) * r0
                    + (s3 - 2.0 * s2 + s) * t * v0
                    + (3.0 * s2 - 2.0 * s3) * to
                    + (s3 - s2) * t * v1
            }
        }
    }

    /// Where the reference of a move from `start` to `to` ends: at rest at `to` under (a)
    /// and (b), at `to` with slope $\sigma(\phi^{\mathrm{to}} - r_0)/T_s$ under (c).
    pub fn reference_end(&self, start: &RefPoint, to: &[f64]) -> RefPoint {
        match self.realisation {
            Realisation::Rest | Realisation::Converged => RefPoint::at_rest(to),
            Realisation::Streamed { via_slope, .. } => RefPoint {
                value: to.to_vec(),
                slope: start
                    .value
                    .iter()
                    .zip(to)
                    .map(|(r0, t)| via_slope * (t - r0) / self.step_time)
                    .collect(),
            },
        }
    }

    /// The saturated PD torque $\operatorname{sat}(k_p(\phi^{\mathrm{ref}} - \phi) - k_d\dot\phi)$.
    pub fn pd_torque(&self, phi_ref: f64, phi: f64, phi_dot: f64) -> f64 {
        let raw = self.k_p * (phi_ref - phi) - self.k_d * phi_dot;
        // `clamp` would pass NaN through; the state is checked for finiteness separately.
        raw.clamp(-self.torque_limit, self.torque_limit)
    }
}

/// Why the lower agents could not realise a desired state.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum PenaltyReason {
    /// At the end of the step, joint `joint` (0-based) was `error_rad` = $\phi_i -
    /// \phi^{\mathrm{to}}\_i$ from its target, the largest error and beyond the tolerance.
    NotConverged {
        /// 0-based joint index.
        joint: usize,
        /// Signed error \[rad\].
        error_rad: f64,
    },
    /// Every joint was within the angle tolerance but joint `joint` still moved at
    /// `velocity` \[rad/s\], the fastest and beyond the rest tolerance.
    NotAtRest {
        /// 0-based joint index.
        joint: usize,
        /// Joint velocity \[rad/s\].
        velocity: f64,
    },
    /// Rule (c): at time `time` (s since the start of the move, the first sample beyond the
    /// bound) joint `joint` was `error_rad` = $\phi_i - \phi^{\mathrm{ref}}\_i$ from the
    /// reference, the largest error at that sample.
    LostTrack {
        /// 0-based joint index.
        joint: usize,
        /// Signed tracking error \[rad\].
        error_rad: f64,
        /// Time since the start of the move \[s\].
        time: f64,
    },
    /// The state became non-finite at time `time` (s since the start of the move).
    Diverged {
        /// Time since the start of the move \[s\].
        time: f64,
    },
}

/// What the lower agents report back to the upper agent.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum MoveOutcome {
    /// Every joint reached its target and rests there at the end of the step.
    Realised {
        /// Settling time \[s\] since the start of the move (see the module docs).
        duration: f64,
    },
    /// The desired state was not realised within the step.
    Penalty {
        /// Why.
        reason: PenaltyReason,
    },
}

impl MoveOutcome {
    /// Whether the move was realised.
    pub fn is_realised(&self) -> bool {
        matches!(self, Self::Realised { .. })
    }
}

/// Bad input to [`execute_move`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LowerError {
    /// A vector has the wrong length.
    #[error("`{what}` has {got} entries, expected {expected}")]
    WrongLength {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// An input holds NaN or an infinity.
    #[error("`{what}` is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// The parameters are out of range.
    #[error("invalid lower-agent parameters: {0}")]
    Params(#[from] RangeError),
}

/// A record of one or more moves, for figures like the paper's Fig. 9.
///
/// [`execute_move`] appends the samples $\tau = 0, h, \dots, T_s - h$ of each move (the end
/// state is the next move's first sample), so consecutive moves with `t0` advancing by the
/// step time make one continuous record. `reference[j][k]`, `actual[j][k]`, `torque[j][k]`
/// are joint `j` at time `t[k]`; the torque is the one held over `[t[k], t[k] + h)`.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MoveTrace {
    /// Record the link centres every `centre_every` samples (0: never).
    pub centre_every: usize,
    /// Sample times \[s\].
    pub t: Vec<f64>,
    /// Reference joint angles \[rad\], per joint.
    pub reference: Vec<Vec<f64>>,
    /// Actual joint angles \[rad\], per joint.
    pub actual: Vec<Vec<f64>>,
    /// Applied joint torques \[N·m\], per joint.
    pub torque: Vec<Vec<f64>>,
    /// Times of the centre samples \[s\].
    pub centre_t: Vec<f64>,
    /// Link centres \[m\] at `centre_t`, tail first.
    pub centres: Vec<Vec<[f64; 2]>>,
}

impl MoveTrace {
    /// An empty trace recording the link centres every `centre_every` samples (0: never).
    pub fn new(centre_every: usize) -> Self {
        Self {
            centre_every,
            ..Self::default()
        }
    }

    fn ensure_joints(&mut self, n_joints: usize) {
        for v in [&mut self.reference, &mut self.actual, &mut self.torque] {
            if v.len() < n_joints {
                v.resize_with(n_joints, Vec::new);
            }
        }
    }
}

fn check_input(
    model: &SnakeModel,
    lp: &LowerAgentParams,
    state: &SnakeState,
    from: &[f64],
    to: &[f64],
    t0: f64,
) -> Result<(), LowerError> {
    lp.validate()?;
    let nj = model.n_joints();
    for (what, got, expected) in [
        ("from", from.len(), nj),
        ("to", to.len(), nj),
        ("state.theta", state.theta.len(), nj + 1),
        ("state.theta_dot", state.theta_dot.len(), nj + 1),
    ] {
        if got != expected {
            return Err(LowerError::WrongLength { what, expected, got });
        }
    }
    for (what, ok) in [
        ("from", from.iter().all(|x| x.is_finite())),
        ("to", to.iter().all(|x| x.is_finite())),
        ("state", state.is_finite()),
        ("t0", t0.is_finite()),
    ] {
        if !ok {
            return Err(LowerError::NonFinite { what });
        }
    }
    Ok(())
}

/// Whether every joint is within tolerance of `to` and, under rule (a), at rest.
fn settled(lp: &LowerAgentParams, phi: &[f64], phi_dot: &[f64], to: &[f64]) -> bool {
    phi.iter().zip(to).all(|(p, t)| (p - t).abs() <= lp.angle_tolerance)
        && (!lp.realisation.is_rest() || phi_dot.iter().all(|w| w.abs() <= lp.rest_tolerance))
}

fn fill_joint_angles(s: &SnakeState, phi: &mut [f64], phi_dot: &mut [f64]) {
    for i in 0..phi.len() {
        phi[i] = s.theta[i] - s.theta[i + 1];
        phi_dot[i] = s.theta_dot[i] - s.theta_dot[i + 1];
    }
}

/// The lower agents try to realise the desired joint angles `to` (rad), starting from the
/// previous desired angles `from`, over exactly `step_time` seconds; `state` is advanced
/// to the end of the step (also on a penalty: the robot has moved). `t0` (s) only labels
/// the samples appended to `trace`. Deterministic: the same input gives the same bits.
///
/// The reference starts at `from` with zero slope: the whole law under rules (a) and (b);
/// under (c) this is the first move of a stream (later ones: [`execute_move_from`]). See
/// the module docs for the control law and the verdict.
///
/// # Errors
/// [`LowerError`] for invalid parameters, wrong lengths or non-finite input; `state` is
/// then left untouched.
pub fn execute_move(
    model: &SnakeModel,
    lp: &LowerAgentParams,
    state: &mut SnakeState,
    from: &[f64],
    to: &[f64],
    t0: f64,
    trace: Option<&mut MoveTrace>,
) -> Result<MoveOutcome, LowerError> {
    execute_move_from(model, lp, state, &RefPoint::at_rest(from), to, t0, trace).map(|r| r.outcome)
}

/// What [`execute_move_from`] measured of one move.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MoveReport {
    /// The verdict under the rule.
    pub outcome: MoveOutcome,
    /// Where the reference ended (the next move's start under rule (c)).
    pub end: RefPoint,
    /// Largest $|\phi^{\mathrm{ref}}\_i - \phi_i|$ over the joints and the samples
    /// $\tau = 0, h, \dots, T_s$ \[rad\] (NaN after a divergence).
    pub max_tracking: f64,
    /// Largest $|\phi_i - \phi^{\mathrm{to}}\_i|$ at $\tau = T_s$ \[rad\].
    pub end_error: f64,
    /// Largest $|\dot\phi_i|$ at $\tau = T_s$ \[rad/s\].
    pub end_speed: f64,
}

/// [`execute_move`] with the reference starting at `start` (value and slope) instead of at
/// rest at `from`; also reports where the reference ends (the next move's start), the
/// largest tracking error over the step and the end error and speed (from which the
/// verdict of every tolerance of the same rule follows, law SN.C17). Under rules (a) and
/// (b) the start's slope is ignored (their ramp starts at rest) and the end is at rest at
/// `to`; under (c) the reference is the Hermite segment of the module docs.
///
/// # Errors
/// As [`execute_move`] (`start`'s value and slope are checked as `from`).
pub fn execute_move_from(
    model: &SnakeModel,
    lp: &LowerAgentParams,
    state: &mut SnakeState,
    start: &RefPoint,
    to: &[f64],
    t0: f64,
    mut trace: Option<&mut MoveTrace>,
) -> Result<MoveReport, LowerError> {
    let from = &start.value[..];
    check_input(model, lp, state, from, to, t0)?;
    let nj = model.n_joints();
    check_slope(start, nj)?;
    crate::work::add(crate::work::Work::SnakeUnits, 1);
    let end = lp.reference_end(start, to);
    let n_steps = lp.n_steps();
    let h = lp.step();
    let mut ws = model.workspace();
    let mut phi = vec![0.0; nj];
    let mut phi_dot = vec![0.0; nj];
    let mut phi_ref = vec![0.0; nj];
    let mut u = vec![0.0; nj];
    if let Some(tr) = trace.as_deref_mut() {
        tr.ensure_joints(nj);
    }
    let streamed = match lp.realisation {
        Realisation::Streamed { tracking_tolerance, .. } => Some(tracking_tolerance),
        _ => None,
    };
    // Rule (c): the first sample at which a joint leaves the bound (time, joint, error).
    let mut lost: Option<(f64, usize, f64)> = None;
    let mut max_tracking = 0.0_f64;
    let mut check_track = |tau: f64, phi: &[f64], phi_ref: &[f64]| {
        let (joint, error) = worst(phi.iter().zip(phi_ref).map(|(p, r)| p - r));
        max_tracking = max_tracking.max(error.abs());
        if let (Some(tol), None) = (streamed, lost) {
            if error.abs() > tol {
                lost = Some((tau, joint, error));
            }
        }
    };
    let reference_at = |tau: f64, out: &mut [f64]| match lp.realisation {
        Realisation::Rest | Realisation::Converged => {
            // One ramp fraction for every joint (the law as first written, bit for bit).
            let r = lp.ramp_fraction(tau);
            for i in 0..nj {
                out[i] = from[i] + (to[i] - from[i]) * r;
            }
        }
        Realisation::Streamed { .. } => {
            for i in 0..nj {
                out[i] = lp.reference(from[i], start.slope[i], to[i], tau);
            }
        }
    };
    fill_joint_angles(state, &mut phi, &mut phi_dot);
    // Start of the current unbroken run of settled samples, if any.
    let mut settled_since = settled(lp, &phi, &phi_dot, to).then_some(0.0);
    for k in 0..n_steps {
        let tau = k as f64 * h;
        reference_at(tau, &mut phi_ref);
        check_track(tau, &phi, &phi_ref);
        for i in 0..nj {
            u[i] = lp.pd_torque(phi_ref[i], phi[i], phi_dot[i]);
        }
        if let Some(tr) = trace.as_deref_mut() {
            tr.sample(model, state, k, t0 + tau, &phi_ref, &phi, &u);
        }
        model.rk4_step_in(&mut ws, state, &u, h);
        if !state.is_finite() {
            return Ok(MoveReport::diverged(end, (k + 1) as f64 * h));
        }
        fill_joint_angles(state, &mut phi, &mut phi_dot);
        if settled(lp, &phi, &phi_dot, to) {
            settled_since.get_or_insert((k + 1) as f64 * h);
        } else {
            settled_since = None;
        }
    }
    // The last sample, τ = T_s, where every rule's reference is at `to`.
    check_track(lp.step_time, &phi, to);
    let errors: Vec<f64> = phi.iter().zip(to).map(|(p, t)| p - t).collect();
    let (joint, error_rad) = worst(errors.iter().copied());
    let outcome = match (streamed, lost, settled_since) {
        (Some(_), None, _) => MoveOutcome::Realised { duration: lp.step_time },
        (Some(_), Some((time, joint, error_rad)), _) => MoveOutcome::Penalty {
            reason: PenaltyReason::LostTrack { joint, error_rad, time },
        },
        (None, _, Some(duration)) => MoveOutcome::Realised { duration },
        (None, _, None) if error_rad.abs() > lp.angle_tolerance => MoveOutcome::Penalty {
            reason: PenaltyReason::NotConverged { joint, error_rad },
        },
        (None, _, None) => {
            let (joint, velocity) = worst(phi_dot.iter().copied());
            MoveOutcome::Penalty {
                reason: PenaltyReason::NotAtRest { joint, velocity },
            }
        }
    };
    Ok(MoveReport {
        outcome,
        end,
        max_tracking,
        end_error: error_rad.abs(),
        end_speed: worst(phi_dot.iter().copied()).1.abs(),
    })
}

/// `start.slope` has one finite entry per joint.
fn check_slope(start: &RefPoint, nj: usize) -> Result<(), LowerError> {
    if start.slope.len() != nj {
        return Err(LowerError::WrongLength {
            what: "start.slope",
            expected: nj,
            got: start.slope.len(),
        });
    }
    if !start.slope.iter().all(|x| x.is_finite()) {
        return Err(LowerError::NonFinite { what: "start.slope" });
    }
    Ok(())
}

impl MoveReport {
    /// The report of a move whose state became non-finite at `time` into it.
    fn diverged(end: RefPoint, time: f64) -> Self {
        Self {
            outcome: MoveOutcome::Penalty {
                reason: PenaltyReason::Diverged { time },
            },
            end,
            max_tracking: f64::NAN,
            end_error: f64::NAN,
            end_speed: f64::NAN,
        }
    }
}

impl MoveTrace {
    /// Appends sample `k` of a move at time `t`: the reference, the joint angles, the
    /// torques and, every `centre_every` samples, the link centres of `state`.
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &mut self,
        model: &SnakeModel,
        state: &SnakeState,
        k: usize,
        t: f64,
        phi_ref: &[f64],
        phi: &[f64],
        u: &[f64],
    ) {
        self.t.push(t);
        for i in 0..phi.len() {
            self.reference[i].push(phi_ref[i]);
            self.actual[i].push(phi[i]);
            self.torque[i].push(u[i]);
        }
        if self.centre_every > 0 && k.is_multiple_of(self.centre_every) {
            self.centre_t.push(t);
            self.centres.push(model.link_centres(state));
        }
    }
}

/// The index and value of the largest |x| (first index on ties: a documented,
/// order-independent rule); (0, 0) when empty.
fn worst(v: impl Iterator<Item = f64>) -> (usize, f64) {
    v.enumerate().fold(
        (0, 0.0_f64),
        |(bi, bv), (i, x)| {
            if x.abs() > bv.abs() {
                (i, x)
            } else {
                (bi, bv)
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SN.C11 — Both ramps start at 0, end at 1 (and stay there), pass 1/2 at mid-ramp; a zero ramp time jumps.
    #[test]
    fn ramp_end_points_and_midpoint() {
        let mut lp = LowerAgentParams::default();
        for ramp in [Ramp::Linear, Ramp::Cosine] {
            lp.ramp = ramp;
            assert_eq!(lp.ramp_fraction(0.0), 0.0);
            assert_eq!(lp.ramp_fraction(lp.ramp_time), 1.0);
            assert_eq!(lp.ramp_fraction(10.0), 1.0);
            assert!((lp.ramp_fraction(0.5 * lp.ramp_time) - 0.5).abs() < 1e-15);
        }
        lp.ramp_time = 0.0;
        assert_eq!(lp.ramp_fraction(0.0), 1.0);
    }

    /// SN.C12 — A move is a whole number of steps h = T_s / n ≤ dt, robust to rounding of T_s / dt.
    #[test]
    fn step_count_is_exact() {
        let lp = LowerAgentParams::default();
        assert_eq!(lp.n_steps(), 1000);
        assert_eq!(lp.step(), 1e-3);
        let lp = LowerAgentParams {
            step_time: 0.25,
            dt: 0.1,
            ramp_time: 0.1,
            ..Default::default()
        };
        assert_eq!(lp.n_steps(), 3);
        assert!((lp.step() * 3.0 - 0.25).abs() < 1e-15);
        let lp = LowerAgentParams {
            step_time: 1.1,
            dt: 0.1,
            ramp_time: 0.1,
            ..Default::default()
        };
        assert_eq!(lp.n_steps(), 11);
    }

    /// SN.C13 — The PD torque saturates at ±torque_limit and is linear inside.
    #[test]
    fn saturation() {
        let lp = LowerAgentParams::default();
        assert_eq!(lp.pd_torque(1.0, 0.0, 0.0), lp.torque_limit);
        assert_eq!(lp.pd_torque(-1.0, 0.0, 0.0), -lp.torque_limit);
        // 100 · 0.001 − 1 · 0.05 = 0.05 (inside the limit).
        assert!((lp.pd_torque(0.001, 0.0, 0.05) - 0.05).abs() < 1e-15);
    }

    /// SN.C14 — Out-of-range lower-agent parameters (and NaN) are rejected, the streamed
    /// rule's bound (> 0) and via-point slope (in [0, 1]) included.
    #[test]
    fn validation() {
        assert!(LowerAgentParams::default().validate().is_ok());
        for bad in [
            LowerAgentParams {
                k_p: 0.0,
                ..Default::default()
            },
            LowerAgentParams {
                k_d: f64::NAN,
                ..Default::default()
            },
            LowerAgentParams {
                ramp_time: 1.5,
                ..Default::default()
            },
            LowerAgentParams {
                dt: 2.0,
                ..Default::default()
            },
            LowerAgentParams {
                dt: 1e-12,
                ..Default::default()
            },
            LowerAgentParams {
                torque_limit: f64::INFINITY,
                ..Default::default()
            },
            LowerAgentParams {
                realisation: Realisation::Streamed {
                    tracking_tolerance: 0.0,
                    via_slope: 0.5,
                },
                ..Default::default()
            },
            LowerAgentParams {
                realisation: Realisation::Streamed {
                    tracking_tolerance: 0.01,
                    via_slope: 1.5,
                },
                ..Default::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
