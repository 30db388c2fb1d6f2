//! Per-link equilibrium LP: an independent check of the closed-form static torques
//! (MODEL.md §4), solved with Clarabel.
//!
//! # Formulation
//!
//! For joint $i = 1..n$ (0-based in code) the unknowns are the reaction force
//! $F_i = (F_{i,x}, F_{i,y})$ and the torque $\tau_i$ that link $i-1$ (or the base) exerts on
//! link $i$ at joint $i$, plus a bound $t$: $3n + 1$ variables. With link vector
//! $d_i = l(\cos\theta_i, \sin\theta_i)$ and $F_{n+1} = 0$, $\tau_{n+1} = 0$, link $i$ is in
//! equilibrium under $F_i$, $-F_{i+1}$ (at its distal end), gravity $(0, -mg)$ at its
//! midpoint and the torques $\tau_i$, $-\tau_{i+1}$:
//!
//! $$ F_{i,x} - F_{i+1,x} = 0, \qquad F_{i,y} - F_{i+1,y} = m g, $$
//! $$ \tau_i - \tau_{i+1} - d_{i,x} F_{i+1,y} + d_{i,y} F_{i+1,x} = \tfrac12 m g\thinspace d_{i,x} $$
//!
//! (moment balance about joint $i$; $a \times b = a_x b_y - a_y b_x$). The LP is
//!
//! $$ \min\ t \quad \text{s.t. the } 3n \text{ equalities above}, \quad \tau_i - t \le 0,\ -\tau_i - t \le 0 \ (i = 1..n), $$
//!
//! in Clarabel's form $A x + s = b$, $s \in \lbrace0\rbrace^{3n} \times \mathbb{R}\_+^{2n}$, $P = 0$,
//! $q = e_t$. The chain is statically determinate, so the equalities fix every $\tau_i$ and
//! the optimum is $t^\star = \max_i |\tau_i|$, which must equal
//! [`Arm::max_abs_torque`](crate::handstand::arm::Arm::max_abs_torque): the two share only the
//! geometry (joint angles, link length), not the torque sums.
//!
//! # Outcomes and tolerances
//!
//! Clarabel runs with its default tolerances ($10^{-8}$ gap and feasibility) and
//! `verbose = false`. `Solved` gives [`LpOutcome::Solved`], `PrimalInfeasible` gives
//! [`LpOutcome::Infeasible`] (it cannot happen in exact arithmetic: the equilibrium always
//! exists), every other status — including `AlmostSolved` — is [`LpOutcome::Unresolved`]
//! with the status name and never becomes a verdict. A pose with a non-finite angle is
//! `Unresolved("non-finite pose")` without calling the solver.
//!
//! * Value agreement ([`T_REL_TOL`]): $|t^\star - \max_i|\tau_i|| \le 10^{-6} \max(\max_i|\tau_i|, mgl)$
//!   — a relative test with an absolute floor of $10^{-6}\thinspace mgl$ for poses that need almost no
//!   torque. Clarabel's $10^{-8}$ tolerances are on scaled residuals; $10^{-6}$ leaves two
//!   orders of margin.
//! * Verdict band ([`VERDICT_REL_BAND`]): with $\beta = 10^{-6}\max(\tau_{\max}, mgl)$ the LP
//!   says holdable if $t^\star \le \tau_{\max} - \beta$, not holdable if
//!   $t^\star \ge \tau_{\max} + \beta$, and [`HoldVerdict::Marginal`] in between: the LP cannot
//!   resolve such a pose, and the closed form (tolerance
//!   [`LIMIT_REL_TOL`](crate::handstand::arm::LIMIT_REL_TOL) $= 10^{-9}$) decides it. Marginal
//!   poses are counted and listed in the [`CrossCheck`] tally, not silently agreed. On the
//!   19-level grid they are the exact ties with the reference pose (e.g. the reference pose
//!   itself).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use rayon::prelude::*;

use crate::handstand::arm::{max_abs, Arm};
use crate::handstand::graph::{config_count, config_of, GraphError, CHUNK};
use crate::handstand::work::{self, Work};
use qdsega::math;

