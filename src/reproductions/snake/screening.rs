//! The seed split of the snake study (spec/snake-study.md): screening runs use the
//! development seeds only; verdicts come from the held-out seeds, which no screening run
//! may touch.

use std::ops::Range;

/// Development seeds, for screening arms.
pub const DEV_SEEDS: Range<u64> = 100..200;

/// Held-out seeds, for the judged runs only.
pub const HELD_OUT_SEEDS: Range<u64> = 1000..1020;

/// `Ok` iff every seed of `seeds` is a development seed.
///
/// # Errors
/// A message naming the range and the development range otherwise.
pub fn check_screening_seeds(seeds: &Range<u64>) -> Result<(), String> {
    if DEV_SEEDS.start <= seeds.start && seeds.end <= DEV_SEEDS.end && seeds.start < seeds.end {
        Ok(())
    } else {
        Err(format!(
            "screening seeds {}..{} leave the development seeds {}..{}: screening never touches \
             other seeds (the held-out seeds are {}..{})",
            seeds.start, seeds.end, DEV_SEEDS.start, DEV_SEEDS.end, HELD_OUT_SEEDS.start, HELD_OUT_SEEDS.end
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn screening_refuses_held_out_seeds() {
        // SNS.R1: development seeds pass; any range reaching outside 100..200 — the held-out
        // seeds above all — is refused.
        assert!(check_screening_seeds(&(100..110)).is_ok());
        assert!(check_screening_seeds(&(100..200)).is_ok());
        for bad in [1000..1020, 99..110, 190..201, 1..9, 1019..1020] {
            assert!(check_screening_seeds(&bad).is_err(), "{bad:?}");
        }
        const { assert!(DEV_SEEDS.end <= HELD_OUT_SEEDS.start) };
    }
}
