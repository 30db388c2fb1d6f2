//! The closed-subset check (§4.4, Fig. 4), called the lens: is the generation's closed
//! subset solvable, and did the learner find the solution?
//!
//! The paper's mechanism is the closed subset (§4.4, §5, Fig. 4): the actions the GA brings
//! fix the interior states the upper agent can reach, and Q-learning searches only that
//! subset. For a generation with space $(S, A)$ the subset is the graph on the Q-table's
//! states $S$ with an edge $s \to s^\prime $ wherever the lower agents realise the move from $s$ to
//! the state of an action leading to $s^\prime $. Breadth-first search from the initial state
//! (state 0) gives
//!
//! * whether the subset holds a path to a goal state (*solvable*), and the fewest moves of
//!   such a path;
//! * the best task progress (e.g. tip height) of any state reachable inside the subset;
//! * and, beside the record's `greedy_goal`, whether the greedy policy of the learned table
//!   follows a solution (it does iff its rollout reaches the goal).
//!
//! The lens asks its own [`MoveOracle`], never the learner's body: its move checks are
//! counted apart (they are not learning steps) and it draws no random number, so a run with
//! the lens equals a run without it in every learning result (test
//! `engine::the_lens_changes_no_learning_result`).

use serde::{Deserialize, Serialize};

use super::space::{Behaviour, Space};

/// Realisability and task facts of a position-controlled body, asked by the lens.
pub trait MoveOracle {
    /// Whether the lower agents realise the move from interior state `from` to `to`.
    fn realised(&mut self, from: &[u8], to: &[u8]) -> bool;
    /// Whether `levels` is a goal state.
    fn is_goal(&self, levels: &[u8]) -> bool;
    /// Task progress of `levels` (higher is better; the handstand's tip height).
    fn progress(&self, levels: &[u8]) -> f64;
}

/// What the lens found in one generation's closed subset (columns of `generations.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SubsetDiagnosis {
    /// A path from the initial state to a goal state exists inside the subset.
    pub subset_solvable: bool,
    /// Fewest moves of such a path (0 if none).
    pub subset_fewest_moves: u32,
    /// States reachable from the initial state inside the subset (the initial state included).
    pub subset_reachable: u32,
    /// Best task progress of a reachable state.
    pub subset_best_progress: f64,
    /// Move tests the lens asked for this generation (memo hits included, so the count
    /// depends only on the subset, not on what earlier generations cached; not learning
    /// steps).
    pub lens_checks: u64,
    /// Q-table entries (state, action) that Q-learning updated in this generation: the
    /// "visited" reading of the size of the Q-table (filled in by the executor, not the
    /// lens; 0 in a record that does not carry it).
    #[serde(default)]
    pub q_visited: u32,
    /// Actions of the Q-table that no episode of this generation used (their fit_u, eq. (5),
    /// is 0; filled in by the executor).
    #[serde(default)]
    pub unused_actions: u32,
}

/// Something that diagnoses a generation; the executor calls it after learning.
pub trait Lens {
    /// The diagnosis of `space`, given the generation's greedy `behaviour`.
    fn diagnose(&mut self, space: &Space, behaviour: &Behaviour) -> SubsetDiagnosis;
}

/// BFS over the closed subset of `space` (module docs), asking `oracle`.
///
/// Edges are tested only from reached states to states not yet reached (in state order), so
/// a subset of $N$ states costs at most $N(N-1)/2$ move checks, most of them memo hits when
/// the population changes little between generations.
pub fn closed_subset(space: &Space, oracle: &mut impl MoveOracle) -> SubsetDiagnosis {
    let n = space.states.len();
    let mut asked = 0u64;
    let mut dist: Vec<Option<u32>> = vec![None; n];
    let mut best = oracle.progress(&space.states[0]);
    let mut goal_at: Option<u32> = oracle.is_goal(&space.states[0]).then_some(0);
    dist[0] = Some(0);
    let mut frontier = vec![0usize];
    let mut depth = 0u32;
    while !frontier.is_empty() {
        depth += 1;
        let mut next = Vec::new();
        for (t, d) in dist.iter_mut().enumerate() {
            if d.is_some() {
                continue;
            }
            if frontier.iter().any(|&f| {
                asked += 1;
                oracle.realised(&space.states[f], &space.states[t])
            }) {
                *d = Some(depth);
                next.push(t);
                best = best.max(oracle.progress(&space.states[t]));
                if goal_at.is_none() && oracle.is_goal(&space.states[t]) {
                    goal_at = Some(depth);
                }
            }
        }
        frontier = next;
    }
    SubsetDiagnosis {
        subset_solvable: goal_at.is_some(),
        subset_fewest_moves: goal_at.unwrap_or(0),
        subset_reachable: dist.iter().filter(|d| d.is_some()).count() as u32,
        subset_best_progress: best,
        lens_checks: asked,
        q_visited: 0,
        unused_actions: 0,
    }
}

