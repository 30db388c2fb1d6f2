//! What a state of the Q-table is (an opt-in extension of §4.7), and how a table inherits
//! the previous generation's values (`QInit::Inherit`).
//!
//! The paper's states are the interior states: the initial one and those the actions lead
//! to, so a state is *the levels reached* ([`QState::Reached`], the default). That is a
//! Markov state when a move's outcome depends only on where it starts and where it goes.
//! When the lower agents carry something from move to move that the levels do not fix
//! (a streamed reference's slope, a body's residual motion), the learner can be given the
//! pair of the last two interior states instead ([`QState::LastTwo`]).
//!
//! With $N$ interior states (`Space::states`, index 0 the initial one) a table state is an
//! index in $0 \dots$ [`QState::count`]$(N) - 1$:
//!
//! * `Reached`: $s$ is the interior state; realising an action that leads to interior
//!   state $c'$ moves to $s' = c'$;
//! * `LastTwo`: $s = pN + c$ for the previous interior state $p$ and the current $c$; the
//!   trial starts at $(0, 0)$, i.e. $s = 0$, and an action leading to $c'$ moves to
//!   $s' = cN + c'$.
//!
//! Everything else (eq. (1), the fitness of eqs. (2)–(6) over the table's rows, the greedy
//! rollout) is the same for both; with `Reached` every index map is the identity (law
//! ENG.R20).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::space::Space;
use crate::config::{require, RangeError};
use crate::qtable::QTable;

/// Largest Q-table (states × actions) a `LastTwo` run may allocate per generation.
pub const MAX_LAST_TWO_ENTRIES: usize = 50_000_000;

/// What a state of the Q-table is (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum QState {
    /// The interior state reached (§4.7). Default.
    #[default]
    Reached,
    /// The pair (previous, current) of interior states.
    LastTwo,
}

impl QState {
    /// Whether this is the default (a config that does not name it serialises without it).
    pub fn is_reached(&self) -> bool {
        matches!(self, Self::Reached)
    }

    /// Table states for `n` interior states.
    pub fn count(self, n: usize) -> usize {
        match self {
            Self::Reached => n,
            Self::LastTwo => n * n,
        }
    }

    /// The table state after an action from table state `s` reaches interior state
    /// `reached`, for `n` interior states.
    pub fn next(self, n: usize, s: usize, reached: usize) -> usize {
        match self {
            Self::Reached => reached,
            Self::LastTwo => (s % n) * n + reached,
        }
    }

    /// The (previous, current) interior states of table state `s` (`Reached`: both are `s`).
    pub fn interior(self, n: usize, s: usize) -> (usize, usize) {
        match self {
            Self::Reached => (s, s),
            Self::LastTwo => (s / n, s % n),
        }
    }

    /// Refuses a `LastTwo` table that could not fit a population of `population`:
    /// (population + 1)² states × population actions at most [`MAX_LAST_TWO_ENTRIES`].
    ///
    /// # Errors
    /// A [`RangeError`] naming `state` (the caller puts its own prefix before it).
    pub fn check(self, population: usize) -> Result<(), RangeError> {
        if self.is_reached() {
            return Ok(());
        }
        let n = population.saturating_add(1);
        let entries = n.saturating_mul(n).saturating_mul(population);
        require(
            entries <= MAX_LAST_TWO_ENTRIES,
            "state",
            "LastTwo",
            &format!("(population + 1)² × population ≤ {MAX_LAST_TWO_ENTRIES} table entries"),
        )
    }
}

/// The table of `space` starting from `prev` (of `prev_space`) wherever the table state (as
/// level vectors) and the action were both there (`QInit::Inherit`); `Reached` is exactly
/// [`inherit_q`].
pub fn inherit(state: QState, prev_space: &Space, prev: &QTable, space: &Space) -> QTable {
    if state.is_reached() {
        return inherit_q(prev_space, prev, space);
    }
    let index = state_index(prev_space);
    let (n, pn) = (space.states.len(), prev_space.states.len());
    let mut q = QTable::zeros(state.count(n), space.actions.len());
    for s in 0..state.count(n) {
        let (p, c) = state.interior(n, s);
        let (Some(&pp), Some(&pc)) = (
            index.get(space.states[p].as_slice()),
            index.get(space.states[c].as_slice()),
        ) else {
            continue;
        };
        inherit_row(&mut q, s, space, prev, pp * pn + pc, prev_space);
    }
    q
}

