//! Baseline gait: lateral undulation under the lower agents' PD control.
//!
//! The reference of joint $i = 1, \dots, N-1$ is the travelling wave
//! $$ \phi^{\mathrm{ref}}\_i(t) = \operatorname{clip}\_{[\phi_{\min}, \phi_{\max}]}
//!    \big(\alpha \sin(\omega t + (i-1)\delta)\big), $$
//! clipped to the joint range the upper agent uses (a parameter). With link 1 the tail,
//! joint $i+1$ leads joint $i$ by $\delta$, so the wave runs from head to tail and pushes
//! the robot forward (head first). Each joint follows its reference with the same saturated
//! PD law, gains, torque limit and step as the lower agents
//! ([`LowerAgentParams::pd_torque`], zero-order hold over each step $h$ = `dt`).
//!
//! The robot starts at rest, heading $\bar\theta = 0$ (along $+x$), centre of mass at the
//! origin, with its joints already at $\phi^{\mathrm{ref}}(0)$ (so nothing jumps at $t = 0$).
//!
//! **Speed.** With $\hat g = (\cos\beta, \sin\beta)$ the direction of a far goal at angle
//! $\beta$ (`goal_direction`) from the initial heading, the speed is the displacement of the
//! centre of mass toward it after the transient $t_0$, over the time it took:
//! $$ v = \frac{\big(p(T) - p(t_0)\big)\cdot \hat g}{T - t_0}. $$
//! Turning away from the goal direction therefore lowers $v$, as it lowers the reward of
//! the upper agent (§7.1: get closer to a far goal).
//!
//! **Grid search.** [`grid_search`] evaluates every $(\alpha, \delta, \omega)$ of a grid in
//! lexicographic order ($\alpha$ outermost, $\omega$ innermost) and returns the largest
//! speed; ties go to the first point in that order, non-finite speeds never win. The
//! parallel path (rayon) computes each point exactly as the serial one and collects in
//! grid order, so both return identical results.

use rayon::prelude::*;

use qdsega::config::{non_negative, positive, require, RangeError, Validate};
use qdsega::math;

use super::dynamics::{SnakeModel, SnakeState};
use super::lower::LowerAgentParams;

/// A lateral undulation $\phi_i(t) = \alpha\sin(\omega t + (i-1)\delta)$.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Undulation {
    /// Amplitude $\alpha$ \[rad\] (≥ 0). Default 30° (MODEL.md §3).
    pub amplitude: f64,
    /// Angular frequency $\omega$ \[rad/s\] (≥ 0). Default 3 rad/s (MODEL.md §3).
    pub frequency: f64,
    /// Phase offset between neighbouring joints $\delta$ \[rad\]. Default 60° (MODEL.md §3).
    pub phase_offset: f64,
}

impl Default for Undulation {
    fn default() -> Self {
        Self {
            amplitude: 30f64.to_radians(),
            frequency: 3.0,
            phase_offset: 60f64.to_radians(),
        }
    }
}

impl Undulation {
    /// The unclipped reference of joint `joint` (0-based, so $i - 1$) at time `t` \[rad\].
    pub fn reference(&self, joint: usize, t: f64) -> f64 {
        self.amplitude * math::sin(self.frequency * t + joint as f64 * self.phase_offset)
    }
}

impl Validate for Undulation {
    fn validate(&self) -> Result<(), RangeError> {
        non_negative("amplitude", self.amplitude)?;
        non_negative("frequency", self.frequency)?;
        require(
            self.phase_offset.is_finite(),
            "phase_offset",
            self.phase_offset,
            "finite",
        )
    }
}

/// How a gait is simulated and scored.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitParams {
    /// The gait. Default [`Undulation::default`].
    pub undulation: Undulation,
    /// Simulated time $T$ \[s\] (> 0). Default 20 s (our choice).
    pub duration: f64,
    /// Transient $t_0$ excluded from the speed and tracking measures \[s\], in $[0, T)$.
    /// Default 5 s (our choice; the body's slowest mode, tangential drag, has time constant
    /// $m / c_t = 2$ s).
    pub transient: f64,
    /// Joint range $[\phi_{\min}, \phi_{\max}]$ \[rad\] the reference is clipped to; pass
    /// the upper agent's range. Default ±90° (our choice).
    pub joint_range: [f64; 2],
    /// Direction $\beta$ of the far goal, from the initial heading \[rad\]. Default 0.
    pub goal_direction: f64,
}

