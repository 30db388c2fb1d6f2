//! The study's configuration (`reproductions/study/config.ron`), pre-registered in
//! `spec/study.md`: the seeds of each stage, the arms (each the first-reading handstand
//! config with the changes it names merged onto it, [`super::bases`]), the curve, the reduced arm, the
//! planner and the claims' thresholds.

use serde::{Deserialize, Serialize};

use qdsega::config::{in_closed, require, RangeError, Validate};

use super::bases::{arm_config, first_reading, DEVELOPMENT_END};
use super::round2::StudyRound2Config;
use qdsega_robots::handstand::planner::WitnessParams;
use qdsega_runset::config::SeedRange;

/// The embedded study config.
pub const DEFAULT_CONFIG: &str = include_str!("../../../reproductions/study/config.ron");

/// Where an arm's runs go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ArmStage {
    /// Development seeds; reported, never judged.
    Screening,
    /// Held-out seeds; the claims.
    Judged,
}

/// One arm: the first-reading config with `changes` merged onto it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyArm {
    /// A short unique name.
    pub name: String,
    /// The date the arm was added to the protocol (YYYY-MM-DD).
    pub added: String,
    /// Development or held-out seeds.
    pub stage: ArmStage,
    /// A partial handstand config (RON), merged onto the first-reading one.
    pub changes: String,
    /// What the arm tests, and why.
    pub why: String,
    /// Seeds of a screening arm other than `dev_seeds` (development seeds only, below
    /// 1000, e.g. 120–139); `None` = the stage's seeds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<SeedRange>,
}

impl StudyArm {
    /// The seeds this arm runs on in `cfg`.
    pub fn seeds<'a>(&'a self, cfg: &'a StudyConfig) -> &'a SeedRange {
        match (self.stage, &self.seeds) {
            (ArmStage::Screening, Some(s)) => s,
            (ArmStage::Screening, None) => &cfg.dev_seeds,
            (ArmStage::Judged, _) => &cfg.heldout_seeds,
        }
    }
}

/// The best arm's success rate against the limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Curve {
    /// The arm (a judged one).
    pub arm: String,
    /// Torque limits, m g l, strong to weak.
    pub limits: Vec<f64>,
    /// Seeds per limit (held-out).
    pub seeds: SeedRange,
}

impl Default for Curve {
    fn default() -> Self {
        Self {
            arm: "best".into(),
            limits: vec![25.5, 20.0, 15.0, 10.0],
            seeds: SeedRange { first: 1000, count: 20 },
        }
    }
}

/// The 3-link reduced arm under an arm's learner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReducedArmStudy {
    /// The arm whose `qdsega` and `task` (but the exact-handstand goal) are used.
    pub arm: String,
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l; `None` = the reduced-arm rule (2.5 for 3 links).
    pub limit: Option<f64>,
    /// Seeds (held-out).
    pub seeds: SeedRange,
    /// Claim: success rate at least this (the reachable config's R4 threshold).
    pub min_success_rate: f64,
    /// Claim: median moves / BFS optimum at most this (R4's).
    pub max_median_ratio: f64,
}

impl Default for ReducedArmStudy {
    fn default() -> Self {
        Self {
            arm: "best".into(),
            n_links: 3,
            limit: None,
            seeds: SeedRange { first: 1000, count: 20 },
            min_success_rate: 0.5,
            max_median_ratio: 2.0,
        }
    }
}

/// The study config (`reproductions/study/config.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StudyConfig {
    /// Development seeds (screening arms).
    pub dev_seeds: SeedRange,
    /// Held-out seeds (judged arms).
    pub heldout_seeds: SeedRange,
    /// The arms, in order.
    pub arms: Vec<StudyArm>,
    /// The paper-literal arm's name.
    pub literal: String,
    /// The best arm's name.
    pub best: String,
    /// The best arm against the limit.
    pub curve: Curve,
    /// The reduced arm.
    pub reduced: ReducedArmStudy,
    /// The planner that gives the fewest moves at the handstand's limit (and the curve's
    /// witnesses).
    pub witness: WitnessParams,
    /// Claim: median moves of the best arm's acquired handstand at most this multiple of
    /// the planner's fewest.
    pub max_moves_ratio: f64,
    /// Round 2 (spec/study.md, *Round 2*): strict claims, screening, selection, fresh
    /// held-out seeds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub round2: Option<StudyRound2Config>,
}

impl Default for StudyConfig {
    fn default() -> Self {
        Self {
            dev_seeds: SeedRange { first: 100, count: 20 },
            heldout_seeds: SeedRange { first: 1000, count: 40 },
            arms: Vec::new(),
            literal: "paper-literal".into(),
            best: "best".into(),
            curve: Curve::default(),
            reduced: ReducedArmStudy::default(),
            witness: WitnessParams::default(),
            max_moves_ratio: 2.0,
            round2: None,
        }
    }
}

