//! The body-image reproduction (spec/bodyimage.md, BI.R*): the limit rule, the budget
//! accounting, each learner against the 2-link optimum, determinism, the claims and the
//! config.

use std::collections::VecDeque;
use std::path::Path;

use approx::assert_relative_eq;
mod common;

use common::{files, options, reproduce, shards, verify};
use qdsega::engine::{Body, Levels, MoveResult, QdsegaParams, Reward, Task};
use qdsega::math;
use qdsega_harness::reproductions::bodyimage::rows::{self, WitnessRow};
use qdsega_harness::reproductions::bodyimage::{judge, BodyImageConfig, BodyImagePlan, DEFAULT_CONFIG};
use qdsega_harness::runs::learner::LearnerRow as RunRow;
use qdsega_robots::bodyimage::env::{Env, TaskProgress};
use qdsega_robots::bodyimage::learner::{Learner, LearnerKind, QParams};
use qdsega_robots::bodyimage::limit;
use qdsega_robots::bodyimage::qdsega::QdsegaLearner;
use qdsega_robots::bodyimage::random::RandomSearch;
use qdsega_robots::bodyimage::tabular::{DesiredStates, Tabular, UnitSteps};
use qdsega_robots::handstand::arm::{Arm, MoveCheck};
use qdsega_robots::handstand::graph::{explore_with, solvable_threshold, ExploreOptions};
use qdsega_runset::claims::Verdict;
use qdsega_runset::{Run, RunOptions, Verified};
use rayon::prelude::*;

/// A small run set: 2 and 3 links, 2 development seeds, a short budget.
const SMALL: &str = "(links: [2, 3], budget: 3000, stage: Development, dev_seeds: (first: 100, count: 2),
    claims: (bi3_links: 3), witness: (planner: (max_expansions: 2000), joints: [2], margins: [1.0]))";

fn plan(text: &str) -> BodyImagePlan {
    let cfg: BodyImageConfig = qdsega_runset::config::parse_onto("test", text, DEFAULT_CONFIG).unwrap();
    BodyImagePlan::new(cfg).unwrap()
}

#[test]
fn the_limit_rule_keeps_every_arm_weak_and_the_two_link_arm_solvable() {
    // BI.R1: τ_max = 0.8 · ½ n² (m g l = 1): 1.6, 3.6, …, 40. With that limit the straight
    // swing-up (peak ½ n² at the horizontal) is blocked on every arm; at the full peak it
    // is realised (so "blocked" is not vacuous). 2 links: solvable at 0.8 · 2 = 1.6, not
    // at 0.7 · 2 = 1.4; the bisected threshold lies in (1.58, 1.59) (√2.5 = 1.5811), so
    // 0.8 is the smallest one-decimal share. 3 links at 3.6: solvable.
    for n in [2usize, 3, 4, 5, 6, 8, 10] {
        let a = limit::arm(n);
        let l = limit::limit(&a, 0.8);
        assert_relative_eq!(l, 0.4 * (n * n) as f64, max_relative = 1e-12);
        assert!(limit::straight_swing_up_blocked(&a, l, 1.0), "n = {n}");
        assert!(
            !limit::straight_swing_up_blocked(&a, limit::limit(&a, 1.0), 1.0),
            "n = {n}"
        );
    }
    let opts = ExploreOptions {
        count_edges: false,
        stop_at_goal: true,
    };
    let a2 = limit::arm(2);
    assert!(explore_with(&a2, limit::limit(&a2, 0.8), 1.0, opts)
        .unwrap()
        .optimum
        .is_some());
    assert!(explore_with(&a2, limit::limit(&a2, 0.7), 1.0, opts)
        .unwrap()
        .optimum
        .is_none());
    let (lo, hi) = solvable_threshold(&a2, 1.0, 1e-4).unwrap();
    assert!(lo > 1.58 && hi < 1.59, "({lo}, {hi})");
    let a3 = limit::arm(3);
    assert!(explore_with(&a3, limit::limit(&a3, 0.8), 1.0, opts)
        .unwrap()
        .optimum
        .is_some());
}

