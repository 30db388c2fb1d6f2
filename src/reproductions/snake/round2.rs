//! The seed split of the snake study's round 2 (spec/snake-study.md, round 2): screening
//! on the development seeds as in round 1 (`screening::DEV_SEEDS`, checked by
//! `screening::check_screening_seeds`); verdicts on held-out seeds that no earlier run touched.

use std::ops::Range;

/// Round 2's held-out seeds, for the judged runs only (after the wiring phase).
pub const HELD_OUT_SEEDS: Range<u64> = 2000..2020;

/// Round 2's stage-1 screening seeds (all arms; continuous-execution arms the first four).
pub const STAGE1_SEEDS: Range<u64> = 110..120;

/// Round 2's stage-2 seeds (the finalists), fresh to the stage-1 selection.
pub const STAGE2_SEEDS: Range<u64> = 120..140;

#[cfg(test)]
mod tests {
    use super::super::screening::{check_screening_seeds, DEV_SEEDS};
    use super::*;

    #[test]
    fn round_two_seeds_are_split() {
        // SNS.R3: both screening stages lie in the development seeds and are disjoint; the
        // round-2 held-out seeds are refused by the screening check and overlap neither the
        // development seeds nor round 1's held-out seeds.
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
