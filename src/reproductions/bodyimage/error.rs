//! Why the body-image measurement cannot be planned.

/// An error of the body-image measurement.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BodyImageError {
    /// The handstand config's exploration is not ε-greedy.
    #[error("the handstand config's exploration must be EpsilonGreedy: learners (b) and (c) share its ε")]
    NotEpsilonGreedy,
    /// The recorded run's handstand config is not this build's.
    #[error("the recorded bodyimage run used another handstand config than this build's")]
    OtherHandstandConfig,
}