/// Relative tolerance (with absolute floor $10^{-6}\thinspace mgl$) for LP $t^\star$ vs closed form.
pub const T_REL_TOL: f64 = 1e-6;

/// Half-width of the verdict band around the limit, relative to $\max(\tau_{\max}, mgl)$.
pub const VERDICT_REL_BAND: f64 = 1e-6;

/// Result of the min-max-torque LP.
#[derive(Debug, Clone, PartialEq)]
pub enum LpOutcome {
    /// Clarabel status `Solved`: the torque the pose needs and the joint torques.
    Solved {
        /// $t^\star = \max_i |\tau_i|$.
        t: f64,
        /// $\tau_1..\tau_n$ from the LP.
        torques: Vec<f64>,
    },
    /// Clarabel status `PrimalInfeasible`.
    Infeasible,
    /// Any other status (or a setup failure / non-finite pose), by name.
    Unresolved(String),
}

/// The LP's verdict on holding a pose under a torque limit.
#[derive(Debug, Clone, PartialEq)]
pub enum HoldVerdict {
    /// $t^\star \le \tau_{\max} - \beta$.
    Holdable,
    /// $t^\star \ge \tau_{\max} + \beta$.
    NotHoldable,
    /// $|t^\star - \tau_{\max}| < \beta$: inside the tolerance band, the LP does not decide.
    Marginal {
        /// The LP's $t^\star$.
        t: f64,
    },
    /// The LP did not solve (status name).
    Unresolved(String),
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    }
}

/// The name of a Clarabel status, as reported in [`LpOutcome::Unresolved`].
pub(crate) fn status_name(status: SolverStatus) -> String {
    format!("{status:?}")
}

/// The data of one Clarabel problem: $\min \tfrac12 x^T P x + q^T x$ s.t. $A x + s = b$, $s \in K$.
struct Problem {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

/// Builds the equilibrium LP for `q` (module docs).
fn build(arm: &Arm, q: &[f64]) -> Problem {
    let n = arm.n_links();
    let p = arm.params();
    let (l, mg) = (p.link_length, p.link_mass * p.gravity);
    // Link vectors d_i.
    let mut dx = Vec::with_capacity(n);
    let mut dy = Vec::with_capacity(n);
    let mut theta = 0.0;
    for i in 0..n {
        theta += q.get(i).copied().unwrap_or(0.0);
        dx.push(l * math::cos(theta));
        dy.push(l * math::sin(theta));
    }
    let nv = 3 * n + 1;
    let nr = 5 * n;
    let mut colptr = Vec::with_capacity(nv + 1);
    let mut rowval = Vec::with_capacity(12 * n);
    let mut nzval = Vec::with_capacity(12 * n);
    colptr.push(0);
    for j in 0..n {
        // Column F_{j,x}: link j-1 force x (-1), link j-1 moment (+d_{j-1,y}), link j force x (+1).
        if j >= 1 {
            rowval.extend([3 * (j - 1), 3 * (j - 1) + 2]);
            nzval.extend([-1.0, dy[j - 1]]);
        }
        rowval.push(3 * j);
        nzval.push(1.0);
        colptr.push(rowval.len());
        // Column F_{j,y}: link j-1 force y (-1), link j-1 moment (-d_{j-1,x}), link j force y (+1).
        if j >= 1 {
            rowval.extend([3 * (j - 1) + 1, 3 * (j - 1) + 2]);
            nzval.extend([-1.0, -dx[j - 1]]);
        }
        rowval.push(3 * j + 1);
        nzval.push(1.0);
        colptr.push(rowval.len());
        // Column tau_j: link j-1 moment (-1), link j moment (+1), |tau_j| <= t rows (+1, -1).
        if j >= 1 {
            rowval.push(3 * (j - 1) + 2);
            nzval.push(-1.0);
        }
        rowval.extend([3 * j + 2, 3 * n + 2 * j, 3 * n + 2 * j + 1]);
        nzval.extend([1.0, 1.0, -1.0]);
        colptr.push(rowval.len());
    }
    // Column t.
    for j in 0..n {
        rowval.extend([3 * n + 2 * j, 3 * n + 2 * j + 1]);
        nzval.extend([-1.0, -1.0]);
    }
    colptr.push(rowval.len());
    let a = CscMatrix::new(nr, nv, colptr, rowval, nzval);
    let mut b = vec![0.0; nr];
    for i in 0..n {
        b[3 * i + 1] = mg;
        b[3 * i + 2] = 0.5 * mg * dx[i];
    }
    let mut c = vec![0.0; nv];
    c[3 * n] = 1.0;
    let cones = vec![
        SupportedConeT::ZeroConeT(3 * n),
        SupportedConeT::NonnegativeConeT(2 * n),
    ];
    Problem {
        p: CscMatrix::zeros((nv, nv)),
        q: c,
        a,
        b,
        cones,
    }
}

/// Solves the min-max-torque LP for pose `q` (radians; padded/truncated to $n$ joints).
pub fn min_max_torque(arm: &Arm, q: &[f64]) -> LpOutcome {
    let n = arm.n_links();
    if q.iter().take(n).any(|v| !v.is_finite()) {
        return LpOutcome::Unresolved("non-finite pose".to_owned());
    }
    if n == 0 {
        return LpOutcome::Solved {
            t: 0.0,
            torques: Vec::new(),
        };
    }
    let pr = build(arm, q);
    let mut solver = match DefaultSolver::new(&pr.p, &pr.q, &pr.a, &pr.b, &pr.cones, settings()) {
        Ok(s) => s,
        Err(e) => return LpOutcome::Unresolved(format!("setup error: {e}")),
    };
    work::add(Work::ConicSolves, 1);
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved => {
            let x = &solver.solution.x;
            LpOutcome::Solved {
                t: x[3 * n],
                torques: (0..n).map(|i| x[3 * i + 2]).collect(),
            }
        }
        SolverStatus::PrimalInfeasible => LpOutcome::Infeasible,
        other => LpOutcome::Unresolved(status_name(other)),
    }
}

