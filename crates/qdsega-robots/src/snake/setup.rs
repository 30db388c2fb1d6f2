//! [`SnakeSetup`]: everything a QDSEGA run of the snake is set up from — the robot, its
//! lower agents and joint levels, where a learning move starts, the goal and the upper
//! agent — and its default, the shipped snake (`reproductions/snake/config.ron`).
//!
//! One type for every run of the snake: the snake reproduction's config holds it (its
//! fields at the config's top level), its runs share it, and the body-image measurement
//! carries the shipped one to N links ([`super::links`]).

use serde::{Deserialize, Serialize};

use super::body::{GoalParams, JointLevels, Locomotion, MoveExecution, SnakeBody};
use super::dynamics::{SnakeModel, SnakeParams};
use super::lower::LowerAgentParams;
use qdsega::config::{RangeError, Validate};
use qdsega::engine::{Exploration, GaParams, InitialPopulation, LearningParams, Mutation, QdsegaParams};

/// Everything a QDSEGA snake run is set up from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SnakeSetup {
    /// The robot.
    pub robot: SnakeParams,
    /// The lower agents.
    pub lower: LowerAgentParams,
    /// The upper agent's joint levels.
    pub levels: JointLevels,
    /// Where a learning move starts.
    pub execution: MoveExecution,
    /// The far goal.
    pub goal: GoalParams,
    /// The upper agent.
    pub qdsega: QdsegaParams,
}

impl Default for SnakeSetup {
    /// The shipped snake: the default robot, lower agents, levels and goal, learning moves
    /// from rest (memoised), and the upper agent [`shipped_qdsega`].
    fn default() -> Self {
        Self {
            robot: SnakeParams::default(),
            lower: LowerAgentParams::default(),
            levels: JointLevels::default(),
            execution: MoveExecution::RestToRest,
            goal: GoalParams::default(),
            qdsega: shipped_qdsega(),
        }
    }
}

/// The shipped snake's upper agent, the snake study's best arm (`combo-gem`,
/// spec/snake-study.md): a small subset (population 20 of 2 401 actions), 10 generations of
/// 200 episodes of 20 steps (40 000 learning steps), ε = 0.4 and uniform mutation.
pub fn shipped_qdsega() -> QdsegaParams {
    QdsegaParams {
        learning: LearningParams {
            episodes: 200,
            max_steps: 20,
            exploration: Exploration::EpsilonGreedy { epsilon: 0.4 },
            ..LearningParams::default()
        },
        ga: GaParams {
            population: 20,
            generations: 10,
            initial: InitialPopulation::AroundInitial { gene_rate: 0.3 },
            mutation_rate: 0.1,
            mutation: Mutation::Uniform,
            ..GaParams::default()
        },
    }
}

impl SnakeSetup {
    /// The body the upper agent drives (a fresh memo), executing as `execution` says.
    ///
    /// # Errors
    /// A [`RangeError`] when the robot is out of range.
    pub fn body(&self) -> Result<SnakeBody, RangeError> {
        self.body_executing(self.execution)
    }

    /// The same body executing its moves as `execution` says instead.
    ///
    /// # Errors
    /// As [`Self::body`].
    pub fn body_executing(&self, execution: MoveExecution) -> Result<SnakeBody, RangeError> {
        let model = SnakeModel::new(&self.robot)?;
        Ok(SnakeBody::new(model, self.lower.clone(), self.levels.clone()).with_execution(execution))
    }

    /// The task.
    pub fn task(&self) -> Locomotion {
        Locomotion::new(&self.goal)
    }

    /// Moves per behaviour: the episode's steps, and the horizon of every gait the
    /// diagnosis compares the behaviour with.
    pub fn horizon(&self) -> usize {
        self.qdsega.learning.max_steps
    }

    /// Learning steps (moves) the upper agent takes at most, its greedy rollouts included:
    /// generations × (episodes × steps + steps), saturating (a config may give any `usize`).
    pub fn qdsega_steps(&self) -> u64 {
        let lp = &self.qdsega.learning;
        let steps = lp.max_steps as u64;
        let per = (lp.episodes as u64).saturating_mul(steps).saturating_add(steps);
        per.saturating_mul(self.qdsega.ga.generations as u64)
    }

    /// The same budget in simulated seconds (every move lasts one step time).
    pub fn qdsega_seconds(&self) -> f64 {
        self.qdsega_steps() as f64 * self.lower.step_time
    }

    /// Length of QDSEGA's episode (and of its judged behaviour) in simulated seconds.
    pub fn episode_seconds(&self) -> f64 {
        self.qdsega.learning.max_steps as f64 * self.lower.step_time
    }
}

impl Validate for SnakeSetup {
    fn validate(&self) -> Result<(), RangeError> {
        self.robot.validate().map_err(|e| e.within("robot"))?;
        self.lower.validate().map_err(|e| e.within("lower"))?;
        self.levels.validate().map_err(|e| e.within("levels"))?;
        self.goal.validate().map_err(|e| e.within("goal"))?;
        self.qdsega.validate().map_err(|e| e.within("qdsega"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_learning_budget_saturates_instead_of_overflowing() {
        // A config may give any `usize` (the run-set's cost bound then refuses it).
        let mut s = SnakeSetup::default();
        assert_eq!(s.qdsega_steps(), 10 * (200 * 20 + 20));
        s.qdsega.learning.episodes = usize::MAX;
        assert_eq!(s.qdsega_steps(), u64::MAX);
    }
}
