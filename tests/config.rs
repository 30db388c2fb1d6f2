//! Configuration files: bad input is reported with file, line and field, never a panic
//! (spec/config.md).

use std::path::Path;

use qdsega_harness::reproductions::handstand::{HandstandConfig, DEFAULT_CONFIG};
use qdsega_runset::config::{self, ConfigError};

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn the_embedded_default_is_valid_and_equals_default() {
    // CFG.R1: the shipped config parses and validates, and merging an empty file onto it
    // changes nothing; `HandstandConfig::default()` is the paper-literal variant.
    let cfg: HandstandConfig = config::parse("config.ron", DEFAULT_CONFIG).unwrap();
    let merged: HandstandConfig = config::parse_onto("empty.ron", "()", DEFAULT_CONFIG).unwrap();
    assert_eq!(cfg, merged);
    let literal: HandstandConfig =
        config::parse("first-reading.ron", qdsega_harness::reproductions::study::FIRST_READING).unwrap();
    assert_eq!(literal, HandstandConfig::default());
}

#[test]
fn a_partial_file_changes_only_what_it_gives() {
    // CFG.R2: a file merged onto the shipped preset changes only what it gives, at any depth.
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "partial.ron", "(qdsega: (learning: (alpha: 0.25)))");
    let cfg: HandstandConfig = config::load_onto(&p, DEFAULT_CONFIG).unwrap();
    let mut expected: HandstandConfig = config::parse("config.ron", DEFAULT_CONFIG).unwrap();
    expected.qdsega.learning.alpha = 0.25;
    assert_eq!(cfg, expected);
}

#[test]
fn a_malformed_file_names_path_line_and_column() {
    // CFG.R3: a syntax error gives `path:line:column: malformed config: …`.
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "broken.ron",
        "(\n  seed: 3,\n  qdsega: (learning: (alpha: 0.5,, )),\n)",
    );
    let err = config::load::<HandstandConfig>(&p).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, ConfigError::Parse { line: 3, .. }), "{msg}");
    assert!(msg.contains("broken.ron:3:"), "{msg}");
}

#[test]
fn an_unknown_field_is_an_error_not_ignored() {
    // CFG.R4: a misspelt field is reported (deny_unknown_fields), since silently ignoring it
    // would run the default instead of what the user meant.
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "typo.ron", "(qdsega: (learning: (alhpa: 0.5)))");
    let msg = config::load::<HandstandConfig>(&p).unwrap_err().to_string();
    assert!(msg.contains("typo.ron:1:") && msg.contains("alhpa"), "{msg}");
}

#[test]
fn out_of_range_values_name_file_line_field_and_range() {
    // CFG.R5: each out-of-range value is reported with its dotted field, the line that
    // sets it, and the allowed range.
    let cases = [
        (
            "(qdsega: (learning: (\n alpha: 1.5)))",
            "qdsega.learning.alpha",
            2,
            "(0, 1]",
        ),
        (
            "(qdsega: (learning: (gamma: 1.0)))",
            "qdsega.learning.gamma",
            1,
            "[0, 1)",
        ),
        ("(qdsega: (learning: (p: 0.0)))", "qdsega.learning.p", 1, "(0, 1)"),
        ("(qdsega: (learning: (k_f: -1.0)))", "qdsega.learning.k_f", 1, ">= 0"),
        ("(qdsega: (ga: (population: 0)))", "qdsega.ga.population", 1, ">= 1"),
        ("(arm: (levels: 1))", "arm.levels", 1, "[2, 256]"),
        (
            "(qdsega: (learning: (alpha: NaN)))",
            "qdsega.learning.alpha",
            1,
            "finite",
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (i, (text, field, line, range)) in cases.iter().enumerate() {
        let p = write(dir.path(), &format!("bad{i}.ron"), text);
        let err = config::load::<HandstandConfig>(&p).unwrap_err();
        let msg = err.to_string();
        match &err {
            ConfigError::Range { line: l, error, .. } => {
                assert_eq!(&error.field, field, "{msg}");
                assert_eq!(l, line, "{msg}");
            }
            other => panic!("{text}: expected a range error, got {other}"),
        }
        assert!(
            msg.contains(&format!("bad{i}.ron:{line}:")) && msg.contains(range),
            "{msg}"
        );
    }
}

#[test]
fn a_missing_file_names_its_path() {
    // CFG.R6
    let msg = config::load::<HandstandConfig>(Path::new("does/not/exist.ron"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("does/not/exist.ron"), "{msg}");
}

#[test]
fn the_embedded_reachable_config_is_valid_and_equals_default() {
    // CFG.R8: the shipped reachable config parses and validates, and its reduced-arm
    // learner is the shipped handstand config's (the study's best arm).
    use qdsega_harness::reproductions::reachable::{ReachableConfig, DEFAULT_CONFIG as REACHABLE};
    let cfg: ReachableConfig = config::parse("config.ron", REACHABLE).unwrap();
    let hs: HandstandConfig = config::parse("config.ron", DEFAULT_CONFIG).unwrap();
    assert_eq!(cfg.qdsega, hs.qdsega);
    assert_eq!(cfg.task.shaping, hs.task.shaping);
}

#[test]
fn parse_errors_name_the_field_and_say_what_to_do() {
    // CFG.R12: a malformed value names the dotted field it is the value of (found from the
    // error's position in the file), says what is wrong in words and what to write instead;
    // an unknown field is named with its block and the nearest known field, in a short
    // message (at most a few of the block's fields, not all of them).
    let cases: [(&str, &[&str]); 5] = [
        (
            "(qdsega:(ga:(population:99999999999999999999)))",
            &["c.ron:1:", "`qdsega.ga.population`", "whole number"],
        ),
        ("(seeds:(first:-1))", &["c.ron:1:", "`seeds.first`", "whole number"]),
        (
            "(qdsega:(ga:(population:\"x\")))",
            &["c.ron:1:", "`qdsega.ga.population`", "integer"],
        ),
        (
            "(qdsega:(ga:(popul:3)))",
            &["c.ron:1:", "`popul`", "`qdsega.ga`", "did you mean `population`"],
        ),
        (
            "(\n  qdsega: (learning: (alpha: 0.5,, )),\n)",
            &["c.ron:2:", "`qdsega.learning`"],
        ),
    ];
    for (text, wanted) in cases {
        let msg = config::parse_onto::<HandstandConfig>("c.ron", text, DEFAULT_CONFIG)
            .unwrap_err()
            .to_string();
        for w in wanted {
            assert!(msg.contains(w), "{text}: `{w}` not in: {msg}");
        }
        assert!(msg.chars().count() < 200, "{} characters: {msg}", msg.chars().count());
    }
}
