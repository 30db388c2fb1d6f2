//! The exploration space of one generation (§4.7) and the greedy behaviour learned on it:
//! what the executor builds every generation and the lens (§4.4) examines.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::body::Levels;

/// The exploration space of one generation: the Q-table's states and actions (§4.7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Space {
    /// States: index 0 is the initial state, then every distinct action state in
    /// lexicographic order (an action equal to the initial state maps to state 0).
    pub states: Vec<Levels>,
    /// Distinct phenotypes of the population, in lexicographic order.
    pub actions: Vec<Levels>,
    /// The state each action leads to when realised (position control: its own levels).
    pub state_of_action: Vec<usize>,
}

impl Space {
    /// The space of `population` from the initial interior state `initial`.
    pub fn new(initial: &[u8], population: &[Levels]) -> Self {
        let distinct: std::collections::BTreeSet<&Levels> = population.iter().collect();
        let actions: Vec<Levels> = distinct.into_iter().cloned().collect();
        let mut states = vec![initial.to_vec()];
        let mut index: BTreeMap<&[u8], usize> = BTreeMap::new();
        index.insert(initial, 0);
        let mut state_of_action = Vec::with_capacity(actions.len());
        for a in &actions {
            let s = match index.get(a.as_slice()) {
                Some(&s) => s,
                None => {
                    states.push(a.clone());
                    index.insert(a.as_slice(), states.len() - 1);
                    states.len() - 1
                }
            };
            state_of_action.push(s);
        }
        Self {
            states,
            actions,
            state_of_action,
        }
    }

    /// Index of the action whose phenotype is `levels`.
    pub fn action_index(&self, levels: &[u8]) -> Option<usize> {
        self.actions.binary_search_by(|a| a.as_slice().cmp(levels)).ok()
    }
}

/// A greedy rollout of the learned policy from the initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Behaviour {
    /// Interior states visited, the initial state first.
    pub states: Vec<Levels>,
    /// Task reward of each step.
    pub rewards: Vec<f64>,
    /// Whether it reached the goal.
    pub reached_goal: bool,
    /// Whether it ended in a penalty (the last desired state was not realised; it is not in
    /// `states`).
    pub penalised: Option<Levels>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn space_dedupes_and_maps_initial() {
        // ENG.R1: population {[1,0], [0,0], [1,0], [2,2]} from initial [0,0]: actions are the
        // 3 distinct phenotypes in lexicographic order; [0,0] is the initial state (0).
        let pop = vec![vec![1u8, 0], vec![0, 0], vec![1, 0], vec![2, 2]];
        let s = Space::new(&[0, 0], &pop);
        assert_eq!(s.actions, vec![vec![0u8, 0], vec![1, 0], vec![2, 2]]);
        assert_eq!(s.states, vec![vec![0u8, 0], vec![1, 0], vec![2, 2]]);
        assert_eq!(s.state_of_action, vec![0, 1, 2]);
        assert_eq!(s.action_index(&[2, 2]), Some(2));
        assert_eq!(s.action_index(&[3, 3]), None);
    }
}