#[test]
fn every_arm_of_the_run_set_has_a_realisable_handstand() {
    // BI.R2: under its limit every arm of the shipped run set reaches the straight handstand
    // by realisable moves: BFS on 2–3 links, the planner's witness (re-checked by
    // Arm::check_move) on 4–10; at least 2 moves, since the swing-up is blocked.
    let p = plan("()");
    for (k, &n) in p.cfg.links.iter().enumerate() {
        let run = p.witness.get(k).unwrap();
        let record = run.run(None).unwrap();
        let bfs = p
            .bfs
            .specs()
            .find(|b| b.n_links == n)
            .map(|b| b.run(None).unwrap().optimum);
        let w = WitnessRow::of(n, run.witness.limit, p.cfg.limit_share, &record, bfs.flatten());
        let fewest = w.bfs_fewest_moves.or(w.witness_moves);
        assert!(fewest.is_some_and(|m| m >= 2), "{w:?}");
        assert!(w.straight_swing_up_blocked, "{w:?}");
        if let Some(t) = w.witness_peak_torque {
            assert!(t <= w.limit * (1.0 + 1e-9), "{w:?}");
        }
    }
}

/// A body whose moves are all penalised (or all realised), counting every try.
struct Stub {
    penalise: bool,
    calls: u64,
}

impl Body for Stub {
    type Physical = Levels;
    fn n_joints(&self) -> usize {
        2
    }
    fn levels(&self) -> usize {
        19
    }
    fn initial(&self) -> (Levels, Levels) {
        (vec![0, 9], vec![0, 9])
    }
    fn try_move(&mut self, _c: &[u8], _p: &Levels, desired: &[u8]) -> MoveResult<Levels> {
        self.calls += 1;
        if self.penalise {
            MoveResult::Penalty
        } else {
            MoveResult::Realised(desired.to_vec())
        }
    }
}

/// A task never reached.
struct Never;

impl Task<Stub> for Never {
    fn reward(&self, _f: &Levels, _t: &Levels, _l: &[u8]) -> Reward {
        Reward::default()
    }
    fn is_goal(&self, _l: &[u8], _p: &Levels) -> bool {
        false
    }
}

fn stub_env(penalise: bool, budget: u64) -> Env<Stub, Never> {
    let progress: TaskProgress = Box::new(|_| 0.0);
    Env::new(Stub { penalise, calls: 0 }, Never, progress, budget)
}

const Q: QParams = QParams {
    alpha: 0.5,
    gamma: 0.9,
    epsilon: 0.2,
    penalty: -1.0,
};

fn small_qdsega() -> QdsegaLearner {
    QdsegaLearner {
        params: qdsega_runset::config::parse(
            "t",
            "(learning: (episodes: 5, max_steps: 4), ga: (population: 10, generations: 5))",
        )
        .unwrap(),
    }
}

fn learn_any(kind: LearnerKind, env: &mut Env<Stub, Never>) -> qdsega_robots::bodyimage::LearnerOutcome {
    match kind {
        LearnerKind::Qdsega => small_qdsega().learn(env, 1),
        LearnerKind::BodyImage => Tabular {
            space: DesiredStates { n: 2, levels: 19 },
            q: Q,
            episode_steps: 20,
            eval_every: 10,
            stream: 2,
        }
        .learn(env, 1),
        LearnerKind::RawJoints => Tabular {
            space: UnitSteps { n: 2, levels: 19 },
            q: Q,
            episode_steps: 20,
            eval_every: 10,
            stream: 3,
        }
        .learn(env, 1),
        LearnerKind::Random => RandomSearch {
            episode_steps: 20,
            stream: 4,
        }
        .learn(env, 1),
    }
}

