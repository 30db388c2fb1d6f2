//! Fuzzing the config loader (BAD.R4, BAD.R7): the shipped configs, mutated at random
//! (numbers replaced by extreme, negative, fractional, non-finite and absurdly fine values;
//! megabyte-long strings; empty lists; a byte-order mark; characters deleted, inserted and
//! repeated), never make the loader or the planner panic, and every rejection is a short,
//! clear error naming the file and either a line or a field, without a raw struct in it.
//! 5 × 1 000 cases in `cargo test`; 5 × 4 000 = 20 000 in the ignored `*_20k` tests
//! (`cargo test --release --test config_fuzz -- --ignored`).

use proptest::prelude::*;
use qdsega::config::Validate;
use qdsega_runset::config::{parse_onto, ConfigError};
use serde::de::DeserializeOwned;

/// A mutation of a config text.
#[derive(Debug, Clone)]
enum Edit {
    /// Replace the n-th number with a value.
    Number(usize, String),
    /// Delete the character at a fraction of the text.
    Delete(f64),
    /// Insert a character at a fraction of the text.
    Insert(f64, char),
    /// Repeat a span at a fraction of the text.
    Repeat(f64, usize),
    /// Replace the n-th list `[…]` (its brackets and what is between them) with `[]`.
    EmptyList(usize),
    /// Put a byte-order mark first.
    Bom,
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let value = prop_oneof![
        Just("0".to_owned()),
        Just("-1".to_owned()),
        Just("-0.5".to_owned()),
        Just("2.5".to_owned()),
        Just("1e308".to_owned()),
        Just("NaN".to_owned()),
        Just("inf".to_owned()),
        Just("18446744073709551615".to_owned()),
        Just("99999999999999999999999".to_owned()),
        Just("100000000000".to_owned()),
        Just("1e-300".to_owned()),
        Just("5e-324".to_owned()),
        Just("1e300".to_owned()),
        Just("0.0".to_owned()),
        Just(format!("\"{}\"", "x".repeat(200_000))),
        (0u64..2000).prop_map(|v| v.to_string()),
        (-10.0f64..10.0).prop_map(|v| format!("{v}")),
    ];
    let edit = prop_oneof![
        4 => ((0usize..200), value).prop_map(|(n, v)| Edit::Number(n, v)),
        1 => (0.0f64..1.0).prop_map(Edit::Delete),
        1 => ((0.0f64..1.0), prop::sample::select(vec!['(', ')', ',', ':', '"', '[', ']', 'x', '1', '.', '/', '\n'])).prop_map(|(f, c)| Edit::Insert(f, c)),
        1 => ((0.0f64..1.0), 1usize..40).prop_map(|(f, n)| Edit::Repeat(f, n)),
        1 => (0usize..20).prop_map(Edit::EmptyList),
        1 => Just(Edit::Bom),
    ];
    prop::collection::vec(edit, 1..4)
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for e in edits {
        let at = |f: f64, len: usize| ((f * len as f64) as usize).min(len.saturating_sub(1));
        match e {
            Edit::Number(n, v) => {
                // The n-th maximal run of digits (with an optional fraction), modulo their count.
                let mut runs = Vec::new();
                let mut i = 0;
                while i < s.len() {
                    if s[i].is_ascii_digit() && (i == 0 || !(s[i - 1].is_alphanumeric() || s[i - 1] == '_')) {
                        let start = i;
                        while i < s.len() && (s[i].is_ascii_digit() || s[i] == '.' || s[i] == 'e') {
                            i += 1;
                        }
                        runs.push((start, i));
                    } else {
                        i += 1;
                    }
                }
                if let Some(&(a, b)) = runs.get(n % runs.len().max(1)) {
                    s.splice(a..b, v.chars());
                }
            }
            Edit::Delete(f) if !s.is_empty() => {
                s.remove(at(*f, s.len()));
            }
            Edit::Insert(f, c) => {
                let i = at(*f, s.len() + 1);
                s.insert(i, *c);
            }
            Edit::Repeat(f, n) if !s.is_empty() => {
                let i = at(*f, s.len());
                let span: Vec<char> = s[i..(i + n).min(s.len())].to_vec();
                s.splice(i..i, span);
            }
            Edit::EmptyList(n) => {
                let opens: Vec<usize> = (0..s.len()).filter(|&i| s[i] == '[').collect();
                if let Some(&a) = opens.get(n % opens.len().max(1)) {
                    let mut depth = 0;
                    if let Some(b) = (a..s.len()).find(|&i| {
                        depth += match s[i] {
                            '[' => 1,
                            ']' => -1,
                            _ => 0,
                        };
                        depth == 0
                    }) {
                        s.splice(a..=b, "[]".chars());
                    }
                }
            }
            Edit::Bom => s.insert(0, '\u{feff}'),
            _ => {}
        }
    }
    s.into_iter().collect()
}

