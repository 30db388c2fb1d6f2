//! The linear torque policy that the learners without a body image ([`super::ars`],
//! [`super::cma`]) learn on the torque-driven snake of [`crate::snake::torque_env`]: what it
//! observes, how it acts, and one episode of it.
//!
//! **Observation** (SI units), for a snake of $N$ links ($N-1$ joints, link 1 the tail,
//! link $N$ the head), at the start of each control interval:
//! $$ o = \big(\phi_1, \dots, \phi_{N-1},\ \dot\phi_1, \dots, \dot\phi_{N-1},\
//!    \sin\theta_N, \cos\theta_N,\ v_\parallel, v_\perp\big) \in \mathbb{R}^{2N+2}, $$
//! the joint angles $\phi_i = \theta_i - \theta_{i+1}$ \[rad\], the joint rates \[rad/s\], the
//! head's heading $\theta_N$ (absolute angle of the head link, as sine and cosine), and the
//! velocity of the centre of mass $\dot p$ \[m/s\] in the **body frame**, the frame turned by
//! the mean link angle $\bar\theta = \frac1N\sum_i \theta_i$:
//! $$ v_\parallel = \dot p_x\cos\bar\theta + \dot p_y\sin\bar\theta, \qquad
//!    v_\perp = -\dot p_x\sin\bar\theta + \dot p_y\cos\bar\theta. $$
//! $\bar\theta$ is the model's heading ([`SnakeState::heading`]), the snake's direction of
//! travel averaged over its body. The head's own angle swings with every wave of a gait, so in
//! a frame turned by it a steady forward speed would oscillate between forward and lateral;
//! in the mean-heading frame $v_\parallel$ is the forward speed. The head's direction itself
//! is already in $o$. The goal lies far along the initial heading ($+x$), so $\theta_N$ also
//! says where the goal is.
//!
//! The **clock variant** ([`Inputs::StateAndClock`]) appends $(\sin\omega t, \cos\omega t)$,
//! $t$ the time since the episode began \[s\], $\omega$ = [`CLOCK_FREQUENCY`] = 3 rad/s, the
//! frequency of the reference undulation the torque-limit rule is calibrated on
//! ([`crate::snake::links`]). It lets a static policy play an open-loop wave; it is recorded
//! beside the judged variant, not judged.
//!
//! **Action.** With the observation normalised as $\hat o = (o - \mu) \odot s$ (a shift $\mu$
//! and a scale $s$ per component; ARS's running statistics, identity for CMA-ES), the torque
//! of joint $i$ is
//! $$ \tau_i = \tau_{\max}\, \operatorname{clip}\big((W\hat o + b)_i, -1, 1\big), $$
//! held over one control interval (zero-order hold, integrated by
//! [`TorqueSnake::step_torques`] with the same RK4 steps as the tabular torque learner's
//! levels). This is $\operatorname{clip}(W'\hat o + b', \pm\tau_{\max})$ with
//! $W' = \tau_{\max} W$, $b' = \tau_{\max} b$: the weights are kept in units of $\tau_{\max}$
//! (as MuJoCo's Swimmer acts in $[-1, 1]$ scaled by its motors' gear), so one parameter
//! scale serves every $N$ although $\tau_{\max}(N)$ spans 0.1–1.6 N·m. The bias is not
//! normalised (its input is the constant 1). The parameters $\theta$ are $W$ and $b$ row by
//! row: row $i$ holds $W_{i,1..d}$ then $b_i$, $(N-1)(d+1)$ numbers for $d = \dim o$.
//!
//! Weights, shift and scale must be finite ([`LinearPolicy::new`]); a torque is never NaN: if
//! $W\hat o + b$ is (huge weights can overflow to $\infty - \infty$), [`LinearPolicy::act`]
//! refuses with [`PolicyError`] and [`run_episode`] ends the episode there, unsimulated.

use serde::{Deserialize, Serialize};