impl Default for GaitParams {
    fn default() -> Self {
        Self {
            undulation: Undulation::default(),
            duration: 20.0,
            transient: 5.0,
            joint_range: [-90f64.to_radians(), 90f64.to_radians()],
            goal_direction: 0.0,
        }
    }
}

/// Most integration steps one gait simulation may take.
pub const MAX_GAIT_STEPS: f64 = 1e9;

impl Validate for GaitParams {
    fn validate(&self) -> Result<(), RangeError> {
        self.undulation.validate().map_err(|e| e.within("undulation"))?;
        positive("duration", self.duration)?;
        require(
            self.transient.is_finite() && 0.0 <= self.transient && self.transient < self.duration,
            "transient",
            self.transient,
            "finite, in [0, duration)",
        )?;
        let [lo, hi] = self.joint_range;
        require(
            lo.is_finite() && hi.is_finite() && lo <= hi,
            "joint_range",
            self.joint_range,
            "finite, min <= max",
        )?;
        require(
            self.goal_direction.is_finite(),
            "goal_direction",
            self.goal_direction,
            "finite",
        )
    }
}

/// Bad input to the gait simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// Gait, grid or lower-agent parameters out of range.
    #[error("invalid gait parameters: {0}")]
    Params(#[from] RangeError),
}

/// What one gait simulation measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GaitResult {
    /// The gait simulated.
    pub undulation: Undulation,
    /// Speed toward the goal direction after the transient \[m/s\] (module docs).
    pub speed: f64,
    /// Largest $|\phi^{\mathrm{ref}}\_i - \phi_i|$ over joints and samples after the transient
    /// \[rad\].
    pub max_tracking_error: f64,
    /// Root mean square of the same \[rad\].
    pub rms_tracking_error: f64,
    /// Largest $|u_i|$ over joints and samples after the transient \[N·m\].
    pub max_torque: f64,
    /// Fraction of joint-samples after the transient at the torque limit.
    pub saturated_fraction: f64,
    /// Heading $\bar\theta(T)$ at the end \[rad\].
    pub final_heading: f64,
    /// Centre of mass at the end \[m\].
    pub final_position: [f64; 2],
}

