//! What a snake run costs on one core ([`qdsega_runset::Run::cost`]): the moves it
//! simulates, each of `n_steps` RK4 steps of about 3 µs on the 5-link model (growing with
//! the square of the links), and the learning steps it takes, each about 8 µs beside any
//! move it simulates (the Q-table, the GA and, on the reset model, the memo's lookup and
//! the carried pose). The learning steps are what a large `episodes` costs: on the reset
//! model the moves simulated stop growing once the memo holds every pair of the tables.

use qdsega_robots::snake::diagnosis::DiagnosisParams;
use qdsega_robots::snake::dynamics::SnakeParams;
use qdsega_robots::snake::lower::LowerAgentParams;
use qdsega_robots::snake::setup::SnakeSetup;
use qdsega_runset::RunCost;

/// Seconds of one RK4 step of the 5-link model.
pub const RK4_STEP_SECONDS: f64 = 3e-6;

/// Seconds of one learning step beside the move it may simulate (measured with the shipped
/// snake: 20 000 episodes a generation against 2 000, on one loaded core).
pub const LEARNING_STEP_SECONDS: f64 = 8e-6;

/// Seconds of one RK4 step of `robot`.
pub fn rk4_seconds(robot: &SnakeParams) -> f64 {
    let n = robot.n_links as f64 / 5.0;
    RK4_STEP_SECONDS * n * n
}

/// Seconds of one lower-agent move of `setup`.
pub fn move_seconds(robot: &SnakeParams, lower: &LowerAgentParams) -> f64 {
    lower.n_steps() as f64 * rk4_seconds(robot)
}

/// Wave cycles of the action set: periods × amplitudes × phases × 2 directions.
pub fn wave_cycles(setup: &SnakeSetup, d: &DiagnosisParams) -> f64 {
    let mid = usize::from(setup.levels.straight());
    let amplitudes = mid.min(setup.levels.levels.saturating_sub(1 + mid)).max(1);
    d.max_period.saturating_sub(1) as f64 * amplitudes as f64 * d.phase_steps.saturating_sub(1) as f64 * 2.0
}

/// The cost of simulating `memoised` moves (each kept in a memo) and `unmemoised` more.
pub fn of_moves(setup: &SnakeSetup, memoised: f64, unmemoised: f64) -> RunCost {
    RunCost {
        seconds: (memoised + unmemoised) * move_seconds(&setup.robot, &setup.lower),
        // The memo (about 1 kB a move) and the tables, records and beams beside it.
        bytes: 2e7 + 1e3 * memoised,
    }
}

/// The learning steps of a QDSEGA run of `setup` (its greedy rollouts included) and the
/// moves it simulates: on the reset model at most once per (state, action) pair the tables
/// of a generation hold, continuously one per step.
pub fn learning(setup: &SnakeSetup) -> (f64, f64) {
    let steps = setup.qdsega_steps() as f64;
    let p = setup.qdsega.ga.population as f64;
    let moves = match setup.execution {
        qdsega_robots::snake::body::MoveExecution::RestToRest => {
            steps.min(setup.qdsega.ga.generations as f64 * p * (p + 1.0) / 2.0)
        }
        qdsega_robots::snake::body::MoveExecution::Continuous => steps,
    };
    (steps, moves)
}
