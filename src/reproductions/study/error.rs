//! Why the study cannot be planned or judged.

/// An error of the study.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StudyError {
    /// The recorded config's first-reading base is not this build's.
    #[error("the recorded study ran on another paper-literal base than this build's")]
    OtherBase,
    /// `reduced.csv` holds no row.
    #[error("reduced.csv has no row")]
    NoReducedRow,
    /// `round2.chosen` names no screening arm.
    #[error("round2.chosen `{0}` is not a screening arm")]
    ChosenNotScreening(String),
}
