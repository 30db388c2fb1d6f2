//! The snake the body-image runs start from: the shipped snake of `reproduce snake`
//! ([`SnakeSetup::default`], `reproductions/snake/config.ron`), which
//! [`SnakeSetup::for_links`] carries to N links under the per-N rule.

use qdsega_robots::snake::setup::SnakeSetup;

/// The shipped snake: its robot, lower agents, levels, execution, goal and upper agent.
pub fn shipped_snake() -> SnakeSetup {
    SnakeSetup::default()
}
