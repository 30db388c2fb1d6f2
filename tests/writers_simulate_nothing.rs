//! The writers and the judge of a reproduction run no simulation (spec/config.md, *Writers
//! compute nothing*): every number they write comes from a record, so `verify --rerun`
//! re-executes every number a reader sees.
//!
//! Each reproduction's tiny run set is executed through a plan that reads the process's
//! simulation counter ([`qdsega_robots::handstand::work`]: move checks, BFS move tests,
//! planner expansions, bound probes, conic solves, environment steps) around its
//! `Plan::write`; the runs must have counted work (so the counter sees them), the writers
//! and the judge none. One test in its own binary, so no other test counts meanwhile.

use std::path::Path;
use std::sync::Mutex;

use qdsega_harness::reproductions::bodyimage::BodyImageReproduction;
use qdsega_harness::reproductions::handstand::HandstandReproduction;
use qdsega_harness::reproductions::reachable::{ReachableConfig, ReachablePlan};
use qdsega_harness::reproductions::study::StudyReproduction;
use qdsega_harness::runs::arm_config::{HandstandConfig, HANDSTAND_CONFIG};
use qdsega_robots::handstand::work::{self, WorkDone};
use qdsega_runset::claims::Claim;
use qdsega_runset::config::{config_text, parse_onto};
use qdsega_runset::{
    execute, ExecuteOptions, Group, OnBase, Plan, Records, ReproError, Reproduction, RunOptions, Sink,
};

/// A plan that counts the work its writers and its judge do.
struct Watched<'a> {
    plan: &'a dyn Plan,
    write: Mutex<Option<WorkDone>>,
}

impl Plan for Watched<'_> {
    fn groups(&self) -> Vec<&dyn Group> {
        self.plan.groups()
    }

    fn write(&self, records: &Records, out: &mut Sink) -> Result<Vec<Claim>, ReproError> {
        let before = work::done();
        let claims = self.plan.write(records, out);
        *self.write.lock().unwrap() = Some(work::done().since(&before));
        claims
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        self.plan.rejudge(dir)
    }
}

/// Runs `plan` (config text `config`) as reproduction `name`; panics unless its runs did
/// simulation work and its writers and its judge (from the files) did none.
fn runs_simulate_writers_do_not(name: &str, config: &str, plan: &dyn Plan) {
    let out = tempfile::tempdir().unwrap();
    let watched = Watched {
        plan,
        write: Mutex::new(None),
    };
    let start = work::done();
    let exec = ExecuteOptions {
        quiet: true,
        ..Default::default()
    };
    execute(name, config, &watched, out.path(), &exec).unwrap();
    let everything = work::done().since(&start);
    let writing = watched.write.lock().unwrap().expect("the writers ran");
    assert!(
        everything.since(&writing).move_checks > 0,
        "{name}: the runs counted no move check ({everything:?}): the counter sees nothing"
    );
    assert!(writing.is_nothing(), "{name}: the writers simulated: {writing:?}");
    let before = work::done();
    plan.rejudge(&out.path().join(name)).unwrap();
    let judging = work::done().since(&before);
    assert!(judging.is_nothing(), "{name}: the judge simulated: {judging:?}");
}

/// The effective config of reproduction `R` from `text` merged onto its built-in config,
/// as its text and its plan.
fn planned<R: Reproduction>(text: &str) -> (String, R::Plan) {
    let input: R::Input = parse_onto("small.ron", text, R::DEFAULT_CONFIG).unwrap();
    let cfg = R::effective(input, &RunOptions::default()).unwrap();
    (config_text(&cfg), R::plan(cfg).unwrap())
}

const SMALL_HANDSTAND: &str = "(
    qdsega: (learning: (episodes: 10), ga: (population: 10, generations: 3)),
    seeds: (first: 1, count: 2),
    sweep: (references: [FirstKHorizontal(k: 3), FirstKHorizontal(k: 10)], seeds: 1),
    witness: (planner: (max_expansions: 200), joints: [2], margins: [1.0]),
)";

const SMALL_REACHABLE: &str = "(
    reduced: [(n_links: 2, limit: Some(1.6))],
    qdsega: (learning: (episodes: 10), ga: (population: 10, generations: 3)),
    seeds: (first: 1, count: 1),
    move_sample: Some(5),
    directions: 12,
    tip_samples: 20,
    witness: (planner: (max_expansions: 200), joints: [2], margins: [1.0]),
    bisect: (planner: (max_expansions: 100), joints: [2], tolerance: 5.0),
    one_move_samples: 50,
)";

