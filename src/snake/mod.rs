//! The snake robot (paper §7).

pub mod body;
pub mod diagnosis;
pub mod dynamics;
pub mod gait;
pub mod links;
pub mod lower;
pub mod torque_env;
pub mod torque_patterns;