use crate::snake::dynamics::SnakeState;
use crate::snake::torque_env::TorqueSnake;
use qdsega::config::{require, RangeError};
use qdsega::math;

/// ω of the clock input \[rad/s\]: the reference undulation's frequency (MODEL.md §3).
pub const CLOCK_FREQUENCY: f64 = 3.0;

/// A standard deviation below this counts as zero: that component of the observation is
/// normalised to 0 (ARS's own threshold, its code's `MeanStdFilter`).
pub const MIN_STD: f64 = 1e-7;

/// What the policy observes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Inputs {
    /// Joint angles and rates, the head's heading, the body-frame velocity (the judged variant).
    State,
    /// The same and a clock $(\sin\omega t, \cos\omega t)$ (recorded beside, not judged).
    StateAndClock,
}

impl Inputs {
    /// The dimension $d$ of the observation on a snake of `joints` joints: $2(N-1) + 4$, and 2
    /// more with the clock.
    pub fn len(self, joints: usize) -> usize {
        2 * joints + 4 + if self == Inputs::StateAndClock { 2 } else { 0 }
    }

    /// The label of the CSV files.
    pub fn label(self) -> &'static str {
        match self {
            Inputs::State => "state",
            Inputs::StateAndClock => "state+clock",
        }
    }
}

/// Writes the observation of `s` at `t` seconds into the episode (module docs) into `out`.
pub fn observe(s: &SnakeState, t: f64, inputs: Inputs, out: &mut Vec<f64>) {
    out.clear();
    out.extend(s.theta.windows(2).map(|w| w[0] - w[1]));
    out.extend(s.theta_dot.windows(2).map(|w| w[0] - w[1]));
    let head = s.theta[s.theta.len() - 1];
    let (sh, ch) = math::sin_cos(head);
    out.push(sh);
    out.push(ch);
    let (sm, cm) = math::sin_cos(s.heading());
    let [vx, vy] = s.p_dot;
    out.push(vx * cm + vy * sm);
    out.push(-vx * sm + vy * cm);
    if inputs == Inputs::StateAndClock {
        let (sc, cc) = math::sin_cos(CLOCK_FREQUENCY * t);
        out.push(sc);
        out.push(cc);
    }
}

/// Why a policy produced no torque.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolicyError {
    /// $(W\hat o + b)_i$ was NaN (the weights overflowed, or the observation was not finite).
    #[error("the torque of joint {joint} is NaN (the weights or the observation are not finite)")]
    NanTorque {
        /// The joint, from 0.
        joint: usize,
    },
}

/// Welford's running mean and variance of every observation component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunningStats {
    n: u64,
    mean: Vec<f64>,
    m2: Vec<f64>,
}

impl RunningStats {
    /// No observation yet, of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        Self {
            n: 0,
            mean: vec![0.0; dim],
            m2: vec![0.0; dim],
        }
    }

    /// Observations pushed.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// Adds one observation (Welford: $\delta = x - \mu$, $\mu \mathrel{+}= \delta / n$,
    /// $M_2 \mathrel{+}= \delta\,(x - \mu)$).
    ///
    /// # Panics
    /// If `x` has not the dimension of the statistics.
    pub fn push(&mut self, x: &[f64]) {
        assert_eq!(x.len(), self.mean.len(), "observation dimension");
        self.n += 1;
        let n = self.n as f64;
        for ((m, m2), &xi) in self.mean.iter_mut().zip(&mut self.m2).zip(x) {
            let d = xi - *m;
            *m += d / n;
            *m2 += d * (xi - *m);
        }
    }

    /// The running mean.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The sample standard deviation $\sqrt{M_2 / (n - 1)}$ of each component (0 before two
    /// observations).
    pub fn std(&self) -> Vec<f64> {
        if self.n < 2 {
            return vec![0.0; self.mean.len()];
        }
        let d = (self.n - 1) as f64;
        self.m2.iter().map(|m2| (m2 / d).sqrt()).collect()
    }

    /// The normalisation (shift, scale) these statistics define: $(\mu, 1/\sigma)$, scale 0
    /// where $\sigma <$ [`MIN_STD`] (a component that never varied is ignored, as ARS treats
    /// it); the identity $(0, 1)$ before two observations.
    pub fn normalisation(&self) -> (Vec<f64>, Vec<f64>) {
        let dim = self.mean.len();
        if self.n < 2 {
            return (vec![0.0; dim], vec![1.0; dim]);
        }
        let scale = self
            .std()
            .iter()
            .map(|&s| if s < MIN_STD { 0.0 } else { 1.0 / s })
            .collect();
        (self.mean.clone(), scale)
    }
}

