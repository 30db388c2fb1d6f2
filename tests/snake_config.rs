//! The snake reproduction's shipped config (spec/snake-task.md).

use qdsega::config;
use qdsega::snake::repro::{SnakeConfig, DEFAULT_CONFIG};

#[test]
fn the_embedded_snake_config_is_valid_and_equals_default() {
    // SNT.R3: the shipped config parses, validates and equals `SnakeConfig::default()`.
    let cfg: SnakeConfig = config::parse("config.ron", DEFAULT_CONFIG).unwrap();
    assert_eq!(cfg, SnakeConfig::default());
}