/// Simulates `gait` under the lower agents' PD law (gains, torque limit, `dt` from `lp`).
///
/// A state that becomes non-finite ends the simulation with speed and errors NaN.
///
/// # Errors
/// [`GaitError::Params`] when `lp` or `gait` is out of range.
pub fn simulate_gait(model: &SnakeModel, lp: &LowerAgentParams, gait: &GaitParams) -> Result<GaitResult, GaitError> {
    lp.validate()?;
    gait.validate()?;
    require(
        gait.duration / lp.dt <= MAX_GAIT_STEPS,
        "duration",
        gait.duration,
        "at most 1e9 integration steps",
    )?;
    crate::work::add(crate::work::Work::SnakeUnits, 1);
    let nj = model.n_joints();
    let g = &gait.undulation;
    let [lo, hi] = gait.joint_range;
    let reference = |i: usize, t: f64| g.reference(i, t).clamp(lo, hi);
    // Whole steps only, so the transient and the end fall on samples: h = T / n ≤ dt and
    // the measurement starts at sample k₀ = ⌈t₀ / h⌉ (the same slack as in
    // `LowerAgentParams::n_steps`).
    let steps_in = |t: f64, h: f64| ((t / h) * (1.0 - 1e-12)).ceil().max(0.0) as usize;
    let n_steps = steps_in(gait.duration, lp.dt).max(1);
    let h = gait.duration / n_steps as f64;
    let k0 = steps_in(gait.transient, h).min(n_steps - 1);
    let phi0: Vec<f64> = (0..nj).map(|i| reference(i, 0.0)).collect();
    let mut s = SnakeState::at_rest(&phi0, 0.0, [0.0, 0.0]);
    let mut ws = model.workspace();
    let mut u = vec![0.0; nj];
    let mut p_start = s.p;
    let (mut max_err, mut sq_err, mut max_u) = (0.0_f64, 0.0, 0.0_f64);
    let (mut n_samples, mut n_sat) = (0usize, 0usize);
    let mut diverged = false;
    for k in 0..n_steps {
        let t = k as f64 * h;
        let measuring = k >= k0;
        if k == k0 {
            p_start = s.p;
        }
        for (i, ui) in u.iter_mut().enumerate() {
            let phi = s.theta[i] - s.theta[i + 1];
            let phi_dot = s.theta_dot[i] - s.theta_dot[i + 1];
            let r = reference(i, t);
            *ui = lp.pd_torque(r, phi, phi_dot);
            if measuring {
                let e = (r - phi).abs();
                max_err = max_err.max(e);
                sq_err += e * e;
                max_u = max_u.max(ui.abs());
                n_samples += 1;
                if ui.abs() >= lp.torque_limit {
                    n_sat += 1;
                }
            }
        }
        model.rk4_step_in(&mut ws, &mut s, &u, h);
        if !s.is_finite() {
            diverged = true;
            break;
        }
    }
    let elapsed = (n_steps - k0) as f64 * h;
    let dir = gait.goal_direction;
    let speed = if diverged {
        f64::NAN
    } else {
        ((s.p[0] - p_start[0]) * math::cos(dir) + (s.p[1] - p_start[1]) * math::sin(dir)) / elapsed
    };
    let nan_if = |x: f64| if diverged { f64::NAN } else { x };
    let samples = n_samples.max(1) as f64;
    Ok(GaitResult {
        undulation: *g,
        speed,
        max_tracking_error: nan_if(max_err),
        rms_tracking_error: nan_if((sq_err / samples).sqrt()),
        max_torque: nan_if(max_u),
        saturated_fraction: nan_if(n_sat as f64 / samples),
        final_heading: s.heading(),
        final_position: s.p,
    })
}

/// One axis of a grid: `points` equally spaced values from `min` to `max` (just `min` when
/// `points` is 1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GridAxis {
    /// First value.
    pub min: f64,
    /// Last value (≥ `min`).
    pub max: f64,
    /// Number of values (≥ 1).
    pub points: usize,
}

impl GridAxis {
    /// The axis' values, `min` first.
    pub fn values(&self) -> Vec<f64> {
        (0..self.points.max(1)).map(|k| self.value(k)).collect()
    }

    /// The `k`-th value (`k` < `points`): `min`, `max` last, equally spaced between.
    pub fn value(&self, k: usize) -> f64 {
        if self.points <= 1 {
            return self.min;
        }
        if k + 1 == self.points {
            self.max
        } else {
            self.min + k as f64 * ((self.max - self.min) / (self.points - 1) as f64)
        }
    }

    fn validate_as(&self, field: &str) -> Result<(), RangeError> {
        require(
            self.min.is_finite() && self.max.is_finite() && self.min <= self.max,
            &format!("{field}.min"),
            [self.min, self.max],
            "finite, min <= max",
        )?;
        require(
            (1..=10_000).contains(&self.points),
            &format!("{field}.points"),
            self.points,
            "in [1, 10000]",
        )
    }
}

/// The grid of gaits [`grid_search`] scans (α, δ in rad; ω in rad/s).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitGrid {
    /// Amplitudes α \[rad\]. Default 10°…60°, 6 points (our choice).
    pub amplitude: GridAxis,
    /// Phase offsets δ \[rad\]. Default 20°…120°, 6 points (our choice).
    pub phase_offset: GridAxis,
    /// Frequencies ω \[rad/s\]. Default 1…6 rad/s, 6 points (our choice).
    pub frequency: GridAxis,
    /// Evaluate the points in parallel (rayon); the result is the same. Default true.
    pub parallel: bool,
}