/// A table for `space` holding `prev`'s value wherever both the state and the action (as
/// level vectors) were in `prev_space`, zero elsewhere.
pub fn inherit_q(prev_space: &Space, prev: &QTable, space: &Space) -> QTable {
    let index = state_index(prev_space);
    let mut q = QTable::zeros(space.states.len(), space.actions.len());
    for (s, levels) in space.states.iter().enumerate() {
        if let Some(&ps) = index.get(levels.as_slice()) {
            inherit_row(&mut q, s, space, prev, ps, prev_space);
        }
    }
    q
}

/// Each interior state of `space` (as a level vector) and its index.
fn state_index(space: &Space) -> BTreeMap<&[u8], usize> {
    space
        .states
        .iter()
        .enumerate()
        .map(|(i, s)| (s.as_slice(), i))
        .collect()
}

/// Row `s` of `q` (over `space`'s actions) takes row `ps` of `prev` (over `prev_space`'s)
/// for every action in both.
fn inherit_row(q: &mut QTable, s: usize, space: &Space, prev: &QTable, ps: usize, prev_space: &Space) {
    for (a, action) in space.actions.iter().enumerate() {
        if let Some(pa) = prev_space.action_index(action) {
            q.set(s, a, prev.get(ps, pa));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn last_two_states_index_pairs() {
        // ENG.R21: with 3 interior states, LastTwo has 9 table states; the trial starts at
        // (0, 0) = 0; an action reaching 2 from (0, 1) = 1 moves to (1, 2) = 5, and from
        // there reaching 0 to (2, 0) = 6; Reached just follows the interior state.
        let st = QState::LastTwo;
        assert_eq!(st.count(3), 9);
        assert_eq!(st.next(3, 0, 1), 1);
        assert_eq!(st.next(3, 1, 2), 5);
        assert_eq!(st.interior(3, 5), (1, 2));
        assert_eq!(st.next(3, 5, 0), 6);
        assert_eq!(QState::Reached.next(3, 5, 0), 0);
        assert_eq!(QState::Reached.count(3), 3);
    }

    #[test]
    fn last_two_inherits_shared_pairs() {
        // ENG.R22: previous space from {[1]} (initial [0]): pairs of [0], [1]. New space from
        // {[1], [2]}: pairs of [0], [1], [2]. The pair ([0], [1]) with action [1] keeps its
        // value; pairs or actions involving [2] start at 0.
        let prev_space = Space::new(&[0], &[vec![1]]);
        let st = QState::LastTwo;
        let mut prev = QTable::zeros(st.count(2), 1);
        prev.set(1, 0, 0.7); // ([0], [1]), action [1]
        prev.set(3, 0, 0.4); // ([1], [1]), action [1]
        let space = Space::new(&[0], &[vec![1], vec![2]]);
        let q = inherit(st, &prev_space, &prev, &space);
        assert_eq!(q.get(1, 0), 0.7);
        assert_eq!(q.get(4, 0), 0.4);
        assert_eq!(q.get(1, 1), 0.0);
        assert_eq!(q.get(2, 0), 0.0);
        let total: f64 = (0..9)
            .flat_map(|s| (0..2).map(move |a| (s, a)))
            .map(|(s, a)| q.get(s, a))
            .sum();
        assert!((total - 1.1).abs() < 1e-15);
    }

    #[test]
    fn inherit_q_copies_shared_entries() {
        // ENG.R11: previous space from {[0], [1]} (initial [0]): states [0], [1]; actions
        // [0], [1]; Q = [[0.1, 0.2], [0.3, 0.4]]. New space from {[1], [2]}: states [0],
        // [1], [2]; actions [1], [2]. Shared (state, action) pairs keep their values:
        // ([0], [1]) = 0.2 and ([1], [1]) = 0.4; everything involving [2] starts at 0.
        let prev_space = Space::new(&[0], &[vec![0], vec![1]]);
        let prev = QTable::from_rows(&[vec![0.1, 0.2], vec![0.3, 0.4]]).unwrap();
        let space = Space::new(&[0], &[vec![1], vec![2]]);
        let q = inherit_q(&prev_space, &prev, &space);
        assert_eq!(q.rows(), vec![vec![0.2, 0.0], vec![0.4, 0.0], vec![0.0, 0.0]]);
        assert_eq!(inherit(QState::Reached, &prev_space, &prev, &space), q);
    }

    #[test]
    fn oversized_last_two_tables_are_refused() {
        // ENG.R23: a LastTwo table beyond the limit is a config error naming the field;
        // Reached has no limit here.
        assert!(QState::LastTwo.check(100).is_ok());
        assert_eq!(QState::LastTwo.check(1000).unwrap_err().field, "state");
        assert!(QState::Reached.check(1000).is_ok());
    }
}
