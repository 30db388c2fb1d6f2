//! The snake the body-image runs start from: the shipped snake of `reproduce snake`
//! ([`SnakeSetup::default`], `reproductions/snake/config.ron`), which
//! [`SnakeSetup::for_links`] carries to N links under the per-N rule; and the best gait
//! $v^*(N)$ round 3 measures speeds against.

use crate::reproductions::snake::{SnakeConfig, DEFAULT_CONFIG};
use crate::runs::snake::gait::GaitSetup;
use qdsega_robots::snake::gait::GaitGrid;
use qdsega_robots::snake::setup::SnakeSetup;
use qdsega_runset::ReproError;

/// The shipped snake: its robot, lower agents, levels, execution, goal and upper agent.
pub fn shipped_snake() -> SnakeSetup {
    SnakeSetup::default()
}

/// The baseline grid of `reproduce snake` carried to `n` links (spec/bodyimage.md, *Round
/// 3*, *The best gait*): the lateral undulations α × δ × ω of the built-in snake config,
/// PD-tracked by its lower agents under τ_max(N), with its duration, transient, joint range
/// and goal direction. $v^*(N)$ is the fastest finite speed of this grid.
///
/// # Errors
/// [`ReproError`] when the built-in config does not parse or `n` is out of range.
pub fn best_gait_grid(n: usize) -> Result<(GaitSetup, GaitGrid), ReproError> {
    let cfg: SnakeConfig = qdsega_runset::config::parse("reproductions/snake/config.ron (built in)", DEFAULT_CONFIG)?;
    let at_n = SnakeSetup::for_links(&cfg.setup, n).map_err(ReproError::domain)?;
    let mut setup = cfg.gait_setup();
    setup.robot = at_n.robot;
    setup.lower = at_n.lower;
    Ok((setup, cfg.baseline.clone()))
}
