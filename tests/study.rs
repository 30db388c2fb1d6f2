//! The handstand study (spec/study.md): seeds split by stage, arms as changes of the
//! paper-literal config, claims judged from the written rows.

mod common;

use common::{listed, reproduce, verify};
use qdsega::engine::{Behaviour, GenerationRecord};
use qdsega_harness::reproductions::study::config::ArmStage;
use qdsega_harness::reproductions::study::judge;
use qdsega_harness::reproductions::study::round2::config::{R2Claims, R2Stage, SizeReading, StudyRound2Config};
use qdsega_harness::reproductions::study::round2::judge::{judge as round2_judge, judge_r2, summaries};
use qdsega_harness::reproductions::study::round2::rows::R2Row;
use qdsega_harness::reproductions::study::rows::ReducedSummary;
use qdsega_harness::reproductions::study::{
    arm_config, StudyConfig, StudyPlan, DEFAULT_CONFIG, FIRST_READING, LITERAL,
};
use qdsega_harness::runs::arm::ArmRecord;
use qdsega_harness::runs::arm_config::{HandstandConfig, HANDSTAND_CONFIG as SHIPPED};
use qdsega_harness::runs::arm_row::{arm_claims, ArmRunRow};
use qdsega_runset::config;
use qdsega_runset::stats::Rate;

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
            ArmStage::Screening => &cfg.dev_seeds,
            ArmStage::Judged => &cfg.heldout_seeds,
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

fn row(role: &str, reached: bool, moves: usize) -> ArmRunRow {
    let arm = qdsega_robots::handstand::arm::Arm::new(&HandstandConfig::default().arm);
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
    ArmRunRow::of(0, role, 1, 25.5, &record)
}

