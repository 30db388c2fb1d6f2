//! The snake reproduction's configuration (`reproductions/snake/config.ron`): the robot, its
//! lower agents and levels, the goal, the upper agent (the snake study's best arm; the
//! paper-literal one ships as a variant), the seeds, the baseline grid, the diagnosis and
//! the claims' thresholds.

use serde::{Deserialize, Serialize};

use qdsega::config::{in_closed, non_negative, RangeError, Validate};

use crate::runs::snake::GaitSetup;
use qdsega::engine::QdsegaParams;
use qdsega_robots::snake::body::{GoalParams, JointLevels, MoveExecution};
use qdsega_robots::snake::diagnosis::DiagnosisParams;
use qdsega_robots::snake::dynamics::SnakeParams;
use qdsega_robots::snake::gait::{GaitGrid, GaitParams};
use qdsega_robots::snake::lower::{LowerAgentParams, Realisation};
use qdsega_robots::snake::setup::{shipped_qdsega, SnakeSetup};
use qdsega_runset::config::SeedRange;
use qdsega_runset::Shared;

/// The embedded default configuration.
pub const DEFAULT_CONFIG: &str = include_str!("../../../reproductions/snake/config.ron");

/// Claim thresholds, fixed before the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SnakeClaims {
    /// S1: the largest joint error at the end of any move of the re-simulated behaviour,
    /// degrees.
    pub s1_max_error_deg: f64,
    /// S2: the least progress toward the goal over the behaviour, m.
    pub s2_min_progress: f64,
    /// S2: winding: every joint's desired angle changes sign at least this often.
    pub s2_min_sign_changes: usize,
    /// Rates: pass when the 95% interval's lower end is at least this.
    pub min_rate: f64,
    /// S4: the acquired gait's speed (continuous re-simulation) as a fraction of the best
    /// lateral undulation's under the same lower agents and joint range, as a median over
    /// the seeds, at least this.
    pub s4_min_fraction: f64,
}

impl Default for SnakeClaims {
    fn default() -> Self {
        Self {
            s1_max_error_deg: 1.0,
            s2_min_progress: 0.1,
            s2_min_sign_changes: 2,
            min_rate: 0.5,
            s4_min_fraction: 0.5,
        }
    }
}

/// The snake study's `round2` held-out set (spec/snake-study.md): its seeds, judged by the
/// claims `S1-rate-r2` … `S4-r2`, and the realisation rules its diagnosis measures
/// (spec/snake.md §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SnakeRound2 {
    /// The held-out seeds (registered: 2000–2019).
    pub seeds: SeedRange,
    /// The rules the diagnosis measures: the best wave cycle, the best undulation under
    /// the rule and the acquired behaviours executed under it. Must hold the config's own
    /// rule (`lower.realisation`, S4's denominator). Default (a), (b), (c) with σ 0.5 and a
    /// 1° tracking bound, as registered.
    pub rules: Vec<Realisation>,
}

impl Default for SnakeRound2 {
    fn default() -> Self {
        Self {
            seeds: SeedRange { first: 2000, count: 20 },
            rules: vec![
                Realisation::Rest,
                Realisation::Converged,
                Realisation::Streamed {
                    tracking_tolerance: 1f64.to_radians(),
                    via_slope: 0.5,
                },
            ],
        }
    }
}

/// The snake reproduction's configuration. Its file holds the setup's fields (`robot`,
/// `lower`, `levels`, `execution`, `goal`, `qdsega`) at its top level, beside the others.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "SnakeConfigFile", into = "SnakeConfigFile")]
pub struct SnakeConfig {
    /// Figure seed.
    pub seed: u64,
    /// The snake every run shares: robot, lower agents, levels, execution, goal, upper agent.
    pub setup: SnakeSetup,
    /// Seeds for the rates.
    pub seeds: SeedRange,
    /// Baseline gait search (lateral undulation under the same lower agents).
    pub baseline: GaitGrid,
    /// Simulated time of each baseline gait, s.
    pub baseline_duration: f64,
    /// Transient excluded from the baseline speed, s.
    pub baseline_transient: f64,
    /// What limits the gait (`diagnosis.rs`).
    pub diagnosis: DiagnosisParams,
    /// Claim thresholds.
    pub claims: SnakeClaims,
    /// The `round2` held-out runs and the diagnosis under each rule (default: as
    /// registered; `None`: neither).
    pub round2: Option<SnakeRound2>,
}

impl Default for SnakeConfig {
    fn default() -> Self {
        Self {
            seed: 1000,
            setup: SnakeSetup::default(),
            seeds: SeedRange { first: 1000, count: 20 },
            baseline: GaitGrid::default(),
            baseline_duration: 20.0,
            baseline_transient: 5.0,
            diagnosis: DiagnosisParams::default(),
            claims: SnakeClaims::default(),
            round2: Some(SnakeRound2::default()),
        }
    }
}

/// The file form of [`SnakeConfig`]: the same fields with the setup's at the top level, in
/// the file's order. (`#[serde(flatten)]` cannot do this: RON writes a flattened struct as
/// a map, `{"robot": …}`, and reads none from the struct syntax `(robot: …)`.) `round2` is
/// always written, `None` too, so that the config read back is the config that ran.
#[derive(Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename = "SnakeConfig")]
struct SnakeConfigFile {
    seed: u64,
    robot: SnakeParams,
    lower: LowerAgentParams,
    levels: JointLevels,
    execution: MoveExecution,
    goal: GoalParams,
    qdsega: QdsegaParams,
    seeds: SeedRange,
    baseline: GaitGrid,
    baseline_duration: f64,
    baseline_transient: f64,
    diagnosis: DiagnosisParams,
    claims: SnakeClaims,
    round2: Option<SnakeRound2>,
}

