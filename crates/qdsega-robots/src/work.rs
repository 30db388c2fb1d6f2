//! The simulation work this process has done, counted by kind: the arm's move checks, the
//! reduced arms' BFS move tests, the planner's expansions, the critical limit's bound
//! probes, the conic solves of the cross-check, the learners' environment steps and the
//! snake's simulated units (a lower-agent move, a gait, a torque interval).
//!
//! A test reads [`done`] before and after a piece of code that must compute nothing of its
//! own (a reproduction's writers and judge) and asserts that [`WorkDone::since`] is
//! [`WorkDone::is_nothing`]. Each thread counts into its own slot (a relaxed load and store
//! of an atomic no other thread writes), so counting costs a few nanoseconds and no
//! contention; [`done`] sums every slot of every thread that ever counted.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

/// A kind of simulation work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Work {
    /// `Arm::check_move` calls (the lower agents' memo misses, the lens's, the planner's
    /// re-checks and merges, the run kinds' re-checks).
    MoveChecks,
    /// Moves the reduced arms' BFS tested.
    BfsMoves,
    /// Configurations the witness planner expanded.
    PlannerExpansions,
    /// Limits at which the critical limit's lower bound was probed.
    BoundProbes,
    /// Clarabel solves (LP and SOCP).
    ConicSolves,
    /// Environment steps of the body-image learners.
    EnvSteps,
    /// The snake's simulated units: a move of its lower agents, a gait, a torque interval.
    SnakeUnits,
}

const KINDS: usize = 7;

/// Work done, by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WorkDone {
    /// [`Work::MoveChecks`].
    pub move_checks: u64,
    /// [`Work::BfsMoves`].
    pub bfs_moves: u64,
    /// [`Work::PlannerExpansions`].
    pub planner_expansions: u64,
    /// [`Work::BoundProbes`].
    pub bound_probes: u64,
    /// [`Work::ConicSolves`].
    pub conic_solves: u64,
    /// [`Work::EnvSteps`].
    pub env_steps: u64,
    /// [`Work::SnakeUnits`].
    pub snake_units: u64,
}

impl WorkDone {
    /// The work done since `earlier` (a reading of [`done`] taken before this one).
    pub fn since(&self, earlier: &WorkDone) -> WorkDone {
        WorkDone {
            move_checks: self.move_checks.saturating_sub(earlier.move_checks),
            bfs_moves: self.bfs_moves.saturating_sub(earlier.bfs_moves),
            planner_expansions: self.planner_expansions.saturating_sub(earlier.planner_expansions),
            bound_probes: self.bound_probes.saturating_sub(earlier.bound_probes),
            conic_solves: self.conic_solves.saturating_sub(earlier.conic_solves),
            env_steps: self.env_steps.saturating_sub(earlier.env_steps),
            snake_units: self.snake_units.saturating_sub(earlier.snake_units),
        }
    }

    /// Whether no work of any kind was done.
    pub fn is_nothing(&self) -> bool {
        *self == WorkDone::default()
    }
}

/// One thread's counts.
#[derive(Default)]
struct Slot([AtomicU64; KINDS]);

/// Every thread's slot, in the order the threads first counted.
static SLOTS: Mutex<Vec<Arc<Slot>>> = Mutex::new(Vec::new());

thread_local! {
    static MINE: Arc<Slot> = {
        let slot = Arc::new(Slot::default());
        SLOTS.lock().unwrap_or_else(PoisonError::into_inner).push(slot.clone());
        slot
    };
}

/// Counts `n` units of `work` on this thread.
pub fn add(work: Work, n: u64) {
    MINE.with(|slot| {
        // Only this thread writes its slot: a load and a store are an exact increment.
        let a = &slot.0[work as usize];
        a.store(a.load(Ordering::Relaxed).wrapping_add(n), Ordering::Relaxed);
    });
}

/// The work done so far by every thread of the process.
pub fn done() -> WorkDone {
    let mut sum = [0u64; KINDS];
    for slot in SLOTS.lock().unwrap_or_else(PoisonError::into_inner).iter() {
        for (s, a) in sum.iter_mut().zip(&slot.0) {
            *s = s.wrapping_add(a.load(Ordering::Relaxed));
        }
    }
    WorkDone {
        move_checks: sum[Work::MoveChecks as usize],
        bfs_moves: sum[Work::BfsMoves as usize],
        planner_expansions: sum[Work::PlannerExpansions as usize],
        bound_probes: sum[Work::BoundProbes as usize],
        conic_solves: sum[Work::ConicSolves as usize],
        env_steps: sum[Work::EnvSteps as usize],
        snake_units: sum[Work::SnakeUnits as usize],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_is_counted_on_every_thread() {
        // WORK.R1: work counted on this thread and on another are both in `done`, and a
        // reading's difference from an earlier one is exactly what was added between them
        // (other tests of this binary may count too, so only lower bounds are exact).
        let before = done();
        add(Work::MoveChecks, 1);
        std::thread::spawn(|| add(Work::BfsMoves, 7)).join().unwrap();
        add(Work::SnakeUnits, 3);
        let d = done().since(&before);
        assert!(d.move_checks >= 1 && d.bfs_moves >= 7 && d.snake_units >= 3, "{d:?}");
        assert!(!d.is_nothing() && WorkDone::default().is_nothing());
    }
}
