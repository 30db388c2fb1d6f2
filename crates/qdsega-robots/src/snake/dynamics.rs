//! Planar N-link snake robot with anisotropic viscous ground friction.
//!
//! # Source, and a substitution
//!
//! The paper (§7) simulates its snake with the model of Saito, Fukaya & Iwasaki (IEEE
//! Control Systems Magazine 22(1), 2002). That text is not available to this project, so we
//! use the equivalent and well-documented planar model of Liljebäck, Pettersen, Stavdahl &
//! Gravdahl, *Snake Robots: Modelling, Mechatronics, and Control* (Springer 2013), ch. 2, in
//! its matrix form. Both are planar chains of rigid links on a plane with anisotropic
//! viscous friction; this substitution is recorded in `spec/snake.md`.
//!
//! # Model (all quantities SI: m, kg, s, rad, N, N·m)
//!
//! $N$ identical links of length $2l$, mass $m$ and moment of inertia $J$ about their
//! centre. Link $1$ is the tail, link $N$ the head. The configuration is the vector of
//! absolute link angles $\theta \in \mathbb{R}^N$ (from the $x$ axis) and the centre of mass
//! $p = (p_x, p_y)$ of the whole robot. Joint $i$ joins link $i$ to link $i+1$; its angle and
//! torque are
//! $$ \phi = D\theta \in \mathbb{R}^{N-1}, \qquad u \in \mathbb{R}^{N-1}, $$
//! with the difference matrix $D$ ($D_{ii} = 1$, $D_{i,i+1} = -1$) and the addition matrix
//! $A$ ($A_{ii} = A_{i,i+1} = 1$), both $(N-1)\times N$. With $e = \mathbf 1_N$,
//! $$ V = A^\top (DD^\top)^{-1} A, \qquad K = A^\top (DD^\top)^{-1} D, $$
//! $S_\theta = \operatorname{diag}(\sin\theta)$ and $C_\theta = \operatorname{diag}(\cos\theta)$,
//! the link centres and their velocities are
//! $$ X = -l K^\top \cos\theta + e\thinspace p_x, \quad Y = -l K^\top \sin\theta + e\thinspace p_y, $$
//! $$ \dot X = l K^\top S_\theta \dot\theta + e\thinspace\dot p_x, \quad
//!    \dot Y = -l K^\top C_\theta \dot\theta + e\thinspace\dot p_y . $$
//!
//! **Friction.** Each link feels a viscous force opposing its velocity, with coefficient
//! $c_t$ along the link and $c_n$ across it ($c_n > c_t$ makes undulation propel the
//! robot). Stacked over the links,
//! $$ f_{R,x} = -(c_t C_\theta^2 + c_n S_\theta^2)\dot X - (c_t - c_n) S_\theta C_\theta \dot Y, $$
//! $$ f_{R,y} = -(c_t - c_n) S_\theta C_\theta \dot X - (c_t S_\theta^2 + c_n C_\theta^2)\dot Y. $$
//!
//! **Equations of motion.**
//! $$ M_\theta \ddot\theta + W_\theta \dot\theta^{2} - l S_\theta K f_{R,x} + l C_\theta K f_{R,y}
//!    = D^\top u, $$
//! $$ N m \ddot p_x = e^\top f_{R,x}, \qquad N m \ddot p_y = e^\top f_{R,y}, $$
//! $$ M_\theta = J I_N + m l^2 (S_\theta V S_\theta + C_\theta V C_\theta), \qquad
//!    W_\theta = m l^2 (S_\theta V C_\theta - C_\theta V S_\theta), $$
//! with $\dot\theta^2$ taken element-wise. Entry-wise, $(M_\theta)\_{ij} = J\delta_{ij} + m l^2
//! V_{ij}\cos(\theta_i - \theta_j)$ and $(W_\theta)\_{ij} = m l^2 V_{ij} \sin(\theta_i -
//! \theta_j)$, which is how they are assembled here. $M_\theta$ is symmetric positive definite
//! ($V \succeq 0$, $J > 0$), so each evaluation solves it by a Cholesky factorisation.
//!
//! **Linear algebra.** $V$ and $K$ are formed once ([`SnakeModel::new`]) by solving
//! $DD^\top X = A$ and $DD^\top X = D$ column by column with the unblocked in-place $LL^\top$
//! of [`cholesky_solve_in_place`], in plain arithmetic with a fixed order of summation, so
//! that they are the same bits on every platform (faer's kernels dispatch on the CPU's
//! SIMD features, FMA among them). In the hot loop $N$ is tiny (5): faer's general blocked
//! Cholesky-and-solve of a $5\times5$ system costs about 590 ns (measured), more than half
//! of an evaluation, so each evaluation assembles the lower triangle of $M_\theta$ and
//! factors it with the same routine (checked against faer in the unit tests), with no
//! allocation: for 2–12 links in a kernel of fixed size on the stack (`fixed`, the same
//! operations in the same order, so the same bits), for other sizes in a preallocated
//! [`Workspace`].
//!
//! # Integrator
//!
//! Classical fixed-step Runge–Kutta of order 4, the input $u$ held constant over the step
//! (zero-order hold, as a sampled controller delivers it). See `spec/snake.md` for why the
//! default step of 1 ms is safe: with the default parameters and the default PD gains of
//! the lower agents, the stiffest mode of the closed loop has $|\lambda|\thinspace h \approx 0.3$,
//! far inside RK4's stability region ($|\lambda h| \lesssim 2.8$ on both axes) and in its
//! accurate range; friction alone is much slower ($c_n/m = 3\ \mathrm{s}^{-1}$).

