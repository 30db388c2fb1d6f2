//! The seed split of the snake study's `round2` (spec/snake-study.md): screening on the
//! development seeds (`screening::DEV_SEEDS`, checked by `screening::check_screening_seeds`);
//! verdicts on held-out seeds disjoint from the development seeds and from the screening
//! module's held-out seeds 1000–1019.

use std::ops::Range;

/// The held-out seeds of `round2`, for the judged runs only.
pub const HELD_OUT_SEEDS: Range<u64> = 2000..2020;

/// The stage-1 screening seeds (all arms; continuous-execution arms the first four).
pub const STAGE1_SEEDS: Range<u64> = 110..120;

/// The stage-2 seeds (the finalists), fresh to the stage-1 selection.
pub const STAGE2_SEEDS: Range<u64> = 120..140;

#[cfg(test)]
mod tests {
    use super::super::screening::{check_screening_seeds, DEV_SEEDS};
    use super::*;

    #[test]
    fn round_two_seeds_are_split() {
        // SNS.R3: both screening stages lie in the development seeds and are disjoint; the
        // held-out seeds of `round2` are refused by the screening check and overlap neither the
        // development seeds nor the screening module's held-out seeds.
        assert!(check_screening_seeds(&STAGE1_SEEDS).is_ok());
        assert!(check_screening_seeds(&STAGE2_SEEDS).is_ok());
        assert!(check_screening_seeds(&HELD_OUT_SEEDS).is_err());
        const {
            assert!(STAGE1_SEEDS.end <= STAGE2_SEEDS.start);
            assert!(DEV_SEEDS.end <= HELD_OUT_SEEDS.start);
            assert!(super::super::screening::HELD_OUT_SEEDS.end <= HELD_OUT_SEEDS.start);
        };
    }
}
