//! The handstand config (`reproductions/handstand/config.ron`): the arm, its reference pose
//! and resolution, the task, the upper agent, the seeds, the torque-limit sweep and its
//! witnesses, and the claims' thresholds. The handstand reproduction runs it; reachable
//! checks its figure run, bodyimage borrows its learner, reward and resolution, and every
//! arm of the study is a variant of it, so it lives below them all.

use serde::{Deserialize, Serialize};

use qdsega::config::{at_least, in_closed, positive, require, RangeError, Validate, MIN_STEP_DEG};

use super::arm::ArmSetup;
use qdsega::engine::QdsegaParams;
use qdsega_robots::handstand::arm::{Arm, ArmParams, ReferencePose};
use qdsega_robots::handstand::body::TaskParams;
use qdsega_robots::handstand::planner::{WitnessParams, MAX_PLANNER_LINKS};
use qdsega_runset::config::{ConfigError, SeedRange};
use qdsega_runset::Shared;

/// The built-in handstand config (`reproductions/handstand/config.ron`).
pub const HANDSTAND_CONFIG: &str = include_str!("../../reproductions/handstand/config.ron");

/// The name the built-in config goes by in messages.
pub const HANDSTAND_CONFIG_NAME: &str = "reproductions/handstand/config.ron (built in)";

/// The built-in handstand config, as this build has it.
pub fn shipped_handstand() -> Result<HandstandConfig, ConfigError> {
    qdsega_runset::config::parse(HANDSTAND_CONFIG_NAME, HANDSTAND_CONFIG)
}

/// The torque-limit sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sweep {
    /// Reference poses, weak to strong; each gives one torque limit.
    pub references: Vec<ReferencePose>,
    /// Seeds per reference pose (the first ones of the seed range), ≥ 1.
    pub seeds: usize,
}

impl Default for Sweep {
    fn default() -> Self {
        Self {
            references: [1, 2, 3, 4, 5, 6, 8, 10]
                .into_iter()
                .map(|k| ReferencePose::FirstKHorizontal { k })
                .collect(),
            seeds: 10,
        }
    }
}

/// Claim thresholds, fixed before the run (each with its reason in the config file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClaimThresholds {
    /// H2: the Q-table must grow at least this factor between generation 1 and the first
    /// generation that realises the task.
    pub h2_min_growth: f64,
    /// H3: the task must first be realised no later than this generation.
    pub h3_latest_generation: usize,
    /// H4: the final Q-table at most this fraction of the largest.
    pub h4_max_final_size_ratio: f64,
    /// H4: mean gain after the first success at least this fraction of the largest gain.
    pub h4_min_gain_ratio: f64,
    /// H5: the largest Q-table within [lo, hi] entries.
    pub h5_size_range: (f64, f64),
    /// A claim's rate over seeds passes when its Wilson interval's lower end is at least
    /// this.
    pub min_rate: f64,
}

impl Default for ClaimThresholds {
    fn default() -> Self {
        Self {
            h2_min_growth: 1.2,
            h3_latest_generation: 4,
            h4_max_final_size_ratio: 0.7,
            h4_min_gain_ratio: 0.5,
            h5_size_range: (5_000.0, 15_000.0),
            min_rate: 0.5,
        }
    }
}

/// The whole reproduction's configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HandstandConfig {
    /// Seed of the figure run.
    pub seed: u64,
    /// The arm.
    pub arm: ArmParams,
    /// The pose whose joint-1 torque is every joint's limit (Fig. 5c).
    pub reference: ReferencePose,
    /// Largest angle between checked samples of a move, degrees, in (0, 1].
    pub max_step_deg: f64,
    /// Goal and reward.
    pub task: TaskParams,
    /// The upper agent.
    pub qdsega: QdsegaParams,
    /// Seeds for the rates.
    pub seeds: SeedRange,
    /// Torque-limit sweep.
    pub sweep: Sweep,
    /// The feasibility witness searched at every sweep limit.
    pub witness: WitnessParams,
    /// Claim thresholds.
    pub claims: ClaimThresholds,
    /// F7 judged over the seeds of the rates (spec/study.md, *Round 3*): `None`, the
    /// default, judges none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f7: Option<F7Claims>,
}

/// Round 3's held-out claim F7-r3 on the seeds of the rates (its items are
/// [`crate::runs::f7`]'s, registered before any trial).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct F7Claims {
    /// What the configuration is (e.g. the selected trial), for the claim's text.
    pub configuration: String,
    /// The claim's id (`F7-r3`, `F7-r3-literal`).
    pub id: String,
    /// F7-r3 passes when its 95% Wilson lower end is at least this.
    pub min_rate: f64,
}