use qdsega::config::{at_least, non_negative, positive, RangeError, Validate};
use qdsega::math;

mod fixed;

/// Physical parameters of the snake (SI units).
///
/// Defaults are the values used with this model in published 5-link simulations
/// (Liljebäck et al. 2013): `n_links` 5, `half_length` 0.14 m, `mass` 1 kg,
/// `inertia` $m l^2/3$, `c_t` 0.5 N·s/m, `c_n` 3 N·s/m.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SnakeParams {
    /// Number of links $N$ (≥ 2); the robot has $N-1$ joints. Default 5 (paper §7).
    pub n_links: usize,
    /// Half the length of a link, $l$ \[m\] (> 0). Default 0.14 m.
    pub half_length: f64,
    /// Mass of one link, $m$ \[kg\] (> 0). Default 1 kg.
    pub mass: f64,
    /// Moment of inertia of one link about its centre, $J$ \[kg·m²\] (> 0);
    /// `None` means a thin rod, $J = m l^2 / 3$. Default `None`.
    pub inertia: Option<f64>,
    /// Tangential viscous friction coefficient $c_t$ \[N·s/m\] (≥ 0). Default 0.5.
    pub c_t: f64,
    /// Normal viscous friction coefficient $c_n$ \[N·s/m\] (≥ 0). Default 3.
    pub c_n: f64,
}

impl Default for SnakeParams {
    fn default() -> Self {
        Self {
            n_links: 5,
            half_length: 0.14,
            mass: 1.0,
            inertia: None,
            c_t: 0.5,
            c_n: 3.0,
        }
    }
}

impl SnakeParams {
    /// The link inertia $J$ in use: the given one, or $m l^2/3$.
    pub fn link_inertia(&self) -> f64 {
        self.inertia
            .unwrap_or(self.mass * self.half_length * self.half_length / 3.0)
    }
}

impl Validate for SnakeParams {
    fn validate(&self) -> Result<(), RangeError> {
        at_least("n_links", self.n_links, 2)?;
        positive("half_length", self.half_length)?;
        positive("mass", self.mass)?;
        if let Some(j) = self.inertia {
            positive("inertia", j)?;
        }
        non_negative("c_t", self.c_t)?;
        non_negative("c_n", self.c_n)?;
        Ok(())
    }
}

/// The state of the snake: absolute link angles, centre of mass and their rates (SI).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SnakeState {
    /// Absolute link angles $\theta$ \[rad\], tail (link 1) first; length $N$.
    pub theta: Vec<f64>,
    /// Centre of mass $p$ \[m\].
    pub p: [f64; 2],
    /// Link angular velocities $\dot\theta$ \[rad/s\]; length $N$.
    pub theta_dot: Vec<f64>,
    /// Velocity of the centre of mass $\dot p$ \[m/s\].
    pub p_dot: [f64; 2],
}

impl SnakeState {
    /// The robot at rest with joint angles `phi` ($N-1$ values, rad), heading `heading`
    /// (the mean link angle $\bar\theta = e^\top\theta/N$, rad) and centre of mass
    /// `position` (m). The number of links is `phi.len() + 1`.
    ///
    /// Solves $D\theta = \phi$, $e^\top\theta / N = \bar\theta$:
    /// $\theta_i = \theta_N + \sum_{k \ge i} \phi_k$ and
    /// $\theta_N = \bar\theta - \frac1N \sum_k k\thinspace\phi_k$.
    pub fn at_rest(phi: &[f64], heading: f64, position: [f64; 2]) -> Self {
        let n = phi.len() + 1;
        let weighted: f64 = phi.iter().enumerate().map(|(k, f)| (k + 1) as f64 * f).sum();
        let mut theta = vec![0.0; n];
        theta[n - 1] = heading - weighted / n as f64;
        for i in (0..n - 1).rev() {
            theta[i] = theta[i + 1] + phi[i];
        }
        Self {
            theta,
            p: position,
            theta_dot: vec![0.0; n],
            p_dot: [0.0; 2],
        }
    }

    /// Number of links $N$.
    pub fn n_links(&self) -> usize {
        self.theta.len()
    }

