//! The learners of the body-image measurement (the paper's title claim; the reproduction
//! is the harness's `reproductions::bodyimage`): QDSEGA and the learners it is measured against,
//! on the handstand arm as it grows from 2 to 10 links, each behind the same [`Learner`]
//! trait and the same budgeted environment.
//!
//! One role per file:
//!
//! * [`limit`] — the arms and their torque limit, one rule for every number of links;
//! * [`env`](mod@env) — the environment every learner sees: the body behind a step meter (the
//!   budget accounting) and the task behind a goal watch;
//! * [`sparse`] — the sparse Q-table of the tabular learners (unvisited entries are 0);
//! * [`learner`] — the [`learner::Learner`] trait and what a run returns;
//! * [`tabular`] — tabular Q-learning over an action space: (b) all desired states (body
//!   image, no structuring) and (c) unit joint steps (no body image);
//! * [`random`] — (d) random desired states, the floor;
//! * [`torque`] — (e) the snake with no lower agents: tabular Q-learning over joint torques;
//! * [`torque_ga`] — (f) the same with QDSEGA's GA structuring its torque actions;
//! * [`policy`] — the linear torque policy of the learners without a body image: its
//!   observation, its clipped action, one episode;
//! * [`policy_run`] — a policy learner's budget in simulated seconds, learning curve and
//!   outcome;
//! * [`ars`] — Augmented Random Search (V2-t) on that policy;
//! * [`cma`] — CMA-ES (the `cmaes` crate) on that policy;
//! * [`policy_arm`] — a round-3 arm of either on the round-2 snake, and the row of one run;
//! * [`snake`] — the round-2 snake runs: QDSEGA with its PD agents and (e), (f) on N-link
//!   snakes under one per-N rule;
//! * [`qdsega`] — (a) QDSEGA as shipped, the engine behind the same trait;
//! * [`confounds`] — opt-in variants that remove the learners' confounds: (b) exploring with
//!   QDSEGA's first-population distribution, QDSEGA with a uniform one, every terminal
//!   transition shaped alike;
//! * [`diagnosis`] — what the shared reward pays along a known solution, to the goal or
//!   ending in a penalty part way.

pub mod ars;
pub mod cma;
pub mod confounds;
pub mod diagnosis;
pub mod env;
pub mod learner;
pub mod limit;
pub mod policy;
pub mod policy_arm;
pub mod policy_run;
pub mod qdsega;
pub mod random;
pub mod snake;
pub mod sparse;
pub mod tabular;
pub mod torque;
pub mod torque_ga;

pub use learner::{Learner, LearnerKind, LearnerOutcome};