impl Default for GaitGrid {
    fn default() -> Self {
        Self {
            amplitude: GridAxis {
                min: 10f64.to_radians(),
                max: 60f64.to_radians(),
                points: 6,
            },
            phase_offset: GridAxis {
                min: 20f64.to_radians(),
                max: 120f64.to_radians(),
                points: 6,
            },
            frequency: GridAxis {
                min: 1.0,
                max: 6.0,
                points: 6,
            },
            parallel: true,
        }
    }
}

impl Validate for GaitGrid {
    fn validate(&self) -> Result<(), RangeError> {
        self.amplitude.validate_as("amplitude")?;
        self.phase_offset.validate_as("phase_offset")?;
        self.frequency.validate_as("frequency")?;
        require(
            self.amplitude.min >= 0.0 && self.frequency.min >= 0.0,
            "amplitude.min",
            [self.amplitude.min, self.frequency.min],
            "amplitude and frequency >= 0",
        )
    }
}

impl GaitGrid {
    /// The number of gaits of the grid (saturating).
    pub fn len(&self) -> usize {
        self.amplitude
            .points
            .max(1)
            .saturating_mul(self.phase_offset.points.max(1))
            .saturating_mul(self.frequency.points.max(1))
    }

    /// Whether the grid has no gait (never: every axis has at least one value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The `k`-th gait of [`GaitGrid::gaits`], computed alone; `None` past the end.
    pub fn gait(&self, k: usize) -> Option<Undulation> {
        if k >= self.len() {
            return None;
        }
        let (nd, nw) = (self.phase_offset.points.max(1), self.frequency.points.max(1));
        Some(Undulation {
            amplitude: self.amplitude.value(k / (nd * nw)),
            frequency: self.frequency.value(k % nw),
            phase_offset: self.phase_offset.value((k / nw) % nd),
        })
    }

    /// Every gait of the grid in evaluation order: α outermost, then δ, ω innermost.
    pub fn gaits(&self) -> Vec<Undulation> {
        let (aa, dd, ww) = (
            self.amplitude.values(),
            self.phase_offset.values(),
            self.frequency.values(),
        );
        let mut out = Vec::with_capacity(aa.len() * dd.len() * ww.len());
        for &amplitude in &aa {
            for &phase_offset in &dd {
                for &frequency in &ww {
                    out.push(Undulation {
                        amplitude,
                        frequency,
                        phase_offset,
                    });
                }
            }
        }
        out
    }
}

/// Everything a grid search measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GridResult {
    /// One result per grid point, in grid order ([`GaitGrid::gaits`]).
    pub points: Vec<GaitResult>,
    /// Index into `points` of the fastest gait (first in grid order on ties), if any speed is
    /// finite.
    pub best: Option<usize>,
}

impl GridResult {
    /// The fastest point, if any.
    pub fn best_point(&self) -> Option<&GaitResult> {
        self.best.and_then(|i| self.points.get(i))
    }
}

/// Index of the largest finite `speed`, the first on ties.
pub fn argmax_speed(points: &[GaitResult]) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, p) in points.iter().enumerate() {
        if p.speed.is_finite() && best.is_none_or(|(_, b)| p.speed > b) {
            best = Some((i, p.speed));
        }
    }
    best.map(|(i, _)| i)
}

