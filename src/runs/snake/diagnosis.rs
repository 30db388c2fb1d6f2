//! What limits the snake's gait, whatever a learner does: [`WaveCycleRun`] (every wave cycle
//! of the action set, rest-to-rest and the best continuously), [`PoolBeamRun`] (the beam
//! search over every wave shape, continuously) and [`RuleDiagnosisRun`] (the same wave
//! search and the best undulation of the baseline grid under one realisation rule).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::gait::GaitSetup;
use super::{body, cost, SnakeRunError};
use qdsega::math;
use qdsega_robots::snake::body::{Locomotion, MoveExecution};
use qdsega_robots::snake::ceiling;
use qdsega_robots::snake::diagnosis::{self, BeamResult, DiagnosisParams, WaveResult};
use qdsega_robots::snake::gait::{GaitGrid, Undulation};
use qdsega_robots::snake::lower::{LowerAgentParams, Realisation};
use qdsega_robots::snake::rule::RuleBody;
use qdsega_robots::snake::setup::SnakeSetup;
use qdsega_runset::{ReproError, Run, RunCost, Shared};

/// Every wave cycle of the action set, rest-to-rest and (the best) continuously.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaveCycleRun {
    /// The config's shared part.
    pub setup: Shared<SnakeSetup>,
    /// The wave family and how many of its best are executed continuously.
    pub diagnosis: DiagnosisParams,
}

impl Run for WaveCycleRun {
    type Record = Vec<WaveResult>;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<Vec<WaveResult>, ReproError> {
        let s = &self.setup;
        let mut rest = body(s, MoveExecution::RestToRest)?;
        let cont = body(s, MoveExecution::Continuous)?;
        let task = Locomotion::new(&s.goal);
        Ok(diagnosis::wave_search(
            &mut rest,
            &cont,
            &task,
            &self.diagnosis,
            s.horizon(),
        ))
    }

    fn cost(&self) -> RunCost {
        let (s, d) = (&self.setup, &self.diagnosis);
        cost::of_moves(
            s,
            cost::wave_cycles(s, d) * d.max_period as f64,
            d.continuous_top as f64 * s.horizon() as f64,
        )
    }

    fn label(&self) -> String {
        "every wave cycle of the action set".into()
    }
}

/// The beam search over every wave shape, executed continuously.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoolBeamRun {
    /// The config's shared part.
    pub setup: Shared<SnakeSetup>,
    /// The wave family (its shapes are the pool) and the beam's width.
    pub diagnosis: DiagnosisParams,
}

impl Run for PoolBeamRun {
    type Record = BeamResult;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<BeamResult, ReproError> {
        let (s, d) = (&self.setup, &self.diagnosis);
        let mut cont = body(s, MoveExecution::Continuous)?;
        let task = Locomotion::new(&s.goal);
        let cycles = diagnosis::wave_cycles(&cont.levels, cont.model.n_joints(), d);
        let pool = diagnosis::shape_pool(&cycles);
        Ok(diagnosis::beam_search(
            &mut cont,
            &task,
            &pool,
            d.pool_beam_continuous,
            s.horizon(),
        ))
    }

    fn cost(&self) -> RunCost {
        let (s, d) = (&self.setup, &self.diagnosis);
        // At most every shape of every cycle, at most every action.
        let actions = math::pow(s.levels.levels as f64, s.robot.n_links.saturating_sub(1) as f64);
        let pool = (cost::wave_cycles(s, d) * d.max_period as f64).min(actions);
        let width = d.pool_beam_continuous as f64;
        cost::of_moves(s, 0.0, width * pool * s.horizon() as f64)
    }

    fn label(&self) -> String {
        "every wave shape, continuously".into()
    }
}

/// The diagnosis under one realisation rule (spec/snake.md §3): every wave cycle of the
/// action set on the rule's memoised reset model, the best of them executed continuously
/// under the rule (`diagnosis::wave_search_over`), and every gait of the baseline grid
/// sampled every step time as moves under the rule (`ceiling::sampled_grid`): the best
/// undulation under the rule, S4-r2's denominator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleDiagnosisRun {
    /// The config's shared part (its lower agents' rule is replaced by `rule`).
    pub setup: Shared<SnakeSetup>,
    /// The wave family and how many of its best are executed continuously.
    pub diagnosis: DiagnosisParams,
    /// The baseline grid's shared part.
    pub gait: Shared<GaitSetup>,
    /// The grid of undulations.
    pub grid: GaitGrid,
    /// The rule.
    pub rule: Realisation,
}

/// What [`RuleDiagnosisRun`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleDiagnosis {
    /// The rule.
    pub rule: Realisation,
    /// Every wave cycle, on the reset model and (the best) continuously, under the rule.
    pub waves: Vec<WaveResult>,
    /// The fastest undulation realised under the rule and its speed, m/s (`None`: none).
    pub undulation: Option<(Undulation, f64)>,
    /// Gaits of the grid whose every sampled move is realised under the rule.
    pub undulations_realised: usize,
}

impl RuleDiagnosisRun {
    /// The lower agents under the rule.
    pub fn lower(&self) -> LowerAgentParams {
        LowerAgentParams {
            realisation: self.rule,
            ..self.setup.lower.clone()
        }
    }
}

impl Run for RuleDiagnosisRun {
    type Record = RuleDiagnosis;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<RuleDiagnosis, ReproError> {
        let (s, d) = (&self.setup, &self.diagnosis);
        let model = body(s, MoveExecution::RestToRest)?.model;
        let lower = self.lower();
        let mut reset = RuleBody::new(
            model.clone(),
            lower.clone(),
            s.levels.clone(),
            MoveExecution::RestToRest,
        );
        let cont = reset.with_execution(MoveExecution::Continuous);
        let task = Locomotion::new(&s.goal);
        let cycles = diagnosis::wave_cycles(&s.levels, model.n_joints(), d);
        let waves = diagnosis::wave_search_over(&mut reset, &cont, &task, cycles, d.continuous_top, s.horizon());
        let gaits =
            ceiling::sampled_grid(&model, &lower, &self.gait.gait, &self.grid).map_err(SnakeRunError::Undulation)?;
        let undulation = ceiling::best_sampled(&lower, &gaits).map(|(i, v)| (gaits[i].undulation, v));
        let undulations_realised = gaits.iter().filter(|g| g.feasible(&lower)).count();
        Ok(RuleDiagnosis {
            rule: self.rule,
            waves,
            undulation,
            undulations_realised,
        })
    }

    fn cost(&self) -> RunCost {
        let (s, d) = (&self.setup, &self.diagnosis);
        let moves_per_gait = self.gait.gait.duration / s.lower.step_time.max(f64::MIN_POSITIVE);
        cost::of_moves(
            s,
            cost::wave_cycles(s, d) * d.max_period as f64,
            d.continuous_top as f64 * s.horizon() as f64 + self.grid.len() as f64 * moves_per_gait,
        )
    }

    fn label(&self) -> String {
        format!("the diagnosis under rule {}", self.rule.label())
    }
}
