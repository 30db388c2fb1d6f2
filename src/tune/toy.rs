//! `qdsega tune toy`: a family of a cheap function of the config and the seed, for the
//! tune machinery's own tests and measurements (spec/tune.md). It is no part of the paper.
//!
//! One run scores its config as a sum of squared distances from an optimum (x = 1, y = −2,
//! `steps` = 7, `rate` = 10⁻², the `Ridge` shape of width 1, `terms` 0), negated, plus
//! Gaussian noise of standard deviation `noise` drawn from the seed's stream (so every
//! trial sees the same noise on one seed); the objective `near` counts the runs whose score
//! is at least `−near` (its second claim, `right`, those with x > 0), and the measure is the
//! score.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{Family, Objective, RunVerdict};
use qdsega::config::{in_closed, non_negative, positive, require, RangeError, Validate};
use qdsega_runset::{ReproError, Run, RunCost, Shared};

/// A point of the plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToyPoint {
    /// Abscissa.
    pub x: f64,
    /// Ordinate.
    pub y: f64,
}

impl Default for ToyPoint {
    fn default() -> Self {
        Self { x: 0.0, y: 0.0 }
    }
}

/// Three more terms, each best at 0 (spaces of more parameters).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToyTerms {
    /// First.
    pub a: f64,
    /// Second.
    pub b: f64,
    /// Third.
    pub c: f64,
}

/// A shape term of the score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ToyShape {
    /// No term.
    Bowl,
    /// A bonus of `1 − (width − 1)²`.
    Ridge {
        /// Its width.
        width: f64,
    },
}

/// The toy's config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToyConfig {
    /// The point scored.
    pub point: ToyPoint,
    /// An integer term.
    pub steps: u32,
    /// A term in the logarithm, > 0.
    pub rate: f64,
    /// The shape term.
    pub shape: ToyShape,
    /// More terms.
    pub terms: ToyTerms,
    /// The noise's standard deviation, ≥ 0.
    pub noise: f64,
    /// The score a run must reach (negated), ≥ 0.
    pub near: f64,
    /// How long one run waits, milliseconds (≤ 10 000): tests that interrupt a tune need
    /// runs that take time. The score does not depend on it.
    pub pause_ms: u64,
}

impl Default for ToyConfig {
    fn default() -> Self {
        Self {
            point: ToyPoint::default(),
            steps: 1,
            rate: 1.0,
            shape: ToyShape::Bowl,
            terms: ToyTerms::default(),
            noise: 0.5,
            near: 1.0,
            pause_ms: 0,
        }
    }
}

impl Validate for ToyConfig {
    fn validate(&self) -> Result<(), RangeError> {
        let finite = |f: &str, v: f64| require(v.is_finite() && v.abs() <= 1e6, f, v, "finite, |v| <= 1e6");
        finite("point.x", self.point.x)?;
        finite("point.y", self.point.y)?;
        finite("terms.a", self.terms.a)?;
        finite("terms.b", self.terms.b)?;
        finite("terms.c", self.terms.c)?;
        require(self.steps <= 1000, "steps", self.steps, "<= 1000")?;
        positive("rate", self.rate)?;
        in_closed("noise", self.noise, 0.0, 1e3)?;
        non_negative("near", self.near)?;
        if let ToyShape::Ridge { width } = self.shape {
            in_closed("shape.width", width, 0.0, 10.0)?;
        }
        require(self.pause_ms <= 10_000, "pause_ms", self.pause_ms, "<= 10000")
    }
}

/// One toy run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToyRun {
    /// The config.
    pub config: Shared<ToyConfig>,
    /// The seed.
    pub seed: u64,
}

/// What a toy run returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToyRecord {
    /// The score.
    pub score: f64,
}

impl ToyConfig {
    /// The score without noise (module docs).
    pub fn clean_score(&self) -> f64 {
        let sq = |v: f64| v * v;
        let shape = match self.shape {
            ToyShape::Bowl => 0.0,
            ToyShape::Ridge { width } => 1.0 - sq(width - 1.0),
        };
        -(sq(self.point.x - 1.0)
            + sq(self.point.y + 2.0)
            + sq((f64::from(self.steps) - 7.0) / 5.0)
            + sq(qdsega::math::log10(self.rate) + 2.0)
            + sq(self.terms.a)
            + sq(self.terms.b)
            + sq(self.terms.c))
            + shape
    }
}

impl Run for ToyRun {
    type Record = ToyRecord;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<ToyRecord, ReproError> {
        use rand::Rng as _;
        if self.config.pause_ms > 0 {
            std::thread::sleep(std::time::Duration::from_millis(self.config.pause_ms));
        }
        // A standard normal draw (Box–Muller) from the seed's own stream.
        let mut rng = qdsega::rng::stream(self.seed, 0);
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random::<f64>();
        let z = (-2.0 * qdsega::math::ln(u1)).sqrt() * qdsega::math::cos(2.0 * std::f64::consts::PI * u2);
        Ok(ToyRecord {
            score: self.config.clean_score() + self.config.noise * z,
        })
    }

    fn cost(&self) -> RunCost {
        RunCost {
            seconds: self.config.pause_ms as f64 / 1000.0 + 1e-6,
            bytes: 1e4,
        }
    }

    fn label(&self) -> String {
        format!("seed {}", self.seed)
    }
}

fn judge_near(run: &ToyRun, record: &ToyRecord) -> RunVerdict {
    RunVerdict {
        passes: vec![record.score >= -run.config.near, run.config.point.x > 0.0],
        measure: record.score,
    }
}

/// The toy family (module docs).
pub struct Toy;

impl Family for Toy {
    const NAME: &'static str = "toy";
    const ABOUT: &'static str =
        "A cheap function of the config and the seed, for the tune machinery's tests (no part of the paper).";
    const BASE: &'static str = "()";
    const DEV_SEEDS: std::ops::Range<u64> = 100..1000;
    type Config = ToyConfig;
    type Run = ToyRun;
    const OBJECTIVES: &'static [Objective<ToyRun>] = &[Objective {
        name: "near",
        claims: &["near", "right"],
        judge: judge_near,
    }];

    fn run(config: &Shared<ToyConfig>, seed: u64) -> ToyRun {
        ToyRun {
            config: config.clone(),
            seed,
        }
    }
}
