//! # qdsega-robots
//!
//! The robots of Ito & Matsuno's paper as bodies of the [`qdsega`] engine, their
//! independent checks, and the learners QDSEGA is measured against.
//!
//! # Layers
//!
//! A module imports only from its own layer or those below, and no two modules import each
//! other; the crate itself depends only on the library [`qdsega`] (and Clarabel, and the
//! `cmaes` crate for one learner).
//!
//! 0. **Foundation** — [`codes`] (level vectors as numbers) and [`work`] (the simulation
//!    work done, counted by kind on every thread, which lets a test show that a writer
//!    simulates nothing).
//! 1. **Robots** — [`handstand`] (the 10-link manipulator of §6: statics, stepping-motor
//!    moves, its lower agents, the feasibility witness and the critical limit) and
//!    [`snake`] (the N-link snake robot of §7: dynamics, PD lower agents under each
//!    realisation rule, gaits, what limits the gait).
//! 2. **Checks** — [`crosscheck`]: the independent LP and SOCP check, solved with
//!    Clarabel, of the handstand arm's torque rule.
//! 3. **Learners** — [`bodyimage`]: the learners of the body-image measurement (QDSEGA,
//!    tabular Q-learning with and without the body image, random search, learners on the
//!    snake's joint torques) and their budgeted environments.

// Every public item says what it is (CI denies warnings, so a missing doc comment fails it).
#![warn(missing_docs)]

pub mod bodyimage;
pub mod codes;
pub mod crosscheck;
pub mod handstand;
pub mod snake;
pub mod work;
