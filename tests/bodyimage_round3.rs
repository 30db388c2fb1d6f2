//! Round 3 of the body-image measurement as a run set (spec/bodyimage.md, *Round 3*): its
//! files, claims, `verify` and shards.

mod common;

use qdsega_harness::reproductions::bodyimage::round3::rows::{BestGaitRow, Round3Row, Round3SummaryRow};

/// A small round-3 run set: the 3-link snake, 2 development seeds, every kind of arm with a
/// sliver of its budget, the ×10 arm on one seed.
const SMALL_ROUND3: &str = r#"(
    round3: Some((
        snake_links: [3],
        seeds: (first: 100, count: 2),
        snake_arms: [
            (name: "snake-qdsega", learner: Qdsega),
            (name: "torque", learner: Torque),
            (name: "torque-random", learner: TorqueRandom),
        ],
        policy_arms: [
            (name: "ars", learner: Ars((step: 0.02, noise: 0.01, directions: 1, top: 1)), budget_factor: 0.002),
            (name: "cma", learner: Cma((sigma0: 0.5, population_scale: 1)), budget_factor: 0.003),
            (name: "ars+clock", learner: Ars((step: 0.02, noise: 0.01, directions: 1, top: 1)), inputs: StateAndClock, budget_factor: 0.002),
        ],
        chance_seeds: (first: 150, count: 3),
        extra: Some((
            arms: [(name: "ars-x10", learner: Ars((step: 0.02, noise: 0.01, directions: 1, top: 1)), budget_factor: 0.02)],
            links: [3],
            seeds: (first: 100, count: 1),
        )),
        torque: (interval: 0.05, dt: 0.005, angle_bins: (count: 3, limit: 90.0), rate_bins: (count: 2, limit: 1.0)),
        success_progress: 0.1,
        budget_factor: 0.002,
        claims: (qdsega: "snake-qdsega", random: "torque-random", judged: ["ars", "cma"], share: 0.5,
                 chance_share_rate: 0.05, bootstrap: 200, bootstrap_seed: 3000),
    )),
)"#;

#[test]
#[ignore = "runs QDSEGA on the 3-link snake for its 10 generations and 216 gaits (about 15 s in release, minutes in a debug build); cargo test --release --test bodyimage_round3 -- --ignored"]
fn round_three_is_wired_verified_and_sharded() {
    // BI.R39: with a `round3` section, `reproduce bodyimage` runs round 3 only and writes
    // best_gait.csv (v*(N)), chance.csv (the chance reference on its development seeds),
    // snake.csv (one row per learner, N and seed, the ×10 arm's included, each with its
    // speed share over v*(N)) and snake_summary.csv; it judges exactly BI6 and BI7 for the
    // judged learners; `verify` re-judges them from the files; two shards merge to the whole.
    let root = tempfile::tempdir().unwrap();
    let whole = root.path().join("whole");
    common::reproduce("bodyimage", &common::options(SMALL_ROUND3, &whole)).unwrap();
    let dir = whole.join("bodyimage");
    assert!(!dir.join("bodyimage.csv").exists() && !dir.join("witness.csv").exists());
    let best: Vec<BestGaitRow> = qdsega_runset::read_csv(&dir.join("best_gait.csv")).unwrap();
    assert_eq!(best.len(), 1);
    assert_eq!((best[0].n_links, best[0].grid_points), (3, 216));
    assert!(best[0].speed_m_per_s > 0.0);
    let chance: Vec<Round3Row> = qdsega_runset::read_csv(&dir.join("chance.csv")).unwrap();
    assert_eq!(chance.iter().map(|r| r.seed).collect::<Vec<_>>(), [150, 151, 152]);
    let snake: Vec<Round3Row> = qdsega_runset::read_csv(&dir.join("snake.csv")).unwrap();
    let learners: Vec<&str> = snake.iter().map(|r| r.learner.as_str()).collect();
    assert_eq!(
        learners,
        [
            "snake-qdsega",
            "snake-qdsega",
            "torque",
            "torque",
            "torque-random",
            "torque-random",
            "ars",
            "ars",
            "cma",
            "cma",
            "ars+clock",
            "ars+clock",
            "ars-x10"
        ]
    );
    for r in &snake {
        assert_eq!(r.speed_share, r.speed_m_per_s / best[0].speed_m_per_s, "{r:?}");
        assert!(r.max_torque_nm.is_none_or(|t| t <= r.torque_limit_nm), "{r:?}");
    }
    assert_eq!(snake[10].inputs, "state+clock");
    assert_eq!(snake[12].learning_s, 10.0 * snake[6].learning_s);
    let summary: Vec<Round3SummaryRow> = qdsega_runset::read_csv(&dir.join("snake_summary.csv")).unwrap();
    assert_eq!(summary.len(), 7);
    assert!(summary
        .iter()
        .all(|r| (r.learner == "torque-random") == r.chance_p.is_none()));
    for f in [
        "round3_success.svg",
        "round3_share.svg",
        "round3_curves_N3.svg",
        "chance_summary.csv",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let written = qdsega_runset::claims::read(&dir.join("claims.csv")).unwrap();
    let ids: Vec<&str> = written.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids, ["BI6-ars", "BI6-cma", "BI7-ars-3", "BI7-cma-3"]);
    match common::verify("bodyimage", &whole) {
        qdsega_runset::Verified::Claims(c) => assert_eq!(c, written),
        qdsega_runset::Verified::Broken(why) => panic!("{why}"),
    }
    let shards = common::shards("bodyimage", root.path(), 2, SMALL_ROUND3);
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &shards).unwrap();
    assert_eq!(common::files(&merged.join("bodyimage")), common::files(&dir));
}