/// Whether `msg` shows a value as Rust's `Debug` of a struct does (`Name { … }`).
fn raw_struct(msg: &str) -> bool {
    msg.match_indices(" { ").any(|(i, _)| {
        let word: String = msg[..i].chars().rev().take_while(|c| c.is_alphanumeric()).collect();
        word.chars().last().is_some_and(|c| c.is_ascii_uppercase())
    })
}

/// Loads the mutated text; on error checks the message; on success runs `after`, then the
/// reproduction's own check of the config, its plan and its budget. A refusal (of the file
/// or of the work) is then given to the command line, which must refuse it too and leave
/// no output directory behind.
fn check<T: DeserializeOwned + Validate>(
    name: &str,
    preset: &str,
    edits: &[Edit],
    after: impl Fn(&T),
) -> Result<(), TestCaseError> {
    let text = apply(preset, edits);
    let refused = match parse_onto::<T>("fuzzed.ron", &text, preset) {
        Ok(cfg) => {
            after(&cfg);
            false
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(msg.starts_with("fuzzed.ron:"), "{msg}");
            // Short (no value echoed whole, no 330-digit bound) and without raw structs.
            let head: String = msg.chars().take(300).collect();
            prop_assert!(msg.len() < 1500, "{} characters: {head}", msg.len());
            prop_assert!(!raw_struct(&msg), "{head}");
            match e {
                // A line of the file (one it has), or the field.
                ConfigError::Parse { line, .. } => prop_assert!(
                    msg.contains("malformed config")
                        && ((line >= 1
                            && line <= text.split('\n').count()
                            && msg.starts_with(&format!("fuzzed.ron:{line}")))
                            || msg.contains("field `")),
                    "{msg}"
                ),
                ConfigError::Range { error, .. } => prop_assert!(
                    !error.field.is_empty() && msg.contains(&error.field) && msg.contains("out of range"),
                    "{msg}"
                ),
                ConfigError::Io(_) => prop_assert!(false, "no I/O here: {msg}"),
            }
            true
        }
    };
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fuzzed.ron");
    std::fs::write(&file, &text).unwrap();
    let out = dir.path().join("out");
    let entry = qdsega_harness::registry::find(name).unwrap();
    let opts = qdsega_runset::RunOptions {
        out: out.clone(),
        config: Some(file.clone()),
        quiet: true,
        ..Default::default()
    };
    let refused = refused || entry.check(&opts).is_err();
    prop_assert!(!out.exists(), "checking the config created {}", out.display());
    if refused {
        use clap::Parser;
        let cli = qdsega_harness::cli::Cli::try_parse_from([
            "qdsega",
            "reproduce",
            name,
            "-q",
            "--config",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .unwrap();
        let code = qdsega_harness::cli::main_with(cli);
        prop_assert!(code != std::process::ExitCode::SUCCESS, "a refused config ran");
        prop_assert!(!out.exists(), "a refused run left {}", out.display());
    }
    Ok(())
}

/// Asks a plan for its run set in order and the cost and label of its first and last
/// three runs: none of it may panic.
fn touch(plan: &dyn qdsega_runset::Plan) {
    let runs = qdsega_runset::order(plan).expect("a plan's runs are numbered 0..n");
    for (g, k) in runs.iter().take(3).chain(runs.iter().rev().take(3)) {
        let _ = (g.cost(*k), g.label(*k));
    }
}

fn handstand(e: &[Edit]) -> Result<(), TestCaseError> {
    check::<qdsega_harness::reproductions::handstand::HandstandConfig>(
        "handstand",
        qdsega_harness::reproductions::handstand::DEFAULT_CONFIG,
        e,
        |cfg| {
            let plan = qdsega_harness::reproductions::handstand::HandstandPlan::new(cfg.clone());
            touch(&plan);
        },
    )
}

fn bodyimage(e: &[Edit]) -> Result<(), TestCaseError> {
    check::<qdsega_harness::reproductions::bodyimage::BodyImageConfig>(
        "bodyimage",
        qdsega_harness::reproductions::bodyimage::DEFAULT_CONFIG,
        e,
        |cfg| {
            let plan = qdsega_harness::reproductions::bodyimage::BodyImagePlan::new(cfg.clone()).unwrap();
            touch(&plan);
        },
    )
}

fn reachable(e: &[Edit]) -> Result<(), TestCaseError> {
    check::<qdsega_harness::reproductions::reachable::ReachableConfig>(
        "reachable",
        qdsega_harness::reproductions::reachable::DEFAULT_CONFIG,
        e,
        |cfg| {
            let handstand =
                qdsega_runset::builtin::<qdsega_harness::reproductions::handstand::HandstandReproduction>().unwrap();
            touch(&qdsega_harness::reproductions::reachable::ReachablePlan::new(
                cfg.clone(),
                handstand,
            ));
        },
    )
}

fn snake(e: &[Edit]) -> Result<(), TestCaseError> {
    check::<qdsega_harness::reproductions::snake::SnakeConfig>(
        "snake",
        qdsega_harness::reproductions::snake::DEFAULT_CONFIG,
        e,
        |cfg| {
            let plan = qdsega_harness::reproductions::snake::SnakePlan::new(cfg.clone());
            touch(&plan);
        },
    )
}

fn study(e: &[Edit]) -> Result<(), TestCaseError> {
    check::<qdsega_harness::reproductions::study::StudyConfig>(
        "study",
        qdsega_harness::reproductions::study::DEFAULT_CONFIG,
        e,
        |cfg| {
            if let Ok(plan) = qdsega_harness::reproductions::study::StudyPlan::new(cfg.clone()) {
                touch(&plan);
            }
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    // BAD.R4
    #[test]
    fn the_handstand_config(e in edits()) { handstand(&e)?; }

    // BAD.R4
    #[test]
    fn the_bodyimage_config(e in edits()) { bodyimage(&e)?; }

    // BAD.R4
    #[test]
    fn the_reachable_config(e in edits()) { reachable(&e)?; }

    // BAD.R4
    #[test]
    fn the_snake_config(e in edits()) { snake(&e)?; }

    // BAD.R4
    #[test]
    fn the_study_config(e in edits()) { study(&e)?; }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    // BAD.R7
    #[test]
    #[ignore = "4 000 cases; run in release (README)"]
    fn the_handstand_config_20k(e in edits()) { handstand(&e)?; }

    // BAD.R7
    #[test]
    #[ignore = "4 000 cases; run in release (README)"]
    fn the_bodyimage_config_20k(e in edits()) { bodyimage(&e)?; }

    // BAD.R7
    #[test]
    #[ignore = "4 000 cases; run in release (README)"]
    fn the_reachable_config_20k(e in edits()) { reachable(&e)?; }

    // BAD.R7
    #[test]
    #[ignore = "4 000 cases; run in release (README)"]
    fn the_snake_config_20k(e in edits()) { snake(&e)?; }

    // BAD.R7
    #[test]
    #[ignore = "4 000 cases; run in release (README)"]
    fn the_study_config_20k(e in edits()) { study(&e)?; }
}