/// A linear torque policy (module docs): parameters, observation variant and normalisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearPolicy {
    /// Joints $N - 1$ (the rows of $W$).
    pub joints: usize,
    /// What it observes.
    pub inputs: Inputs,
    /// $\theta$: $W$ and $b$ row by row (row $i$: $W_{i,1..d}$ then $b_i$), in units of
    /// $\tau_{\max}$ per unit of normalised observation.
    pub theta: Vec<f64>,
    /// The shift $\mu$ of the normalisation, one per observation component.
    pub shift: Vec<f64>,
    /// The scale $s$ of the normalisation (≥ 0), one per observation component.
    pub scale: Vec<f64>,
}

impl LinearPolicy {
    /// Parameters of a policy on `joints` joints observing `inputs`: $(N-1)(d+1)$.
    pub fn parameter_count(joints: usize, inputs: Inputs) -> usize {
        joints * (inputs.len(joints) + 1)
    }

    /// The policy $\theta$ with the normalisation (`shift`, `scale`).
    ///
    /// # Errors
    /// A [`RangeError`] naming `theta`, `shift` or `scale` when a length is wrong or a value
    /// not finite (or a scale negative).
    pub fn new(
        joints: usize,
        inputs: Inputs,
        theta: Vec<f64>,
        shift: Vec<f64>,
        scale: Vec<f64>,
    ) -> Result<Self, RangeError> {
        let d = inputs.len(joints);
        require(joints >= 1, "joints", joints, ">= 1")?;
        let p = Self::parameter_count(joints, inputs);
        require(theta.len() == p, "theta", theta.len(), &format!("{p} parameters"))?;
        require(shift.len() == d, "shift", shift.len(), &format!("{d} components"))?;
        require(scale.len() == d, "scale", scale.len(), &format!("{d} components"))?;
        if let Some(i) = theta.iter().position(|x| !x.is_finite()) {
            return Err(RangeError::new(format!("theta[{i}]"), theta[i], "finite"));
        }
        if let Some(i) = shift.iter().position(|x| !x.is_finite()) {
            return Err(RangeError::new(format!("shift[{i}]"), shift[i], "finite"));
        }
        if let Some(i) = scale.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(RangeError::new(format!("scale[{i}]"), scale[i], "finite, >= 0"));
        }
        Ok(Self {
            joints,
            inputs,
            theta,
            shift,
            scale,
        })
    }

    /// The policy $\theta$ without normalisation (shift 0, scale 1).
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn unnormalised(joints: usize, inputs: Inputs, theta: Vec<f64>) -> Result<Self, RangeError> {
        let d = inputs.len(joints);
        Self::new(joints, inputs, theta, vec![0.0; d], vec![1.0; d])
    }

    /// The observation dimension $d$.
    pub fn observation_len(&self) -> usize {
        self.inputs.len(self.joints)
    }

    /// Writes the torques \[N·m\] for observation `o` under the limit `torque_limit` into `out`
    /// (one per joint): $\tau_{\max}\operatorname{clip}((W\hat o + b)_i, -1, 1)$. Every torque
    /// written is within ±`torque_limit`.
    ///
    /// # Errors
    /// [`PolicyError::NanTorque`] when some $(W\hat o + b)_i$ is NaN; `out` is then all zeros.
    ///
    /// # Panics
    /// If `o` or `out` has the wrong length.
    pub fn act(&self, o: &[f64], torque_limit: f64, out: &mut [f64]) -> Result<(), PolicyError> {
        let d = self.observation_len();
        assert_eq!(o.len(), d, "observation dimension");
        assert_eq!(out.len(), self.joints, "one torque per joint");
        for (i, (row, tau)) in self.theta.chunks_exact(d + 1).zip(out.iter_mut()).enumerate() {
            let mut a = row[d];
            for (((w, x), mu), s) in row[..d].iter().zip(o).zip(&self.shift).zip(&self.scale) {
                // A component of scale 0 is ignored whatever its value.
                if *s != 0.0 {
                    a += w * ((x - mu) * s);
                }
            }
            if a.is_nan() {
                out.fill(0.0);
                return Err(PolicyError::NanTorque { joint: i });
            }
            *tau = torque_limit * a.clamp(-1.0, 1.0);
        }
        Ok(())
    }
}