#[test]
fn the_round_three_config_is_the_registered_one() {
    // BI.R42: reproductions/bodyimage/variants/round3.ron, laid onto the shipped config, holds
    // what spec/bodyimage.md *Round 3* registers and the development selection picked: N = 3,
    // 5, 7, 9, held-out seeds 3000–3019, the three round-2 learners, the selected ARS
    // (ars-n4-nu05) and CMA-ES (cma-s05-2l) arms with their clock variants at the base
    // budget, the chance reference's seeds 100–199, the ×10 arm at N = 5 and 9 on 3000–3009,
    // round 2's torque settings and threshold, the claims' thresholds; it plans 864 gaits,
    // 400 chance runs, 240 snake runs and 360 policy runs.
    use qdsega_harness::reproductions::bodyimage::{BodyImageConfig, BodyImagePlan, DEFAULT_CONFIG};
    use qdsega_robots::bodyimage::policy::Inputs;
    use qdsega_robots::bodyimage::policy_arm::{ArsArm, CmaArm, PolicyLearner};
    use qdsega_robots::bodyimage::snake::SnakeLearner;
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/reproductions/bodyimage/variants/round3.ron")).unwrap();
    let cfg: BodyImageConfig = qdsega_runset::config::parse_onto("round3.ron", &text, DEFAULT_CONFIG).unwrap();
    let r3 = cfg.round3.clone().unwrap();
    assert_eq!(r3.snake_links, [3, 5, 7, 9]);
    assert_eq!(r3.seeds.seeds(), (3000..3020).collect::<Vec<u64>>());
    assert_eq!(r3.chance_seeds.seeds(), (100..200).collect::<Vec<u64>>());
    let snake: Vec<(&str, SnakeLearner)> = r3.snake_arms.iter().map(|a| (a.name.as_str(), a.learner)).collect();
    assert_eq!(
        snake,
        [
            ("snake-qdsega", SnakeLearner::Qdsega),
            ("torque", SnakeLearner::Torque),
            ("torque-random", SnakeLearner::TorqueRandom)
        ]
    );
    assert!(r3.snake_arms.iter().all(|a| a.alpha.is_none() && a.epsilon.is_none()));
    let ars = PolicyLearner::Ars(ArsArm {
        step: 0.02,
        noise: 0.05,
        directions: 4,
        top: 2,
    });
    let cma = PolicyLearner::Cma(CmaArm {
        sigma0: 0.5,
        population_scale: 2,
    });
    let policy: Vec<(&str, PolicyLearner, Inputs, f64)> = r3
        .policy_arms
        .iter()
        .map(|a| (a.name.as_str(), a.learner, a.inputs, a.budget_factor))
        .collect();
    assert_eq!(
        policy,
        [
            ("ars", ars, Inputs::State, 1.0),
            ("cma", cma, Inputs::State, 1.0),
            ("ars+clock", ars, Inputs::StateAndClock, 1.0),
            ("cma+clock", cma, Inputs::StateAndClock, 1.0)
        ]
    );
    // The selected arms are the development selection's.
    let selection =
        std::fs::read_to_string(format!("{root}/reproductions/bodyimage/round3-dev/selection.csv")).unwrap();
    let selected: Vec<&str> = selection
        .lines()
        .filter(|l| l.ends_with(",true"))
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(selected, ["ars-n4-nu05", "cma-s05-2l"]);
    let x = r3.extra.clone().unwrap();
    assert_eq!(
        (x.links.as_slice(), x.seeds.seeds()),
        (&[5, 9][..], (3000..3010).collect::<Vec<u64>>())
    );
    let extra: Vec<(&str, PolicyLearner, f64)> = x
        .arms
        .iter()
        .map(|a| (a.name.as_str(), a.learner, a.budget_factor))
        .collect();
    assert_eq!(extra, [("ars-x10", ars, 10.0), ("cma-x10", cma, 10.0)]);
    let t = &r3.torque;
    assert_eq!(
        (t.interval, t.dt, t.angle_bins.count, t.rate_bins.count, t.evaluations),
        (0.05, 0.005, 3, 2, 10)
    );
    assert_eq!((r3.success_progress, r3.budget_factor), (0.1, 1.0));
    let c = &r3.claims;
    assert_eq!(
        (c.qdsega.as_str(), c.random.as_str()),
        ("snake-qdsega", "torque-random")
    );
    assert_eq!(c.judged, ["ars", "cma"]);
    assert_eq!(
        (c.share, c.chance_share_rate, c.bootstrap, c.bootstrap_seed),
        (0.5, 0.05, 10_000, 3000)
    );
    let plan = BodyImagePlan::new(cfg).unwrap();
    let p = plan.round3.as_ref().unwrap();
    let gaits: usize = p.gaits.iter().map(|(_, r)| r.len()).sum();
    assert_eq!(
        (gaits, p.chance.len(), p.snake.len(), p.policy.len()),
        (864, 400, 240, 360)
    );
    assert!(plan.runs.is_empty() && plan.witness.is_empty());
}
