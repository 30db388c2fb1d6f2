//! What a run checks before it starts: its parameters, the [`Body`] contract, and (for a
//! resumed run) that the saved state fits both; [`QdsegaError`] names what is wrong.
//!
//! The generation loop indexes levels, tables and populations without further checks, so
//! everything it relies on from outside is checked here, once, when the run is made.

use super::body::{Body, Levels};
use super::params::{QInit, QdsegaParams};
use super::record::RunState;
use crate::config::{clip, RangeError, Validate};

/// The most levels a joint may have: a level is a `u8`.
pub const MAX_LEVELS: usize = 256;

/// Why a run could not be made (`Qdsega::new`, `Qdsega::resume`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QdsegaError {
    /// A parameter out of range (the error names the field).
    #[error(transparent)]
    Params(#[from] RangeError),
    /// [`Body::levels`] outside 1..=256 (a level is a `u8`, so more levels would wrap).
    #[error("Body::levels() is {0}, outside 1..={MAX_LEVELS}: a level is a u8")]
    Levels(usize),
    /// [`Body::initial`] gives levels of the wrong length or out of range.
    #[error(
        "Body::initial() gives {} levels {}; the body has {n_joints} joints with levels 0..{levels}",
        initial.len(),
        clip(&format!("{initial:?}"), 80)
    )]
    Initial {
        /// The levels it gives.
        initial: Levels,
        /// [`Body::n_joints`].
        n_joints: usize,
        /// [`Body::levels`].
        levels: usize,
    },
    /// A saved population of another size than `ga.population`.
    #[error("the saved run state has {len} individuals; ga.population is {expected}")]
    Population {
        /// Individuals in the saved state.
        len: usize,
        /// `ga.population`.
        expected: usize,
    },
    /// A saved individual that is not an action of this body.
    #[error(
        "individual {index} of the saved population has {} levels {}; the body has {n_joints} joints with levels 0..{levels}",
        individual.len(),
        clip(&format!("{individual:?}"), 80)
    )]
    Individual {
        /// Its place in the population.
        index: usize,
        /// Its levels.
        individual: Levels,
        /// [`Body::n_joints`].
        n_joints: usize,
        /// [`Body::levels`].
        levels: usize,
    },
    /// A saved previous table (`QInit::Inherit`) that does not fit its own space.
    #[error(
        "the saved previous Q-table is {n_states} × {n_actions}; its space needs {expected_states} × {expected_actions}"
    )]
    Carried {
        /// Its states.
        n_states: usize,
        /// Its actions.
        n_actions: usize,
        /// The table states its space has (`learning.state`).
        expected_states: usize,
        /// The actions its space has.
        expected_actions: usize,
    },
}

/// The parameters' ranges ([`Validate`]) and the [`Body`] contract: `levels()` in
/// 1..=256 and an initial state of one level per joint, each below `levels()`.
pub fn check_new<B: Body>(body: &B, params: &QdsegaParams) -> Result<(), QdsegaError> {
    params.validate()?;
    let levels = body.levels();
    if !(1..=MAX_LEVELS).contains(&levels) {
        return Err(QdsegaError::Levels(levels));
    }
    let (initial, _) = body.initial();
    if !is_action(body, &initial) {
        return Err(QdsegaError::Initial {
            initial,
            n_joints: body.n_joints(),
            levels,
        });
    }
    Ok(())
}

/// [`check_new`], and a saved `state` that fits: `ga.population` individuals (up to
/// `ga.grow`'s `max` with a growing population), each an
/// action of the body, and with `QInit::Inherit` a previous table of its space's size.
pub fn check_resume<B: Body>(body: &B, params: &QdsegaParams, state: &RunState) -> Result<(), QdsegaError> {
    check_new(body, params)?;
    let sizes = params.ga.population..=params.ga.grow.map_or(params.ga.population, |g| g.max);
    if !sizes.contains(&state.population.len()) {
        return Err(QdsegaError::Population {
            len: state.population.len(),
            expected: params.ga.population,
        });
    }
    if let Some((index, individual)) = state.population.iter().enumerate().find(|(_, g)| !is_action(body, g)) {
        return Err(QdsegaError::Individual {
            index,
            individual: individual.clone(),
            n_joints: body.n_joints(),
            levels: body.levels(),
        });
    }
    if let (QInit::Inherit, Some((space, q))) = (params.learning.q_init, &state.carried) {
        let expected = (params.learning.state.count(space.states.len()), space.actions.len());
        if (q.n_states(), q.n_actions()) != expected {
            return Err(QdsegaError::Carried {
                n_states: q.n_states(),
                n_actions: q.n_actions(),
                expected_states: expected.0,
                expected_actions: expected.1,
            });
        }
    }
    Ok(())
}

/// Whether `levels` is a desired state of `body`: one level per joint, each below
/// `levels()`.
fn is_action<B: Body>(body: &B, levels: &[u8]) -> bool {
    levels.len() == body.n_joints() && levels.iter().all(|&l| usize::from(l) < body.levels())
}
