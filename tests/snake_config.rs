//! The snake reproduction's shipped configs (spec/snake-task.md, spec/snake-study.md).

use qdsega::config;
use qdsega::reproductions::snake::config::paper_literal_qdsega;
use qdsega::reproductions::snake::{SnakeConfig, DEFAULT_CONFIG};

#[test]
fn the_embedded_snake_config_is_valid_and_equals_default() {
    // SNT.R3: the shipped config parses, validates and equals `SnakeConfig::default()`.
    let cfg: SnakeConfig = config::parse("config.ron", DEFAULT_CONFIG).unwrap();
    assert_eq!(cfg, SnakeConfig::default());
}

#[test]
fn the_paper_literal_variant_differs_only_in_the_study_factors() {
    // SNS.R2: `variants/paper-literal.ron` is the shipped config with the upper agent of
    // before the study, and the study's arm files are full configs that parse.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reproductions/snake");
    let pl: SnakeConfig = config::load(&root.join("variants/paper-literal.ron")).unwrap();
    let expected = SnakeConfig {
        qdsega: paper_literal_qdsega(),
        ..SnakeConfig::default()
    };
    assert_eq!(pl, expected);
    let arm: SnakeConfig = config::load(&root.join("study/paper-literal.ron")).unwrap();
    assert_eq!(arm.qdsega, pl.qdsega);
    assert_eq!((arm.robot, arm.lower, arm.levels), (pl.robot, pl.lower, pl.levels));
    let best: SnakeConfig = config::load(&root.join("study/combo-gem.ron")).unwrap();
    assert_eq!(best.qdsega, SnakeConfig::default().qdsega);
}