/// Where a run lost the task, from its per-generation diagnoses (REPORT.md's diagnosis).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum RunDiagnosis {
    /// No generation's subset was solvable: the GA never brought the needed actions.
    NeverInSubset,
    /// Some subset was solvable, but no greedy policy followed a solution: Q-learning
    /// within a generation missed it.
    InSubsetNotLearned,
    /// Some greedy policy followed a solution, but the last one does not: lost to selection.
    LearnedThenLost,
    /// The last generation's greedy policy follows a solution.
    Kept,
}

impl RunDiagnosis {
    /// The diagnosis of a run from `(subset_solvable, greedy_goal)` per generation, in order.
    pub fn of(generations: &[(bool, bool)]) -> Self {
        if generations.last().is_some_and(|&(_, g)| g) {
            RunDiagnosis::Kept
        } else if generations.iter().any(|&(_, g)| g) {
            RunDiagnosis::LearnedThenLost
        } else if generations.iter().any(|&(s, _)| s) {
            RunDiagnosis::InSubsetNotLearned
        } else {
            RunDiagnosis::NeverInSubset
        }
    }

    /// A short name for CSV files and tables.
    pub fn label(self) -> &'static str {
        match self {
            RunDiagnosis::NeverInSubset => "never in subset",
            RunDiagnosis::InSubsetNotLearned => "in subset, not learned",
            RunDiagnosis::LearnedThenLost => "learned, then lost",
            RunDiagnosis::Kept => "kept",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line of 5 levels on one joint: a move is realised iff it changes the level by at
    /// most 1; level 4 is the goal; progress is the level.
    struct Line(u64);
    impl MoveOracle for Line {
        fn realised(&mut self, from: &[u8], to: &[u8]) -> bool {
            self.0 += 1;
            from[0].abs_diff(to[0]) <= 1
        }
        fn is_goal(&self, levels: &[u8]) -> bool {
            levels[0] == 4
        }
        fn progress(&self, levels: &[u8]) -> f64 {
            f64::from(levels[0])
        }
    }

    #[test]
    fn a_hand_built_subset_with_a_known_answer() {
        // LENS.R1: from [0], actions {1, 2, 3, 4} form the chain 0-1-2-3-4: solvable in 4 moves,
        // all 5 states reachable, best progress 4. Without action 2 the chain breaks after 1:
        // not solvable, 2 states reachable (0 and 1), best progress 1.
        let pop: Vec<Vec<u8>> = [1u8, 2, 3, 4, 4, 1].iter().map(|&l| vec![l]).collect();
        let d = closed_subset(&Space::new(&[0], &pop), &mut Line(0));
        assert!(d.subset_solvable);
        assert_eq!((d.subset_fewest_moves, d.subset_reachable), (4, 5));
        assert_eq!(d.subset_best_progress, 4.0);
        let pop: Vec<Vec<u8>> = [1u8, 3, 4].iter().map(|&l| vec![l]).collect();
        let d = closed_subset(&Space::new(&[0], &pop), &mut Line(0));
        assert!(!d.subset_solvable);
        assert_eq!((d.subset_fewest_moves, d.subset_reachable), (0, 2));
        assert_eq!(d.subset_best_progress, 1.0);
        // Tests from [0] to 1, 3 and 4, then from 1 to 3 and 4.
        assert_eq!(d.lens_checks, 5);
    }

    #[test]
    fn run_diagnosis_order() {
        // LENS.R2: the four outcomes, from (solvable, greedy goal) per generation.
        use RunDiagnosis::*;
        assert_eq!(RunDiagnosis::of(&[(false, false), (false, false)]), NeverInSubset);
        assert_eq!(RunDiagnosis::of(&[(true, false), (false, false)]), InSubsetNotLearned);
        assert_eq!(RunDiagnosis::of(&[(true, true), (true, false)]), LearnedThenLost);
        assert_eq!(RunDiagnosis::of(&[(false, false), (true, true)]), Kept);
    }
}
