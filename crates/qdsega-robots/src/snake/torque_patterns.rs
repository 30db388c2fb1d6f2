//! What the torque action set can express: periodic torque waves, executed open loop on the
//! torque-driven snake ([`super::torque_env`]), and how well a discretised state
//! determines them. The measurements that fix the control interval, the integration step
//! and the state bins of the torque learner (`spec/bodyimage.md`, section *Round 2*).
//!
//! **Torque wave.** Joint $i$ (0-based) in interval $k$ gets the level of
//! $$ x_{ik} = \sin\!\big(2\pi (k + \tfrac12)/K + s\, i\, \delta\big), \qquad
//!    u_{ik} = \tau_{\max}\,\operatorname{sign}(x_{ik})\ \text{if}\ |x_{ik}| > z,
//!    \ \text{else}\ 0, $$
//! period $K$ intervals, phase offset $\delta$ between neighbouring joints, direction
//! $s = \pm1$ and dead zone $z \in [0, 1)$: a travelling wave of the three torque levels,
//! the shape of the lateral undulation the PD agents track (`super::gait`), in bang–bang
//! form. Every action it takes is one of the $3^{N-1}$ actions of the learner.
//!
//! **Bang–bang tracking gait** ([`BangBang`]). An open-loop wave has no restoring force:
//! the joints wind up (the measured waves turn joints through thousands of degrees) and its
//! progress is chaotic. The closed-loop family tracks a lateral undulation (α, δ, ω) with the
//! three torque levels, sampled once per interval: the best gait the action set expresses
//! at a given interval when the phase is known.
//!
//! **Determinacy of a state discretisation.** Along a wave's trajectory (after a
//! transient), each interval pairs the discretised state at its start with the action the
//! wave takes. A tabular policy can reproduce the wave only if that pairing is a function.
//! [`determinacy`] reports the share of intervals whose state's most frequent action is
//! theirs (1 when the pairing is a function) and the number of distinct states visited.

use std::collections::BTreeMap;

use rand::Rng as _;
use serde::{Deserialize, Serialize};

use super::dynamics::SnakeState;
use super::gait::Undulation;
use super::torque_env::{Bins, TorqueSnake};
use qdsega::math;
use qdsega::rng::Rng;

/// One periodic torque wave (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TorqueWave {
    /// Period K, in control intervals (≥ 1).
    pub period: usize,
    /// Phase offset δ between neighbouring joints, degrees.
    pub phase_deg: f64,
    /// Direction s: +1 or −1.
    pub direction: i8,
    /// Dead zone z in [0, 1): |x| ≤ z gives zero torque.
    pub dead_zone: f64,
}

impl TorqueWave {
    /// The torque levels (0, 1 = −τ, 2 = +τ) of interval `k`, written into `out` (one per
    /// joint).
    pub fn levels(&self, k: usize, out: &mut [u8]) {
        let k = k % self.period.max(1);
        let delta = self.phase_deg.to_radians() * f64::from(self.direction);
        for (i, o) in out.iter_mut().enumerate() {
            let x =
                math::sin(2.0 * std::f64::consts::PI * (k as f64 + 0.5) / self.period.max(1) as f64 + i as f64 * delta);
            *o = if x.abs() <= self.dead_zone {
                0
            } else if x > 0.0 {
                2
            } else {
                1
            };
        }
    }
}

/// What one open-loop execution measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TorqueRollout {
    /// Progress toward the goal over the whole execution from QDSEGA's initial state \[m\].
    pub progress: f64,
    /// Progress after the transient, per second \[m/s\].
    pub steady_speed: f64,
    /// Largest |joint angle| at an interval's end \[deg\].
    pub max_angle_deg: f64,
    /// Whether the state stayed finite.
    pub finite: bool,
    /// States at the start of every interval after the transient, with the levels taken.
    #[serde(skip)]
    pub samples: Vec<(SnakeState, Vec<u8>)>,
}

/// Executes `wave` for `intervals` intervals from `env`'s initial state; the speed and the
/// samples count from interval `transient` on (samples kept only when `keep`).
pub fn run_wave(
    env: &mut TorqueSnake,
    wave: &TorqueWave,
    intervals: usize,
    transient: usize,
    keep: bool,
) -> TorqueRollout {
    run_policy(env, intervals, transient, keep, |k, _, out| wave.levels(k, out))
}

/// Executes `gait` (closed loop) as [`run_wave`] executes a wave.
pub fn run_bang_bang(
    env: &mut TorqueSnake,
    gait: &BangBang,
    intervals: usize,
    transient: usize,
    keep: bool,
) -> TorqueRollout {
    let interval = env.params().interval;
    run_policy(env, intervals, transient, keep, |k, s, out| {
        gait.levels(k as f64 * interval, s, out)
    })
}

