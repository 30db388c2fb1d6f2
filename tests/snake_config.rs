//! The snake reproduction's shipped configs (spec/snake-task.md, spec/snake-study.md).

use qdsega_harness::reproductions::snake::config::paper_literal_qdsega;
use qdsega_harness::reproductions::snake::{SnakeConfig, DEFAULT_CONFIG};
use qdsega_runset::config;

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
    let mut expected = SnakeConfig::default();
    expected.setup.qdsega = paper_literal_qdsega();
    assert_eq!(pl, expected);
    let arm: SnakeConfig = config::load(&root.join("study/paper-literal.ron")).unwrap();
    assert_eq!(arm.setup.qdsega, pl.setup.qdsega);
    assert_eq!(
        (arm.setup.robot, arm.setup.lower, arm.setup.levels),
        (pl.setup.robot, pl.setup.lower, pl.setup.levels)
    );
    let best: SnakeConfig = config::load(&root.join("study/combo-gem.ron")).unwrap();
    assert_eq!(best.setup.qdsega, SnakeConfig::default().setup.qdsega);
}

#[test]
fn the_round_two_arms_differ_from_the_shipped_config_in_their_factor_only() {
    // SNS.R4: every round-2 arm file parses and validates; `r2-shipped` is the shipped
    // config and `r2-paper-literal` the paper-literal variant (but the development seeds);
    // every other arm's name says its change from `r2-shipped`: the rule by its prefix
    // (`b-` converged, `c-` streamed σ 0.5, 1°, else rest), `-cont` continuous learning,
    // `last2` the last two levels as the state, `ramp-1.0` a 1-s ramp; an arm with nothing
    // else in its name equals `r2-shipped` once those are undone, and an arm with GA or
    // learning factors (and the combinations added after stage 1) keeps the shipped robot,
    // lower agents but those, levels and claims.
    use qdsega::engine::QState;
    use qdsega_robots::snake::body::MoveExecution;
    use qdsega_robots::snake::lower::Realisation;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reproductions/snake/round2/arms");
    let load = |name: &str| -> SnakeConfig { config::load(&root.join(format!("{name}.ron"))).unwrap() };
    let dev = |mut c: SnakeConfig| {
        c.seed = 110;
        c.seeds = qdsega_runset::config::SeedRange { first: 110, count: 10 };
        c
    };
    let shipped = load("r2-shipped");
    assert_eq!(shipped, dev(SnakeConfig::default()));
    let pl: SnakeConfig = config::load(&root.join("../../variants/paper-literal.ron")).unwrap();
    assert_eq!(load("r2-paper-literal"), dev(pl));
    let mut n = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let arm = load(&name);
        n += 1;
        if name == "r2-paper-literal" {
            continue;
        }
        let expected_rule = match &name[..2] {
            "b-" => Realisation::Converged,
            "c-" => Realisation::Streamed {
                tracking_tolerance: 1f64.to_radians(),
                via_slope: 0.5,
            },
            _ => Realisation::Rest,
        };
        assert_eq!(arm.setup.lower.realisation, expected_rule, "{name}");
        assert_eq!(
            arm.setup.execution == MoveExecution::Continuous,
            name.contains("-cont"),
            "{name}"
        );
        assert_eq!(
            arm.setup.qdsega.learning.state == QState::LastTwo,
            name.contains("last2"),
            "{name}"
        );
        assert_eq!(arm.setup.lower.ramp_time == 1.0, name.contains("ramp-1.0"), "{name}");
        let mut back = arm.clone();
        back.setup.lower.realisation = Realisation::Rest;
        back.setup.lower.ramp_time = shipped.setup.lower.ramp_time;
        back.setup.execution = MoveExecution::RestToRest;
        back.setup.qdsega.learning.state = QState::Reached;
        let rest: Vec<&str> = name
            .trim_start_matches("a-")
            .trim_start_matches("b-")
            .trim_start_matches("c-")
            .split('-')
            .filter(|w| !["reset", "cont", "last2", "ramp", "1.0", "shipped", "r2"].contains(w))
            .collect();
        if rest.is_empty() {
            assert_eq!(back, shipped, "{name} changes more than its name says");
        } else {
            assert_eq!(
                (
                    &back.setup.robot,
                    &back.setup.lower,
                    &back.setup.levels,
                    back.setup.execution,
                    &back.claims
                ),
                (
                    &shipped.setup.robot,
                    &shipped.setup.lower,
                    &shipped.setup.levels,
                    shipped.setup.execution,
                    &shipped.claims
                ),
                "{name}"
            );
            assert_ne!(
                back.setup.qdsega, shipped.setup.qdsega,
                "{name} changes nothing of the upper agent"
            );
        }
    }
    assert_eq!(n, 28, "the registered arms");
}

#[test]
fn the_committed_manifests_record_what_the_config_files_give() {
    // SNT.R17: the config text of the committed manifests (the shipped run and the
    // paper-literal variant) is the config text of their files' effective configs as read
    // today, so the setup held as one field writes the file's form unchanged.
    use qdsega_harness::reproductions::snake::SnakeReproduction;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reproductions/snake");
    for (file, manifest) in [
        ("config.ron", "run.ron"),
        ("variants/paper-literal.ron", "variants/paper-literal/snake/run.ron"),
    ] {
        let opts = qdsega_runset::RunOptions {
            config: Some(root.join(file)),
            ..Default::default()
        };
        let cfg = qdsega_runset::config_of::<SnakeReproduction>(&opts).unwrap();
        let m: qdsega_runset::Manifest = ron::from_str(&std::fs::read_to_string(root.join(manifest)).unwrap()).unwrap();
        assert_eq!(config::config_text(&cfg), m.config, "{file}");
        let back: SnakeConfig = config::parse("manifest", &m.config).unwrap();
        assert_eq!(back, cfg, "{manifest} reads back as the config that ran");
    }
}
