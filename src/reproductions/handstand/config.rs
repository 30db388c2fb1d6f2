//! The handstand's configuration (`reproductions/handstand/config.ron`): the handstand
//! config every reproduction built on the arm shares ([`crate::runs::arm_config`]), run
//! here as it is.

pub use crate::runs::arm_config::{
    reference_label, ClaimThresholds, HandstandConfig, Sweep, HANDSTAND_CONFIG as DEFAULT_CONFIG,
};