impl Validate for StudyConfig {
    fn validate(&self) -> Result<(), RangeError> {
        self.validate_seeds()?;
        self.validate_arms()?;
        require(
            !self.curve.limits.is_empty()
                && self.curve.limits.iter().all(|l| l.is_finite() && *l > 0.0)
                && self
                    .curve
                    .limits
                    .iter()
                    .enumerate()
                    .all(|(i, l)| !self.curve.limits[..i].contains(l)),
            "curve.limits",
            &self.curve.limits,
            "a non-empty list of distinct limits > 0",
        )?;
        self.curve.seeds.validate().map_err(|e| e.within("curve.seeds"))?;
        require(
            (2..=4).contains(&self.reduced.n_links),
            "reduced.n_links",
            self.reduced.n_links,
            "in 2..=4",
        )?;
        self.reduced.seeds.validate().map_err(|e| e.within("reduced.seeds"))?;
        in_closed("reduced.min_success_rate", self.reduced.min_success_rate, 0.0, 1.0)?;
        require(
            self.reduced.max_median_ratio >= 1.0,
            "reduced.max_median_ratio",
            self.reduced.max_median_ratio,
            ">= 1",
        )?;
        self.witness.validate().map_err(|e| e.within("witness"))?;
        self.validate_round2()?;
        require(
            self.max_moves_ratio >= 1.0,
            "max_moves_ratio",
            self.max_moves_ratio,
            ">= 1",
        )
    }
}

/// Whether two seed ranges share no seed.
fn disjoint(a: &SeedRange, b: &SeedRange) -> bool {
    a.first.saturating_add(a.count as u64) <= b.first || b.first.saturating_add(b.count as u64) <= a.first
}

impl StudyConfig {
    /// Development and held-out seeds apart; the curve and the reduced arm on held-out ones.
    fn validate_seeds(&self) -> Result<(), RangeError> {
        self.dev_seeds.validate().map_err(|e| e.within("dev_seeds"))?;
        self.heldout_seeds.validate().map_err(|e| e.within("heldout_seeds"))?;
        let overlap = self.dev_seeds.first < self.heldout_seeds.first + self.heldout_seeds.count as u64
            && self.heldout_seeds.first < self.dev_seeds.first + self.dev_seeds.count as u64;
        require(
            !overlap,
            "heldout_seeds",
            &self.heldout_seeds,
            "disjoint from dev_seeds",
        )?;
        require(
            disjoint(&self.curve.seeds, &self.dev_seeds),
            "curve.seeds",
            &self.curve.seeds,
            "disjoint from dev_seeds (the curve is judged on held-out seeds)",
        )?;
        require(
            disjoint(&self.reduced.seeds, &self.dev_seeds),
            "reduced.seeds",
            &self.reduced.seeds,
            "disjoint from dev_seeds (the reduced arm is judged on held-out seeds)",
        )?;
        Ok(())
    }

    /// Every arm well formed, and the arms the claims name judged ones.
    fn validate_arms(&self) -> Result<(), RangeError> {
        require(
            !self.arms.is_empty(),
            "arms",
            &self.arms,
            "at least one arm (the study compares arms)",
        )?;
        let base = first_reading().ok();
        for (i, a) in self.arms.iter().enumerate() {
            require(
                a.name != "curve",
                &format!("arms[{i}].name"),
                &a.name,
                "not `curve` (the name of the curve's rows)",
            )?;
            if let (Some(base), Ok(cfg)) = (&base, arm_config(&a.changes)) {
                require(
                    cfg.claims == base.claims,
                    &format!("arms[{i}].changes"),
                    &a.changes,
                    "changes that leave the claim thresholds as pre-registered (no `claims`)",
                )?;
            }
            if let Some(seeds) = &a.seeds {
                seeds.validate().map_err(|e| e.within(&format!("arms[{i}].seeds")))?;
                require(
                    a.stage == ArmStage::Screening
                        && seeds.first.saturating_add(seeds.count as u64) <= DEVELOPMENT_END
                        && disjoint(seeds, &self.heldout_seeds),
                    &format!("arms[{i}].seeds"),
                    seeds,
                    "a screening arm's development seeds (below 1000, none held out)",
                )?;
            }
            require(
                !a.name.is_empty() && self.arms.iter().filter(|b| b.name == a.name).count() == 1,
                &format!("arms[{i}].name"),
                &a.name,
                "a unique, non-empty name",
            )?;
            require(
                a.added.len() == 10 && a.added.as_bytes()[4] == b'-' && a.added.as_bytes()[7] == b'-',
                &format!("arms[{i}].added"),
                &a.added,
                "a date YYYY-MM-DD",
            )?;
            if let Err(e) = arm_config(&a.changes) {
                return Err(RangeError::new(
                    format!("arms[{i}].changes"),
                    &a.changes,
                    format!("a partial handstand config that loads onto the first-reading one ({e})"),
                ));
            }
        }
        for (field, name) in [
            ("literal", &self.literal),
            ("best", &self.best),
            ("curve.arm", &self.curve.arm),
            ("reduced.arm", &self.reduced.arm),
        ] {
            require(
                self.arms.iter().any(|a| &a.name == name && a.stage == ArmStage::Judged),
                field,
                name,
                "the name of a judged arm",
            )?;
        }
        Ok(())
    }

    /// Round 2's protocol, on seeds no other stage uses.
    fn validate_round2(&self) -> Result<(), RangeError> {
        let Some(r2) = &self.round2 else {
            return Ok(());
        };
        r2.validate()?;
        for (field, seeds) in [
            ("round2.dev_seeds", &r2.dev_seeds),
            ("round2.heldout_seeds", &r2.heldout_seeds),
        ] {
            for other in [&self.heldout_seeds, &self.curve.seeds, &self.reduced.seeds] {
                require(
                    disjoint(seeds, other),
                    field,
                    seeds,
                    "disjoint from round 1's held-out seeds",
                )?;
            }
        }
        require(
            disjoint(&r2.heldout_seeds, &r2.dev_seeds),
            "round2.heldout_seeds",
            &r2.heldout_seeds,
            "disjoint from round2.dev_seeds",
        )?;
        Ok(())
    }
}
