//! Clarabel cross-check of the static-torque limits.

pub mod graph;
pub mod lp;
pub mod repro;
pub mod socp;
pub mod witness;
