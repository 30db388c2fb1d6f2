//! The snake robot (paper §7).

pub mod body;
pub mod ceiling;
pub mod diagnosis;
pub mod dynamics;
pub mod gait;
pub mod lens;
pub mod links;
pub mod lower;
pub mod rule;
pub mod setup;
pub mod torque_env;
pub mod torque_patterns;
