//! The registry of reproductions: the one list `reproduce all`, `verify` and `merge` walk,
//! in order, and the command line's names; and the families `qdsega tune` searches.

use crate::reproductions::bodyimage::BodyImageReproduction;
use crate::reproductions::handstand::HandstandReproduction;
use crate::reproductions::reachable::ReachableReproduction;
use crate::reproductions::snake::SnakeReproduction;
use crate::reproductions::study::StudyReproduction;
use crate::tune::handstand::HandstandFamily;
use crate::tune::toy::Toy;
use crate::tune::{TuneEntry, Tuned};
use qdsega_runset::{Entry, Registered};

/// Every reproduction, in the order `reproduce all` runs them.
pub static REPRODUCTIONS: [&dyn Entry; 5] = [
    &Registered::<HandstandReproduction>::new(),
    &Registered::<ReachableReproduction>::new(),
    &Registered::<SnakeReproduction>::new(),
    &Registered::<StudyReproduction>::new(),
    &Registered::<BodyImageReproduction>::new(),
];

/// The reproduction called `name`.
pub fn find(name: &str) -> Option<&'static dyn Entry> {
    REPRODUCTIONS.iter().copied().find(|e| e.name() == name)
}

/// Every family `qdsega tune` can search, in the order `--help` and `verify` list them.
pub static TUNES: [&dyn TuneEntry; 2] = [&Tuned::<HandstandFamily>::new(), &Tuned::<Toy>::new()];

/// The tune family called `name`.
pub fn find_tune(name: &str) -> Option<&'static dyn TuneEntry> {
    TUNES.iter().copied().find(|e| e.name() == name)
}