    /// Mean link angle $\bar\theta$ \[rad\], the heading of the robot.
    pub fn heading(&self) -> f64 {
        self.theta.iter().sum::<f64>() / self.theta.len() as f64
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.theta
            .iter()
            .chain(&self.theta_dot)
            .chain(&self.p)
            .chain(&self.p_dot)
            .all(|x| x.is_finite())
    }
}

/// Scratch memory for evaluating the dynamics without allocating.
///
/// Create one per thread with [`SnakeModel::workspace`] and reuse it.
pub struct Workspace {
    n: usize,
    /// $M_\theta$ (lower triangle, row-major), overwritten by its Cholesky factor.
    m: Vec<f64>,
    /// Right-hand side, overwritten by $\ddot\theta$.
    rhs: Vec<f64>,
    sin: Vec<f64>,
    cos: Vec<f64>,
    fx: Vec<f64>,
    fy: Vec<f64>,
    // RK4 stages: accelerations and intermediate states.
    k_acc: [Vec<f64>; 4],
    k_vel: [Vec<f64>; 4],
    k_pacc: [[f64; 2]; 4],
    k_pvel: [[f64; 2]; 4],
    stage: SnakeState,
}

impl std::fmt::Debug for Workspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Workspace").field("n", &self.n).finish()
    }
}

/// The snake's equations of motion, with the constant matrices precomputed.
#[derive(Debug, Clone)]
pub struct SnakeModel {
    params: SnakeParams,
    n: usize,
    l: f64,
    m: f64,
    j: f64,
    /// $V$, row-major $N\times N$.
    v: Vec<f64>,
    /// $K$, row-major $N\times N$.
    k: Vec<f64>,
    /// $K^\top$, row-major (for contiguous access in the hot loop).
    kt: Vec<f64>,
}

