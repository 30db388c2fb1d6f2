//! Outer bound on the tip positions of holdable poses: an SOCP per direction (MODEL.md §4).
//!
//! # Formulation
//!
//! Write link $k$ (0-based) as $l\thinspace u_k$ with a direction variable $u_k \in \mathbb{R}^2$. The
//! static torques ([`crate::handstand::arm`]) are linear in $u$,
//!
//! $$ \tau_i(u) = \sum_{k \ge i} w_k\thinspace u_{k,x}, \qquad w_k = m g l\thinspace(n - k - \tfrac12), $$
//!
//! and so is the tip, $p_n = l \sum_k u_k$. For a direction $d$ the support value is
//!
//! $$ h(d) = \max_u\ d \cdot p_n \quad \text{s.t.}\quad |\tau_i(u)| \le \tau_{\max}(1 + \varepsilon)\ (i = 1..n), \qquad \lVert u_k \rVert_2 \le 1\ (k = 1..n), $$
//!
//! with $\varepsilon$ = [`LIMIT_REL_TOL`] (the closed form's acceptance rule, so every pose
//! it accepts is feasible here). In Clarabel's form $A x + s = b$ with
//! $x = (u_{0,x}, u_{0,y}, \dots)$: $2n$ rows in $\mathbb{R}\_+$ ($\pm\tau_i \le \tau_{\max}$),
//! then for each link a 3-dimensional second-order cone $s = (1, u_{k,x}, u_{k,y})$;
//! objective $q = -l\thinspace(d, d, \dots, d)$, $P = 0$.
//!
//! # A relaxation
//!
//! Two things are relaxed, so $h$ bounds the true holdable tips from outside:
//! $\lVert u_k\rVert = 1$ (unit links) is relaxed to $\le 1$, and the joint-range limits
//! ($\pm 90°$ relative) and the 19-level discretisation are dropped. Every holdable pose
//! $q$ gives a feasible $u_k = (\cos\theta_k, \sin\theta_k)$, hence $d\cdot p_n(q) \le h(d)$
//! for every $d$: the tip lies in the polygon $\lbrace p : d_j\cdot p \le h(d_j)\ \forall j\rbrace$
//! ([`inside`]). The problem is always feasible ($u = 0$) and bounded ($\lVert u\rVert\le 1$);
//! any Clarabel status other than `Solved` is an error naming the direction and status.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::lp::status_name;
use crate::handstand::arm::{Arm, LIMIT_REL_TOL};
use crate::handstand::work::{self, Work};
use qdsega::math;

/// One support point: direction $d$, value $h(d)$ and a maximising (relaxed) tip.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BoundPoint {
    /// Unit direction $d$.
    pub d: [f64; 2],
    /// $h(d) = \max d\cdot p_n$.
    pub h: f64,
    /// The tip $l\sum_k u_k$ at the optimum (on the boundary of the relaxed set).
    pub tip: [f64; 2],
}

/// Why a bound could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SocpError {
    /// The limit is negative or not finite.
    #[error("torque limit {0} must be finite and >= 0")]
    BadLimit(f64),
    /// The direction is zero or not finite.
    #[error("direction {0:?} must be finite and non-zero")]
    BadDirection([f64; 2]),
    /// Fewer than 3 directions do not bound a polygon.
    #[error("{0} directions: need at least 3")]
    TooFewDirections(usize),
    /// The arm has no links.
    #[error("the arm has no links")]
    NoLinks,
    /// Clarabel did not return `Solved`.
    #[error("SOCP for direction {d:?} not solved: {status}")]
    Unresolved {
        /// The direction.
        d: [f64; 2],
        /// Clarabel's status (or setup error).
        status: String,
    },
}

