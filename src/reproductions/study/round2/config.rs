//! The protocol of the study's round 2 (the `round2` block of
//! `reproductions/study/config.ron`, spec/study.md *Round 2*): the strict claims' thresholds
//! in the paper's words, the screening arms on development seeds, the reading of the size of
//! the Q-table, and the arm the selection rule chose for the fresh held-out seeds.

use serde::{Deserialize, Serialize};

use super::super::bases::{Base, DEVELOPMENT_END};
use super::super::error::StudyError;
use crate::runs::arm_config::HandstandConfig;
use qdsega::config::{require, RangeError, Validate};
use qdsega_runset::config::SeedRange;
use qdsega_runset::ReproError;

/// One round-2 screening arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct R2Arm {
    /// A short unique name.
    pub name: String,
    /// When the arm was added (YYYY-MM-DD); arms added after the registration say so in `why`.
    pub added: String,
    /// The config its changes are merged onto.
    pub base: Base,
    /// A partial handstand config (RON).
    pub changes: String,
    /// What the arm tests, and why.
    pub why: String,
}

/// What "size of Q-table" counts (H2r, H4r, H5r).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SizeReading {
    /// The generation's whole table, (N_s + 1) × N_a entries (`q_size`).
    Dense,
    /// The entries Q-learning updated in the generation.
    Visited,
}

/// The strict claims' thresholds (spec/study.md, *Round 2*), in the paper's words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct R2Claims {
    /// H2r: the table at the generation of first success ≥ this × generation 1's.
    pub h2_min_growth: f64,
    /// H3r: the task is realised by this generation ("in 2nd generation").
    pub h3_latest_generation: usize,
    /// H4r: from this generation on ("after 3rd generation"): the final table ≤
    /// `h4_max_final_size_ratio` × the peak from it, the mean gain from it ≥
    /// `h4_min_gain_ratio` × the best gain.
    pub h4_from_generation: usize,
    /// H4r: final / peak size from `h4_from_generation`.
    pub h4_max_final_size_ratio: f64,
    /// H4r: mean gain from `h4_from_generation` / best gain.
    pub h4_min_gain_ratio: f64,
    /// H5r: the peak table lies in this range ("about 10000").
    pub h5_size_range: (f64, f64),
    /// Rates: a claim passes when the 95% Wilson lower end is ≥ this.
    pub min_rate: f64,
}

impl Default for R2Claims {
    fn default() -> Self {
        Self {
            h2_min_growth: 1.2,
            h3_latest_generation: 2,
            h4_from_generation: 3,
            h4_max_final_size_ratio: 0.7,
            h4_min_gain_ratio: 0.5,
            h5_size_range: (8000.0, 12000.0),
            min_rate: 0.5,
        }
    }
}

/// Round 2's protocol (the `round2` block of `reproductions/study/config.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StudyRound2Config {
    /// The date of the registration commit.
    pub registered: String,
    /// Development seeds of the screening arms.
    pub dev_seeds: SeedRange,
    /// Held-out seeds of the judged runs (untouched before the registration).
    pub heldout_seeds: SeedRange,
    /// The primary reading of the size of the Q-table; the other is reported beside it.
    pub size_reading: SizeReading,
    /// The thresholds.
    pub claims: R2Claims,
    /// The screening arms, in order (the order breaks the selection rule's last tie).
    pub arms: Vec<R2Arm>,
    /// The arm the selection rule chose on the development rows, set by the selection
    /// commit; `None` runs no held-out seed.
    pub chosen: Option<String>,
}

impl Default for StudyRound2Config {
    fn default() -> Self {
        Self {
            registered: String::new(),
            dev_seeds: SeedRange { first: 140, count: 40 },
            heldout_seeds: SeedRange { first: 2000, count: 40 },
            size_reading: SizeReading::Dense,
            claims: R2Claims::default(),
            arms: Vec::new(),
            chosen: None,
        }
    }
}

/// The held-out arms' names beside the chosen one.
pub const HELDOUT_BESIDE: [(&str, Base); 2] = [("literal", Base::Literal), ("first-reading", Base::FirstReading)];

impl StudyRound2Config {
    /// Every round-2 arm that runs: (name, stage, config), screening arms first, then — if
    /// an arm is chosen — the chosen one, `literal` and `first-reading` on the held-out seeds.
    pub fn arms_to_run(&self) -> Result<Vec<(String, R2Stage, HandstandConfig)>, ReproError> {
        let mut out = Vec::new();
        for a in &self.arms {
            out.push((a.name.clone(), R2Stage::Dev, a.base.config(&a.changes)?));
        }
        if let Some(chosen) = &self.chosen {
            let a = self
                .arms
                .iter()
                .find(|a| &a.name == chosen)
                .ok_or_else(|| ReproError::domain(StudyError::ChosenNotScreening(chosen.clone())))?;
            out.push((a.name.clone(), R2Stage::Heldout, a.base.config(&a.changes)?));
            for (name, base) in HELDOUT_BESIDE {
                out.push((name.to_owned(), R2Stage::Heldout, base.config("()")?));
            }
        }
        Ok(out)
    }

    /// The seeds of a stage.
    pub fn seeds(&self, stage: R2Stage) -> &SeedRange {
        match stage {
            R2Stage::Dev => &self.dev_seeds,
            R2Stage::Heldout => &self.heldout_seeds,
        }
    }
}

impl Validate for StudyRound2Config {
    fn validate(&self) -> Result<(), RangeError> {
        self.dev_seeds.validate().map_err(|e| e.within("round2.dev_seeds"))?;
        self.heldout_seeds
            .validate()
            .map_err(|e| e.within("round2.heldout_seeds"))?;
        require(
            self.dev_seeds.first.saturating_add(self.dev_seeds.count as u64) <= DEVELOPMENT_END,
            "round2.dev_seeds",
            &self.dev_seeds,
            "development seeds (below 1000)",
        )?;
        require(
            self.heldout_seeds.first >= 2000,
            "round2.heldout_seeds",
            &self.heldout_seeds,
            "seeds no earlier run touched (2000 and up)",
        )?;
        let c = &self.claims;
        require(
            c.h2_min_growth >= 1.0
                && c.h3_latest_generation >= 1
                && c.h4_from_generation >= 1
                && (0.0..=1.0).contains(&c.h4_max_final_size_ratio)
                && (0.0..=1.0).contains(&c.h4_min_gain_ratio)
                && c.h5_size_range.0 <= c.h5_size_range.1
                && (0.0..=1.0).contains(&c.min_rate),
            "round2.claims",
            c,
            "growth >= 1, generations >= 1, ratios and min_rate in [0, 1], an ordered range",
        )?;
        for (i, a) in self.arms.iter().enumerate() {
            require(
                !a.name.is_empty() && self.arms.iter().filter(|b| b.name == a.name).count() == 1,
                &format!("round2.arms[{i}].name"),
                &a.name,
                "a unique, non-empty name",
            )?;
            if let Err(e) = a.base.config(&a.changes) {
                return Err(RangeError::new(
                    format!("round2.arms[{i}].changes"),
                    &a.changes,
                    format!("a partial handstand config that loads onto its base ({e})"),
                ));
            }
        }
        if let Some(chosen) = &self.chosen {
            require(
                self.arms.iter().any(|a| &a.name == chosen),
                "round2.chosen",
                chosen,
                "the name of a screening arm",
            )?;
        }
        Ok(())
    }
}

/// Where a round-2 run belongs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum R2Stage {
    /// Development seeds (screening; informs the selection).
    Dev,
    /// Held-out seeds (the verdicts).
    Heldout,
}