/// One 20-s episode of a policy from the initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// Progress toward the goal \[m\]: the sum of the intervals' rewards.
    pub progress: f64,
    /// Intervals simulated.
    pub intervals: usize,
    /// Whether the state stayed finite and the policy gave a torque at every interval.
    pub finite: bool,
    /// The largest |torque| applied \[N·m\].
    pub max_torque: f64,
    /// The largest |joint angle| at an interval's end \[deg\].
    pub max_angle_deg: f64,
}

/// Runs `policy` on `env` for one episode (`env`'s `episode_time`) from QDSEGA's initial state,
/// pushing every observation into `stats` when given. The episode ends early, not finite, when
/// the state becomes non-finite or the policy gives no torque ([`PolicyError`]).
///
/// # Panics
/// If `policy` is not for `env`'s number of joints, or `stats` not of its dimension.
pub fn run_episode(env: &mut TorqueSnake, policy: &LinearPolicy, mut stats: Option<&mut RunningStats>) -> Episode {
    assert_eq!(policy.joints, env.n_joints(), "a policy for this snake's joints");
    let limit = env.params().torque_limit;
    let dt = env.params().interval;
    let mut s = env.initial();
    let mut o = Vec::with_capacity(policy.observation_len());
    let mut tau = vec![0.0; policy.joints];
    let mut e = Episode {
        progress: 0.0,
        intervals: 0,
        finite: true,
        max_torque: 0.0,
        max_angle_deg: 0.0,
    };
    for k in 0..env.params().intervals_per_episode() {
        observe(&s, k as f64 * dt, policy.inputs, &mut o);
        if let Some(st) = stats.as_deref_mut() {
            st.push(&o);
        }
        if policy.act(&o, limit, &mut tau).is_err() {
            e.finite = false;
            break;
        }
        for t in &tau {
            e.max_torque = e.max_torque.max(t.abs());
        }
        match env.step_torques(&mut s, &tau) {
            Some(r) => e.progress += r,
            None => {
                e.intervals += 1;
                e.finite = false;
                break;
            }
        }
        e.intervals += 1;
        for w in s.theta.windows(2) {
            e.max_angle_deg = e.max_angle_deg.max((w[0] - w[1]).abs().to_degrees());
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observation_by_hand() {
        // The components in their order and units: a 3-link snake with joints at 0.2 and
        // −0.1 rad, links turning at 0.3, 0.1, −0.2 rad/s (joint rates 0.2, 0.3), mean
        // heading 0.4 rad, centre of mass moving at (1, 2) m/s. The head is the last link,
        // the body frame is turned by the mean heading 0.4 rad, the clock at t = 0.5 s is
        // (sin 1.5, cos 1.5). A wrong frame, sign, link or order changes a component.
        let mut s = SnakeState::at_rest(&[0.2, -0.1], 0.4, [5.0, 6.0]);
        s.theta_dot = vec![0.3, 0.1, -0.2];
        s.p_dot = [1.0, 2.0];
        let mut o = Vec::new();
        observe(&s, 0.5, Inputs::StateAndClock, &mut o);
        let head = s.theta[2];
        assert!((head - s.theta[0] + 0.1).abs() < 1e-15, "θ₃ = θ₁ − φ₁ − φ₂");
        let (sm, cm) = math::sin_cos(0.4);
        let want = [
            0.2,
            -0.1,
            0.2,
            0.3,
            math::sin(head),
            math::cos(head),
            cm + 2.0 * sm,
            -sm + 2.0 * cm,
            math::sin(1.5),
            math::cos(1.5),
        ];
        assert_eq!(o.len(), Inputs::StateAndClock.len(2));
        for (got, want) in o.iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{o:?}");
        }
        observe(&s, 0.5, Inputs::State, &mut o);
        assert_eq!(o.len(), 8);
    }

    #[test]
    fn act_is_the_clipped_affine_map() {
        // Two joints, a 3-component observation: τ = τ_max clip(W((o − μ)·s) + b, ±1), the
        // component of scale 0 ignored even when huge; hand values.
        let p = LinearPolicy::new(
            2,
            Inputs::State,
            // Inputs::State on 2 joints has 8 components; only the first three are used.
            {
                let mut t = vec![0.0; 18];
                t[..3].copy_from_slice(&[0.5, -1.0, 7.0]);
                t[8] = 0.1;
                t[9] = 3.0;
                t[17] = -0.2;
                t
            },
            vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![2.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        let o = [1.5, 0.2, 1e300, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut tau = [0.0; 2];
        p.act(&o, 0.5, &mut tau).unwrap();
        // Row 0: 0.5·(0.5·2) − 1·0.2 + 0.1 = 0.4 → 0.2 N·m; row 1: 3·1 − 0.2 = 2.8 → clipped.
        assert!((tau[0] - 0.2).abs() < 1e-15, "{tau:?}");
        assert_eq!(tau[1], 0.5);
    }

    #[test]
    fn welford_matches_the_two_pass_statistics() {
        // Mean and sample std by Welford equal the two-pass formulas; a constant component
        // gets scale 0; before two observations the normalisation is the identity.
        let xs = [[1.0, 5.0], [2.0, 5.0], [4.0, 5.0], [-3.0, 5.0]];
        let mut st = RunningStats::new(2);
        assert_eq!(st.normalisation(), (vec![0.0; 2], vec![1.0; 2]));
        for x in &xs {
            st.push(x);
        }
        let mean = xs.iter().map(|x| x[0]).sum::<f64>() / 4.0;
        let var = xs.iter().map(|x| (x[0] - mean) * (x[0] - mean)).sum::<f64>() / 3.0;
        assert!((st.mean()[0] - mean).abs() < 1e-15);
        assert!((st.std()[0] - var.sqrt()).abs() < 1e-15);
        let (shift, scale) = st.normalisation();
        assert_eq!(shift[1], 5.0);
        assert_eq!(scale[1], 0.0);
        assert!((scale[0] - 1.0 / var.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn bad_policies_are_refused_naming_the_field() {
        // Wrong lengths and non-finite numbers are refused with the field and index.
        let p = LinearPolicy::parameter_count(2, Inputs::State);
        let err = |theta: Vec<f64>, scale: Vec<f64>| {
            LinearPolicy::new(2, Inputs::State, theta, vec![0.0; 8], scale)
                .unwrap_err()
                .field
        };
        assert_eq!(err(vec![0.0; p - 1], vec![1.0; 8]), "theta");
        let mut t = vec![0.0; p];
        t[4] = f64::NAN;
        assert_eq!(err(t, vec![1.0; 8]), "theta[4]");
        let mut s = vec![1.0; 8];
        s[2] = -1.0;
        assert_eq!(err(vec![0.0; p], s), "scale[2]");
    }
}
