//! The handstand of a 10-link manipulator (paper §6).

pub mod arm;
pub mod body;
pub mod lens;
pub mod repro;
pub mod run;
