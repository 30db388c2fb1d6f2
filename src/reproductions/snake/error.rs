//! Why the snake reproduction refused a config, or could not write or re-judge its files.

use std::path::PathBuf;

use qdsega_runset::ReproError;

/// What the snake reproduction found wrong.
#[derive(Debug, thiserror::Error)]
pub enum SnakeError {
    /// The config's rule is not one the reproduction learns and judges under.
    #[error("config field `lower.realisation`: {rule} is not run by `qdsega reproduce snake`, which learns and judges under Rest (rule (a)); name other rules under `round2.rules`, or run them with examples/snake_round2.rs")]
    RuleNotRun {
        /// The rule's label.
        rule: String,
    },
    /// `round2.rules` lacks the config's own rule.
    #[error("config field `round2.rules` must hold the config's own rule (`lower.realisation`): S4-r2's denominator")]
    RulesLackOwnRule,
    /// A seed of the rates has no run in the run set.
    #[error("seed {0} has no run")]
    SeedWithoutRun(u64),
    /// No gait of the baseline grid has a finite speed.
    #[error("baseline: no gait of the grid has a finite speed")]
    NoFiniteBaseline,
    /// The figure run's record holds no trace.
    #[error("the figure run's record holds no trace of its re-simulation")]
    NoTrace,
    /// A held-out seed's record lacks its execution under a rule of the diagnosis.
    #[error("the record of held-out seed {seed} holds no execution under rule {rule}")]
    NoRuleExecution {
        /// The seed.
        seed: u64,
        /// The rule's name.
        rule: String,
    },
    /// `runs.csv` does not hold exactly one figure run of the config's seed.
    #[error("runs.csv does not hold exactly one figure run of seed {seed}")]
    FigureRow {
        /// The config's figure seed.
        seed: u64,
    },
    /// The rated rows of `runs.csv` are not the config's seeds.
    #[error("runs.csv: the rated runs are not the config's {count} seeds from {first}")]
    RatedSeeds {
        /// Seeds of the config.
        count: usize,
        /// The first.
        first: u64,
    },
    /// The `round2` rows of `runs.csv` are not the config's held-out seeds.
    #[error("runs.csv: the round-2 runs are not the config's {count} held-out seeds from {first}")]
    HeldOutSeeds {
        /// Held-out seeds of the config.
        count: usize,
        /// The first.
        first: u64,
    },
    /// `diagnosis.csv` has no held-out row under a rule of `round2.rules`.
    #[error("diagnosis.csv: no round-2 row under rule {rule}")]
    NoRuleRow {
        /// The rule's name.
        rule: String,
    },
    /// A file the claims are judged from has no row.
    #[error("{}: no row", .0.display())]
    NoRow(PathBuf),
}

impl From<SnakeError> for ReproError {
    fn from(e: SnakeError) -> Self {
        ReproError::domain(e)
    }
}
