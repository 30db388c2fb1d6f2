//! The arm's move check counted as simulation work ([`crate::work`]): every caller that
//! checks a move for a result goes through [`check_move`], so a test can show that a writer
//! checks none.

use super::arm::{Arm, MoveCheck};
pub use crate::work::{add, done, Work, WorkDone};

/// [`Arm::check_move`], counted as one [`Work::MoveChecks`].
pub fn check_move(arm: &Arm, from: &[u8], to: &[u8], limit: f64, max_step_deg: f64) -> MoveCheck {
    add(Work::MoveChecks, 1);
    arm.check_move(from, to, limit, max_step_deg)
}