/// Half-width $\beta$ of the verdict band for `limit` (module docs).
pub fn verdict_band(arm: &Arm, limit: f64) -> f64 {
    VERDICT_REL_BAND * limit.abs().max(arm.mgl())
}

/// The LP's verdict on holding `q` under `limit` (module docs: band, outcomes).
///
/// A NaN or infinite `limit` gives `Unresolved`.
pub fn holdable(arm: &Arm, q: &[f64], limit: f64) -> HoldVerdict {
    if !limit.is_finite() {
        return HoldVerdict::Unresolved(format!("non-finite limit {limit}"));
    }
    match min_max_torque(arm, q) {
        LpOutcome::Solved { t, .. } => verdict_of(arm, t, limit),
        LpOutcome::Infeasible => HoldVerdict::Unresolved(
            "PrimalInfeasible (the equilibrium equations always have a solution: solver failure)".to_owned(),
        ),
        LpOutcome::Unresolved(s) => HoldVerdict::Unresolved(s),
    }
}

fn verdict_of(arm: &Arm, t: f64, limit: f64) -> HoldVerdict {
    let band = verdict_band(arm, limit);
    if t <= limit - band {
        HoldVerdict::Holdable
    } else if t >= limit + band {
        HoldVerdict::NotHoldable
    } else {
        HoldVerdict::Marginal { t }
    }
}

/// What disagreed between the LP and the closed form.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum DisagreementKind {
    /// $t^\star$ differs from $\max_i |\tau_i|$ by more than [`T_REL_TOL`].
    Value,
    /// Outside the band, the LP's verdict differs from [`Arm::holds`].
    Verdict,
}

/// One pose on which the LP and the closed form disagree.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Disagreement {
    /// Joint angles, radians.
    pub pose: Vec<f64>,
    /// Closed-form $\max_i |\tau_i|$.
    pub closed_form: f64,
    /// LP $t^\star$.
    pub lp: f64,
    /// The limit checked against.
    pub limit: f64,
    /// What disagreed.
    pub kind: DisagreementKind,
}

