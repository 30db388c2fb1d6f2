//! The reachable reproduction's rows, made from the records alone: everything measured
//! ([`Summary`], written to `summary.ron`; the claims are judged from it), and what the
//! writers draw beside it (the 10-link witness, the holdable tips and the acquired
//! behaviour's tip path). The judge and the writers both read them; neither makes its own.

use serde::{Deserialize, Serialize};

use super::plan::ReachablePlan;
use crate::runs::crosscheck::OneMove;
use crate::runs::reduced::{ReducedSeed, SeedTally};
use qdsega_robots::crosscheck::lp::CrossCheck;
use qdsega_robots::crosscheck::socp::BoundPoint;
use qdsega_robots::handstand::planner::Witness;
use qdsega_runset::{Records, ReproError};

/// Every row of the reachable run set.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachableRows {
    /// Everything measured (`summary.ron`).
    pub summary: Summary,
    /// Links of the witness's arm.
    pub witness_links: usize,
    /// The 10-link witness at the handstand's limit, if found.
    pub witness: Option<Witness>,
    /// Holdable tips of random poses (the figure's points).
    pub samples: Vec<[f64; 2]>,
    /// The acquired behaviour's tip path (the figure's path).
    pub path: Vec<[f64; 2]>,
}

impl ReachableRows {
    /// The rows of `plan`'s records.
    pub fn of(plan: &ReachablePlan, records: &Records) -> Result<Self, ReproError> {
        let witness = records.one(&plan.witness)?;
        let check = records.one(&plan.cross_check)?.record;
        Ok(Self {
            summary: Summary::of(plan, records)?,
            witness_links: witness.run.arm.n_links,
            witness: witness.record.witness,
            samples: check.samples,
            path: check.path,
        })
    }
}

/// One reduced arm's results (a row of `reduced.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReducedRow {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l.
    pub limit: f64,
    /// Configurations.
    pub configs: usize,
    /// Holdable configurations.
    pub holdable: usize,
    /// Reachable from hanging.
    pub reachable: usize,
    /// BFS fewest moves, if reachable.
    pub optimum: Option<usize>,
    /// QDSEGA seeds whose acquired behaviour reached the handstand.
    pub qdsega_successes: usize,
    /// QDSEGA seeds run.
    pub qdsega_runs: usize,
    /// Median over successful seeds of moves / optimum.
    pub median_ratio: Option<f64>,
    /// Seeds whose subset never held a solution (lens diagnosis).
    pub never_in_subset: usize,
    /// Seeds whose subset held one that Q-learning did not learn.
    pub in_subset_not_learned: usize,
    /// Seeds that learned it and lost it to selection.
    pub learned_then_lost: usize,
    /// Seeds that kept it.
    pub kept: usize,
    /// LP cross-check of every configuration: poses.
    pub lp_poses: u64,
    /// Disagreements.
    pub lp_disagreements: usize,
    /// Unresolved LPs.
    pub lp_unresolved: u64,
}

/// The critical limit: the smallest torque limit under which the handstand is realisable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalLimit {
    /// Proven: no grid configuration with the first link horizontal (a pose every path
    /// passes through) is held below this, m g l.
    pub lower_bound: f64,
    /// Found: the planner realises a handstand at this limit, m g l.
    pub upper_bound: Option<f64>,
    /// Moves of the witness at the upper bound.
    pub upper_bound_moves: Option<usize>,
    /// The bisection's calls (limit, found).
    pub bisection: Vec<(f64, bool)>,
}

/// The witness at the handstand's limit (`summary.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WitnessSummary {
    /// The handstand's limit, m g l.
    pub limit: f64,
    /// A witness was found.
    pub found: bool,
    /// Its fewest moves.
    pub moves: Option<usize>,
    /// Its unit-step path's length.
    pub path_steps: Option<usize>,
    /// Largest static torque over every sample, m g l.
    pub peak_torque: Option<f64>,
    /// The limit its path was planned at, and the joints per unit step.
    pub planned_at: Option<(f64, usize)>,
    /// Every move realised by `check_move`.
    pub realised: bool,
    /// LP poses checked.
    pub lp_poses: u64,
    /// LP disagreements.
    pub lp_disagreements: usize,
    /// LP unresolved.
    pub lp_unresolved: u64,
    /// Planner expansions.
    pub expansions: usize,
}