#[test]
fn every_attempted_move_counts_and_no_learner_exceeds_its_budget() {
    // BI.R3: on a body that penalises every move, or realises every move of a task never
    // reached, (b)–(d) spend exactly their budget; every move the body saw is a step or an
    // evaluation move; QDSEGA never exceeds the budget either. A bug that skipped counting
    // penalised moves, or let the last episode run past the budget, fails here.
    for penalise in [true, false] {
        for budget in [1u64, 7, 1000] {
            for kind in LearnerKind::ALL {
                let mut env = stub_env(penalise, budget);
                let out = learn_any(kind, &mut env);
                let calls = env.body.inner().calls;
                assert_eq!(env.steps() + env.eval_moves(), calls, "{kind:?} {penalise} {budget}");
                assert!(env.steps() <= budget, "{kind:?}: {} > {budget}", env.steps());
                if kind != LearnerKind::Qdsega {
                    assert_eq!(env.steps(), budget, "{kind:?} {penalise}");
                    assert!(out.episodes >= 1);
                }
                if penalise && kind != LearnerKind::Qdsega {
                    assert_eq!(out.penalties, out.episodes, "{kind:?}: every episode ends in a penalty");
                }
            }
        }
    }
}

#[test]
fn qdsega_runs_only_generations_that_fit_the_budget() {
    // BI.R12: a generation of 5 episodes × 4 steps plus a 4-move greedy rollout takes at
    // most 24 steps, exactly 24 when every move is realised and the goal never reached.
    // Budget 2 × 24 + 1: two generations, 48 steps; budget 23: none; budget 1000: all 5.
    let q = small_qdsega();
    assert_eq!(q.worst_generation(), 24);
    for (budget, generations) in [(49u64, 2usize), (23, 0), (1000, 5)] {
        let mut env = stub_env(false, budget);
        let out = q.learn(&mut env, 3);
        assert_eq!(out.generations, Some(generations), "budget {budget}");
        assert_eq!(env.steps(), 24 * generations as u64, "budget {budget}");
        assert_eq!(env.eval_moves(), 0);
    }
}

/// Fewest moves from hanging into the goal region by BFS, with `targets(c)` the desired
/// states a learner can order from `c`.
fn region_bfs(
    arm: &Arm,
    lim: f64,
    goal: &dyn Fn(&[u8]) -> bool,
    targets: &dyn Fn(&[u8]) -> Vec<Vec<u8>>,
) -> Option<usize> {
    let mut dist = std::collections::BTreeMap::new();
    let start = arm.hanging();
    dist.insert(start.clone(), 0usize);
    let mut queue = VecDeque::from([start]);
    while let Some(c) = queue.pop_front() {
        let d = dist[&c];
        if goal(&c) {
            return Some(d);
        }
        for t in targets(&c) {
            if !dist.contains_key(&t) && arm.check_move(&c, &t, lim, 1.0) == MoveCheck::Realised {
                dist.insert(t.clone(), d + 1);
                queue.push_back(t);
            }
        }
    }
    None
}

#[test]
fn each_learner_reaches_the_two_link_handstand_against_the_bfs_optimum() {
    // BI.R4: 2 links at 1.6 m g l, budget 20 000. The fewest desired-state moves into the
    // goal region (tip ≥ 0.95 · 2) and the fewest unit steps, by BFS; every learner
    // reaches the goal within the budget, and a greedy policy that succeeds needs at least
    // the fewest moves of its own move model (a learner claiming fewer would be counting
    // wrong). Raw-joints' greedy policy does not succeed on every seed (REPORT.md): the
    // first of seeds 1–10 on which it does is checked.
    let p = plan("(budget: 20000)");
    let arm = limit::arm(2);
    let lim = limit::limit(&arm, 0.8);
    let task = p.task(0, &arm);
    let goal = |c: &[u8]| task.reached(c);
    let all: Vec<Vec<u8>> = (0..19u8).flat_map(|a| (0..19u8).map(move |b| vec![a, b])).collect();
    let fewest_moves = region_bfs(&arm, lim, &goal, &|_| all.clone()).unwrap();
    let unit = UnitSteps { n: 2, levels: 19 };
    let fewest_steps = region_bfs(&arm, lim, &goal, &|c| {
        (0..9)
            .map(|a| {
                let mut out = Vec::new();
                qdsega_robots::bodyimage::tabular::ActionSpace::target(&unit, c, a, &mut out);
                out
            })
            .collect()
    })
    .unwrap();
    assert!(
        fewest_moves >= 2 && fewest_steps >= 18,
        "{fewest_moves}, {fewest_steps}"
    );
    for kind in LearnerKind::ALL {
        let rows: Vec<RunRow> = (1..=10)
            .map(|seed| p.learner_run(0, 2, kind, seed).run(None).unwrap())
            .collect();
        assert!(
            rows[0].success && rows[0].steps_to_success.is_some_and(|s| s <= 20_000),
            "{:?}",
            rows[0]
        );
        let fewest = if kind == LearnerKind::RawJoints {
            fewest_steps
        } else {
            fewest_moves
        };
        let greedy = rows.iter().find(|r| r.greedy_success);
        let g = greedy.unwrap_or_else(|| panic!("{kind:?}: no greedy success on seeds 1–10"));
        if kind != LearnerKind::RawJoints {
            assert!(rows[0].greedy_success, "{kind:?}: {:?}", rows[0]);
        }
        let moves = g.greedy_moves.unwrap();
        assert!(moves >= fewest, "{kind:?}: {moves} moves < fewest {fewest}");
        assert!(g.steps_to_greedy.is_some_and(|s| s >= g.steps_to_success.unwrap()));
    }
}

