//! The two roles a robot plays for the upper agent: its body (the lower agents) and its task.
//!
//! An *action* of the upper agent is a desired interior state: one discrete level per joint
//! (paper §4.4). The [`Body`] tries to realise it from the current state — the lower agents
//! of §4.3 — and either reports the new physical state or a penalty (the incomplete body
//! image of §5). The [`Task`] says what the move was worth and whether the goal is reached.

/// A desired (or realised) interior state: one level index per joint.
pub type Levels = Vec<u8>;

/// What the lower agents report back for one desired state.
#[derive(Debug, Clone, PartialEq)]
pub enum MoveResult<P> {
    /// Every joint reached its desired level; `P` is the new physical state (interior and
    /// exterior).
    Realised(P),
    /// Some lower agent could not realise its desired state: the upper agent is penalised
    /// and the trial ends.
    Penalty,
}

/// The body driven by the lower agents.
pub trait Body {
    /// The full physical state during a trial (interior and exterior): for the quasi-static
    /// arm just the configuration, for the snake also position, heading and velocities.
    type Physical: Clone;

    /// Number of joints (genes of an action).
    fn n_joints(&self) -> usize;

    /// Number of discrete levels per joint; a level is `0..levels()`.
    fn levels(&self) -> usize;

    /// The state every trial starts from: its levels and its physical state.
    fn initial(&self) -> (Levels, Self::Physical);

    /// The lower agents try to move the body from `physical` (at interior state `current`)
    /// to the interior state `desired`.
    fn try_move(&mut self, current: &[u8], physical: &Self::Physical, desired: &[u8]) -> MoveResult<Self::Physical>;
}

/// A reward split into the task's own reward and a shaping term.
///
/// The learner receives the sum; the paper's *gain* (average reward per step, §6.3) counts
/// only `task`, so that shaping cannot make an unsolved task look solved.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reward {
    /// The task's reward for this step.
    pub task: f64,
    /// An auxiliary (e.g. potential-based) shaping reward.
    pub shaping: f64,
}

impl Reward {
    /// What the Q-learning update receives.
    pub fn total(self) -> f64 {
        self.task + self.shaping
    }
}

/// The task the upper agent learns on a body.
pub trait Task<B: Body + ?Sized> {
    /// The reward for the realised move `from` → `to` (physical states; `to_levels` is the
    /// interior state reached).
    fn reward(&self, from: &B::Physical, to: &B::Physical, to_levels: &[u8]) -> Reward;

    /// Whether the trial has reached the goal (it then ends).
    fn is_goal(&self, levels: &[u8], physical: &B::Physical) -> bool;

    /// A shaping term added to the learner's penalty when a move from `from` (at interior
    /// state `from_levels`) is penalised. Default 0: the penalty alone, as the paper's
    /// §4.3 has it (a task may shape every terminal transition alike; REPORT.md, audit 23).
    fn penalty_shaping(&self, _from: &B::Physical, _from_levels: &[u8]) -> f64 {
        0.0
    }
}