/// A pose whose LP value lies inside the verdict band (the closed form decided it).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MarginalPose {
    /// Joint angles, radians.
    pub pose: Vec<f64>,
    /// Closed-form $\max_i |\tau_i|$.
    pub closed_form: f64,
    /// LP $t^\star$.
    pub lp: f64,
    /// The closed form's verdict ([`Arm::holds`]).
    pub closed_form_holds: bool,
}

/// Most unresolved examples a tally keeps (all are counted).
pub const MAX_UNRESOLVED_EXAMPLES: usize = 16;

/// Tally of an LP-vs-closed-form cross-check.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CrossCheck {
    /// Poses checked.
    pub poses: u64,
    /// Poses on which the two disagree (value or verdict).
    pub disagreements: Vec<Disagreement>,
    /// Poses inside the verdict band.
    pub marginal: Vec<MarginalPose>,
    /// Poses the LP did not solve (`Infeasible` or `Unresolved`).
    pub unresolved: u64,
    /// The first [`MAX_UNRESOLVED_EXAMPLES`] unresolved poses and their status.
    pub unresolved_examples: Vec<(Vec<f64>, String)>,
    /// Largest $|t^\star - \max_i|\tau_i|| / \max(\max_i|\tau_i|, mgl)$ seen.
    pub max_rel_error: f64,
}

impl CrossCheck {
    /// `true` when nothing disagreed and nothing was left unresolved.
    pub fn is_clean(&self) -> bool {
        self.disagreements.is_empty() && self.unresolved == 0
    }

    /// Appends `other` (in order: merging in a fixed order keeps tallies deterministic).
    pub fn merge(&mut self, other: CrossCheck) {
        self.poses += other.poses;
        self.disagreements.extend(other.disagreements);
        self.marginal.extend(other.marginal);
        self.unresolved += other.unresolved;
        for ex in other.unresolved_examples {
            if self.unresolved_examples.len() < MAX_UNRESOLVED_EXAMPLES {
                self.unresolved_examples.push(ex);
            }
        }
        if other.max_rel_error > self.max_rel_error || other.max_rel_error.is_nan() {
            self.max_rel_error = other.max_rel_error;
        }
    }
}

/// Cross-checks one pose: LP $t^\star$ against the closed form, and both verdicts under
/// `limit`; adds the result to `tally`.
pub fn cross_check_pose(arm: &Arm, q: &[f64], limit: f64, tally: &mut CrossCheck) {
    tally.poses += 1;
    let closed = arm.max_abs_torque(q);
    let closed_holds = arm.holds(q, limit);
    let pose = || q.iter().take(arm.n_links()).copied().collect::<Vec<f64>>();
    let t = match min_max_torque(arm, q) {
        LpOutcome::Solved { t, torques } => {
            // The LP's own torques must also give t (t >= max |tau| is enforced; equality is
            // optimality).
            let own = max_abs(&torques);
            if (own - t).abs() > T_REL_TOL * t.abs().max(arm.mgl()) {
                tally.unresolved += 1;
                if tally.unresolved_examples.len() < MAX_UNRESOLVED_EXAMPLES {
                    tally
                        .unresolved_examples
                        .push((pose(), format!("Solved but t = {t} != max|tau| = {own}")));
                }
                return;
            }
            t
        }
        LpOutcome::Infeasible => {
            tally.unresolved += 1;
            if tally.unresolved_examples.len() < MAX_UNRESOLVED_EXAMPLES {
                tally.unresolved_examples.push((pose(), "PrimalInfeasible".to_owned()));
            }
            return;
        }
        LpOutcome::Unresolved(s) => {
            tally.unresolved += 1;
            if tally.unresolved_examples.len() < MAX_UNRESOLVED_EXAMPLES {
                tally.unresolved_examples.push((pose(), s));
            }
            return;
        }
    };
    let scale = closed.abs().max(arm.mgl());
    let rel = (t - closed).abs() / scale;
    if rel > tally.max_rel_error || rel.is_nan() {
        tally.max_rel_error = rel;
    }
    let value_agrees = rel <= T_REL_TOL; // false on NaN
    if !value_agrees {
        tally.disagreements.push(Disagreement {
            pose: pose(),
            closed_form: closed,
            lp: t,
            limit,
            kind: DisagreementKind::Value,
        });
        return;
    }
    let lp_holds = match verdict_of(arm, t, limit) {
        HoldVerdict::Holdable => true,
        HoldVerdict::NotHoldable => false,
        _ => {
            tally.marginal.push(MarginalPose {
                pose: pose(),
                closed_form: closed,
                lp: t,
                closed_form_holds: closed_holds,
            });
            return;
        }
    };
    if lp_holds != closed_holds {
        tally.disagreements.push(Disagreement {
            pose: pose(),
            closed_form: closed,
            lp: t,
            limit,
            kind: DisagreementKind::Verdict,
        });
    }
}

