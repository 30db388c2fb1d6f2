//! The protocol of the body-image measurement's round 2 (the `round2` section of
//! `reproductions/bodyimage/variants/round2.ron`, spec/bodyimage.md *Round 2*): the snake
//! links and arms, the torque learners' settings and budget, the arm learners' variants,
//! and the arms and thresholds of the claims.

use serde::{Deserialize, Serialize};

use qdsega::config::{in_closed, require, RangeError, Validate};
use qdsega_robots::bodyimage::confounds::ArmVariant;
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_robots::bodyimage::snake::{SnakeLearner, TorqueSettings};

/// One snake arm: a learner and, for a torque learner, α and ε when not QDSEGA's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SnakeArm {
    /// The arm's name (the `learner` column of `snake.csv`).
    pub name: String,
    /// The learner.
    pub learner: SnakeLearner,
    /// α (`None`: QDSEGA's).
    #[serde(default)]
    pub alpha: Option<f64>,
    /// ε (`None`: QDSEGA's).
    #[serde(default)]
    pub epsilon: Option<f64>,
}

/// The names of the arms the claims compare.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Round2Claims {
    /// A rate "holds" when its Wilson lower end is ≥ this; "falls below" when its upper end
    /// is < this.
    pub rate: f64,
    /// BI4 and BI5: the torque learner falls below at some N ≤ this.
    pub by_links: usize,
    /// BI4's body-image learner.
    pub qdsega: String,
    /// BI4's torque learner.
    pub torque: String,
    /// BI4-tuned's torque learner.
    pub torque_tuned: String,
    /// BI5's learner (the GA without the body image).
    pub torque_ga: String,
}

/// The round-2 section of the config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyImageRound2Config {
    /// Links N of the snakes.
    pub snake_links: Vec<usize>,
    /// The snake arms.
    pub snake_arms: Vec<SnakeArm>,
    /// The torque learners' settings.
    pub torque: TorqueSettings,
    /// Progress over the judged episode that counts as success \[m\].
    pub success_progress: f64,
    /// The torque learners' budget as a multiple of QDSEGA's (1, the registered value: the
    /// same simulated time; smaller only in tests).
    #[serde(default = "one")]
    pub budget_factor: f64,
    /// The arm learners' variants run beside the shipped learners (every task, arm, seed).
    pub variants: Vec<(LearnerKind, ArmVariant)>,
    /// The claims' arms and thresholds.
    pub claims: Round2Claims,
}

impl Validate for BodyImageRound2Config {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            !self.snake_links.is_empty() && self.snake_links.iter().all(|n| (2..=12).contains(n)),
            "round2.snake_links",
            &self.snake_links,
            "non-empty, each in [2, 12]",
        )?;
        for (i, a) in self.snake_arms.iter().enumerate() {
            require(
                !a.name.is_empty() && self.snake_arms.iter().filter(|b| b.name == a.name).count() == 1,
                &format!("round2.snake_arms[{i}].name"),
                &a.name,
                "a unique, non-empty name",
            )?;
        }
        for (i, &(l, v)) in self.variants.iter().enumerate() {
            require(
                v.applies_to(l) && !v.is_shipped(),
                &format!("round2.variants[{i}]"),
                (l, v),
                "a variant other than Shipped that applies to its learner",
            )?;
        }
        require(
            self.success_progress.is_finite() && self.success_progress > 0.0,
            "round2.success_progress",
            self.success_progress,
            "> 0",
        )?;
        require(
            self.budget_factor.is_finite() && self.budget_factor > 0.0 && self.budget_factor <= 1.0,
            "round2.budget_factor",
            self.budget_factor,
            "in (0, 1]",
        )?;
        in_closed("round2.claims.rate", self.claims.rate, 0.0, 1.0)?;
        let c = &self.claims;
        for (field, name) in [
            ("qdsega", &c.qdsega),
            ("torque", &c.torque),
            ("torque_tuned", &c.torque_tuned),
            ("torque_ga", &c.torque_ga),
        ] {
            require(
                self.snake_arms.iter().any(|a| &a.name == name),
                &format!("round2.claims.{field}"),
                name,
                "the name of one of `snake_arms`",
            )?;
        }
        Ok(())
    }
}

fn one() -> f64 {
    1.0
}
