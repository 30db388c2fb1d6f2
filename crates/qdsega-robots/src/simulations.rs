//! A count of the simulations run on this thread, so that a test can show that code which
//! should only format results (the writers of a reproduction) simulates nothing.
//!
//! Every simulator of a robot calls [`record`] once per unit it simulates: the snake per
//! move of its lower agents ([`crate::snake::lower::execute_move_from`]), per gait
//! ([`crate::snake::gait::simulate_gait`]) and per torque interval
//! ([`crate::snake::torque_env::TorqueSnake::step`]). [`counted`] runs a closure and returns
//! how many were recorded meanwhile. The count is per thread, so tests running side by side
//! do not see each other's simulations; code that spreads its work over a thread pool is
//! counted whole by running it inside a one-thread pool (`rayon::ThreadPool::install`).

use std::cell::Cell;

thread_local! {
    static SIMULATED: Cell<u64> = const { Cell::new(0) };
}

/// Records one simulated unit on this thread.
#[inline]
pub fn record() {
    SIMULATED.with(|c| c.set(c.get().wrapping_add(1)));
}

/// Units simulated on this thread so far.
pub fn on_this_thread() -> u64 {
    SIMULATED.with(Cell::get)
}

/// Runs `f`; its result and the units it simulated on this thread.
pub fn counted<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let before = on_this_thread();
    let value = f();
    (value, on_this_thread().wrapping_sub(before))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_what_the_closure_records_on_this_thread() {
        let ((), n) = counted(|| {
            record();
            record();
            // Another thread's simulations are its own.
            std::thread::spawn(record).join().unwrap();
        });
        assert_eq!(n, 2);
        assert_eq!(counted(|| ()).1, 0);
    }
}