#[test]
fn same_seed_same_record_and_parallel_equals_serial() {
    // BI.R7: every record of the small run set, computed one by one, equals the same record
    // computed again, and the run set computed in parallel (rayon) equals the serial one.
    let p = plan(SMALL);
    let specs: Vec<_> = p.runs.specs().collect();
    let run = |s: &&qdsega_harness::runs::learner::LearnerRun| -> RunRow { s.run(None).unwrap() };
    let serial: Vec<RunRow> = specs.iter().map(run).collect();
    let again: Vec<RunRow> = specs.iter().map(run).collect();
    let parallel: Vec<RunRow> = specs.par_iter().map(run).collect();
    assert_eq!(serial, again);
    assert_eq!(serial, parallel);
    assert_eq!(serial.len(), 2 * 2 * 4 * 2);
    let witnesses: Vec<_> = p.witness.specs().map(|w| w.run(None).unwrap()).collect();
    let parallel: Vec<_> = p
        .witness
        .specs()
        .collect::<Vec<_>>()
        .par_iter()
        .map(|w| w.run(None).unwrap())
        .collect();
    assert_eq!(witnesses, parallel);
}

#[test]
fn outputs_are_byte_identical_and_rejudge_equals_the_written_claims() {
    // BI.R8: two runs of the same config write the same bytes (figures included); `verify`
    // re-judges from bodyimage.csv the claims of claims.csv; a changed row is caught.
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for d in [a.path(), b.path()] {
        reproduce("bodyimage", &options(SMALL, d)).unwrap();
    }
    let (fa, fb) = (files(&a.path().join("bodyimage")), files(&b.path().join("bodyimage")));
    let names: Vec<&str> = fa.iter().map(|f| f.0.as_str()).collect();
    for f in [
        "bodyimage.csv",
        "summary.csv",
        "fits.csv",
        "witness.csv",
        "claims.csv",
        "success_handstand.svg",
        "steps_lift.svg",
        "entries_handstand.svg",
    ] {
        assert!(names.contains(&f), "{f} missing: {names:?}");
    }
    assert_eq!(fa, fb);
    let written = qdsega_runset::claims::read(&a.path().join("bodyimage/claims.csv")).unwrap();
    match verify("bodyimage", a.path()) {
        Verified::Claims(c) => assert_eq!(c, written),
        Verified::Broken(why) => panic!("{why}"),
    }
    assert_eq!(written.len(), 4);
    // Tamper with the rows (and nothing else): verify must notice.
    let csv = a.path().join("bodyimage/bodyimage.csv");
    let text = std::fs::read_to_string(&csv).unwrap().replacen("true", "false", 1);
    std::fs::write(&csv, text).unwrap();
    assert!(matches!(verify("bodyimage", a.path()), Verified::Broken(_)));
}

