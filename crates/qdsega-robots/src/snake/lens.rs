//! The snake's lens: does a generation's closed subset hold a full wave, and does the
//! learner's greedy behaviour wind?
//!
//! The handstand's lens (`engine::lens`) asks whether the subset the GA brought holds a
//! path to the goal. The snake has no goal state; what S2 declares is *winding*: every
//! joint's desired angle changes sign (zeros skipped) at least `min_changes` times over the
//! behaviour. So for a generation's space $(S, A)$ the lens searches, breadth first from the
//! initial state, the realisable paths of at most `horizon` moves through the subset (a
//! move $c \to a$ for every action $a$, realised by the learner's model of the lower agents:
//! the memoised reset move of `rule::RuleBody`, whose verdict under rule (c) also depends on
//! the state before $c$) and reports the fewest moves of a path along which every joint
//! changes sign `min_changes` times ([`WindingDiagnosis::winding_moves`]). A search state is
//! (previous state, current state, and per joint the last non-zero sign and the sign
//! changes so far, capped at `min_changes`); a state reached again later is dominated, so
//! the first visit is kept. It also reports how many joints have levels of both signs among
//! the reachable states (a necessary condition) and the greedy behaviour's fewest sign
//! changes.
//!
//! Over a run, [`RunDiagnosis::of`] on (subset winds, greedy winds) per generation says
//! where winding was lost: never in a subset, in a subset but not learned, learned then
//! lost, or kept; [`lost_at`] gives the first generation after the last whose subset held a
//! winding path. The lens has its own body and memo and draws no random number: it changes
//! no learning result.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use super::body::MoveExecution;
use super::lower::Realisation;
use super::rule::RuleBody;
use qdsega::engine::lens::RunDiagnosis;
use qdsega::engine::{Behaviour, Levels, Space};

/// Most joints the lens packs (4 bits each in a `u64`).
pub const MAX_LENS_JOINTS: usize = 16;

/// What the lens found in one generation (columns of `examples/snake_round2.rs`'s generation rows).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WindingDiagnosis {
    /// Interior states of the subset reachable from the initial state (itself included).
    pub reachable: u32,
    /// Joints with levels of both signs among the reachable states.
    pub both_sides: u32,
    /// Fewest moves of a realisable path in the subset that winds (`None`: no such path
    /// within the horizon).
    pub winding_moves: Option<u32>,
    /// Fewest sign changes of a joint's desired angle in the generation's greedy behaviour.
    pub greedy_fewest_sign_changes: u32,
    /// Move checks the lens asked (memo hits included).
    pub lens_checks: u64,
}

impl WindingDiagnosis {
    /// Whether the subset holds a winding path.
    pub fn subset_winds(&self) -> bool {
        self.winding_moves.is_some()
    }
}

/// The sign of a level's angle: 0 (zero), 1 (positive), 2 (negative).
fn sign_code(body: &RuleBody, level: u8) -> u64 {
    let a = body.levels.angle(level);
    if a > 0.0 {
        1
    } else if a < 0.0 {
        2
    } else {
        0
    }
}

/// The sign state after desired levels `to`: per joint 2 bits of last sign, 2 bits of
/// changes (capped at `cap`).
fn advance(body: &RuleBody, signs: u64, to: &[u8], cap: u64) -> u64 {
    let mut out = signs;
    for (j, &l) in to.iter().enumerate() {
        let s = sign_code(body, l);
        if s == 0 {
            continue;
        }
        let shift = 4 * j as u64;
        let (last, count) = ((out >> shift) & 3, (out >> (shift + 2)) & 3);
        let count = if last != 0 && last != s {
            (count + 1).min(cap)
        } else {
            count
        };
        out = (out & !(15 << shift)) | ((s | (count << 2)) << shift);
    }
    out
}

fn winds(signs: u64, n_joints: usize, cap: u64) -> bool {
    (0..n_joints).all(|j| (signs >> (4 * j + 2)) & 3 >= cap)
}

/// Sign changes of each joint over a sequence of desired levels (zeros skipped).
pub fn level_sign_changes(body: &RuleBody, seq: &[Levels]) -> Vec<usize> {
    let nj = body.model.n_joints();
    (0..nj)
        .map(|j| {
            let s: Vec<u64> = seq.iter().map(|l| sign_code(body, l[j])).filter(|&c| c != 0).collect();
            s.windows(2).filter(|w| w[0] != w[1]).count()
        })
        .collect()
}

