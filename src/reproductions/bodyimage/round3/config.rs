//! The protocol of the body-image measurement's round 3 (the `round3` section of
//! `reproductions/bodyimage/variants/round3.ron`, spec/bodyimage.md *Round 3*).

use serde::{Deserialize, Serialize};

use super::super::round2::config::SnakeArm;
use qdsega::config::{at_least, in_closed, require, RangeError, Validate};
use qdsega_robots::bodyimage::policy_arm::PolicyArm;
use qdsega_robots::bodyimage::snake::{SnakeLearner, TorqueSettings};
use qdsega_runset::config::SeedRange;

/// The claims' arms and thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Round3Claims {
    /// The body-image learner (a snake arm).
    pub qdsega: String,
    /// The chance reference (a snake arm running `TorqueRandom`).
    pub random: String,
    /// The judged learners without a body image (policy arms), each with its BI6 and BI7.
    pub judged: Vec<String>,
    /// BI7's level: the median speed share that passes.
    pub share: f64,
    /// BI7 is uninformative at N where the chance runs reach `share` this often or more.
    pub chance_share_rate: f64,
    /// BI6's bootstrap resamples.
    pub bootstrap: usize,
    /// The seed of BI6's bootstrap stream.
    pub bootstrap_seed: u64,
}

/// The ×10 budget arm: recorded beside the verdicts, not judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Round3Extra {
    /// Its arms (each with its own budget factor).
    pub arms: Vec<PolicyArm>,
    /// Links N.
    pub links: Vec<usize>,
    /// Seeds.
    pub seeds: SeedRange,
}

/// The round-3 section of the config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyImageRound3Config {
    /// Links N of the snakes.
    pub snake_links: Vec<usize>,
    /// The held-out seeds of the verdicts.
    pub seeds: SeedRange,
    /// Round 2's snake learners run again (QDSEGA, the tabular torque learner, the chance
    /// reference).
    pub snake_arms: Vec<SnakeArm>,
    /// The policy learners (the judged ones and those recorded beside).
    pub policy_arms: Vec<PolicyArm>,
    /// The seeds of the chance reference's share rate (development seeds).
    pub chance_seeds: SeedRange,
    /// The ×10 budget arm (`None`: not run).
    #[serde(default)]
    pub extra: Option<Round3Extra>,
    /// The snake runs' torque settings (round 2's).
    pub torque: TorqueSettings,
    /// Progress over the judged episode that counts as success \[m\].
    pub success_progress: f64,
    /// The round-2 torque learners' budget as a multiple of QDSEGA's (1, the registered
    /// value; smaller only in tests).
    #[serde(default = "one")]
    pub budget_factor: f64,
    /// The claims' arms and thresholds.
    pub claims: Round3Claims,
}

fn one() -> f64 {
    1.0
}

impl BodyImageRound3Config {
    /// Every arm name of the verdict runs, snake arms first.
    pub fn arm_names(&self) -> Vec<&str> {
        self.snake_arms
            .iter()
            .map(|a| a.name.as_str())
            .chain(self.policy_arms.iter().map(|a| a.name.as_str()))
            .collect()
    }
}

fn links_ok(links: &[usize]) -> bool {
    !links.is_empty() && links.iter().all(|n| (2..=12).contains(n)) && links.windows(2).all(|w| w[0] < w[1])
}

impl Validate for BodyImageRound3Config {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            links_ok(&self.snake_links),
            "round3.snake_links",
            &self.snake_links,
            "non-empty, ascending, each in [2, 12]",
        )?;
        self.seeds.validate().map_err(|e| e.within("round3.seeds"))?;
        self.chance_seeds
            .validate()
            .map_err(|e| e.within("round3.chance_seeds"))?;
        // Every arm's name, with the field it stands in, in file order.
        let mut named: Vec<(String, &str)> = Vec::new();
        named.extend(
            self.snake_arms
                .iter()
                .enumerate()
                .map(|(i, a)| (format!("round3.snake_arms[{i}].name"), a.name.as_str())),
        );
        named.extend(
            self.policy_arms
                .iter()
                .enumerate()
                .map(|(i, a)| (format!("round3.policy_arms[{i}].name"), a.name.as_str())),
        );
        if let Some(x) = &self.extra {
            named.extend(
                x.arms
                    .iter()
                    .enumerate()
                    .map(|(i, a)| (format!("round3.extra.arms[{i}].name"), a.name.as_str())),
            );
        }
        for (field, name) in &named {
            require(
                !name.is_empty() && named.iter().filter(|(_, m)| m == name).count() == 1,
                field,
                name,
                "a unique, non-empty name over snake_arms, policy_arms and extra.arms",
            )?;
        }
        for (i, a) in self.policy_arms.iter().enumerate() {
            a.validate()
                .map_err(|e| e.within(&format!("round3.policy_arms[{i}]")))?;
        }
        if let Some(x) = &self.extra {
            require(
                links_ok(&x.links) && x.links.iter().all(|n| self.snake_links.contains(n)),
                "round3.extra.links",
                &x.links,
                "non-empty, ascending, each one of `snake_links` (v*(N) is measured there)",
            )?;
            x.seeds.validate().map_err(|e| e.within("round3.extra.seeds"))?;
            for (i, a) in x.arms.iter().enumerate() {
                a.validate().map_err(|e| e.within(&format!("round3.extra.arms[{i}]")))?;
            }
        }
        require(
            self.success_progress.is_finite() && self.success_progress > 0.0,
            "round3.success_progress",
            self.success_progress,
            "> 0",
        )?;
        require(
            self.budget_factor.is_finite() && self.budget_factor > 0.0 && self.budget_factor <= 1.0,
            "round3.budget_factor",
            self.budget_factor,
            "in (0, 1]",
        )?;
        let c = &self.claims;
        require(
            self.snake_arms
                .iter()
                .any(|a| a.name == c.qdsega && a.learner == SnakeLearner::Qdsega),
            "round3.claims.qdsega",
            &c.qdsega,
            "the name of a snake arm running Qdsega",
        )?;
        require(
            self.snake_arms
                .iter()
                .any(|a| a.name == c.random && a.learner == SnakeLearner::TorqueRandom),
            "round3.claims.random",
            &c.random,
            "the name of a snake arm running TorqueRandom",
        )?;
        for (i, j) in c.judged.iter().enumerate() {
            require(
                self.policy_arms.iter().any(|a| &a.name == j),
                &format!("round3.claims.judged[{i}]"),
                j,
                "the name of one of `policy_arms`",
            )?;
        }
        in_closed("round3.claims.share", c.share, 0.0, 10.0)?;
        in_closed("round3.claims.chance_share_rate", c.chance_share_rate, 0.0, 1.0)?;
        at_least("round3.claims.bootstrap", c.bootstrap, 1)?;
        require(
            c.bootstrap <= 1_000_000,
            "round3.claims.bootstrap",
            c.bootstrap,
            "<= 1000000",
        )
    }
}