#[test]
fn shards_merge_to_the_unsharded_run() {
    // BI.R7: the small run set in two shards, merged, writes exactly the files of one
    // unsharded run (each run is seeded from its own spec, never from its shard).
    let root = tempfile::tempdir().unwrap();
    reproduce("bodyimage", &options(SMALL, &root.path().join("whole"))).unwrap();
    let shards = shards("bodyimage", root.path(), 2, SMALL);
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &shards).unwrap();
    assert_eq!(
        files(&merged.join("bodyimage")),
        files(&root.path().join("whole/bodyimage"))
    );
}

fn row(task: &str, n: usize, learner: LearnerKind, seed: u64, steps: Option<u64>) -> RunRow {
    RunRow {
        task: task.into(),
        goal_height: 0.95,
        n_links: n,
        limit: 1.0,
        learner: learner.label().into(),
        seed,
        success: steps.is_some(),
        steps_to_success: steps,
        greedy_success: steps.is_some(),
        steps_to_greedy: steps,
        greedy_moves: steps.map(|_| 2),
        steps: steps.unwrap_or(1000),
        eval_moves: 0,
        episodes: 1,
        penalties: 0,
        entries: 0,
        move_checks: 0,
        moves_asked: 0,
        generations: None,
        eval_end: None,
        eval_untried: None,
        best_tip: 0.5,
    }
}

#[test]
fn claims_follow_the_rows() {
    // BI.R10: arms 2, 6, 10; budget 100 000; 4 seeds. Passing world: raw-joints succeeds
    // at 2 links only, with steps 100·e^n (slope 1); qdsega always, in 100 + seed steps
    // (slope 0); body-image never at 10 links. Then BI1 (raw 0/4 at 6 ≤ 6, qdsega 4/4
    // everywhere), BI2 (raw slope ≥ 1 − censoring flattens it to (ln 1e5 − 2 − ln 100)/8 ≈
    // 0.61 > 0) and BI3 (1 − 0 ≥ 0.3) pass. Failing world: qdsega fails at 10 links once
    // per two seeds (BI1 fails), raw-joints's steps flat (BI2 fails), body-image as good
    // as qdsega (BI3 fails).
    let cfg: BodyImageConfig = qdsega_runset::config::parse_onto(
        "t",
        "(links: [2, 6, 10], budget: 100000, claims: (steps_tasks: [\"handstand\"]))",
        DEFAULT_CONFIG,
    )
    .unwrap();
    let world = |pass: bool| -> Vec<RunRow> {
        let mut rows = Vec::new();
        for n in [2usize, 6, 10] {
            for seed in 0..4u64 {
                let raw = if pass {
                    (n == 2).then(|| (100.0 * math::exp(n as f64)) as u64)
                } else {
                    Some(500 + seed)
                };
                let qd = (pass || n < 10 || seed % 2 == 0).then_some(100 + seed);
                let bi = if pass { (n < 10).then_some(50) } else { Some(60) };
                rows.push(row("handstand", n, LearnerKind::RawJoints, seed, raw));
                rows.push(row("handstand", n, LearnerKind::Qdsega, seed, qd));
                rows.push(row("handstand", n, LearnerKind::BodyImage, seed, bi));
            }
        }
        rows
    };
    let verdicts = |rows: &[RunRow]| -> Vec<(String, Verdict)> {
        judge::claims(&cfg, rows)
            .into_iter()
            .map(|c| (c.id, c.verdict))
            .collect()
    };
    let ids = ["BI1", "BI2-handstand", "BI3"];
    assert_eq!(
        verdicts(&world(true)),
        ids.map(|i| (i.to_owned(), Verdict::Pass)).to_vec()
    );
    assert_eq!(
        verdicts(&world(false)),
        ids.map(|i| (i.to_owned(), Verdict::Fail)).to_vec()
    );
    // Censoring: raw-joints's fit uses the budget for its failures.
    let (fit, censored) = rows::steps_fit(&world(true), "handstand", LearnerKind::RawJoints.label(), 100_000);
    let fit = fit.unwrap();
    assert_eq!(censored, 8);
    let (y2, y) = (
        qdsega::math::ln((100.0 * qdsega::math::exp(2.0)).floor()),
        qdsega::math::ln(100_000.0),
    );
    // Four points at x = 2 and eight at y = ln 1e5 (x = 6, 10): slope (y − y2)/8.
    assert!((fit.slope - (y - y2) / 8.0).abs() < 1e-9, "{fit:?}");
}