/// The lens of one run: a reset-model body with its own memo (module docs).
pub struct WindingLens {
    body: RuleBody,
    horizon: usize,
    min_changes: usize,
    checks: u64,
}

impl WindingLens {
    /// A lens judging moves by `body`'s rule in its reset model (the body's execution is
    /// replaced; its memo starts empty), paths of at most `horizon` moves, winding = every
    /// joint `min_changes` sign changes (at most 3, for at most [`MAX_LENS_JOINTS`] joints).
    ///
    /// # Errors
    /// A message when `min_changes` or the joints exceed what the lens packs.
    pub fn new(body: &RuleBody, horizon: usize, min_changes: usize) -> Result<Self, String> {
        if min_changes > 3 || body.model.n_joints() > MAX_LENS_JOINTS {
            return Err(format!(
                "the winding lens packs at most {MAX_LENS_JOINTS} joints and 3 sign changes \
                 (got {} joints, {min_changes})",
                body.model.n_joints()
            ));
        }
        Ok(Self {
            body: body.with_execution(MoveExecution::RestToRest),
            horizon,
            min_changes,
            checks: 0,
        })
    }

    fn realised(&mut self, prev: &[u8], cur: &[u8], to: &[u8]) -> bool {
        self.checks += 1;
        self.body.canonical_move(prev, cur, to).is_some()
    }

    /// The diagnosis of `space` and its greedy `behaviour`.
    pub fn diagnose(&mut self, space: &Space, behaviour: &Behaviour) -> WindingDiagnosis {
        let before = self.checks;
        let n = space.states.len();
        let nj = self.body.model.n_joints();
        let cap = self.min_changes as u64;
        // Under (a) and (b) a move does not depend on the state before: collapse it.
        let uses_previous = matches!(self.body.lower.realisation, Realisation::Streamed { .. });
        let mut seen: BTreeSet<(usize, usize, u64)> = BTreeSet::new();
        let mut reached = vec![false; n];
        reached[0] = true;
        let mut frontier = vec![(0usize, 0usize, 0u64)];
        seen.insert(frontier[0]);
        let mut winding_moves = (cap == 0).then_some(0);
        for depth in 1..=self.horizon as u32 {
            let mut next = Vec::new();
            for &(p, c, signs) in &frontier {
                for (a, action) in space.actions.iter().enumerate() {
                    let t = space.state_of_action[a];
                    if !self.realised(&space.states[p], &space.states[c], action) {
                        continue;
                    }
                    reached[t] = true;
                    let s2 = advance(&self.body, signs, action, cap);
                    if winding_moves.is_none() && winds(s2, nj, cap) {
                        winding_moves = Some(depth);
                    }
                    let key = (if uses_previous { c } else { t }, t, s2);
                    if seen.insert(key) {
                        next.push(key);
                    }
                }
            }
            if next.is_empty() || winding_moves.is_some() && reached.iter().all(|&r| r) {
                break;
            }
            frontier = next;
        }
        let reach: Vec<&Levels> = (0..n).filter(|&i| reached[i]).map(|i| &space.states[i]).collect();
        let both_sides = (0..nj)
            .filter(|&j| {
                let codes: BTreeSet<u64> = reach.iter().map(|l| sign_code(&self.body, l[j])).collect();
                codes.contains(&1) && codes.contains(&2)
            })
            .count() as u32;
        let greedy = level_sign_changes(&self.body, &behaviour.states[1..]);
        WindingDiagnosis {
            reachable: reach.len() as u32,
            both_sides,
            winding_moves,
            greedy_fewest_sign_changes: greedy.iter().copied().min().unwrap_or(0) as u32,
            lens_checks: self.checks - before,
        }
    }

    /// Whether a greedy behaviour winds (every joint at least `min_changes` sign changes).
    pub fn greedy_winds(&self, d: &WindingDiagnosis) -> bool {
        d.greedy_fewest_sign_changes as usize >= self.min_changes
    }
}

