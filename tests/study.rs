//! The handstand study (spec/study.md): seeds split by stage, arms as changes of the
//! paper-literal config, claims judged from the written rows.

mod common;

use common::{listed, reproduce, verify};
use qdsega::config;
use qdsega::engine::{Behaviour, GenerationRecord};
use qdsega::reproductions::handstand::judge::{judge_row, RunRow};
use qdsega::reproductions::handstand::{HandstandConfig, DEFAULT_CONFIG as SHIPPED};
use qdsega::reproductions::study::config::Stage;
use qdsega::reproductions::study::judge::ReducedSummary;
use qdsega::reproductions::study::{arm_config, StudyConfig, StudyPlan, DEFAULT_CONFIG, FIRST_READING};
use qdsega::runs::arm::ArmRecord;
use qdsega::stats::Rate;

const SMALL: &str = r#"(
    dev_seeds: (first: 50, count: 2),
    heldout_seeds: (first: 60, count: 2),
    arms: [
        (name: "s-one", added: "2026-12-13", stage: Screening,
         changes: "(qdsega: (ga: (generations: 2, population: 10), learning: (episodes: 10)))", why: "x"),
        (name: "paper-literal", added: "2026-12-13", stage: Judged,
         changes: "(qdsega: (ga: (generations: 2, population: 10), learning: (episodes: 10)))", why: "x"),
        (name: "best", added: "2026-12-13", stage: Judged,
         changes: "(qdsega: (ga: (generations: 2, population: 10, immigrants: 0.5), learning: (episodes: 10, q_init: Inherit)))", why: "x"),
    ],
    curve: (arm: "best", limits: [25.5], seeds: (first: 60, count: 1)),
    reduced: (arm: "best", n_links: 2, limit: Some(1.6), seeds: (first: 60, count: 1)),
    witness: (planner: (max_expansions: 100), joints: [2], margins: [1.0]),
)"#;

#[test]
fn seeds_are_split_by_stage() {
    // STUDY.R4: screening arms run on development seeds only, judged arms on held-out seeds
    // only, and overlapping ranges are refused.
    let cfg: StudyConfig = config::parse("small", SMALL).unwrap();
    let plan = StudyPlan::new(cfg.clone()).unwrap();
    for (arm, runs) in cfg.arms.iter().zip(&plan.runs) {
        let range = match arm.stage {
            Stage::Screening => &cfg.dev_seeds,
            Stage::Judged => &cfg.heldout_seeds,
        };
        let seeds: Vec<u64> = runs.specs().map(|r| r.seed).collect();
        assert_eq!(seeds, range.seeds(), "{}", arm.name);
    }
    let bad = SMALL.replace("heldout_seeds: (first: 60", "heldout_seeds: (first: 51");
    let err = config::parse::<StudyConfig>("bad", &bad).unwrap_err().to_string();
    assert!(err.contains("heldout_seeds") && err.contains("disjoint"), "{err}");
    // The shipped study: development 100–119, held-out 1000–1039.
    let shipped: StudyConfig = config::parse("study", DEFAULT_CONFIG).unwrap();
    assert_eq!((shipped.dev_seeds.first, shipped.heldout_seeds.first), (100, 1000));
}