impl SnakeModel {
    /// The model for `params`, after validating them.
    pub fn new(params: &SnakeParams) -> Result<Self, RangeError> {
        params.validate()?;
        let n = params.n_links;
        let m = n - 1;
        // D (difference) and A (addition), (N−1)×N, row-major.
        let mut d = vec![0.0; m * n];
        let mut a = vec![0.0; m * n];
        for i in 0..m {
            d[i * n + i] = 1.0;
            d[i * n + i + 1] = -1.0;
            a[i * n + i] = 1.0;
            a[i * n + i + 1] = 1.0;
        }
        // D Dᵀ is the (positive definite) tridiagonal matrix 2, -1: Cholesky never fails.
        let mut ddt = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                ddt[i * m + j] = (0..n).map(|k| d[i * n + k] * d[j * n + k]).sum();
            }
        }
        // (D Dᵀ)⁻¹ X for X = A or D, one column at a time; then Aᵀ times it.
        let solve = |x: &[f64]| -> Result<Vec<f64>, RangeError> {
            let mut out = vec![0.0; m * n];
            for col in 0..n {
                let mut f = ddt.clone();
                let mut b: Vec<f64> = (0..m).map(|r| x[r * n + col]).collect();
                if !cholesky_solve_in_place(m, &mut f, &mut b) {
                    return Err(RangeError::new("n_links", n, "a size for which D Dᵀ is SPD"));
                }
                for r in 0..m {
                    out[r * n + col] = b[r];
                }
            }
            Ok(out)
        };
        let at_times = |y: &[f64]| -> Vec<f64> {
            let mut out = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    out[i * n + j] = (0..m).map(|r| a[r * n + i] * y[r * n + j]).sum();
                }
            }
            out
        };
        let v = at_times(&solve(&a)?);
        let k = at_times(&solve(&d)?);
        let mut kt = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                kt[j * n + i] = k[i * n + j];
            }
        }
        Ok(Self {
            params: params.clone(),
            n,
            l: params.half_length,
            m: params.mass,
            j: params.link_inertia(),
            v,
            k,
            kt,
        })
    }

    /// The parameters this model was built from.
    pub fn params(&self) -> &SnakeParams {
        &self.params
    }

    /// Number of links $N$.
    pub fn n_links(&self) -> usize {
        self.n
    }

    /// Number of joints $N-1$.
    pub fn n_joints(&self) -> usize {
        self.n - 1
    }

    /// $V_{ij}$.
    pub fn v(&self, i: usize, j: usize) -> f64 {
        self.v[i * self.n + j]
    }

    /// $K_{ij}$.
    pub fn k(&self, i: usize, j: usize) -> f64 {
        self.k[i * self.n + j]
    }

    /// Scratch memory for [`Self::accelerations_in`] and [`Self::rk4_step_in`].
    pub fn workspace(&self) -> Workspace {
        let n = self.n;
        let zero = SnakeState {
            theta: vec![0.0; n],
            p: [0.0; 2],
            theta_dot: vec![0.0; n],
            p_dot: [0.0; 2],
        };
        Workspace {
            n,
            m: vec![0.0; n * n],
            rhs: vec![0.0; n],
            sin: vec![0.0; n],
            cos: vec![0.0; n],
            fx: vec![0.0; n],
            fy: vec![0.0; n],
            k_acc: std::array::from_fn(|_| vec![0.0; n]),
            k_vel: std::array::from_fn(|_| vec![0.0; n]),
            k_pacc: [[0.0; 2]; 4],
            k_pvel: [[0.0; 2]; 4],
            stage: zero,
        }
    }

    /// $\ddot\theta$ (written to `out_theta_ddot`) and $\ddot p$ (returned) for state `s` and
    /// joint torques `u` (N·m). Allocates a workspace; see [`Self::accelerations_in`].
    ///
    /// # Panics
    /// If `s` does not have $N$ links, `u` does not have $N-1$ entries or the output does
    /// not have $N$ entries.
    pub fn accelerations(&self, s: &SnakeState, u: &[f64], out_theta_ddot: &mut [f64]) -> [f64; 2] {
        let mut ws = self.workspace();
        self.accelerations_in(&mut ws, s, u, out_theta_ddot)
    }

    /// As [`Self::accelerations`], with caller-provided scratch memory (no allocation).
    ///
    /// A non-finite state yields non-finite accelerations (never a panic).
    ///
    /// # Panics
    /// On mismatched lengths, as [`Self::accelerations`], or a workspace of another size.
    pub fn accelerations_in(
        &self,
        ws: &mut Workspace,
        s: &SnakeState,
        u: &[f64],
        out_theta_ddot: &mut [f64],
    ) -> [f64; 2] {
        self.assert_sizes(ws, s, u);
        assert_eq!(out_theta_ddot.len(), self.n, "output must have N entries");
        use fixed::accelerations_of;
        fixed::with_fixed_size!(
            self.n,
            accelerations_of(self, s, u, out_theta_ddot),
            self.accelerations_slices(ws, s, u, out_theta_ddot)
        )
    }

    /// Panics unless `ws`, `s` and `u` are sized for this model's $N$ links.
    fn assert_sizes(&self, ws: &Workspace, s: &SnakeState, u: &[f64]) {
        let n = self.n;
        assert_eq!(ws.n, n, "workspace built for another number of links");
        assert_eq!(s.theta.len(), n, "state has the wrong number of links");
        assert_eq!(s.theta_dot.len(), n, "state has the wrong number of links");
        assert_eq!(u.len(), n - 1, "torque vector must have N-1 entries");
    }

    /// [`Self::accelerations_in`] for any number of links, on the workspace's slices: the
    /// reference that the fixed-size kernels repeat operation for operation.
    fn accelerations_slices(
        &self,
        ws: &mut Workspace,
        s: &SnakeState,
        u: &[f64],
        out_theta_ddot: &mut [f64],
    ) -> [f64; 2] {
        let n = self.n;
        let (l, m, j) = (self.l, self.m, self.j);
        let (ct, cn) = (self.params.c_t, self.params.c_n);
        let ml2 = m * l * l;
        for i in 0..n {
            let (si, ci) = math::sin_cos(s.theta[i]);
            ws.sin[i] = si;
            ws.cos[i] = ci;
        }
        // Link velocities and friction forces (stored in fx, fy).
        let mut fx_sum = 0.0;
        let mut fy_sum = 0.0;
        for i in 0..n {
            let kt_row = &self.kt[i * n..(i + 1) * n];
            let mut xd = 0.0;
            let mut yd = 0.0;
            for ((kt, w), (sj, cj)) in kt_row.iter().zip(&s.theta_dot).zip(ws.sin.iter().zip(&ws.cos)) {
                let a = kt * w;
                xd += a * sj;
                yd -= a * cj;
            }
            let xd = l * xd + s.p_dot[0];
            let yd = l * yd + s.p_dot[1];
            let (si, ci) = (ws.sin[i], ws.cos[i]);
            let cross = (ct - cn) * si * ci;
            let fx = -(ct * ci * ci + cn * si * si) * xd - cross * yd;
            let fy = -cross * xd - (ct * si * si + cn * ci * ci) * yd;
            ws.fx[i] = fx;
            ws.fy[i] = fy;
            fx_sum += fx;
            fy_sum += fy;
        }
        // Mass matrix (lower triangle) and right-hand side.
        for i in 0..n {
            let (si, ci) = (ws.sin[i], ws.cos[i]);
            let v_row = &self.v[i * n..(i + 1) * n];
            let k_row = &self.k[i * n..(i + 1) * n];
            let mut w_term = 0.0;
            let mut kfx = 0.0;
            let mut kfy = 0.0;
            for jj in 0..n {
                let (sj, cj) = (ws.sin[jj], ws.cos[jj]);
                if jj <= i {
                    ws.m[i * n + jj] = ml2 * v_row[jj] * (si * sj + ci * cj);
                }
                let w = s.theta_dot[jj];
                w_term += ml2 * v_row[jj] * (si * cj - ci * sj) * w * w;
                kfx += k_row[jj] * ws.fx[jj];
                kfy += k_row[jj] * ws.fy[jj];
            }
            ws.m[i * n + i] += j;
            let mut dtu = 0.0;
            if i < n - 1 {
                dtu += u[i];
            }
            if i > 0 {
                dtu -= u[i - 1];
            }
            ws.rhs[i] = dtu - w_term + l * si * kfx - l * ci * kfy;
        }
        if cholesky_solve_in_place(n, &mut ws.m, &mut ws.rhs) {
            out_theta_ddot.copy_from_slice(&ws.rhs);
        } else {
            // Only a non-finite state makes the SPD matrix fail to factor: report NaN.
            out_theta_ddot.fill(f64::NAN);
        }
        let nm = n as f64 * m;
        [fx_sum / nm, fy_sum / nm]
    }

    /// One classical RK4 step of length `dt` (s) with torques `u` held constant.
    /// Allocates a workspace; see [`Self::rk4_step_in`].
    pub fn rk4_step(&self, s: &mut SnakeState, u: &[f64], dt: f64) {
        let mut ws = self.workspace();
        self.rk4_step_in(&mut ws, s, u, dt);
    }

    /// One classical RK4 step, with caller-provided scratch memory (no allocation).
    ///
    /// # Panics
    /// On mismatched lengths, as [`Self::accelerations`].
    pub fn rk4_step_in(&self, ws: &mut Workspace, s: &mut SnakeState, u: &[f64], dt: f64) {
        self.assert_sizes(ws, s, u);
        use fixed::rk4_step;
        fixed::with_fixed_size!(self.n, rk4_step(self, s, u, dt), self.rk4_step_slices(ws, s, u, dt))
    }

    /// [`Self::rk4_step_in`] for any number of links, on the workspace's slices (the
    /// reference of the fixed-size kernels).
    fn rk4_step_slices(&self, ws: &mut Workspace, s: &mut SnakeState, u: &[f64], dt: f64) {
        let n = self.n;
        // Temporarily take the stage buffers out so `accelerations_slices` can borrow `ws`.
        let mut stage = std::mem::replace(
            &mut ws.stage,
            SnakeState {
                theta: Vec::new(),
                p: [0.0; 2],
                theta_dot: Vec::new(),
                p_dot: [0.0; 2],
            },
        );
        let mut k_acc = std::mem::take(&mut ws.k_acc);
        let mut k_vel = std::mem::take(&mut ws.k_vel);
        let coeff = [0.0, 0.5 * dt, 0.5 * dt, dt];
        for q in 0..4 {
            let src: &SnakeState = if q == 0 {
                s
            } else {
                let h = coeff[q];
                for i in 0..n {
                    stage.theta[i] = s.theta[i] + h * k_vel[q - 1][i];
                    stage.theta_dot[i] = s.theta_dot[i] + h * k_acc[q - 1][i];
                }
                for c in 0..2 {
                    stage.p[c] = s.p[c] + h * ws.k_pvel[q - 1][c];
                    stage.p_dot[c] = s.p_dot[c] + h * ws.k_pacc[q - 1][c];
                }
                &stage
            };
            k_vel[q].copy_from_slice(&src.theta_dot);
            ws.k_pvel[q] = src.p_dot;
            ws.k_pacc[q] = self.accelerations_slices(ws, src, u, &mut k_acc[q]);
        }
        let w = dt / 6.0;
        for i in 0..n {
            s.theta[i] += w * (k_vel[0][i] + 2.0 * k_vel[1][i] + 2.0 * k_vel[2][i] + k_vel[3][i]);
            s.theta_dot[i] += w * (k_acc[0][i] + 2.0 * k_acc[1][i] + 2.0 * k_acc[2][i] + k_acc[3][i]);
        }
        for c in 0..2 {
            let kv = &ws.k_pvel;
            let ka = &ws.k_pacc;
            s.p[c] += w * (kv[0][c] + 2.0 * kv[1][c] + 2.0 * kv[2][c] + kv[3][c]);
            s.p_dot[c] += w * (ka[0][c] + 2.0 * ka[1][c] + 2.0 * ka[2][c] + ka[3][c]);
        }
        ws.stage = stage;
        ws.k_acc = k_acc;
        ws.k_vel = k_vel;
    }

    /// Joint angles $\phi = D\theta$ \[rad\].
    pub fn joint_angles(&self, s: &SnakeState) -> Vec<f64> {
        s.theta.windows(2).map(|w| w[0] - w[1]).collect()
    }

    /// Joint velocities $\dot\phi = D\dot\theta$ \[rad/s\].
    pub fn joint_velocities(&self, s: &SnakeState) -> Vec<f64> {
        s.theta_dot.windows(2).map(|w| w[0] - w[1]).collect()
    }

    /// Link centres $(X_i, Y_i)$ \[m\], tail first.
    pub fn link_centres(&self, s: &SnakeState) -> Vec<[f64; 2]> {
        let n = self.n;
        (0..n)
            .map(|i| {
                let mut x = 0.0;
                let mut y = 0.0;
                for jj in 0..n {
                    let kji = self.k[jj * n + i];
                    x += kji * math::cos(s.theta[jj]);
                    y += kji * math::sin(s.theta[jj]);
                }
                [-self.l * x + s.p[0], -self.l * y + s.p[1]]
            })
            .collect()
    }

    /// Link-centre velocities $(\dot X_i, \dot Y_i)$ \[m/s\], tail first.
    pub fn link_velocities(&self, s: &SnakeState) -> Vec<[f64; 2]> {
        let n = self.n;
        (0..n)
            .map(|i| {
                let mut xd = 0.0;
                let mut yd = 0.0;
                for jj in 0..n {
                    let kji = self.k[jj * n + i];
                    xd += kji * math::sin(s.theta[jj]) * s.theta_dot[jj];
                    yd -= kji * math::cos(s.theta[jj]) * s.theta_dot[jj];
                }
                [self.l * xd + s.p_dot[0], self.l * yd + s.p_dot[1]]
            })
            .collect()
    }

    /// Ground friction force on each link \[N\], tail first (the $f_R$ above).
    pub fn friction_forces(&self, s: &SnakeState) -> Vec<[f64; 2]> {
        let (ct, cn) = (self.params.c_t, self.params.c_n);
        self.link_velocities(s)
            .iter()
            .zip(&s.theta)
            .map(|(v, th)| {
                let (si, ci) = math::sin_cos(*th);
                let cross = (ct - cn) * si * ci;
                [
                    -(ct * ci * ci + cn * si * si) * v[0] - cross * v[1],
                    -cross * v[0] - (ct * si * si + cn * ci * ci) * v[1],
                ]
            })
            .collect()
    }

    /// Kinetic energy $\tfrac12\sum_i \big(m(\dot X_i^2 + \dot Y_i^2) + J\dot\theta_i^2\big)$ \[J\].
    pub fn kinetic_energy(&self, s: &SnakeState) -> f64 {
        let trans: f64 = self.link_velocities(s).iter().map(|v| v[0] * v[0] + v[1] * v[1]).sum();
        let rot: f64 = s.theta_dot.iter().map(|w| w * w).sum();
        0.5 * (self.m * trans + self.j * rot)
    }

    /// Total linear momentum $\sum_i m(\dot X_i, \dot Y_i) = N m \dot p$ \[kg·m/s\].
    pub fn linear_momentum(&self, s: &SnakeState) -> [f64; 2] {
        let vel = self.link_velocities(s);
        let mut out = [0.0; 2];
        for v in &vel {
            out[0] += self.m * v[0];
            out[1] += self.m * v[1];
        }
        out
    }

    /// Total angular momentum about the origin,
    /// $\sum_i \big(J\dot\theta_i + m(X_i\dot Y_i - Y_i\dot X_i)\big)$ \[kg·m²/s\].
    pub fn angular_momentum(&self, s: &SnakeState) -> f64 {
        let pos = self.link_centres(s);
        let vel = self.link_velocities(s);
        pos.iter()
            .zip(&vel)
            .zip(&s.theta_dot)
            .map(|((x, v), w)| self.j * w + self.m * (x[0] * v[1] - x[1] * v[0]))
            .sum()
    }
}