/// Executes the policy `choose(interval index, state, levels out)` for `intervals` intervals
/// from `env`'s initial state; the speed and the samples count from interval `transient` on
/// (samples kept only when `keep`).
pub fn run_policy(
    env: &mut TorqueSnake,
    intervals: usize,
    transient: usize,
    keep: bool,
    mut choose: impl FnMut(usize, &SnakeState, &mut [u8]),
) -> TorqueRollout {
    let mut s = env.initial();
    let mut levels = vec![0u8; env.n_joints()];
    let (mut progress, mut steady) = (0.0, 0.0);
    let mut samples = Vec::new();
    let mut max_angle = 0.0_f64;
    let mut finite = true;
    for k in 0..intervals {
        choose(k, &s, &mut levels);
        if keep && k >= transient {
            samples.push((s.clone(), levels.clone()));
        }
        match env.step(&mut s, &levels) {
            Some(r) => {
                progress += r;
                if k >= transient {
                    steady += r;
                }
            }
            None => {
                finite = false;
                break;
            }
        }
        for w in s.theta.windows(2) {
            max_angle = max_angle.max((w[0] - w[1]).abs());
        }
    }
    let t = (intervals.saturating_sub(transient)).max(1) as f64 * env.params().interval;
    TorqueRollout {
        progress: if finite { progress } else { f64::NAN },
        steady_speed: if finite { steady / t } else { f64::NAN },
        max_angle_deg: max_angle.to_degrees(),
        finite,
        samples,
    }
}

/// A bang–bang tracking gait: the lateral undulation of [`super::gait`] as a reference, and
/// each joint's torque level from the sign of its tracking error (module docs):
/// $$ x_i = \phi^{\mathrm{ref}}_i(t_k) - \phi_i - c\,\dot\phi_i, \qquad
///    u_i = \tau_{\max}\operatorname{sign}(x_i)\ \text{if}\ |x_i| > z,\ \text{else}\ 0, $$
/// sampled at the start of every interval. It knows the time (the reference's phase), which a
/// tabular policy does not; [`determinacy`] says whether its actions are nevertheless a
/// function of the discretised state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BangBang {
    /// The reference undulation.
    pub undulation: Undulation,
    /// Damping time c \[s\] (≥ 0): the rate's weight against the angle error.
    pub damping: f64,
    /// Dead zone z \[deg\] (≥ 0).
    pub dead_zone_deg: f64,
}

impl BangBang {
    /// The torque levels at time `t` from state `s`, written into `out`.
    pub fn levels(&self, t: f64, s: &SnakeState, out: &mut [u8]) {
        let z = self.dead_zone_deg.to_radians();
        for (i, o) in out.iter_mut().enumerate() {
            let phi = s.theta[i] - s.theta[i + 1];
            let rate = s.theta_dot[i] - s.theta_dot[i + 1];
            let x = self.undulation.reference(i, t) - phi - self.damping * rate;
            *o = if x.abs() <= z {
                0
            } else if x > 0.0 {
                2
            } else {
                1
            };
        }
    }
}

/// How well a discretisation determines a wave's actions (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Determinacy {
    /// Share of samples whose state's most frequent action is theirs, in [0, 1].
    pub share: f64,
    /// Distinct discretised states among the samples.
    pub states: usize,
    /// Share of the second half's samples whose state occurs in the first half with theirs as
    /// its most frequent action there (first on ties, in action order): what a table filled
    /// from one half of the gait reproduces of the other, in [0, 1].
    pub recurrent: f64,
}

/// The determinacy of `samples` (states and the levels taken there) under angle bins
/// `angle` (degrees) and rate bins `rate` (rad/s). Ties between actions of a state count
/// once.
pub fn determinacy(samples: &[(SnakeState, Vec<u8>)], angle: &Bins, rate: &Bins) -> Determinacy {
    let key = |s: &SnakeState| -> Vec<(u64, u64)> {
        s.theta
            .windows(2)
            .zip(s.theta_dot.windows(2))
            .map(|(t, w)| (angle.index((t[0] - t[1]).to_degrees()), rate.index(w[0] - w[1])))
            .collect()
    };
    type Tally<'a> = BTreeMap<Vec<(u64, u64)>, BTreeMap<&'a [u8], usize>>;
    fn tally<'a>(part: &'a [(SnakeState, Vec<u8>)], key: &dyn Fn(&SnakeState) -> Vec<(u64, u64)>) -> Tally<'a> {
        let mut by_state: Tally<'a> = BTreeMap::new();
        for (s, levels) in part {
            *by_state
                .entry(key(s))
                .or_default()
                .entry(levels.as_slice())
                .or_default() += 1;
        }
        by_state
    }
    let all = tally(samples, &key);
    let agreeing: usize = all.values().map(|m| m.values().copied().max().unwrap_or(0)).sum();
    let (first, second) = samples.split_at(samples.len() / 2);
    let learned = tally(first, &key);
    let majority = |m: &BTreeMap<&[u8], usize>| -> Option<Vec<u8>> {
        let best = m.values().copied().max()?;
        m.iter().find(|(_, &c)| c == best).map(|(a, _)| a.to_vec())
    };
    let reproduced = second
        .iter()
        .filter(|(s, levels)| learned.get(&key(s)).and_then(majority).is_some_and(|a| &a == levels))
        .count();
    Determinacy {
        share: if samples.is_empty() {
            1.0
        } else {
            agreeing as f64 / samples.len() as f64
        },
        states: all.len(),
        recurrent: if second.is_empty() {
            1.0
        } else {
            reproduced as f64 / second.len() as f64
        },
    }
}

