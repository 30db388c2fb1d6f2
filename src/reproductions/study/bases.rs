//! The handstand configs the study's arms start from: the first-reading config
//! (`reproductions/handstand/variants/first-reading.ron`: what the paper states and our
//! first readings where it is silent) and the literal one (`variants/literal.ron`: only the
//! paper's values and the uniform first population, §4.5); an arm is one of them with the
//! changes it names merged onto it.

use serde::{Deserialize, Serialize};

use crate::runs::arm_config::HandstandConfig;
use qdsega_runset::config::ConfigError;

/// The first-reading handstand config (the base of every arm of `arms`).
pub const FIRST_READING: &str = include_str!("../../../reproductions/handstand/variants/first-reading.ron");

/// The literal handstand config: only the paper's values and the uniform first population,
/// every other value marked `ours`.
pub const LITERAL: &str = include_str!("../../../reproductions/handstand/variants/literal.ron");

/// Every development seed lies below this one (held-out seeds are 1000 and up).
pub const DEVELOPMENT_END: u64 = 1000;

/// The first-reading config, as this build has it.
pub fn first_reading() -> Result<HandstandConfig, ConfigError> {
    qdsega_runset::config::parse("first-reading.ron", FIRST_READING)
}

/// An arm's handstand config: its `changes` merged onto the first-reading config.
pub fn arm_config(changes: &str) -> Result<HandstandConfig, ConfigError> {
    Base::FirstReading.config(changes)
}

/// Which config an arm's changes are merged onto.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Base {
    /// `variants/literal.ron`.
    Literal,
    /// `variants/first-reading.ron`.
    FirstReading,
}

impl Base {
    /// The base's config text.
    pub fn text(self) -> &'static str {
        match self {
            Base::Literal => LITERAL,
            Base::FirstReading => FIRST_READING,
        }
    }

    /// The handstand config of `changes` merged onto this base.
    pub fn config(self, changes: &str) -> Result<HandstandConfig, ConfigError> {
        qdsega_runset::config::parse_onto("an arm's changes", changes, self.text())
    }
}
