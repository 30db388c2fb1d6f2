//! F7, Fig. 7's whole shape in one handstand run (spec/study.md, *Round 3*, registered
//! before any trial; dense table sizes): the six items and the run's row, judged from its
//! record alone. The search (`tune::handstand`) and the held-out run (the handstand
//! reproduction with an `f7` section) judge with the same function.

use serde::{Deserialize, Serialize};

use super::arm::{first_success, ArmRecord};
use super::arm_row::ArmRunRow;
use qdsega::engine::GenerationRecord;

/// Item 2: generation 2's table against generation 1's.
pub const F7_MIN_GROWTH: f64 = 1.2;
/// Item 3: the generation of the first goal episode.
pub const F7_FIRST_SUCCESS: usize = 2;
/// Item 4's first generation.
pub const F7_FROM: usize = 3;
/// Item 4: the last table against the largest from generation 3 on.
pub const F7_MAX_FINAL_RATIO: f64 = 0.7;
/// Item 4: the mean gain from generation 3 on against the run's largest.
pub const F7_MIN_GAIN_RATIO: f64 = 0.5;
/// Item 5: the largest table from generation 2 on.
pub const F7_PEAK: (usize, usize) = (8_000, 12_000);

/// F7's claims, in the order of the registration: the whole shape, then items 1–6.
pub const F7_CLAIMS: &[&str] = &[
    "F7",
    "gain0_gen1",
    "grows_to_gen2",
    "first_success_gen2",
    "shrinks_gain_kept",
    "peak_8k_12k",
    "greedy_realised",
];

/// F7's items 1–6 of one run.
pub fn f7_items(record: &ArmRecord) -> [bool; 6] {
    let r = &record.records;
    let at = |g: usize| r.iter().find(|x| x.generation == g);
    let size = |g: usize| at(g).map(|x| x.q_size);
    let item1 = at(1).is_some_and(|x| x.gain == 0.0 && x.goal_episodes == 0);
    let item2 = matches!((size(1), size(2)), (Some(a), Some(b)) if b as f64 >= F7_MIN_GROWTH * a as f64);
    let item3 = first_success(r) == Some(F7_FIRST_SUCCESS);
    let later: Vec<&GenerationRecord> = r.iter().filter(|x| x.generation >= F7_FROM).collect();
    let max_gain = r.iter().map(|x| x.gain).fold(0.0, f64::max);
    let item4 = match (later.iter().map(|x| x.q_size).max(), r.last()) {
        (Some(peak), Some(last)) if max_gain > 0.0 => {
            let mean = later.iter().map(|x| x.gain).sum::<f64>() / later.len() as f64;
            last.q_size as f64 <= F7_MAX_FINAL_RATIO * peak as f64 && mean >= F7_MIN_GAIN_RATIO * max_gain
        }
        _ => false,
    };
    let peak2 = r.iter().filter(|x| x.generation >= 2).map(|x| x.q_size).max();
    let item5 = peak2.is_some_and(|p| (F7_PEAK.0..=F7_PEAK.1).contains(&p));
    let item6 = ArmRunRow::of(0, "", 0, 0.0, record).success();
    [item1, item2, item3, item4, item5, item6]
}

/// One run's F7 (a row of the handstand's `f7.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct F7Row {
    /// The seed.
    pub seed: u64,
    /// All six items.
    pub f7: bool,
    /// Item 1.
    pub gain0_gen1: bool,
    /// Item 2.
    pub grows_to_gen2: bool,
    /// Item 3.
    pub first_success_gen2: bool,
    /// Item 4.
    pub shrinks_gain_kept: bool,
    /// Item 5.
    pub peak_8k_12k: bool,
    /// Item 6.
    pub greedy_realised: bool,
    /// Learning steps over the run.
    pub learning_steps: u64,
}

impl F7Row {
    /// The row of the run on `seed` with `record`.
    pub fn of(seed: u64, record: &ArmRecord) -> Self {
        let i = f7_items(record);
        Self {
            seed,
            f7: i.iter().all(|&x| x),
            gain0_gen1: i[0],
            grows_to_gen2: i[1],
            first_success_gen2: i[2],
            shrinks_gain_kept: i[3],
            peak_8k_12k: i[4],
            greedy_realised: i[5],
            learning_steps: record.records.iter().map(|x| x.steps).sum(),
        }
    }

    /// F7, then items 1–6, in [`F7_CLAIMS`] order.
    pub fn passes(&self) -> [bool; 7] {
        [
            self.f7,
            self.gain0_gen1,
            self.grows_to_gen2,
            self.first_success_gen2,
            self.shrinks_gain_kept,
            self.peak_8k_12k,
            self.greedy_realised,
        ]
    }
}