/// The best stationary state-feedback policy a random local search finds: a table from
/// discretised state (the environment's [`TorqueSnake::state_code`]) to action, zero torque
/// where unset. Starting from the all-zero table, each of `evaluations` rounds changes the
/// action of `changes` uniformly chosen states of the last accepted rollout to uniformly
/// random actions and keeps the change if the episode's progress does not fall. Returns the
/// best progress over one episode from the initial state, the table's size, and the
/// progress after each accepted change. What the action set and the bins can express as a
/// policy a tabular learner could hold (a lower bound: the search is local).
pub fn search_policy(env: &mut TorqueSnake, evaluations: usize, changes: usize, rng: &mut Rng) -> PolicySearch {
    let intervals = env.params().intervals_per_episode();
    let actions = env.actions();
    let mut levels = Vec::with_capacity(env.n_joints());
    let mut rollout = |env: &mut TorqueSnake, table: &BTreeMap<u64, u64>| -> (f64, Vec<u64>) {
        let mut s = env.initial();
        let mut visited = Vec::new();
        let mut progress = 0.0;
        for _ in 0..intervals {
            let code = env.state_code(&s);
            visited.push(code);
            let a = table.get(&code).copied().unwrap_or(0);
            match env.step_action(&mut s, a, &mut levels) {
                Some(r) => progress += r,
                None => return (f64::NEG_INFINITY, visited),
            }
        }
        visited.sort_unstable();
        visited.dedup();
        (progress, visited)
    };
    let mut table = BTreeMap::new();
    let (mut best, mut visited) = rollout(env, &table);
    let mut accepted = vec![best];
    for _ in 0..evaluations {
        let mut trial = table.clone();
        for _ in 0..changes.max(1) {
            let code = visited[rng.random_range(0..visited.len())];
            trial.insert(code, rng.random_range(0..actions));
        }
        let (p, v) = rollout(env, &trial);
        if p >= best {
            if p > best {
                accepted.push(p);
            }
            (best, visited, table) = (p, v, trial);
        }
    }
    PolicySearch {
        progress: best,
        entries: table.len(),
        accepted,
        table,
    }
}

/// What [`search_policy`] found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicySearch {
    /// The best episode's progress \[m\].
    pub progress: f64,
    /// States the best table sets.
    pub entries: usize,
    /// The progress after each strict improvement, the all-zero table's first.
    pub accepted: Vec<f64>,
    /// The best table: state code → action code.
    pub table: BTreeMap<u64, u64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wave_levels_by_hand() {
        // BI.R17: K = 4, δ = 90°, s = +1, z = 0 on 2 joints: joint 0 sees sin(π/4 + kπ/2):
        // +, +, −, −; joint 1 leads by 90°: +, −, −, +. With z = 0.8 every |x| = 0.707 is
        // in the dead zone (level 0).
        let w = TorqueWave {
            period: 4,
            phase_deg: 90.0,
            direction: 1,
            dead_zone: 0.0,
        };
        let mut out = [0u8; 2];
        let seq: Vec<[u8; 2]> = (0..5)
            .map(|k| {
                w.levels(k, &mut out);
                out
            })
            .collect();
        assert_eq!(seq, vec![[2, 2], [2, 1], [1, 1], [1, 2], [2, 2]]);
        let z = TorqueWave { dead_zone: 0.8, ..w };
        z.levels(1, &mut out);
        assert_eq!(out, [0, 0]);
    }

    #[test]
    fn determinacy_counts_the_majority_action() {
        // BI.R17: three samples in one discretised state, two taking [2] and one [1], and one
        // sample in another state: 3 of 4 agree with their state's majority, 2 states. Halves
        // [s0:2, s0:1] and [s0:2, s1:1]: the first half's majority in s0 is [1] (a tie,
        // first in action order), so s0:2 is not reproduced, and s1 never occurs in the first
        // half: 0 of 2.
        let s0 = SnakeState::at_rest(&[0.0], 0.0, [0.0, 0.0]);
        let s1 = SnakeState::at_rest(&[1.0], 0.0, [0.0, 0.0]);
        let samples = vec![
            (s0.clone(), vec![2u8]),
            (s0.clone(), vec![1u8]),
            (s0, vec![2u8]),
            (s1, vec![1u8]),
        ];
        let d = determinacy(
            &samples,
            &Bins { count: 3, limit: 30.0 },
            &Bins { count: 1, limit: 1.0 },
        );
        assert_eq!(
            d,
            Determinacy {
                share: 0.75,
                states: 2,
                recurrent: 0.0
            }
        );
        // The same gait twice over: the second half is reproduced entirely.
        let twice: Vec<_> = samples.iter().chain(&samples).cloned().collect();
        let d = determinacy(&twice, &Bins { count: 3, limit: 30.0 }, &Bins { count: 1, limit: 1.0 });
        assert_eq!(d.recurrent, 0.75);
    }
}