/// Solves the SOCP for one direction `d` (normalised internally).
pub fn support(arm: &Arm, limit: f64, d: [f64; 2]) -> Result<BoundPoint, SocpError> {
    let n = arm.n_links();
    if n == 0 {
        return Err(SocpError::NoLinks);
    }
    if !(limit.is_finite() && limit >= 0.0) {
        return Err(SocpError::BadLimit(limit));
    }
    let norm = math::hypot(d[0], d[1]);
    if !(norm.is_finite() && norm > 0.0) {
        return Err(SocpError::BadDirection(d));
    }
    let d = [d[0] / norm, d[1] / norm];
    let l = arm.params().link_length;
    let mgl = arm.mgl();
    let bound = limit * (1.0 + LIMIT_REL_TOL);
    let nv = 2 * n;
    let nr = 2 * n + 3 * n;
    let mut colptr = Vec::with_capacity(nv + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for k in 0..n {
        let w = mgl * (n as f64 - k as f64 - 0.5);
        // Column u_{k,x}: +w in row 2i (tau_i <= L), -w in row 2i+1 (-tau_i <= L), i <= k;
        // -1 in the cone row of u_{k,x}.
        for i in 0..=k {
            rowval.extend([2 * i, 2 * i + 1]);
            nzval.extend([w, -w]);
        }
        rowval.push(2 * n + 3 * k + 1);
        nzval.push(-1.0);
        colptr.push(rowval.len());
        // Column u_{k,y}: -1 in its cone row.
        rowval.push(2 * n + 3 * k + 2);
        nzval.push(-1.0);
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(nr, nv, colptr, rowval, nzval);
    let mut b = vec![bound; 2 * n];
    for _ in 0..n {
        b.extend([1.0, 0.0, 0.0]);
    }
    let c: Vec<f64> = (0..n).flat_map(|_| [-l * d[0], -l * d[1]]).collect();
    let mut cones = vec![SupportedConeT::NonnegativeConeT(2 * n)];
    cones.extend((0..n).map(|_| SupportedConeT::SecondOrderConeT(3)));
    let p = CscMatrix::zeros((nv, nv));
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &c, &a, &b, &cones, settings).map_err(|e| SocpError::Unresolved {
        d,
        status: format!("setup error: {e}"),
    })?;
    work::add(Work::ConicSolves, 1);
    solver.solve();
    if solver.solution.status != SolverStatus::Solved {
        return Err(SocpError::Unresolved {
            d,
            status: status_name(solver.solution.status),
        });
    }
    let x = &solver.solution.x;
    let tip = [
        l * (0..n).map(|k| x[2 * k]).sum::<f64>(),
        l * (0..n).map(|k| x[2 * k + 1]).sum::<f64>(),
    ];
    Ok(BoundPoint {
        d,
        h: d[0] * tip[0] + d[1] * tip[1],
        tip,
    })
}

/// The support function over `directions` evenly spaced unit directions
/// $d_j = (\cos 2\pi j/N, \sin 2\pi j/N)$, $j = 0..N-1$ (use $N \ge 180$ for a figure).
pub fn tip_bound(arm: &Arm, limit: f64, directions: usize) -> Result<Vec<BoundPoint>, SocpError> {
    if directions < 3 {
        return Err(SocpError::TooFewDirections(directions));
    }
    (0..directions)
        .map(|j| {
            let a = std::f64::consts::TAU * j as f64 / directions as f64;
            support(arm, limit, [math::cos(a), math::sin(a)])
        })
        .collect()
}

/// `true` iff $d\cdot p \le h(d) + $ `tol` for every point of `bound` (false on NaN).
pub fn inside(bound: &[BoundPoint], p: [f64; 2], tol: f64) -> bool {
    bound.iter().all(|b| b.d[0] * p[0] + b.d[1] * p[1] <= b.h + tol)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handstand::arm::{ArmParams, ReferencePose};
    use approx::assert_relative_eq;

    // SOCP.P3 (hand-derived): for 10 links at the k = 3 limit 25.5, the x-reach is bounded
    // by tau_1 alone: put u_x = 1 on the lightest (outermost) links, weights 0.5, 1.5, ...,
    // 6.5 (sum 24.5), then 1/7.5 of the next (weight 7.5): h((1,0)) = 7 + 1/7.5.
    // Straight up (0, 10) needs no torque, so h((0,1)) = 10.
    #[test]
    fn hand_derived_support_values() {
        let arm = Arm::new(&ArmParams::default());
        let lim = arm.torque_limit(&ReferencePose::FirstKHorizontal { k: 3 });
        let right = support(&arm, lim, [1.0, 0.0]).map(|b| b.h).unwrap_or(f64::NAN);
        assert_relative_eq!(right, 7.0 + 1.0 / 7.5, max_relative = 1e-6);
        let up = support(&arm, lim, [0.0, 2.0]).map(|b| b.h).unwrap_or(f64::NAN);
        assert_relative_eq!(up, 10.0, max_relative = 1e-6);
        assert!(matches!(
            support(&arm, f64::NAN, [1.0, 0.0]),
            Err(SocpError::BadLimit(_))
        ));
        assert!(matches!(
            support(&arm, lim, [0.0, 0.0]),
            Err(SocpError::BadDirection(_))
        ));
    }
}