#[test]
fn the_claims_are_judged_from_the_rows() {
    // STUDY.R1, STUDY.R2, STUDY.R3: H<k>-<arm> are Wilson rates of the per-run claims;
    // M-best compares the median moves with twice the planner's fewest; R4-<n>-best uses the
    // reduced summary.
    let cfg: StudyConfig = config::parse("small", SMALL).unwrap();
    let plan = StudyPlan::new(cfg).unwrap();
    let mut rows: Vec<ArmRunRow> = (0..10).map(|_| row("best", true, 3)).collect();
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
    let claims = judge::claims(&plan, &rows, Some(2), &reduced);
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
            .map(|r| arm_claims(r, &thresholds))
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
    let mut mixed: Vec<ArmRunRow> = (0..7).map(|_| row("best", true, 3)).collect();
    mixed.extend((0..3).map(|_| row("best", false, 3)));
    let h6 = judge::claims(&plan, &mixed, Some(2), &reduced);
    assert_eq!(
        h6.iter().find(|c| c.id == "H6-best").unwrap().verdict.to_string(),
        "fail"
    );
    // Median 3 moves ≤ 2 × 2.
    assert_eq!(verdict("M-best"), "pass");
    assert_eq!(
        judge::claims(&plan, &rows, Some(1), &reduced)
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
        judge::claims(&plan, &rows, Some(2), r)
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
}

#[test]
fn a_finished_study_rejudges_to_its_claims() {
    // STUDY.R6: a finished study re-judges from its files to exactly its claims.csv. The
    // file is laid onto the shipped config, so `round2: None` keeps the registered round 2
    // (hundreds of full runs) out of this small study, and its manifest reads back as it ran.
    let out = tempfile::tempdir().unwrap();
    let cfg_path = out.path().join("study.ron");
    std::fs::write(&cfg_path, without_round2()).unwrap();
    let opts = qdsega_runset::RunOptions {
        out: out.path().to_path_buf(),
        config: Some(cfg_path),
        quiet: true,
        ..Default::default()
    };
    reproduce("study", &opts).unwrap();
    match verify("study", out.path()) {
        qdsega_runset::Verified::Claims(c) => {
            assert_eq!(
                c,
                qdsega_runset::claims::read(&out.path().join("study/claims.csv")).unwrap()
            )
        }
        qdsega_runset::Verified::Broken(why) => panic!("{why}"),
    }
}

#[test]
fn merged_study_shards_equal_the_unsharded_study() {
    // STUDY.R7: the study in three shards, merged, writes exactly the files of one run (with
    // a round 2 of two small arms in place of the registered one).
    let root = tempfile::tempdir().unwrap();
    let cfg_path = root.path().join("study.ron");
    std::fs::write(&cfg_path, small_round2(r#"Some("y")"#)).unwrap();
    let opts = |out: std::path::PathBuf, shard: Option<(usize, usize)>| qdsega_runset::RunOptions {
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
    qdsega_harness::cli::merge(&root.path().join("merged"), &shards).unwrap();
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

#[test]
fn arms_may_name_development_seeds_only() {
    // STUDY.R9: a screening arm runs on its own development seeds; seeds of 1000 and up, or
    // on a judged arm, are refused naming the field.
    let own = SMALL.replacen(
        r#"(name: "s-one", added: "2026-12-13", stage: Screening,"#,
        r#"(name: "s-one", added: "2026-12-13", stage: Screening, seeds: Some((first: 70, count: 3)),"#,
        1,
    );
    assert_ne!(own, SMALL);
    let plan = StudyPlan::new(config::parse("own", &own).unwrap()).unwrap();
    let seeds: Vec<u64> = plan.runs[0].specs().map(|r| r.seed).collect();
    assert_eq!(seeds, vec![70, 71, 72]);
    for bad in [
        own.replace("first: 70, count: 3", "first: 999, count: 3"),
        own.replace("first: 70, count: 3", "first: 59, count: 3"),
        SMALL.replacen(
            r#"(name: "best", added: "2026-12-13", stage: Judged,"#,
            r#"(name: "best", added: "2026-12-13", stage: Judged, seeds: Some((first: 70, count: 3)),"#,
            1,
        ),
    ] {
        let err = config::parse::<StudyConfig>("bad.ron", &bad).unwrap_err().to_string();
        assert!(err.contains("seeds"), "{err}");
    }
}

fn r2_row(arm: &str, stage: R2Stage) -> R2Row {
    // A run shaped like Fig. 7: no success in generation 1 on a 3 721-entry table, success in
    // generation 2 on 9 900 entries, a peak of 10 100, shrinking to 4 000 with a high gain.
    R2Row {
        index: 0,
        arm: arm.into(),
        stage,
        seed: 1,
        generations: 60,
        first_gain: 0.0,
        first_goal_episodes: 0,
        first_success: Some(2),
        size_first: 3721,
        size_at_success: Some(9900),
        size_peak: 10100,
        size_peak_from: 9000,
        size_final: 4000,
        visited_first: 900,
        visited_at_success: Some(1000),
        visited_peak: 1500,
        visited_peak_from: 1400,
        visited_final: 1200,
        actions_first: 61,
        actions_second: Some(99),
        unused_first: 3,
        max_gain: 0.2,
        mean_gain_from: Some(0.15),
        success: true,
        moves: 3,
        learning_steps: 1000,
    }
}

#[test]
fn round2_claims_follow_the_paper_words() {
    // STUDY.R10: H1r–H6r per run, under either reading of the size.
    let c = R2Claims::default();
    let fig7 = r2_row("a", R2Stage::Dev);
    assert_eq!(judge_r2(&fig7, &c, SizeReading::Dense), [true; 6]);
    // The visited reading: growth 1000/900 < 1.2, the final 1200 > 0.7 × 1400, peak 1500 far
    // below 8 000.
    assert_eq!(
        judge_r2(&fig7, &c, SizeReading::Visited),
        [true, false, true, false, false, true]
    );
    // A run that never succeeds fails H2r (whatever its growth), H3r, H4r and H6r.
    let never = R2Row {
        first_success: None,
        size_at_success: None,
        visited_at_success: None,
        max_gain: 0.0,
        mean_gain_from: Some(0.0),
        success: false,
        ..fig7.clone()
    };
    assert_eq!(
        judge_r2(&never, &c, SizeReading::Dense),
        [true, false, false, false, true, false]
    );
    // Success in generation 3 misses H3r; in generation 1 it misses H1r and (growth 1) H2r.
    let late = R2Row {
        first_success: Some(3),
        ..fig7.clone()
    };
    assert!(!judge_r2(&late, &c, SizeReading::Dense)[2]);
    let early = R2Row {
        first_success: Some(1),
        first_goal_episodes: 4,
        first_gain: 0.01,
        size_at_success: Some(3721),
        ..fig7.clone()
    };
    assert_eq!(&judge_r2(&early, &c, SizeReading::Dense)[..3], &[false, false, true]);
    // H4r: a final table above 0.7 × the peak from generation 3, or a low mean gain, fails;
    // H5r: a peak of 7 999 or 12 001 fails.
    for bad in [
        R2Row {
            size_final: 6301,
            ..fig7.clone()
        },
        R2Row {
            mean_gain_from: Some(0.09),
            ..fig7.clone()
        },
    ] {
        assert!(!judge_r2(&bad, &c, SizeReading::Dense)[3]);
    }
    for peak in [7999, 12001] {
        let r = R2Row {
            size_peak: peak,
            ..fig7.clone()
        };
        assert!(!judge_r2(&r, &c, SizeReading::Dense)[4]);
    }
}

/// [`SMALL`] without a round 2 (a config file is laid onto the shipped config, whose round 2
/// it would keep otherwise).
fn without_round2() -> String {
    SMALL.trim_end().trim_end_matches(')').to_owned() + "    round2: None,\n)"
}

fn small_round2(chosen: &str) -> String {
    SMALL.trim_end().trim_end_matches(')').to_owned()
        + &format!(
            r#"    round2: Some((
        registered: "2026-12-18",
        dev_seeds: (first: 80, count: 2),
        heldout_seeds: (first: 2000, count: 3),
        arms: [
            (name: "x", added: "2026-12-18", base: Literal, changes: "(qdsega: (ga: (generations: 2, population: 10), learning: (episodes: 10)))", why: "x"),
            (name: "y", added: "2026-12-18", base: FirstReading, changes: "(qdsega: (ga: (generations: 2, population: 10), learning: (episodes: 10)))", why: "y"),
        ],
        chosen: {chosen},
    )),
)"#
        )
}

#[test]
fn round2_heldout_runs_wait_for_the_selection() {
    // STUDY.R12: no held-out seed while `chosen` is None; then the chosen arm, literal and
    // first-reading on the held-out seeds; overlapping ranges are refused.
    let plan = StudyPlan::new(config::parse("r2", &small_round2("None")).unwrap()).unwrap();
    let seeds: Vec<Vec<u64>> = plan
        .round2
        .as_ref()
        .unwrap()
        .runs
        .iter()
        .map(|r| r.specs().map(|s| s.seed).collect())
        .collect();
    assert_eq!(seeds, vec![vec![80, 81], vec![80, 81]]);
    let plan = StudyPlan::new(config::parse("r2", &small_round2(r#"Some("y")"#)).unwrap()).unwrap();
    let r2 = plan.round2.as_ref().unwrap();
    let names: Vec<(&str, R2Stage)> = r2.arms.iter().map(|(n, s, _)| (n.as_str(), *s)).collect();
    assert_eq!(
        names,
        vec![
            ("x", R2Stage::Dev),
            ("y", R2Stage::Dev),
            ("y", R2Stage::Heldout),
            ("literal", R2Stage::Heldout),
            ("first-reading", R2Stage::Heldout),
        ]
    );
    let literal: HandstandConfig = config::parse("literal.ron", LITERAL).unwrap();
    assert_eq!(r2.arms[3].2, literal);
    assert_eq!(
        r2.arms[4].2,
        config::parse::<HandstandConfig>("first-reading.ron", FIRST_READING).unwrap()
    );
    for r in &r2.runs[2..] {
        assert_eq!(r.specs().map(|s| s.seed).collect::<Vec<_>>(), vec![2000, 2001, 2002]);
    }
    // The literal file differs from first-reading only in its first population and seeds.
    let first: HandstandConfig = config::parse("first-reading.ron", FIRST_READING).unwrap();
    let mut lit = literal.clone();
    lit.qdsega.ga.initial = first.qdsega.ga.initial;
    lit.seeds = first.seeds.clone();
    assert_eq!(lit, first);
    for (bad, field) in [
        (small_round2(r#"Some("z")"#), "round2.chosen"),
        (
            small_round2("None").replace("dev_seeds: (first: 80", "dev_seeds: (first: 60"),
            "round2.dev_seeds",
        ),
        (
            small_round2("None").replace("heldout_seeds: (first: 2000", "heldout_seeds: (first: 1500"),
            "round2.heldout_seeds",
        ),
    ] {
        let err = config::parse::<StudyConfig>("bad.ron", &bad).unwrap_err().to_string();
        assert!(err.contains(field), "{field}: {err}");
    }
}

#[test]
fn round2_selection_follows_the_rule() {
    // STUDY.R11: most claims passing, then the rate sum, then fewer learning steps, then order.
    let cfg: StudyConfig = config::parse("r2", &small_round2(r#"Some("x")"#)).unwrap();
    let r2 = cfg.round2.clone().unwrap();
    let c = &r2.claims;
    let good = r2_row("y", R2Stage::Dev);
    let slow = R2Row {
        learning_steps: 5000,
        ..r2_row("x", R2Stage::Dev)
    };
    // x and y pass all six; y is cheaper, so y ranks first and `chosen: x` fails SEL-r2.
    let mut rows: Vec<R2Row> = (0..10).map(|_| slow.clone()).collect();
    rows.extend((0..10).map(|_| good.clone()));
    let order = vec![("x".to_owned(), R2Stage::Dev), ("y".to_owned(), R2Stage::Dev)];
    let s = summaries(&rows, &order, c, SizeReading::Dense);
    assert_eq!((s[0].rank, s[1].rank), (Some(2), Some(1)));
    let sel = |r2: &StudyRound2Config, rows: &[R2Row]| {
        round2_judge(r2, rows)
            .claims
            .into_iter()
            .find(|c| c.id == "SEL-r2")
            .unwrap()
            .verdict
            .to_string()
    };
    assert_eq!(sel(&r2, &rows), "fail");
    let chose_y = StudyRound2Config {
        chosen: Some("y".into()),
        ..r2.clone()
    };
    assert_eq!(sel(&chose_y, &rows), "pass");
    // More claims passing beats a larger rate sum and the cost: x fails H3r in 4 of 10 runs
    // (lower end < 0.5), y fails H5r in every run but passes the other five.
    let mut rows: Vec<R2Row> = (0..10)
        .map(|i| R2Row {
            first_success: Some(if i < 4 { 3 } else { 2 }),
            learning_steps: 10,
            ..r2_row("x", R2Stage::Dev)
        })
        .collect();
    rows.extend((0..10).map(|_| R2Row {
        size_peak: 5000,
        ..r2_row("y", R2Stage::Dev)
    }));
    let s = summaries(&rows, &order, c, SizeReading::Dense);
    assert_eq!((s[0].passing, s[1].passing), (5, 5));
    // Equal counts: the larger rate sum (x: 5 + 0.6 = 5.6 > y: 5) wins.
    assert_eq!(s[0].rank, Some(1));
    // Held-out claims exist only for the chosen arm and the two beside it.
    let ids: Vec<String> = round2_judge(&r2, &rows).claims.into_iter().map(|c| c.id).collect();
    assert!(ids.contains(&"H3-r2".to_owned()) && ids.contains(&"H5-r2-first-reading".to_owned()));
    assert!(round2_judge(&StudyRound2Config { chosen: None, ..r2 }, &rows)
        .claims
        .is_empty());
}

#[test]
fn the_chosen_variant_is_the_chosen_arm_on_its_own_seeds() {
    // STUDY.R13: `variants/round2-chosen.ron` is the study's chosen round-2 arm — its base
    // with its changes — and differs from it only in the figure seed and the seeds of the
    // rates, which lie after round 2's held-out seeds.
    let study: StudyConfig = config::parse("config.ron", DEFAULT_CONFIG).unwrap();
    let r2 = study.round2.expect("the study has a round 2");
    let name = r2.chosen.clone().expect("round 2 has chosen its arm");
    let arm = r2.arms.iter().find(|a| a.name == name).unwrap();
    let mut from_arm = arm.base.config(&arm.changes).unwrap();
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reproductions/handstand/variants/round2-chosen.ron");
    let variant: HandstandConfig = config::load(&path).unwrap();
    assert_eq!(
        (variant.seed, variant.seeds.first, variant.seeds.count),
        (2040, 2040, 40)
    );
    assert!(variant.seeds.first >= r2.heldout_seeds.first + r2.heldout_seeds.count as u64);
    from_arm.seed = variant.seed;
    from_arm.seeds = variant.seeds.clone();
    assert_eq!(from_arm, variant);
}

#[test]
fn round_3s_held_out_literal_run_is_the_literal_config_on_fresh_seeds_with_f7() {
    // STUDY.R14: reproductions/study/round3/heldout-literal.ron (and round 3b's), laid onto
    // the built-in handstand config, is variants/literal.ron with only its figure seed, its
    // seeds (the round's held-out 40), no sweep and the F7 claim changed.
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let load =
        |p: &str| -> HandstandConfig { config::load_onto(&root.join(p), SHIPPED).unwrap_or_else(|e| panic!("{e}")) };
    let literal = load("reproductions/handstand/variants/literal.ron");
    for (round, first, id) in [("round3", 3000, "F7-r3-literal"), ("round3b", 3040, "F7-r3b-literal")] {
        let heldout = load(&format!("reproductions/study/{round}/heldout-literal.ron"));
        assert_eq!(heldout.seed, first, "{round}");
        assert_eq!((heldout.seeds.first, heldout.seeds.count), (first, 40), "{round}");
        assert!(heldout.sweep.references.is_empty());
        let f7 = heldout.f7.clone().expect("an f7 section");
        assert_eq!((f7.id.as_str(), f7.min_rate), (id, 0.5));
        let back = HandstandConfig {
            seed: literal.seed,
            seeds: literal.seeds.clone(),
            sweep: literal.sweep.clone(),
            f7: None,
            ..heldout
        };
        assert_eq!(back, literal, "{round}");
    }
}

#[test]
fn round_3s_held_out_chosen_run_is_the_selected_trial_on_fresh_seeds_with_f7() {
    // STUDY.R15: reproductions/study/round3/heldout-chosen.ron (and round 3b's), laid onto
    // the built-in handstand config, is the config the search ran for selection.csv's
    // rank-1 trial (its values of trials.csv set on the space's base) with only its figure
    // seed, its seeds (the round's held-out 40), no sweep and the round's F7 claim changed.
    use qdsega_harness::tune::handstand::HandstandFamily;
    use qdsega_harness::tune::space::SearchSpace;
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    for (round, space_file, first, id) in [
        ("round3", "f7.ron", 3000, "F7-r3"),
        ("round3b", "f7g.ron", 3040, "F7-r3b"),
    ] {
        let r3 = root.join("reproductions/study").join(round);
        let selection = std::fs::read_to_string(r3.join("selection.csv")).unwrap();
        let trial: usize = selection
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .nth(1)
            .unwrap()
            .parse()
            .unwrap();
        let space =
            SearchSpace::load::<HandstandFamily>(&root.join("reproductions/study/tune").join(space_file)).unwrap();
        let mut r = csv::Reader::from_path(r3.join("handstand/tune/trials.csv")).unwrap();
        let header = r.headers().unwrap().clone();
        let row = r
            .records()
            .map(Result::unwrap)
            .find(|x| x.get(0) == Some(trial.to_string().as_str()))
            .unwrap();
        let values: Vec<String> = space
            .parameters
            .iter()
            .map(|p| {
                row.get(header.iter().position(|h| h == p.name).unwrap())
                    .unwrap()
                    .to_owned()
            })
            .collect();
        let base = space.base_text::<HandstandFamily>("base").unwrap();
        let searched: HandstandConfig = space.trial_config::<HandstandFamily>(&base, &values, "trial").unwrap();
        let heldout: HandstandConfig =
            config::load_onto(&r3.join("heldout-chosen.ron"), SHIPPED).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (heldout.seed, heldout.seeds.first, heldout.seeds.count),
            (first, first, 40),
            "{round}"
        );
        assert!(heldout.sweep.references.is_empty());
        let f7 = heldout.f7.clone().expect("an f7 section");
        assert_eq!((f7.id.as_str(), f7.min_rate), (id, 0.5));
        assert!(f7.configuration.contains(&format!("trial {trial}")));
        let back = HandstandConfig {
            seed: searched.seed,
            seeds: searched.seeds.clone(),
            sweep: searched.sweep.clone(),
            f7: None,
            ..heldout
        };
        assert_eq!(back, searched, "{round}");
    }
}
