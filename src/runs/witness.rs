//! The arm's possibilities under a torque limit, whatever a learner does: [`WitnessRun`]
//! (the planner's feasibility witness, §6.1) and [`CriticalLimitRun`] (bounds on the weakest
//! actuators that still allow the handstand).

use std::path::Path;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use qdsega_robots::crosscheck::lp::{cross_check_move, CrossCheck};
use qdsega_robots::handstand::arm::{Arm, ArmParams, MoveCheck};
use qdsega_robots::handstand::critical::{critical_upper_bound, lower_bound, Bisect, BisectRecord};
use qdsega_robots::handstand::planner::{find_witness, Witness, WitnessParams};
use qdsega_robots::handstand::work;
use qdsega_runset::{ReproError, Run, RunCost};

/// The planner's witness on `arm` at `limit`, searched above the proven lower bound
/// (bisected to `lower_bound_tolerance`), every move re-checked when `recheck` (by
/// `check_move` and by the LP on every sample).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WitnessRun {
    /// The arm.
    pub arm: ArmParams,
    /// The torque limit, m g l.
    pub limit: f64,
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// The planner's calls.
    pub params: WitnessParams,
    /// Absolute width of the lower bound's bisection, m g l.
    pub lower_bound_tolerance: f64,
    /// Re-check every move of the witness.
    pub recheck: bool,
}

/// What a witness search found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WitnessRecord {
    /// The witness, if one was found.
    pub witness: Option<Witness>,
    /// Planner expansions spent.
    pub expansions: usize,
    /// The re-check, when asked for.
    pub recheck: Option<Recheck>,
}

/// Every move of a witness re-checked.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Recheck {
    /// Every move is realised by `check_move`.
    pub realised: bool,
    /// The LP over every sample of every move.
    pub lp: CrossCheck,
}

impl WitnessRecord {
    /// Moves of the witness, if one was found.
    pub fn moves(&self) -> Option<usize> {
        self.witness.as_ref().map(|w| w.moves.len() - 1)
    }
}

impl Run for WitnessRun {
    type Record = WitnessRecord;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<WitnessRecord, ReproError> {
        let arm = Arm::new(&self.arm);
        let (limit, h) = (self.limit, self.max_step_deg);
        let floor = lower_bound(&arm, limit, self.lower_bound_tolerance);
        let (witness, expansions) = find_witness(&arm, limit, h, &self.params, floor);
        let recheck = self.recheck.then(|| {
            let moves: Vec<&[Vec<u8>]> = witness.as_ref().map_or(Vec::new(), |w| w.moves.windows(2).collect());
            let realised = witness.is_some()
                && moves
                    .iter()
                    .all(|m| work::check_move(&arm, &m[0], &m[1], limit, h) == MoveCheck::Realised);
            let parts: Vec<CrossCheck> = moves
                .par_iter()
                .map(|m| {
                    let mut t = CrossCheck::default();
                    cross_check_move(&arm, &m[0], &m[1], limit, h, &mut t);
                    t
                })
                .collect();
            let mut lp = CrossCheck::default();
            for p in parts {
                lp.merge(p);
            }
            Recheck { realised, lp }
        });
        Ok(WitnessRecord {
            witness,
            expansions,
            recheck,
        })
    }

    fn cost(&self) -> RunCost {
        RunCost {
            seconds: 2.0,
            bytes: 1e8,
        }
    }

    fn label(&self) -> String {
        format!("witness of the {}-link arm at {} m g l", self.arm.n_links, self.limit)
    }
}

/// Bounds on the critical limit of `arm` below `limit`: the proven lower bound, then the
/// planner's bisection from `limit` down to it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalLimitRun {
    /// The arm.
    pub arm: ArmParams,
    /// The limit the bisection starts from, m g l.
    pub limit: f64,
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// Absolute width of the lower bound's bisection, m g l.
    pub lower_bound_tolerance: f64,
    /// The bisection from above.
    pub bisect: Bisect,
}

/// The bounds found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalLimitRecord {
    /// Proven: no grid configuration with the first link horizontal is held below this.
    pub lower_bound: f64,
    /// The bisection's calls and the upper bound found.
    pub upper: BisectRecord,
}

impl Run for CriticalLimitRun {
    type Record = CriticalLimitRecord;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<CriticalLimitRecord, ReproError> {
        let arm = Arm::new(&self.arm);
        let lower = lower_bound(&arm, self.limit, self.lower_bound_tolerance);
        let upper = critical_upper_bound(&arm, self.limit, lower, self.max_step_deg, &self.bisect);
        Ok(CriticalLimitRecord {
            lower_bound: lower,
            upper,
        })
    }

    fn cost(&self) -> RunCost {
        RunCost {
            seconds: 2.0,
            bytes: 1e8,
        }
    }

    fn label(&self) -> String {
        format!("bounds on the critical limit below {} m g l", self.limit)
    }
}