const SMALL_STUDY: &str = r#"(
    dev_seeds: (first: 50, count: 1),
    heldout_seeds: (first: 60, count: 1),
    arms: [
        (name: "s-one", added: "2026-12-13", stage: Screening,
         changes: "(qdsega: (ga: (generations: 2, population: 10), learning: (episodes: 10)))", why: "x"),
        (name: "paper-literal", added: "2026-12-13", stage: Judged,
         changes: "(qdsega: (ga: (generations: 2, population: 10), learning: (episodes: 10)))", why: "x"),
        (name: "best", added: "2026-12-13", stage: Judged,
         changes: "(qdsega: (ga: (generations: 2, population: 10), learning: (episodes: 10)))", why: "x"),
    ],
    curve: (arm: "best", limits: [25.5], seeds: (first: 60, count: 1)),
    reduced: (arm: "best", n_links: 2, limit: Some(1.6), seeds: (first: 60, count: 1)),
    witness: (planner: (max_expansions: 100), joints: [2], margins: [1.0]),
    round2: Some((
        registered: "2026-12-18",
        dev_seeds: (first: 80, count: 1),
        heldout_seeds: (first: 2000, count: 1),
        arms: [(name: "x", added: "2026-12-18", base: Literal,
                changes: "(qdsega: (ga: (generations: 2, population: 10), learning: (episodes: 10)))", why: "x")],
        chosen: Some("x"),
    )),
)"#;

/// Two arms, one seed, a short budget; with a round 2 of one variant and one cheap snake arm.
const SMALL_BODYIMAGE: &str = r#"(links: [2, 3], budget: 2000, stage: Development, dev_seeds: (first: 100, count: 1),
    tasks: [(name: "handstand", goal_height: 0.95)],
    claims: (bi3_links: 3, steps_tasks: ["handstand"]),
    witness: (planner: (max_expansions: 2000), joints: [2], margins: [1.0]),
    round2: Some((
        snake_links: [3],
        snake_arms: [(name: "random", learner: TorqueRandom)],
        torque: (interval: 0.05, dt: 0.005, angle_bins: (count: 3, limit: 90.0), rate_bins: (count: 2, limit: 1.0)),
        success_progress: 0.1,
        budget_factor: 0.002,
        variants: [(Qdsega, QdsegaUniformFirst)],
        claims: (rate: 0.5, by_links: 9, qdsega: "random", torque: "random", torque_tuned: "random", torque_ga: "random"),
    )),
)"#;

#[test]
fn writers_and_judges_run_no_simulation() {
    // WRITE.R1: for a tiny run set of handstand, reachable, study (with its round 2) and
    // bodyimage (without and with its round 2), the runs count work and `Plan::write` (the
    // rows, the judge, the writers) and `Plan::rejudge` count none.
    let (text, plan) = planned::<HandstandReproduction>(SMALL_HANDSTAND);
    runs_simulate_writers_do_not("handstand", &text, &plan);

    let hs: HandstandConfig = parse_onto("small.ron", SMALL_HANDSTAND, HANDSTAND_CONFIG).unwrap();
    let cfg: ReachableConfig = parse_onto(
        "small.ron",
        SMALL_REACHABLE,
        qdsega_harness::reproductions::reachable::DEFAULT_CONFIG,
    )
    .unwrap();
    let text = config_text(&OnBase {
        config: cfg.clone(),
        base: hs.clone(),
    });
    runs_simulate_writers_do_not("reachable", &text, &ReachablePlan::new(cfg, hs));

    let (text, plan) = planned::<StudyReproduction>(SMALL_STUDY);
    runs_simulate_writers_do_not("study", &text, &plan);

    let without_round2 = SMALL_BODYIMAGE.split("    round2:").next().unwrap().to_owned() + ")";
    let (text, plan) = planned::<BodyImageReproduction>(&without_round2);
    assert!(plan.round2.is_none());
    runs_simulate_writers_do_not("bodyimage", &text, &plan);
    let (text, plan) = planned::<BodyImageReproduction>(SMALL_BODYIMAGE);
    assert!(plan.round2.is_some());
    runs_simulate_writers_do_not("bodyimage", &text, &plan);
}