impl Default for SnakeConfigFile {
    fn default() -> Self {
        SnakeConfig::default().into()
    }
}

impl From<SnakeConfig> for SnakeConfigFile {
    fn from(c: SnakeConfig) -> Self {
        let SnakeSetup {
            robot,
            lower,
            levels,
            execution,
            goal,
            qdsega,
        } = c.setup;
        Self {
            seed: c.seed,
            robot,
            lower,
            levels,
            execution,
            goal,
            qdsega,
            seeds: c.seeds,
            baseline: c.baseline,
            baseline_duration: c.baseline_duration,
            baseline_transient: c.baseline_transient,
            diagnosis: c.diagnosis,
            claims: c.claims,
            round2: c.round2,
        }
    }
}

impl From<SnakeConfigFile> for SnakeConfig {
    fn from(f: SnakeConfigFile) -> Self {
        Self {
            seed: f.seed,
            setup: SnakeSetup {
                robot: f.robot,
                lower: f.lower,
                levels: f.levels,
                execution: f.execution,
                goal: f.goal,
                qdsega: f.qdsega,
            },
            seeds: f.seeds,
            baseline: f.baseline,
            baseline_duration: f.baseline_duration,
            baseline_transient: f.baseline_transient,
            diagnosis: f.diagnosis,
            claims: f.claims,
            round2: f.round2,
        }
    }
}

/// Most gaits the baseline grid may hold (each is a run of its own).
pub const MAX_GAITS: usize = 1_000_000;

/// The paper-literal upper agent (before the study): 20 generations of 100 episodes,
/// ε = 0.2 and step mutations of at most two levels (`variants/paper-literal.ron`).
pub fn paper_literal_qdsega() -> QdsegaParams {
    use qdsega::engine::Mutation;
    let mut q = shipped_qdsega();
    q.learning.episodes = 100;
    q.learning.exploration = qdsega::engine::Exploration::EpsilonGreedy { epsilon: 0.2 };
    q.ga.generations = 20;
    q.ga.mutation = Mutation::Step { max: 2 };
    q
}

impl Validate for SnakeConfig {
    fn validate(&self) -> Result<(), RangeError> {
        self.setup.validate()?;
        self.seeds.validate().map_err(|e| e.within("seeds"))?;
        self.baseline.validate().map_err(|e| e.within("baseline"))?;
        qdsega::config::require(
            self.baseline.len() <= MAX_GAITS,
            "baseline",
            self.baseline.len(),
            &format!("at most {MAX_GAITS} gaits (amplitude × phase_offset × frequency points), one run each"),
        )?;
        qdsega::config::positive("baseline_duration", self.baseline_duration)?;
        qdsega::config::in_closed_open(
            "baseline_transient",
            self.baseline_transient,
            0.0,
            self.baseline_duration,
        )?;
        self.diagnosis.validate().map_err(|e| e.within("diagnosis"))?;
        non_negative("claims.s1_max_error_deg", self.claims.s1_max_error_deg)?;
        non_negative("claims.s2_min_progress", self.claims.s2_min_progress)?;
        non_negative("claims.s4_min_fraction", self.claims.s4_min_fraction)?;
        in_closed("claims.min_rate", self.claims.min_rate, 0.0, 1.0)?;
        if let Some(r) = &self.round2 {
            r.seeds.validate().map_err(|e| e.within("round2.seeds"))?;
            for (i, rule) in r.rules.iter().enumerate() {
                let lower = LowerAgentParams {
                    realisation: *rule,
                    ..self.setup.lower.clone()
                };
                lower.validate().map_err(|e| e.within(&format!("round2.rules[{i}]")))?;
            }
            let (a, b) = (self.seeds.seeds(), r.seeds.seeds());
            qdsega::config::require(
                !b.iter().any(|s| a.contains(s)) && !b.contains(&self.seed),
                "round2.seeds",
                format!("{}..{}", r.seeds.first, r.seeds.first + r.seeds.count as u64),
                "seeds disjoint from `seeds` and `seed` (the held-out seeds of `round2` are fresh)",
            )?;
        }
        Ok(())
    }
}

impl SnakeConfig {
    /// What every run of this config shares.
    pub fn setup(&self) -> Shared<SnakeSetup> {
        Shared::new(self.setup.clone())
    }

    /// What every gait of the baseline grid shares: the robot, the lower agents and
    /// [`baseline_params`].
    pub fn gait_setup(&self) -> GaitSetup {
        GaitSetup {
            robot: self.setup.robot.clone(),
            lower: self.setup.lower.clone(),
            gait: baseline_params(self),
        }
    }

    /// Moves per behaviour (the horizon of every gait of the diagnosis).
    pub fn horizon(&self) -> usize {
        self.setup.horizon()
    }

    /// The judged behaviour's simulated time, s.
    pub fn duration(&self) -> f64 {
        self.horizon() as f64 * self.setup.lower.step_time
    }
}

/// The settings of every baseline gait but the undulation: `cfg`'s duration, transient,
/// joint range (the levels' range) and goal direction.
pub fn baseline_params(cfg: &SnakeConfig) -> GaitParams {
    let levels = &cfg.setup.levels;
    let lo = levels.angle(0);
    let hi = levels.angle((levels.levels - 1) as u8);
    GaitParams {
        duration: cfg.baseline_duration,
        transient: cfg.baseline_transient,
        joint_range: [lo, hi],
        goal_direction: cfg.setup.goal.direction_deg.to_radians(),
        ..Default::default()
    }
}
