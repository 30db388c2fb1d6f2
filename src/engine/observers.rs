//! Standard observers of the generation loop: progress display and checkpoints.

use std::io::IsTerminal;
use std::path::PathBuf;

use super::executor::{GenerationOutcome, Observer, ObserverError, RunState};
use crate::io::write_atomic;

/// Shows progress: a bar when stderr is a terminal, otherwise one plain line per
/// generation.
pub struct Progress {
    label: String,
    bar: Option<indicatif::ProgressBar>,
    quiet: bool,
}

impl Progress {
    /// Progress of `generations` generations, labelled `label`; `quiet` prints nothing.
    pub fn new(label: &str, generations: usize, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(generations as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg}") {
                b.set_style(style);
            }
            b.set_prefix(label.to_owned());
            b
        });
        Self {
            label: label.to_owned(),
            bar,
            quiet,
        }
    }
}

impl Observer for Progress {
    fn observe(&mut self, outcome: &GenerationOutcome, _state: &RunState) -> Result<(), ObserverError> {
        let r = &outcome.record;
        let msg = format!(
            "gain {:.4}  Q-table {}×{} = {}  penalties {}  goal episodes {}",
            r.gain, r.q_states, r.q_actions, r.q_size, r.penalties, r.goal_episodes
        );
        match &self.bar {
            Some(b) => {
                b.set_message(msg);
                b.inc(1);
            }
            None if !self.quiet => eprintln!("{} generation {}: {msg}", self.label, r.generation),
            None => {}
        }
        Ok(())
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// A saved run with the tag of what it belongs to (a digest of the config and the seed).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tagged {
    /// What the run belongs to.
    pub tag: String,
    /// The state after the last generation run.
    pub state: RunState,
}

/// Saves the resumable [`RunState`] after every generation, atomically, with `tag` (what it
/// belongs to), so that a resume can refuse a state of another config or seed.
pub struct TaggedCheckpoint {
    /// Where the state is written.
    pub path: PathBuf,
    /// What the run belongs to.
    pub tag: String,
}

impl Observer for TaggedCheckpoint {
    fn observe(&mut self, _outcome: &GenerationOutcome, state: &RunState) -> Result<(), ObserverError> {
        let saved = Tagged {
            tag: self.tag.clone(),
            state: state.clone(),
        };
        let text = ron::ser::to_string_pretty(&saved, ron::ser::PrettyConfig::default())
            .map_err(|e| ObserverError(Box::new(e)))?;
        write_atomic(&self.path, text.as_bytes()).map_err(|e| ObserverError(Box::new(e)))
    }
}
