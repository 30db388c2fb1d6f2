//! The reproductions, one folder each, shaped alike: `config` (the configuration),
//! `plan` (the run set: typed lists of run kinds, [`crate::runs`]), `rows` (the rows, made
//! from the records once), `judge` (the claims, from the rows alone) and `write` (the
//! files, through the sink: it formats the rows and the judge's verdicts); `mod.rs` ties
//! them to the runner ([`qdsega_runset::Reproduction`], [`qdsega_runset::Plan`]) and hands
//! the rows to the judge and the writers, which never call each other. A round of a
//! reproduction (`study::round2`, `bodyimage::round2`) is a folder of the same shape inside
//! it. What several share is in [`crate::runs`].
//!
//! | reproduction | paper | outputs |
//! |---|---|---|
//! | [`handstand`] | §6, Figs. 6–7 | `reproductions/handstand/` |
//! | [`reachable`] | §4.3, §6.1: the lower agents' rule checked, the handstand possible | `reproductions/reachable/` |
//! | [`snake`] | §7, Figs. 9–10 | `reproductions/snake/` |
//! | [`study`] | the choices §6 leaves open, pre-registered | `reproductions/study/` |
//! | [`bodyimage`] | the title claim, on 2–10 links | `reproductions/bodyimage/` |
//!
//! [`charts`] holds the charts the handstand and the snake share.

pub mod bodyimage;
pub mod charts;
pub mod handstand;
pub mod reachable;
pub mod snake;
pub mod study;