/// Simulates every gait of `grid` (other settings from `base`) and finds the fastest.
///
/// # Errors
/// [`GaitError::Params`] when `lp`, `base` or `grid` is out of range.
pub fn grid_search(
    model: &SnakeModel,
    lp: &LowerAgentParams,
    base: &GaitParams,
    grid: &GaitGrid,
) -> Result<GridResult, GaitError> {
    grid.validate()?;
    lp.validate()?;
    base.validate()?;
    let run = |undulation: Undulation| {
        simulate_gait(
            model,
            lp,
            &GaitParams {
                undulation,
                ..base.clone()
            },
        )
    };
    let gaits = grid.gaits();
    let points: Result<Vec<GaitResult>, GaitError> = if grid.parallel {
        gaits.into_par_iter().map(run).collect()
    } else {
        gaits.into_iter().map(run).collect()
    };
    let points = points?;
    let best = argmax_speed(&points);
    Ok(GridResult { points, best })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SN.G5 — Grid axes are inclusive linspaces (one point: just `min`).
    #[test]
    fn axis_values() {
        let a = GridAxis {
            min: 1.0,
            max: 2.0,
            points: 3,
        };
        assert_eq!(a.values(), vec![1.0, 1.5, 2.0]);
        let b = GridAxis {
            min: 1.0,
            max: 2.0,
            points: 1,
        };
        assert_eq!(b.values(), vec![1.0]);
    }

    /// SN.G6 — Grid order is lexicographic: α outermost, then δ, ω innermost.
    #[test]
    fn grid_order_is_alpha_delta_omega() {
        let grid = GaitGrid {
            amplitude: GridAxis {
                min: 0.1,
                max: 0.2,
                points: 2,
            },
            phase_offset: GridAxis {
                min: 1.0,
                max: 2.0,
                points: 2,
            },
            frequency: GridAxis {
                min: 3.0,
                max: 4.0,
                points: 2,
            },
            parallel: false,
        };
        let g = grid.gaits();
        assert_eq!(g.len(), 8);
        assert_eq!((g[1].amplitude, g[1].phase_offset, g[1].frequency), (0.1, 1.0, 4.0));
        assert_eq!((g[2].amplitude, g[2].phase_offset, g[2].frequency), (0.1, 2.0, 3.0));
        assert_eq!(g[4].amplitude, 0.2);
    }

    /// SN.G7 — The best gait is the first of equal speeds; NaN and ±∞ speeds never win.
    #[test]
    fn argmax_takes_first_of_ties_and_skips_nan() {
        let mk = |speed: f64| GaitResult {
            undulation: Undulation::default(),
            speed,
            max_tracking_error: 0.0,
            rms_tracking_error: 0.0,
            max_torque: 0.0,
            saturated_fraction: 0.0,
            final_heading: 0.0,
            final_position: [0.0; 2],
        };
        let pts = vec![mk(f64::NAN), mk(0.1), mk(0.3), mk(0.3), mk(f64::INFINITY)];
        assert_eq!(argmax_speed(&pts), Some(2));
        assert_eq!(argmax_speed(&[mk(f64::NAN)]), None);
    }

    /// SN.G8 — Out-of-range gait and grid parameters are rejected.
    #[test]
    fn validation() {
        assert!(GaitParams::default().validate().is_ok());
        assert!(GaitGrid::default().validate().is_ok());
        let bad = GaitParams {
            transient: 20.0,
            ..Default::default()
        };
        assert!(bad.validate().is_err());
        let bad = GaitParams {
            joint_range: [1.0, -1.0],
            ..Default::default()
        };
        assert!(bad.validate().is_err());
        let mut g = GaitGrid::default();
        g.frequency.points = 0;
        assert!(g.validate().is_err());
    }

    #[test]
    fn a_gait_alone_equals_its_place_in_the_grid() {
        // SNT.R11: `gait(k)` (one baseline run's gait) is the k-th of `gaits()` for every k,
        // on a grid of unequal axes and on the default one; `None` past the end.
        let axis = |min: f64, max: f64, points: usize| GridAxis { min, max, points };
        let grids = [
            GaitGrid {
                amplitude: axis(0.1, 0.3, 3),
                phase_offset: axis(1.0, 2.0, 2),
                frequency: axis(3.0, 5.0, 4),
                parallel: false,
            },
            GaitGrid::default(),
        ];
        for grid in grids {
            let all = grid.gaits();
            assert_eq!(grid.len(), all.len());
            for (k, g) in all.iter().enumerate() {
                assert_eq!(grid.gait(k).as_ref(), Some(g), "gait {k}");
            }
            assert_eq!(grid.gait(all.len()), None);
        }
    }
}
