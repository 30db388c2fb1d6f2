//! Why the reachable reproduction cannot be configured or judged.

use std::path::PathBuf;

/// An error of the reachable reproduction.
#[derive(Debug, thiserror::Error)]
pub enum ReachableError {
    /// `--seed` names a figure seed, and reachable has none of its own.
    #[error(
        "reachable has no figure seed of its own (it checks the handstand config's figure run); --seed does not apply"
    )]
    NoFigureSeed,
    /// `summary.ron` cannot be read back.
    #[error("{}: unreadable: {source}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// What RON found.
        source: ron::error::SpannedError,
    },
}
