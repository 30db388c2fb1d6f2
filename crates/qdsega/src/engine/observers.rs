//! Observers of the generation loop: the trait [`Observer`], and the two the engine ships,
//! [`Progress`] (a log line per generation) and [`Checkpoint`].
//!
//! An observer sees every generation's outcome and the run state after it, may see the
//! body as the generation left it, and may ask the run to stop before its next generation;
//! it only reads, so a watched run learns exactly what an unwatched one does.
//!
//! Checkpoints, as argmin keeps them: an observer saves the resumable [`RunState`] after
//! every generation, with what the body must keep for the rest of the run to be the same
//! (the snake's memo of simulated moves, whose size is a result), and the same value loads
//! it back. A saved run carries a tag (a digest of what it belongs to), so that a resume can
//! refuse a state of another config or seed.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::record::{GenerationOutcome, RunState};
use crate::io::{read_text, write_atomic};

/// Watches the generation loop of a run on a body of type `B` (writers, budgets, a
/// learner's own accounting, checkpoints), as argmin's observers watch its executor.
///
/// Every method has a default that does nothing, so an observer writes only what it needs:
/// [`Observer::observe`] for what a generation produced, [`Observer::observe_body`] when it
/// must read the body too (a checkpoint keeping the body's memo), [`Observer::stop`] to end
/// the run early. An observer that does not look at the body implements `Observer<B>` for
/// every `B`:
///
/// ```
/// use qdsega::prelude::*;
///
/// /// Counts the generations that reached the goal.
/// struct Goals(usize);
///
/// impl<B> Observer<B> for Goals {
///     fn observe(&mut self, outcome: &GenerationOutcome, _next: &RunState) -> Result<(), ObserverError> {
///         self.0 += usize::from(outcome.record.greedy_goal);
///         Ok(())
///     }
/// }
/// ```
pub trait Observer<B> {
    /// Called after every generation with its outcome and the run state *after* it (the
    /// next population), from which the run can be resumed. Default: nothing.
    fn observe(&mut self, _outcome: &GenerationOutcome, _state: &RunState) -> Result<(), ObserverError> {
        Ok(())
    }

    /// Called right after [`Observer::observe`], with the body as the generation left it.
    /// Default: nothing.
    fn observe_body(
        &mut self,
        _outcome: &GenerationOutcome,
        _state: &RunState,
        _body: &B,
    ) -> Result<(), ObserverError> {
        Ok(())
    }

    /// Whether the run should stop before its next generation (a budget spent, a goal
    /// reached); asked before every generation, the first included. Default: never.
    fn stop(&self, _state: &RunState) -> bool {
        false
    }
}

/// An observer's failure (e.g. a writer's I/O error); it stops the run.
#[derive(Debug, thiserror::Error)]
#[error("observer failed: {0}")]
pub struct ObserverError(#[from] pub Box<dyn std::error::Error + Send + Sync>);

/// Logging: one line per generation written to `out` (e.g. [`std::io::stderr`]): the
/// generation, its gain (task reward per learning step, §6.3), the Q-table's size
/// N_s × N_a, the penalties of its learning episodes and whether the greedy rollout reached
/// the goal. It reads the record only, so it changes no result.
///
/// ```text
/// generation   3: gain 0.0123  Q-table 12 × 11 = 132  penalties 40  greedy goal: yes
/// ```
#[derive(Debug)]
pub struct Progress<W> {
    out: W,
}

impl<W: Write> Progress<W> {
    /// A log written to `out`.
    pub fn new(out: W) -> Self {
        Self { out }
    }

    /// The writer back (e.g. the `Vec<u8>` a test logged into).
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<B, W: Write> Observer<B> for Progress<W> {
    fn observe(&mut self, outcome: &GenerationOutcome, _state: &RunState) -> Result<(), ObserverError> {
        let r = &outcome.record;
        writeln!(
            self.out,
            "generation {:3}: gain {:.4}  Q-table {} × {} = {}  penalties {}  greedy goal: {}",
            r.generation,
            r.gain,
            r.q_states,
            r.q_actions,
            r.q_size,
            r.penalties,
            if r.greedy_goal { "yes" } else { "no" }
        )
        .map_err(|e| ObserverError(Box::new(e)))
    }
}

/// A saved run: its tag, the state after the last generation saved, and what was kept of
/// the body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Saved<M> {
    /// What the run belongs to.
    pub tag: String,
    /// The state after the last generation saved.
    pub state: RunState,
    /// What the body keeps (`()` for a body without a memo worth keeping).
    pub body: M,
}

/// Saves the run to `path` after every generation before generation `until` (a run whose
/// last generation's outcome is part of its result saves every one but the last, so that a
/// resume repeats it), keeping `keep(body)`.
pub struct Checkpoint<F> {
    path: PathBuf,
    tag: String,
    until: usize,
    keep: F,
}

/// Why a checkpoint could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file cannot be read.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
    /// The file is not a saved run.
    #[error("{path}: cannot resume: {message}")]
    Unreadable {
        /// The checkpoint.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// It belongs to another config or seed.
    #[error("{0}: the checkpoint belongs to another config or seed; run without --resume to start over")]
    Foreign(PathBuf),
}

impl<F> Checkpoint<F> {
    /// A checkpoint at `path` of the run tagged `tag`, saved after every generation
    /// `g < until`, keeping `keep(body)`.
    pub fn new(path: &Path, tag: &str, until: usize, keep: F) -> Self {
        Self {
            path: path.to_path_buf(),
            tag: tag.to_owned(),
            until,
            keep,
        }
    }

    /// The saved run, if the file is there; refused if it belongs to another tag.
    pub fn load<M: DeserializeOwned>(&self) -> Result<Option<Saved<M>>, CheckpointError> {
        if !self.path.exists() {
            return Ok(None);
        }
        let text = read_text(&self.path)?;
        let saved: Saved<M> = ron::from_str(&text).map_err(|e| CheckpointError::Unreadable {
            path: self.path.clone(),
            message: e.to_string(),
        })?;
        if saved.tag != self.tag {
            return Err(CheckpointError::Foreign(self.path.clone()));
        }
        Ok(Some(saved))
    }
}

impl<B, M: Serialize, F: Fn(&B) -> M> Observer<B> for Checkpoint<F> {
    fn observe_body(&mut self, _outcome: &GenerationOutcome, state: &RunState, body: &B) -> Result<(), ObserverError> {
        if state.generation >= self.until {
            return Ok(());
        }
        let saved = Saved {
            tag: self.tag.clone(),
            state: state.clone(),
            body: (self.keep)(body),
        };
        let text = ron::ser::to_string(&saved).map_err(|e| ObserverError(Box::new(e)))?;
        write_atomic(&self.path, text.as_bytes()).map_err(|e| ObserverError(Box::new(e)))
    }
}
