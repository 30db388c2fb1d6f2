//! [`ShapedWitnessRun`]: a body-image arm's handstand under its limit and what the shared
//! reward pays along it (spec/bodyimage.md): whether the straight swing-up is blocked, the
//! planner's witness ([`WitnessRun`]), and the discounted returns of following the witness's
//! unit steps and its moves to the goal against the best return of a penalty part way
//! ([`qdsega_robots::bodyimage::diagnosis`]). The body-image writers format these; they
//! compute none of them.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::witness::{WitnessRecord, WitnessRun};
use qdsega_robots::bodyimage::diagnosis::{returns, Returns};
use qdsega_robots::bodyimage::limit::straight_swing_up_blocked;
use qdsega_robots::handstand::arm::Arm;
use qdsega_robots::handstand::body::{Handstand, TaskParams};
use qdsega_runset::{ReproError, Run, RunCost};

/// The witness of `witness` with the returns of `task`'s reward along it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapedWitnessRun {
    /// The witness search: its arm, limit and path resolution are this run's.
    pub witness: WitnessRun,
    /// The task whose reward is paid along the witness (its goal ends the path).
    pub task: TaskParams,
    /// Discount γ.
    pub gamma: f64,
    /// The penalty's reward.
    pub penalty: f64,
}

/// What a [`ShapedWitnessRun`] found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapedWitnessRecord {
    /// The witness search's record.
    pub witness: WitnessRecord,
    /// The straight swing-up (hanging → handstand in one move) is not realised.
    pub straight_swing_up_blocked: bool,
    /// The returns along the witness's unit-step path (`None` without a witness).
    pub unit_returns: Option<Returns>,
    /// The returns along the witness's moves (desired states).
    pub move_returns: Option<Returns>,
}

impl Run for ShapedWitnessRun {
    type Record = ShapedWitnessRecord;

    fn run(&self, checkpoint: Option<&Path>) -> Result<ShapedWitnessRecord, ReproError> {
        let w = &self.witness;
        let arm = Arm::new(&w.arm);
        let witness = w.run(checkpoint)?;
        let task = Handstand::new(arm.clone(), self.task.clone(), self.gamma);
        let along = |path: &[Vec<u8>]| returns(&task, path, self.gamma, self.penalty);
        let found = witness.witness.as_ref();
        Ok(ShapedWitnessRecord {
            straight_swing_up_blocked: straight_swing_up_blocked(&arm, w.limit, w.max_step_deg),
            unit_returns: found.map(|f| along(&f.path)),
            move_returns: found.map(|f| along(&f.moves)),
            witness,
        })
    }

    fn cost(&self) -> RunCost {
        self.witness.cost()
    }

    fn label(&self) -> String {
        self.witness.label()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use qdsega_robots::handstand::planner::WitnessParams;

    fn run(limit: f64) -> (ShapedWitnessRun, ShapedWitnessRecord) {
        let spec = ShapedWitnessRun {
            witness: WitnessRun {
                arm: qdsega_robots::bodyimage::limit::arm(2).params().clone(),
                limit,
                max_step_deg: 1.0,
                params: WitnessParams::default(),
                lower_bound_tolerance: 1e-3,
                recheck: false,
            },
            task: TaskParams::default(),
            gamma: 0.9,
            penalty: -1.0,
        };
        let record = spec.run(None).unwrap();
        (spec, record)
    }

    #[test]
    fn the_record_holds_the_witness_the_swing_up_and_the_returns_along_it() {
        // BI.R31: on the 2-link arm at its share-rule limit 1.6 (peak 2), the record is the
        // witness run's own record, the straight swing-up is blocked, and the returns are
        // `diagnosis::returns` along the witness's unit steps and along its moves under the
        // run's task, γ and penalty; at the full peak 2.0 the swing-up is realised.
        let (spec, r) = run(1.6);
        assert_eq!(r.witness, spec.witness.run(None).unwrap());
        assert!(r.straight_swing_up_blocked);
        let w = r.witness.witness.as_ref().expect("a 2-link witness at 1.6");
        let task = Handstand::new(Arm::new(&spec.witness.arm), spec.task.clone(), 0.9);
        assert_eq!(r.unit_returns, Some(returns(&task, &w.path, 0.9, -1.0)));
        assert_eq!(r.move_returns, Some(returns(&task, &w.moves, 0.9, -1.0)));
        assert_ne!(r.unit_returns, r.move_returns);
        assert!(!run(2.0).1.straight_swing_up_blocked);
    }
}
