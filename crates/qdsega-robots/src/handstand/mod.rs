//! The handstand of a 10-link manipulator (paper §6): the arm and its lower agents, the
//! task, the lens on the closed subset, and what the arm allows at all.
//!
//! * [`arm`] — statics and stepping-motor moves (Fig. 5);
//! * [`body`] — the lower agents ([`body::ArmBody`]) and the task ([`body::Handstand`]);
//! * [`lens`] — the closed-subset check (§4.4) of a handstand run;
//! * [`planner`] — the feasibility witness: a realisable handstand under a limit;
//! * [`critical`] — bounds on the critical limit (the weakest actuators that still allow
//!   it);
//! * [`graph`] — reduced arms exhaustively: every configuration, every move, the exact
//!   fewest moves;
//! * [`work`] — the simulation work done, counted (so a test can show that code which
//!   must only format ran none).

pub mod arm;
pub mod body;
pub mod critical;
pub mod graph;
pub mod lens;
pub mod planner;
pub mod work;