#[test]
fn bad_configs_name_the_field_and_seeds_are_split() {
    // BI.R11: out-of-range values name their field; held-out seeds overlapping the
    // development seeds are refused; a file's error names the file and the line; --seed
    // and --seeds are refused (the seeds are pre-registered).
    let bad = |text: &str| -> String {
        qdsega_runset::config::parse_onto::<BodyImageConfig>("t", text, DEFAULT_CONFIG)
            .unwrap_err()
            .to_string()
    };
    for (text, field) in [
        ("(heldout_seeds: (first: 150, count: 20))", "heldout_seeds"),
        ("(limit_share: 1.0)", "limit_share"),
        ("(links: [3, 2])", "links"),
        ("(links: [2, 13])", "links"),
        ("(budget: 0)", "budget"),
        ("(raw_joints: (episode_steps: 0))", "raw_joints.episode_steps"),
        (
            "(tasks: [(name: \"handstand\", goal_height: 0.95)])",
            "claims.steps_tasks[0]",
        ),
        ("(tasks: [(name: \"a/b\", goal_height: 0.5)])", "tasks[0].name"),
        ("(claims: (bi3_links: 7))", "claims.bi3_links"),
        ("(learners: [Qdsega, Qdsega])", "learners"),
        ("(heldout_seeds: (first: 1000, count: 100000))", "heldout_seeds.count"),
    ] {
        let e = bad(text);
        assert!(e.contains(&format!("`{field}`")), "{text}: {e}");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.ron");
    std::fs::write(&path, "(\n    links: [2, 3],\n    limit_share: 1.5,\n)\n").unwrap();
    let e = qdsega_runset::config::load_onto::<BodyImageConfig>(&path, DEFAULT_CONFIG)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.ron:3") && e.contains("limit_share"), "{e}");
    let opts = RunOptions {
        out: dir.path().to_path_buf(),
        seed: Some(5),
        quiet: true,
        ..Default::default()
    };
    let e = reproduce("bodyimage", &opts).unwrap_err().to_string();
    assert!(e.contains("pre-registered"), "{e}");
}

#[test]
fn committed_results_verify() {
    // BI.R13: reproductions/bodyimage/ holds a finished run whose manifest, hashes and
    // claims (re-judged from bodyimage.csv) check out, judged on the held-out seeds.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reproductions");
    match verify("bodyimage", &root) {
        Verified::Claims(c) => {
            assert_eq!(c.len(), 4);
            assert!(c.iter().all(|c| c.measured.contains("held-out seeds")), "{c:?}");
        }
        Verified::Broken(why) => panic!("{why}"),
    }
}

#[test]
fn the_shipped_config_is_the_pre_registered_one() {
    // BI.R1, BI.R11: the built-in config loads, runs the held-out seeds 1000–1019 on
    // 2–10 links with all four learners, and its QDSEGA is the shipped handstand config's.
    let p = plan("()");
    assert_eq!(p.cfg.links, vec![2, 3, 4, 5, 6, 8, 10]);
    assert_eq!(p.cfg.seeds(), (1000..1020).collect::<Vec<u64>>());
    assert_eq!(p.cfg.learners, LearnerKind::ALL.to_vec());
    let hs = qdsega_harness::runs::arm_config::shipped_handstand().unwrap();
    let shipped: QdsegaParams = hs.qdsega;
    assert_eq!(p.hs.qdsega, shipped);
    let lp = &shipped.learning;
    assert_eq!(
        p.cfg.budget,
        (shipped.ga.generations * (lp.episodes * lp.max_steps + lp.max_steps)) as u64
    );
}