/// Where a run lost winding, from its generations' diagnoses and whether each greedy
/// behaviour wound.
pub fn run_diagnosis(gens: &[(WindingDiagnosis, bool)]) -> RunDiagnosis {
    let pairs: Vec<(bool, bool)> = gens.iter().map(|(d, g)| (d.subset_winds(), *g)).collect();
    RunDiagnosis::of(&pairs)
}

/// The first generation (1-based) after the last whose subset held a winding path, `None`
/// if the last one holds it or none ever did.
pub fn lost_at(gens: &[WindingDiagnosis]) -> Option<usize> {
    let last = gens.iter().rposition(WindingDiagnosis::subset_winds)?;
    (last + 1 < gens.len()).then_some(last + 2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::snake::body::JointLevels;
    use crate::snake::dynamics::{SnakeModel, SnakeParams};
    use crate::snake::lower::LowerAgentParams;

    fn body() -> RuleBody {
        RuleBody::new(
            SnakeModel::new(&SnakeParams::default()).unwrap(),
            LowerAgentParams::default(),
            JointLevels::default(),
            MoveExecution::RestToRest,
        )
    }

    fn behaviour(states: Vec<Levels>) -> Behaviour {
        Behaviour {
            states,
            rewards: Vec::new(),
            reached_goal: false,
            penalised: None,
        }
    }

    #[test]
    fn a_subset_with_a_full_wave_winds_and_a_one_sided_one_does_not() {
        // SNL.R1: the actions of a 4-move wave (every joint ±40°) form a winding path (two
        // sign changes per joint take at most 4 moves beyond the first); with every
        // negative level of joint 3 removed, no path winds and only 3 joints have both signs.
        let b = body();
        let wave = vec![vec![3u8, 5, 3, 1], vec![5, 3, 1, 3], vec![3, 1, 3, 5], vec![1, 3, 5, 3]];
        let space = Space::new(&[3, 3, 3, 3], &wave);
        let mut lens = WindingLens::new(&b, 20, 2).unwrap();
        let d = lens.diagnose(&space, &behaviour(vec![vec![3; 4]]));
        assert!(d.subset_winds(), "{d:?}");
        assert!(d.winding_moves.unwrap() <= 6, "{d:?}");
        assert_eq!((d.reachable, d.both_sides), (5, 4));
        let one_sided: Vec<Levels> = wave.iter().map(|l| vec![l[0], l[1], l[2].max(3), l[3]]).collect();
        let space = Space::new(&[3, 3, 3, 3], &one_sided);
        let d = lens.diagnose(&space, &behaviour(vec![vec![3; 4]]));
        assert!(!d.subset_winds(), "{d:?}");
        assert_eq!(d.both_sides, 3);
    }

    #[test]
    fn sign_changes_skip_zeros_as_s2_counts_them() {
        // SNL.R2: levels 5, 3 (0°), 1, 3, 5 of one joint: +, −, + (zeros skipped): 2 changes;
        // the lens's packed count agrees and caps at 2.
        let b = body();
        let seq: Vec<Levels> = [5u8, 3, 1, 3, 5].iter().map(|&l| vec![l, 3, 3, 3]).collect();
        assert_eq!(level_sign_changes(&b, &seq)[0], 2);
        let mut signs = 0;
        for l in &seq {
            signs = advance(&b, signs, l, 2);
        }
        assert_eq!((signs >> 2) & 3, 2);
        assert!(!winds(signs, 4, 2));
        assert!(winds(signs, 1, 2));
    }

    #[test]
    fn run_diagnosis_and_loss() {
        // SNL.R3: a subset that winds in generations 1–2 and not 3 was lost at generation 3;
        // with no greedy winding that is "in subset, not learned".
        let d = |w: Option<u32>| WindingDiagnosis {
            reachable: 1,
            both_sides: 0,
            winding_moves: w,
            greedy_fewest_sign_changes: 0,
            lens_checks: 0,
        };
        let gens = [d(Some(5)), d(Some(6)), d(None)];
        assert_eq!(lost_at(&gens), Some(3));
        assert_eq!(lost_at(&gens[..2]), None);
        assert_eq!(lost_at(&[d(None)]), None);
        let with: Vec<_> = gens.iter().map(|g| (*g, false)).collect();
        assert_eq!(run_diagnosis(&with), RunDiagnosis::InSubsetNotLearned);
    }
}