/// Cross-checks every sample of the stepping-motor move `from → to`
/// ([`Arm::move_samples`]) and adds the results to `tally`.
pub fn cross_check_move(arm: &Arm, from: &[u8], to: &[u8], limit: f64, max_step_deg: f64, tally: &mut CrossCheck) {
    for q in arm.move_samples(from, to, max_step_deg) {
        cross_check_pose(arm, &q, limit, tally);
    }
}

/// The LP cross-check ([`cross_check_pose`]) of every configuration of the arm under `limit`
/// (a reduced arm: [`config_count`] refuses large ones).
pub fn cross_check_configs(arm: &Arm, limit: f64) -> Result<CrossCheck, GraphError> {
    let configs = config_count(arm)?;
    let parts: Vec<CrossCheck> = (0..configs.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut tally = CrossCheck::default();
            let lo = c * CHUNK;
            for i in lo..(lo + CHUNK).min(configs) {
                cross_check_pose(arm, &arm.angles(&config_of(arm, i)), limit, &mut tally);
            }
            tally
        })
        .collect();
    let mut tally = CrossCheck::default();
    for p in parts {
        tally.merge(p);
    }
    Ok(tally)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handstand::arm::{ArmParams, ReferencePose};
    use approx::assert_relative_eq;

    // LP.P3 (hand-derived): one horizontal link needs tau = mgl/2, the LP's t must say so.
    #[test]
    fn single_horizontal_link() {
        let arm = Arm::new(&ArmParams::with_links(1));
        match min_max_torque(&arm, &[0.0]) {
            LpOutcome::Solved { t, torques } => {
                assert_relative_eq!(t, 0.5, max_relative = 1e-7);
                assert_relative_eq!(torques[0], 0.5, max_relative = 1e-7);
            }
            other => panic!("expected Solved, got {other:?}"),
        }
    }

    // LP.P3: the k = 3 reference ties the limit (Marginal), the horizontal arm (50) is not
    // holdable, hanging (0) is; NaN poses and limits are Unresolved, never a verdict.
    #[test]
    fn k3_reference_is_marginal_and_horizontal_is_not_holdable() {
        let arm = Arm::new(&ArmParams::default());
        let r = ReferencePose::FirstKHorizontal { k: 3 };
        let lim = arm.torque_limit(&r);
        let q = arm.reference_angles(&r).unwrap_or_default();
        assert!(matches!(holdable(&arm, &q, lim), HoldVerdict::Marginal { .. }));
        assert_eq!(holdable(&arm, &[0.0; 10], lim), HoldVerdict::NotHoldable);
        assert_eq!(holdable(&arm, &arm.angles(&arm.hanging()), lim), HoldVerdict::Holdable);
        assert!(matches!(
            min_max_torque(&arm, &[f64::NAN; 10]),
            LpOutcome::Unresolved(_)
        ));
        assert!(matches!(
            holdable(&arm, &[0.0; 10], f64::NAN),
            HoldVerdict::Unresolved(_)
        ));
    }
}