/// The first-reading configuration (`reproductions/handstand/variants/first-reading.ron`);
/// the shipped `config.ron` is the study's best one (spec/study.md).
impl Default for HandstandConfig {
    fn default() -> Self {
        Self {
            seed: 1000,
            arm: ArmParams::default(),
            reference: ReferencePose::FirstKHorizontal { k: 3 },
            max_step_deg: 1.0,
            task: TaskParams::default(),
            qdsega: QdsegaParams::default(),
            seeds: SeedRange { first: 1000, count: 40 },
            sweep: Sweep::default(),
            witness: WitnessParams::default(),
            claims: ClaimThresholds::default(),
            f7: None,
        }
    }
}

impl Validate for HandstandConfig {
    fn validate(&self) -> Result<(), RangeError> {
        self.arm.validate().map_err(|e| e.within("arm"))?;
        let most = MAX_PLANNER_LINKS;
        require(
            self.arm.n_links <= most,
            "arm.n_links",
            self.arm.n_links,
            &format!("at most {most} (the witness planner packs a configuration into 64 bits)"),
        )?;
        require(
            self.arm.levels <= 32,
            "arm.levels",
            self.arm.levels,
            "at most 32 (the witness planner packs a level into 5 bits)",
        )?;
        check_reference("reference", &self.reference, &self.arm)?;
        in_closed("max_step_deg", self.max_step_deg, MIN_STEP_DEG, 1.0)?;
        self.task.validate().map_err(|e| e.within("task"))?;
        self.qdsega.validate().map_err(|e| e.within("qdsega"))?;
        self.seeds.validate().map_err(|e| e.within("seeds"))?;
        at_least("sweep.seeds", self.sweep.seeds, 1)?;
        for (i, r) in self.sweep.references.iter().enumerate() {
            check_reference(&format!("sweep.references[{i}]"), r, &self.arm)?;
        }
        self.witness.validate().map_err(|e| e.within("witness"))?;
        let c = &self.claims;
        positive("claims.h2_min_growth", c.h2_min_growth)?;
        at_least("claims.h3_latest_generation", c.h3_latest_generation, 1)?;
        in_closed("claims.h4_max_final_size_ratio", c.h4_max_final_size_ratio, 0.0, 1.0)?;
        in_closed("claims.h4_min_gain_ratio", c.h4_min_gain_ratio, 0.0, 1.0)?;
        let (lo, hi) = c.h5_size_range;
        require(
            lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi,
            "claims.h5_size_range",
            c.h5_size_range,
            "finite, 0 <= lo <= hi",
        )?;
        in_closed("claims.min_rate", c.min_rate, 0.0, 1.0)?;
        if let Some(f) = &self.f7 {
            in_closed("f7.min_rate", f.min_rate, 0.0, 1.0)?;
            require(!f.id.is_empty(), "f7.id", &f.id, "a claim id")?;
        }
        Ok(())
    }
}

fn check_reference(field: &str, r: &ReferencePose, arm: &ArmParams) -> Result<(), RangeError> {
    check_reference_shape(field, r, arm)?;
    let limit = Arm::new(arm).try_torque_limit(r).map_err(|e| e.within(field))?;
    require(
        limit.is_finite() && limit > 1e-9 * arm.link_mass * arm.gravity * arm.link_length,
        field,
        r,
        &format!("a pose whose joint-1 torque is > 0 (this one needs {limit} m g l: every move would be penalised)"),
    )
}

fn check_reference_shape(field: &str, r: &ReferencePose, arm: &ArmParams) -> Result<(), RangeError> {
    match r {
        ReferencePose::FirstKHorizontal { k } => require(
            *k >= 1 && *k <= arm.n_links,
            &format!("{field}.k"),
            k,
            &format!("in 1..={}", arm.n_links),
        ),
        ReferencePose::Angles(a) => require(
            a.len() == arm.n_links && a.iter().all(|x| x.is_finite()),
            field,
            a,
            &format!("{} finite angles (degrees)", arm.n_links),
        ),
        ReferencePose::Limit(t) => require(
            t.is_finite() && *t > 0.0,
            &format!("{field}.Limit"),
            t,
            "a finite limit > 0 (m g l); a zero limit penalises every move",
        ),
    }
}

impl HandstandConfig {
    /// What every QDSEGA run of this config shares.
    pub fn setup(&self) -> Shared<ArmSetup> {
        Shared::new(ArmSetup {
            arm: self.arm.clone(),
            max_step_deg: self.max_step_deg,
            task: self.task.clone(),
            qdsega: self.qdsega.clone(),
        })
    }
}

/// A short label of a reference pose.
pub fn reference_label(r: &ReferencePose) -> String {
    match r {
        ReferencePose::FirstKHorizontal { k } => format!("first {k} horizontal"),
        ReferencePose::Angles(a) => format!("angles {a:?}"),
        ReferencePose::Limit(t) => format!("limit {t}"),
    }
}
