//! [`GaitRun`]: one lateral undulation of the baseline grid under the lower agents, and
//! [`baseline`], the whole grid at once.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{cost, SnakeRunError};
use qdsega_robots::snake::dynamics::{SnakeModel, SnakeParams};
use qdsega_robots::snake::gait::{
    grid_search, simulate_gait, GaitGrid, GaitParams, GaitResult, GridResult, Undulation,
};
use qdsega_robots::snake::lower::LowerAgentParams;
use qdsega_runset::{ReproError, Run, RunCost, Shared};

/// What every gait of the baseline grid shares: the robot, the lower agents, and the gait's
/// settings but its undulation (duration, transient, joint range, goal direction).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitSetup {
    /// The robot.
    pub robot: SnakeParams,
    /// The lower agents.
    pub lower: LowerAgentParams,
    /// The gait's settings (its undulation is each run's own).
    pub gait: GaitParams,
}

impl GaitSetup {
    fn model(&self) -> Result<SnakeModel, SnakeRunError> {
        SnakeModel::new(&self.robot).map_err(SnakeRunError::Robot)
    }
}

/// One lateral undulation under the lower agents (a gait of the baseline grid).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitRun {
    /// The grid's shared part.
    pub setup: Shared<GaitSetup>,
    /// The undulation.
    pub undulation: Undulation,
}

impl Run for GaitRun {
    type Record = GaitResult;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<GaitResult, ReproError> {
        let s = &self.setup;
        let gait = GaitParams {
            undulation: self.undulation,
            ..s.gait.clone()
        };
        Ok(simulate_gait(&s.model()?, &s.lower, &gait).map_err(SnakeRunError::Baseline)?)
    }

    fn cost(&self) -> RunCost {
        let s = &self.setup;
        let samples = s.gait.duration / s.lower.dt.max(f64::MIN_POSITIVE);
        RunCost {
            seconds: samples * cost::rk4_seconds(&s.robot),
            bytes: 1e6,
        }
    }

    fn label(&self) -> String {
        let u = &self.undulation;
        format!(
            "α {:.1}°, δ {:.1}°, ω {} rad/s",
            u.amplitude.to_degrees(),
            u.phase_offset.to_degrees(),
            u.frequency
        )
    }
}

/// Every gait of `grid` on `setup` at once (the run set runs one gait per run, with the
/// same results); the best is the largest finite speed, first in grid order on ties.
///
/// # Errors
/// [`SnakeRunError`] for a robot or gait out of range.
pub fn baseline(setup: &GaitSetup, grid: &GaitGrid) -> Result<GridResult, ReproError> {
    Ok(grid_search(&setup.model()?, &setup.lower, &setup.gait, grid).map_err(SnakeRunError::Baseline)?)
}