#[test]
fn a_config_that_bends_the_protocol_is_refused() {
    // STUDY.R8: each edit below is refused with an error naming its field.
    let first_changes = r#"changes: "(qdsega: (ga: (generations: 2, population: 10), learning: (episodes: 10)))", why: "x"),
        (name: "paper-literal""#;
    assert!(SMALL.contains(first_changes));
    let cases = [
        (
            SMALL.replacen(r#"name: "s-one""#, r#"name: "curve""#, 1),
            "arms[0].name",
        ),
        (
            SMALL.replacen(
                first_changes,
                r#"changes: "(claims: (min_rate: 0.3))", why: "x"),
        (name: "paper-literal""#,
                1,
            ),
            "arms[0].changes",
        ),
        (
            SMALL.replace("limits: [25.5], seeds: (first: 60", "limits: [25.5], seeds: (first: 51"),
            "curve.seeds",
        ),
        (
            SMALL.replace(
                "limit: Some(1.6), seeds: (first: 60",
                "limit: Some(1.6), seeds: (first: 50",
            ),
            "reduced.seeds",
        ),
        (SMALL.replace("limits: [25.5]", "limits: [25.5, 25.5]"), "curve.limits"),
    ];
    for (text, field) in &cases {
        assert_ne!(text, SMALL, "{field}: the edit did not apply");
        let err = config::parse::<StudyConfig>("bad.ron", text).unwrap_err().to_string();
        assert!(err.contains(field), "{field}: {err}");
    }
}

#[test]
fn arms_are_the_paper_literal_config_with_their_changes() {
    // STUDY.R5: an arm without changes is the paper-literal config; the shipped handstand
    // config is the study's `best` arm; the paper-literal variant is `HandstandConfig::default`.
    let literal: HandstandConfig = config::parse("first-reading.ron", FIRST_READING).unwrap();
    assert_eq!(arm_config("()").unwrap(), literal);
    assert_eq!(literal, HandstandConfig::default());
    let study: StudyConfig = config::parse("study", DEFAULT_CONFIG).unwrap();
    let best = study.arms.iter().find(|a| a.name == study.best).unwrap();
    let shipped: HandstandConfig = config::parse("config.ron", SHIPPED).unwrap();
    assert_eq!(arm_config(&best.changes).unwrap(), shipped);
    let lit = study.arms.iter().find(|a| a.name == study.literal).unwrap();
    assert_eq!(arm_config(&lit.changes).unwrap(), literal);
    // Run with --config (merged onto the shipped best config), the variant is still the
    // paper-literal config: it gives every field.
    let via_cli: HandstandConfig = config::parse_onto("first-reading.ron", FIRST_READING, SHIPPED).unwrap();
    assert_eq!(via_cli, literal);
}

fn row(role: &str, reached: bool, moves: usize) -> RunRow {
    let arm = qdsega::handstand::arm::Arm::new(&HandstandConfig::default().arm);
    let record = ArmRecord {
        records: vec![GenerationRecord {
            generation: 1,
            gain: 0.0,
            greedy_gain: 0.0,
            greedy_goal: reached,
            greedy_steps: moves,
            q_states: 80,
            q_actions: 80,
            q_size: 6400,
            steps: 100,
            penalties: 0,
            goal_episodes: 0,
            best_fitness: 0.0,
            mean_fitness: 0.0,
            subset: None,
        }],
        behaviour: Behaviour {
            states: vec![arm.hanging(); moves + 1],
            rewards: vec![0.0; moves],
            reached_goal: reached,
            penalised: None,
        },
        moves_realisable: true,
    };
    RunRow::of(0, role, 1, 25.5, &record)
}

#[test]
fn the_claims_are_judged_from_the_rows() {
    // STUDY.R1, STUDY.R2, STUDY.R3: H<k>-<arm> are Wilson rates of the per-run claims;
    // M-best compares the median moves with twice the planner's fewest; R4-<n>-best uses the
    // reduced summary.
    // STUDY.R6: a finished study re-judges from its files to exactly its claims.csv.
    let cfg: StudyConfig = config::parse("small", SMALL).unwrap();
    let plan = StudyPlan::new(cfg).unwrap();
    let mut rows: Vec<RunRow> = (0..10).map(|_| row("best", true, 3)).collect();
    rows.extend((0..10).map(|_| row("paper-literal", false, 20)));
    let reduced = ReducedSummary {
        n_links: 2,
        limit: 1.6,
        optimum: Some(2),
        runs: 4,
        successes: 3,
        median_ratio: Some(1.5),
        never_in_subset: 1,
        in_subset_not_learned: 0,
        learned_then_lost: 0,
        kept: 3,
    };
    let claims = plan.claims(&rows, Some(2), &reduced);
    let verdict = |id: &str| {
        claims
            .iter()
            .find(|c| c.id == id)
            .map(|c| c.verdict.to_string())
            .unwrap()
    };
    // 10/10 reach the goal: Wilson lower end 0.72 ≥ 0.5.
    assert_eq!(verdict("H6-best"), "pass");
    assert_eq!(verdict("H6-literal"), "fail");
    // Every H<k>-<arm>, k = 1..6: the Wilson rate of the per-run claim H<k> over the arm's
    // rows, judged with the paper-literal thresholds.
    let thresholds = config::parse::<HandstandConfig>("first-reading.ron", FIRST_READING)
        .unwrap()
        .claims;
    let mut seen = std::collections::BTreeSet::new();
    for (which, role) in [("literal", "paper-literal"), ("best", "best")] {
        let per: Vec<_> = rows
            .iter()
            .filter(|r| r.role == role)
            .map(|r| judge_row(r, &thresholds))
            .collect();
        for k in 0..6 {
            let passed = per.iter().filter(|c| c[k].verdict.to_string() == "pass").count();
            let want = if Rate::wilson(passed, per.len()).lo >= 0.5 {
                "pass"
            } else {
                "fail"
            };
            assert_eq!(verdict(&format!("H{}-{which}", k + 1)), want, "H{}-{which}", k + 1);
            seen.insert(want);
        }
    }
    assert_eq!(seen.len(), 2, "the rows give both verdicts");
    // 7 of 10 reaching the goal is a 70% rate whose Wilson lower end (0.40) is below 0.5.
    let mut mixed: Vec<RunRow> = (0..7).map(|_| row("best", true, 3)).collect();
    mixed.extend((0..3).map(|_| row("best", false, 3)));
    let h6 = plan.claims(&mixed, Some(2), &reduced);
    assert_eq!(
        h6.iter().find(|c| c.id == "H6-best").unwrap().verdict.to_string(),
        "fail"
    );
    // Median 3 moves ≤ 2 × 2.
    assert_eq!(verdict("M-best"), "pass");
    assert_eq!(
        plan.claims(&rows, Some(1), &reduced)
            .iter()
            .find(|c| c.id == "M-best")
            .unwrap()
            .verdict
            .to_string(),
        "fail"
    );
    assert_eq!(verdict("R4-2-best"), "pass");
    // R4 fails on too few successes, too long a behaviour, or no runs.
    let r4 = |r: &ReducedSummary| {
        plan.claims(&rows, Some(2), r)
            .iter()
            .find(|c| c.id == "R4-2-best")
            .unwrap()
            .verdict
            .to_string()
    };
    assert_eq!(
        r4(&ReducedSummary {
            successes: 1,
            ..reduced.clone()
        }),
        "fail"
    );
    assert_eq!(
        r4(&ReducedSummary {
            median_ratio: Some(2.5),
            ..reduced.clone()
        }),
        "fail"
    );
    assert_eq!(
        r4(&ReducedSummary {
            runs: 0,
            successes: 0,
            median_ratio: None,
            ..reduced.clone()
        }),
        "fail"
    );

    let out = tempfile::tempdir().unwrap();
    let cfg_path = out.path().join("study.ron");
    std::fs::write(&cfg_path, SMALL).unwrap();
    let opts = qdsega::runset::RunOptions {
        out: out.path().to_path_buf(),
        config: Some(cfg_path),
        quiet: true,
        ..Default::default()
    };
    reproduce("study", &opts).unwrap();
    match verify("study", out.path()) {
        qdsega::runset::Verified::Claims(c) => {
            assert_eq!(c, qdsega::claims::read(&out.path().join("study/claims.csv")).unwrap())
        }
        qdsega::runset::Verified::Broken(why) => panic!("{why}"),
    }
}

#[test]
fn merged_study_shards_equal_the_unsharded_study() {
    // STUDY.R7: the study in three shards, merged, writes exactly the files of one run.
    let root = tempfile::tempdir().unwrap();
    let cfg_path = root.path().join("study.ron");
    std::fs::write(&cfg_path, SMALL).unwrap();
    let opts = |out: std::path::PathBuf, shard: Option<(usize, usize)>| qdsega::runset::RunOptions {
        out,
        config: Some(cfg_path.clone()),
        shard,
        quiet: true,
        ..Default::default()
    };
    reproduce("study", &opts(root.path().join("whole"), None)).unwrap();
    let shards: Vec<std::path::PathBuf> = (1..=3)
        .map(|k| {
            let d = root.path().join(format!("s{k}"));
            reproduce("study", &opts(d.clone(), Some((k, 3)))).unwrap();
            d
        })
        .collect();
    qdsega::cli::merge(&root.path().join("merged"), &shards).unwrap();
    // Every output the writers wrote (the manifest's list), not a list typed here; the merge
    // lists the same files.
    let outputs = listed(&root.path().join("whole/study"));
    assert!(outputs.len() >= 8, "{outputs:?}");
    assert_eq!(outputs, listed(&root.path().join("merged/study")));
    for f in &outputs {
        let a = std::fs::read(root.path().join("whole/study").join(f)).unwrap();
        let b = std::fs::read(root.path().join("merged/study").join(f)).unwrap();
        assert!(a == b, "{f} differs");
    }
}