/// Solves $Ax = b$ for a symmetric positive definite $n\times n$ matrix $A$ given by its
/// lower triangle (row-major in `a`, the upper part is ignored), by an unblocked in-place
/// Cholesky factorisation $A = LL^\top$: `a` is overwritten by $L$, `b` by $x$.
///
/// Returns `false` (and leaves `b` partly overwritten) when a pivot is not positive or
/// not finite, i.e. when $A$ is not numerically SPD or holds NaN.
///
/// # Panics
/// If `a` has fewer than $n^2$ or `b` fewer than $n$ entries.
pub fn cholesky_solve_in_place(n: usize, a: &mut [f64], b: &mut [f64]) -> bool {
    let (a, b) = (&mut a[..n * n], &mut b[..n]);
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        // `!(d > 0)` also catches NaN.
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let ljj = d.sqrt();
        a[j * n + j] = ljj;
        for i in j + 1..n {
            let mut x = a[i * n + j];
            for k in 0..j {
                x -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = x / ljj;
        }
    }
    // Forward substitution L y = b.
    for i in 0..n {
        let mut x = b[i];
        for k in 0..i {
            x -= a[i * n + k] * b[k];
        }
        b[i] = x / a[i * n + i];
    }
    // Back substitution Lᵀ x = y.
    for i in (0..n).rev() {
        let mut x = b[i];
        for k in i + 1..n {
            x -= a[k * n + i] * b[k];
        }
        b[i] = x / a[i * n + i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::{Mat, Side};

    /// SN.D13 — For N = 2: D = (1, -1), A = (1, 1), D Dᵀ = 2, so V = AᵀA/2 = [[1,1],[1,1]]/2 and
    /// K = AᵀD/2 = [[1,-1],[1,-1]]/2 (hand-derived).
    #[test]
    fn two_link_matrices_by_hand() {
        let model = SnakeModel::new(&SnakeParams {
            n_links: 2,
            ..SnakeParams::default()
        })
        .expect("valid");
        for (i, j, v, k) in [(0, 0, 0.5, 0.5), (0, 1, 0.5, -0.5), (1, 0, 0.5, 0.5), (1, 1, 0.5, -0.5)] {
            assert!((model.v(i, j) - v).abs() < 1e-15);
            assert!((model.k(i, j) - k).abs() < 1e-15);
        }
    }

    /// Two straight links along x with centre of mass at the origin: centres at ∓l.
    #[test]
    fn two_link_centres_by_hand() {
        let model = SnakeModel::new(&SnakeParams {
            n_links: 2,
            ..SnakeParams::default()
        })
        .expect("valid");
        let s = SnakeState::at_rest(&[0.0], 0.0, [0.0, 0.0]);
        let c = model.link_centres(&s);
        assert!((c[0][0] + 0.14).abs() < 1e-15 && c[0][1].abs() < 1e-15);
        assert!((c[1][0] - 0.14).abs() < 1e-15 && c[1][1].abs() < 1e-15);
    }

    #[test]
    fn at_rest_inverts_joint_angles_and_heading() {
        let phi = [0.3, -0.2, 0.5, 0.1];
        let s = SnakeState::at_rest(&phi, 0.7, [1.0, 2.0]);
        let model = SnakeModel::new(&SnakeParams::default()).expect("valid");
        for (a, b) in model.joint_angles(&s).iter().zip(phi) {
            assert!((a - b).abs() < 1e-14);
        }
        assert!((s.heading() - 0.7).abs() < 1e-14);
    }

    /// SN.D15 — Out-of-range parameters (and NaN) are rejected; zero friction is allowed.
    #[test]
    fn validation_rejects_bad_values() {
        let bad = [
            SnakeParams {
                n_links: 1,
                ..Default::default()
            },
            SnakeParams {
                half_length: 0.0,
                ..Default::default()
            },
            SnakeParams {
                mass: f64::NAN,
                ..Default::default()
            },
            SnakeParams {
                inertia: Some(-1.0),
                ..Default::default()
            },
            SnakeParams {
                c_t: -0.1,
                ..Default::default()
            },
            SnakeParams {
                c_n: f64::INFINITY,
                ..Default::default()
            },
        ];
        for p in bad {
            assert!(p.validate().is_err(), "{p:?}");
            assert!(SnakeModel::new(&p).is_err());
        }
        assert!(SnakeParams {
            c_t: 0.0,
            c_n: 0.0,
            ..Default::default()
        }
        .validate()
        .is_ok());
    }

    /// SN.D14 — V = Aᵀ(DDᵀ)⁻¹A and K = Aᵀ(DDᵀ)⁻¹D, formed in plain arithmetic, agree with
    /// faer's to 1e-13 relative for 2–12 links (cond(DDᵀ) grows as N², so both carry
    /// rounding errors of order N² ε; a wrong index or transpose would be off by O(1)).
    #[test]
    fn model_matrices_match_faer() {
        for n in 2..=12 {
            let model = SnakeModel::new(&SnakeParams {
                n_links: n,
                ..SnakeParams::default()
            })
            .expect("valid");
            let mut d = Mat::<f64>::zeros(n - 1, n);
            let mut a = Mat::<f64>::zeros(n - 1, n);
            for i in 0..n - 1 {
                d[(i, i)] = 1.0;
                d[(i, i + 1)] = -1.0;
                a[(i, i)] = 1.0;
                a[(i, i + 1)] = 1.0;
            }
            let chol = (&d * d.transpose()).llt(Side::Lower).expect("SPD");
            let v = a.transpose() * chol.solve(&a);
            let k = a.transpose() * chol.solve(&d);
            for i in 0..n {
                for j in 0..n {
                    let close = |x: f64, y: f64| (x - y).abs() <= 1e-13 * (1.0 + y.abs());
                    assert!(close(model.v[i * n + j], v[(i, j)]), "V n={n} ({i},{j})");
                    assert!(close(model.k[i * n + j], k[(i, j)]), "K n={n} ({i},{j})");
                    assert_eq!(model.kt[j * n + i], model.k[i * n + j]);
                }
            }
        }
    }

    /// SN.D14 — The hot-loop Cholesky agrees with faer's on SPD matrices like M_θ (and rejects
    /// a matrix that is not positive definite).
    #[test]
    fn hand_cholesky_matches_faer() {
        for n in [1usize, 2, 5, 9] {
            // A = BᵀB + I with a deterministic, dense B.
            let b = Mat::<f64>::from_fn(n, n, |i, j| math::sin((i * 7 + j * 3) as f64 * 0.37));
            let a = b.transpose() * &b + Mat::<f64>::identity(n, n);
            let rhs = Mat::<f64>::from_fn(n, 1, |i, _| math::cos(i as f64 * 1.3));
            let want = a.llt(Side::Lower).expect("SPD").solve(&rhs);
            let mut flat: Vec<f64> = (0..n * n).map(|k| a[(k / n, k % n)]).collect();
            let mut x: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
            assert!(cholesky_solve_in_place(n, &mut flat, &mut x));
            for i in 0..n {
                assert!((x[i] - want[(i, 0)]).abs() < 1e-12, "n = {n}");
            }
        }
        let mut not_spd = vec![1.0, 0.0, 2.0, 1.0];
        assert!(!cholesky_solve_in_place(2, &mut not_spd, &mut [1.0, 1.0]));
        let mut nan = vec![f64::NAN];
        assert!(!cholesky_solve_in_place(1, &mut nan, &mut [1.0]));
    }

    /// SN.D17 — The fixed-size kernels (2–12 links) give the slice path's bits: the
    /// accelerations of arbitrary states and torques, and 300 RK4 steps of a driven snake
    /// from them, compared bit for bit (a NaN state included).
    #[test]
    fn fixed_sizes_give_the_slice_paths_bits() {
        use proptest::prelude::*;
        use proptest::test_runner::{Config, TestRunner};
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        let state_bits = |s: &SnakeState| [bits(&s.theta), bits(&s.theta_dot), bits(&s.p), bits(&s.p_dot)];
        let mut runner = TestRunner::new(Config {
            cases: 64,
            ..Config::default()
        });
        let case = (
            2usize..=13,
            proptest::collection::vec(-4.0f64..4.0, 4 * 13 + 2),
            0.1f64..5.0,
        );
        runner
            .run(&case, |(n, x, amplitude)| {
                let model = SnakeModel::new(&SnakeParams {
                    n_links: n,
                    ..SnakeParams::default()
                })
                .expect("valid");
                let mut ws = model.workspace();
                let mut s = SnakeState::at_rest(&x[..n - 1], x[n], [x[n + 1], x[n + 2]]);
                s.theta_dot.copy_from_slice(&x[2 * n..3 * n]);
                s.p_dot = [x[3 * n], x[3 * n + 1]];
                let u: Vec<f64> = x[3 * n + 2..4 * n + 1].iter().map(|v| amplitude * v).collect();
                let (mut fast, mut slow) = (vec![0.0; n], vec![0.0; n]);
                let pf = model.accelerations_in(&mut ws, &s, &u, &mut fast);
                let ps = model.accelerations_slices(&mut ws, &s, &u, &mut slow);
                prop_assert_eq!(bits(&fast), bits(&slow));
                prop_assert_eq!(bits(&pf), bits(&ps));
                let (mut a, mut b) = (s.clone(), s);
                for k in 0..300 {
                    let u: Vec<f64> = u.iter().map(|v| v * math::sin(0.01 * k as f64)).collect();
                    model.rk4_step_in(&mut ws, &mut a, &u, 1e-3);
                    model.rk4_step_slices(&mut ws, &mut b, &u, 1e-3);
                }
                prop_assert_eq!(state_bits(&a), state_bits(&b));
                Ok(())
            })
            .expect("same bits");
        let model = SnakeModel::new(&SnakeParams::default()).expect("valid");
        let mut ws = model.workspace();
        let mut s = SnakeState::at_rest(&[0.1; 4], 0.0, [0.0; 2]);
        s.theta_dot[1] = f64::NAN;
        let (mut fast, mut slow) = (vec![0.0; 5], vec![0.0; 5]);
        model.accelerations_in(&mut ws, &s, &[0.5; 4], &mut fast);
        model.accelerations_slices(&mut ws, &s, &[0.5; 4], &mut slow);
        assert_eq!(bits(&fast), bits(&slow));
    }

    /// SN.D16 — A non-finite state gives NaN accelerations, never a panic.
    #[test]
    fn non_finite_state_gives_nan_not_panic() {
        let model = SnakeModel::new(&SnakeParams::default()).expect("valid");
        let mut s = SnakeState::at_rest(&[0.0; 4], 0.0, [0.0; 2]);
        s.theta[2] = f64::NAN;
        let mut out = vec![0.0; 5];
        let _ = model.accelerations(&s, &[0.0; 4], &mut out);
        assert!(out.iter().any(|x| x.is_nan()));
    }
}
