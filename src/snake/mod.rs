//! The snake robot (paper §7).

pub mod dynamics;
pub mod gait;
pub mod lower;