/// Everything measured (`summary.ron`): what the claims are judged from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Reduced arms.
    pub reduced: Vec<ReducedRow>,
    /// Every QDSEGA seed on the reduced arms.
    pub reduced_seeds: Vec<ReducedSeed>,
    /// LP cross-check of the 10-link handstand run.
    pub handstand_cross_check: CrossCheck,
    /// Distinct configurations and moves the handstand run visited, and moves checked.
    pub handstand_visited: (usize, usize, usize),
    /// SOCP bound.
    pub bound: Vec<BoundPoint>,
    /// Poses tested against the bound, and how many were outside.
    pub bound_tested: (usize, usize),
    /// The witness at the handstand's limit.
    pub witness: WitnessSummary,
    /// Bounds on the critical limit.
    pub critical_limit: CriticalLimit,
    /// Random configurations as one-move stepping stones.
    pub one_move: OneMove,
}

impl Summary {
    /// The summary of `plan`'s records.
    pub fn of(plan: &ReachablePlan, records: &Records) -> Result<Self, ReproError> {
        let check = records.one(&plan.cross_check)?.record;
        let witness = records.one(&plan.witness)?;
        let (limit, wit) = (witness.run.limit, witness.record);
        let critical = records.one(&plan.critical)?.record;
        let one = records.one(&plan.one_move)?.record;
        let bfs = records.of(&plan.bfs)?;
        let mut seeds = Vec::new();
        for runs in &plan.reduced {
            seeds.extend(records.of(runs)?.into_iter().map(|r| r.record));
        }
        let rows = bfs
            .iter()
            .map(|a| {
                let a = &a.record;
                let t = SeedTally::of(seeds.iter().filter(|s| s.n_links == a.n_links), a.optimum);
                let lp = a.lp.clone().unwrap_or_default();
                ReducedRow {
                    n_links: a.n_links,
                    limit: a.limit,
                    configs: a.configs,
                    holdable: a.holdable,
                    reachable: a.reachable,
                    optimum: a.optimum,
                    qdsega_successes: t.successes,
                    qdsega_runs: t.runs,
                    median_ratio: t.median_ratio,
                    never_in_subset: t.never_in_subset,
                    in_subset_not_learned: t.in_subset_not_learned,
                    learned_then_lost: t.learned_then_lost,
                    kept: t.kept,
                    lp_poses: lp.poses,
                    lp_disagreements: lp.disagreements.len(),
                    lp_unresolved: lp.unresolved,
                }
            })
            .collect();
        let w = wit.witness.as_ref();
        let recheck = wit.recheck.clone().unwrap_or_default();
        Ok(Summary {
            reduced: rows,
            reduced_seeds: seeds,
            handstand_cross_check: check.tally,
            handstand_visited: check.visited,
            bound: check.bound,
            bound_tested: check.bound_tested,
            witness: WitnessSummary {
                limit,
                found: w.is_some(),
                moves: w.map(|w| w.moves.len() - 1),
                path_steps: w.map(|w| w.path.len() - 1),
                peak_torque: w.map(|w| w.peak_torque),
                planned_at: w.map(|w| (w.planned_at, w.joints)),
                realised: recheck.realised,
                lp_poses: recheck.lp.poses,
                lp_disagreements: recheck.lp.disagreements.len(),
                lp_unresolved: recheck.lp.unresolved,
                expansions: w.map_or(0, |w| w.expansions),
            },
            critical_limit: CriticalLimit {
                lower_bound: critical.lower_bound,
                upper_bound: critical.upper.upper_bound,
                upper_bound_moves: critical.upper.upper_bound_moves,
                bisection: critical.upper.calls,
            },
            one_move: one,
        })
    }
}

impl Summary {
    /// Poses on which the LP and the lower agents disagree, over every check.
    pub fn lp_disagreements(&self) -> usize {
        self.reduced.iter().map(|r| r.lp_disagreements).sum::<usize>()
            + self.handstand_cross_check.disagreements.len()
            + self.witness.lp_disagreements
    }
}
