//! Why the handstand's rows cannot be judged.

/// An error of the handstand reproduction.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum HandstandError {
    /// `runs.csv` holds no row of role `figure`.
    #[error("runs.csv has no figure run")]
    NoFigureRun,
}
