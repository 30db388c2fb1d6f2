//! Round 2 of the body-image measurement (spec/bodyimage.md, *Round 2*, BI.R15–BI.R27): the
//! snake learners without lower agents, QDSEGA on N-link snakes under the per-N rule, and the
//! confound variants of the arm learners.

use qdsega::engine::{ga, Body, GaParams, InitialPopulation, Levels, MoveResult, Qdsega, QdsegaParams, Reward, Task};
use qdsega::equations::{eq1_update, fitness_of_table};
use qdsega::qtable::QTable;
use qdsega_harness::reproductions::bodyimage::snake::shipped_snake;
use qdsega_harness::reproductions::bodyimage::{BodyImageConfig, BodyImagePlan, DEFAULT_CONFIG};
use qdsega_robots::bodyimage::confounds::{
    first_population_draw, first_population_prior, uniform_first_population, ArmVariant, TerminalShaped,
};
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_robots::bodyimage::limit;
use qdsega_robots::bodyimage::snake::{run_one, SnakeDevConfig, SnakeLearner, SnakeRunRow};
use qdsega_robots::bodyimage::sparse::SparseQ;
use qdsega_robots::bodyimage::torque::{TorqueLearning, TorqueQ};
use qdsega_robots::bodyimage::torque_ga::TorqueGa;
use qdsega_robots::handstand::body::Pose;
use qdsega_robots::snake::body::GoalParams;
use qdsega_robots::snake::dynamics::{SnakeModel, SnakeParams};
use qdsega_robots::snake::links::torque_limit;
use qdsega_robots::snake::setup::SnakeSetup;
use qdsega_robots::snake::torque_env::{Bins, TorqueEnvParams, TorqueSnake, TORQUE_LEVELS};
use qdsega_runset::Run;
use rand::Rng as _;

/// The shipped snake with a short QDSEGA (2 generations of 5 episodes: 240 s of learning).
fn small_base() -> SnakeSetup {
    let mut b = shipped_snake();
    b.qdsega.learning.episodes = 5;
    b.qdsega.ga.generations = 2;
    b
}

fn small_config(links: Vec<usize>, seeds: Vec<u64>) -> SnakeDevConfig {
    SnakeDevConfig {
        links,
        learners: SnakeLearner::ALL.to_vec(),
        seeds,
        base: Some(small_base()),
        ..SnakeDevConfig::default()
    }
}

fn env(n: usize, params: TorqueEnvParams) -> TorqueSnake {
    let model = SnakeModel::new(&SnakeParams {
        n_links: n,
        ..SnakeParams::default()
    })
    .unwrap();
    TorqueSnake::new(model, params, &GoalParams::default()).unwrap()
}

#[test]
fn the_torque_limit_is_respected_at_every_step() {
    // BI.R15: every torque either torque learner applies, at every integration step of every
    // interval, is 0 or ±τ_max of the rule: the largest |torque| of the run equals the rule's
    // limit (reached, never exceeded), on 3 and 5 links.
    let cfg = small_config(vec![3, 5], vec![100]);
    for n in [3, 5] {
        let tau = torque_limit(n).unwrap();
        for learner in [SnakeLearner::Torque, SnakeLearner::TorqueGa] {
            let row = run_one(&cfg, n, learner, 100).unwrap();
            assert_eq!(row.max_torque_nm, Some(tau), "{learner:?} on {n} links");
            assert_eq!(row.torque_limit_nm, tau);
        }
    }
    // Every action of a 3-link snake, held for an interval from rest: the applied torques are
    // exactly the levels' 0, ±τ_max.
    let tau = 0.3;
    for a in 0..9u64 {
        let mut e = env(
            3,
            TorqueEnvParams {
                torque_limit: tau,
                ..TorqueEnvParams::default()
            },
        );
        let mut s = e.initial();
        let mut levels = Vec::new();
        e.step_action(&mut s, a, &mut levels).unwrap();
        let expected = if levels.iter().any(|&l| l != 0) { tau } else { 0.0 };
        assert_eq!(e.max_torque_applied(), expected, "action {a}: {levels:?}");
    }
}

fn csv_of(rows: &[SnakeRunRow]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).unwrap();
    }
    w.into_inner().unwrap()
}

#[test]
fn the_same_seed_gives_the_same_snake_run() {
    // BI.R19: every snake learner's row (everything but the caller's wall time) is the same
    // bytes for the same seed and config; another seed gives another torque run.
    let cfg = small_config(vec![3], vec![100, 101]);
    for learner in SnakeLearner::ALL {
        let a = run_one(&cfg, 3, learner, 100).unwrap();
        let b = run_one(&cfg, 3, learner, 100).unwrap();
        assert_eq!(csv_of(std::slice::from_ref(&a)), csv_of(&[b]), "{learner:?}");
        if learner != SnakeLearner::Qdsega {
            let c = run_one(&cfg, 3, learner, 101).unwrap();
            assert_ne!(csv_of(&[a]), csv_of(&[c]), "{learner:?}: seeds 100 and 101 ran alike");
        }
    }
}

#[test]
fn the_sparse_torque_table_equals_a_dense_one() {
    // BI.R20: on a 3-link snake with 3 × 3 bins per joint (81 states, 9 actions) every update
    // the tabular torque learner made, replayed by eq. (1) into a dense 81 × 9 table, gives
    // the sparse table's values, row maxima and greedy choices (lowest index) at every state.
    let mut e = env(
        3,
        TorqueEnvParams {
            angle_bins: Bins { count: 3, limit: 60.0 },
            rate_bins: Bins { count: 3, limit: 3.0 },
            ..TorqueEnvParams::default()
        },
    );
    let learning = TorqueLearning {
        alpha: 0.5,
        gamma: 0.95,
        epsilon: 0.4,
    };
    let learner = TorqueQ {
        learning,
        budget: 400.0,
        evaluations: 2,
        stream: 5,
    };
    let mut seen = Vec::new();
    let (out, sparse) = learner.learn_observed(&mut e, 7, |t| seen.push(t));
    assert_eq!(out.episodes, 20);
    assert_eq!(seen.len(), 20 * 200);
    let mut dense = QTable::zeros(81, 9);
    for &(s, a, r, s2) in &seen {
        eq1_update::update(&mut dense, s as usize, a as usize, r, Some(s2 as usize), 0.5, 0.95);
    }
    let stored = (0..81u64)
        .flat_map(|s| (0..9u64).map(move |a| (s, a)))
        .filter(|&(s, a)| sparse.is_stored(s, a))
        .count() as u64;
    assert_eq!(stored, sparse.entries());
    assert!(stored > 9, "too small a case: {stored} entries");
    for s in 0..81 {
        for a in 0..9 {
            assert_eq!(sparse.get(s, a), dense.get(s as usize, a as usize), "Q({s}, {a})");
        }
        assert_eq!(sparse.v_max(s), dense.v_max(s as usize), "V_max({s})");
        assert_eq!(sparse.greedy(s), dense.argmax(s as usize) as u64, "greedy({s})");
    }
}

#[test]
fn the_ga_variant_population_and_table_are_consistent() {
    // BI.R21: in every generation of the GA-structured torque learner the table's actions are
    // the population's distinct phenotypes in order, its rows the distinct states visited
    // (the initial state first), the usage counts sum to the learning intervals, the fitness
    // is eqs. (2)–(6) of that table, an individual's fitness its phenotype's, the intervals
    // include the greedy rollout, and the next population is the engine's GA applied to them
    // with the GA stream.
    let mut e = env(4, TorqueEnvParams::default());
    let mut qd = shipped_snake().qdsega;
    qd.learning.episodes = 3;
    qd.ga.generations = 3;
    qd.ga.population = 12;
    let learner = TorqueGa {
        qdsega: qd.clone(),
        gamma: 0.99,
        stream_ga: 6,
        stream_learning: 7,
    };
    learner.check().unwrap();
    let mut state = learner.start(&e, 3);
    assert_eq!(state.population.len(), 12);
    assert!(state
        .population
        .iter()
        .all(|g| g.len() == 3 && g.iter().all(|&l| l < 3)));
    let initial_code = e.state_code(&e.initial());
    for generation in 1..=3 {
        let before = state.clone();
        let g = learner.generation(&mut e, &mut state);
        assert_eq!(g.generation, generation);
        assert_eq!(g.population, before.population);
        let mut distinct: Vec<Levels> = before.population.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(g.actions, distinct);
        assert_eq!(g.q.n_actions(), g.actions.len());
        assert_eq!(g.q.n_states(), g.states.len());
        assert_eq!(g.states[0], initial_code);
        let mut codes = g.states.clone();
        codes.sort_unstable();
        codes.dedup();
        assert_eq!(codes.len(), g.states.len(), "a state has two rows");
        let per_episode = e.params().intervals_per_episode() as u64;
        assert_eq!(g.usage.iter().sum::<u64>(), 3 * per_episode);
        assert_eq!(g.intervals, 3 * per_episode + g.greedy.intervals as u64);
        let lp = &qd.learning;
        assert_eq!(g.fitness, fitness_of_table(&g.q, &g.usage, lp.p, lp.weights, lp.k_f));
        for (ind, f) in g.population.iter().zip(&g.individual_fitness) {
            let a = g.actions.iter().position(|x| x == ind).unwrap();
            assert_eq!(*f, g.fitness[a]);
        }
        let mut rng = before.rng_ga.clone();
        let expected = ga::next_population(
            &qd.ga,
            &before.population,
            &g.individual_fitness,
            TORQUE_LEVELS,
            &[],
            &[0, 0, 0],
            &mut rng,
        );
        assert_eq!(state.population, expected);
        assert_eq!(state.rng_ga, rng);
    }
    // A carried-over table is refused.
    let mut bad = learner.clone();
    bad.qdsega.learning.q_init = qdsega::engine::QInit::Inherit;
    assert_eq!(bad.check().unwrap_err().field, "qdsega.learning.q_init");
}

#[test]
fn the_snake_learners_share_qdsegas_budget() {
    // BI.R22: the shipped snake's QDSEGA takes at most 10 × (200 × 20 + 20) moves of 1 s =
    // 40 200 s; the tabular torque learner gets that many seconds of 20-s episodes (2 010),
    // the GA variant 10 × 201 episodes; on a small config every torque run learns exactly
    // QDSEGA's budget, QDSEGA never more, the random-torque reference none.
    let shipped = shipped_snake();
    assert_eq!(shipped.qdsega_seconds(), 40_200.0);
    assert_eq!(shipped.episode_seconds(), 20.0);
    let e = env(5, TorqueEnvParams::default());
    let q = TorqueQ {
        learning: TorqueLearning::of_qdsega(&shipped.qdsega, 1.0, 0.1).unwrap(),
        budget: shipped.qdsega_seconds(),
        evaluations: 10,
        stream: 5,
    };
    assert_eq!(q.episodes(&e), 2010);
    let g = TorqueGa {
        qdsega: shipped.qdsega.clone(),
        gamma: 0.99,
        stream_ga: 6,
        stream_learning: 7,
    };
    assert_eq!(g.seconds(&e), 40_200.0);
    // γ per interval carries QDSEGA's 0.9 per second: 0.9^0.1.
    assert_eq!(q.learning.gamma, qdsega::math::pow(0.9, 0.1));
    assert_eq!((q.learning.alpha, q.learning.epsilon), (0.5, 0.4));
    let cfg = small_config(vec![3], vec![100]);
    let budget = small_base().qdsega_seconds();
    assert_eq!(budget, 240.0);
    for learner in SnakeLearner::ALL {
        let row = run_one(&cfg, 3, learner, 100).unwrap();
        if learner == SnakeLearner::Qdsega {
            assert!(row.learning_s <= budget, "{row:?}");
        } else if learner == SnakeLearner::TorqueRandom {
            // The chance reference learns nothing: one episode of random torques.
            assert_eq!((row.learning_s, row.episodes), (0.0, 0), "{row:?}");
        } else {
            assert!(
                (row.learning_s - budget).abs() < 1e-9,
                "{learner:?}: {}",
                row.learning_s
            );
        }
    }
}

#[test]
fn snake_rule_gives_the_shipped_five_link_snake() {
    // BI.R23: the per-N set-up at 5 links is the shipped snake, bit for bit; at 3 links only
    // the number of links and the torque limit differ.
    let shipped = shipped_snake();
    assert_eq!(SnakeSetup::for_links(&shipped, 5).unwrap(), shipped);
    let three = SnakeSetup::for_links(&shipped, 3).unwrap();
    let mut back = three.clone();
    back.robot.n_links = 5;
    back.lower.torque_limit = 0.5;
    assert_eq!(back, shipped);
    assert!(three.lower.torque_limit < 0.5);
}

#[test]
fn the_chosen_step_is_within_tolerance_of_a_fine_one() {
    // BI.R24: with the development runs' interval (0.05 s) and step (5 ms), one interval from
    // each of 60 states of random torque play (up to 3 s in) ends within 0.1° of every joint
    // angle and 10⁻⁶ m of reward of the same interval at 0.25 ms, on 5 and 9 links.
    for n in [5usize, 9] {
        let p = |dt: f64| TorqueEnvParams {
            torque_limit: torque_limit(n).unwrap(),
            interval: 0.05,
            dt,
            ..TorqueEnvParams::default()
        };
        let (mut coarse, mut fine) = (env(n, p(0.005)), env(n, p(0.00025)));
        let mut rng = qdsega::rng::stream(4, n as u64);
        let mut s = fine.initial();
        let mut levels = vec![0u8; n - 1];
        for _ in 0..60 {
            levels.iter_mut().for_each(|l| *l = rng.random_range(0..3u8));
            let (mut a, mut b) = (s.clone(), s.clone());
            let ra = coarse.step(&mut a, &levels).unwrap();
            let rb = fine.step(&mut b, &levels).unwrap();
            assert!((ra - rb).abs() <= 1e-6, "{n} links: reward {ra} vs {rb}");
            for (x, y) in coarse
                .model()
                .joint_angles(&a)
                .iter()
                .zip(fine.model().joint_angles(&b))
            {
                assert!((x - y).abs().to_degrees() <= 0.1, "{n} links: {x} vs {y}");
            }
            s = b;
        }
    }
}

#[test]
fn the_prior_draws_follow_qdsegas_first_population() {
    // BI.R25: a `Mixed { uniform: 0.3, gene_rate: 0 }` prior draws the initial state with
    // probability 0.7 (every other draw is uniform, so it hits the initial state only by
    // chance, 19⁻³); `AroundInitial { gene_rate: 1 }` mutates every gene; the code prior is
    // the code of the drawn configuration. A sparse table's exploring choice draws a fresh
    // state's action from the prior, and on a visited state never returns a visited action
    // through the prior.
    let mixed = GaParams {
        initial: InitialPopulation::Mixed {
            uniform: 0.3,
            gene_rate: 0.0,
        },
        ..GaParams::default()
    };
    let initial = [0u8, 9, 9];
    let mut rng = qdsega::rng::stream(11, 0);
    let n = 20_000;
    let at_initial = (0..n)
        .filter(|_| first_population_draw(&mixed, &initial, 19, &mut rng) == initial)
        .count();
    let share = at_initial as f64 / n as f64;
    assert!((share - 0.7).abs() < 0.015, "{share}");
    let all = GaParams {
        initial: InitialPopulation::AroundInitial { gene_rate: 1.0 },
        ..GaParams::default()
    };
    for _ in 0..100 {
        let g = first_population_draw(&all, &initial, 19, &mut rng);
        assert!(g.iter().zip(&initial).all(|(a, b)| a != b), "{g:?}");
    }
    let mut prior = first_population_prior(&all, &[0u8, 0], 19);
    let mut q = SparseQ::new(19 * 19);
    let mut r1 = qdsega::rng::stream(12, 0);
    let mut r2 = r1.clone();
    assert_eq!(q.explore_greedy_with(5, &mut r1, &mut prior), {
        let mut p = first_population_prior(&all, &[0u8, 0], 19);
        p(&mut r2)
    });
    // Visit (and penalise) every action whose joints both move, but one: the prior (which
    // moves both joints) can then only give the one left.
    let left = 19 * 3 + 4;
    for a in 0..19 * 19u64 {
        if a / 19 != 0 && a % 19 != 0 && a != left {
            q.update(5, a, -1.0, None, 1.0, 0.9);
        }
    }
    for _ in 0..200 {
        let a = q.explore_greedy_with(5, &mut r1, &mut prior);
        assert!(!q.is_stored(5, a), "a visited action {a} from the prior");
    }
    let qd = uniform_first_population(&QdsegaParams::default());
    assert_eq!(qd.ga.initial, InitialPopulation::Uniform);
}

fn small_arm_plan() -> BodyImagePlan {
    let cfg: BodyImageConfig = qdsega_runset::config::parse_onto(
        "test",
        "(links: [2, 3], budget: 3000, stage: Development, dev_seeds: (first: 100, count: 2),
        claims: (bi3_links: 3), witness: (planner: (max_expansions: 2000), joints: [2], margins: [1.0]))",
        DEFAULT_CONFIG,
    )
    .unwrap();
    BodyImagePlan::new(cfg).unwrap()
}

#[test]
fn terminal_shaping_telescopes_to_the_start_potential() {
    // BI.R26: with every terminal state at potential 0, the discounted shaping of a trial
    // that ends at the goal and of one that ends in a penalty both sum to −k Φ(s₀); a
    // non-terminal move is shaped as shipped.
    let plan = small_arm_plan();
    let arm = limit::arm(2);
    let hs = plan.task(0, &arm);
    let k = plan.hs.task.shaping;
    let gamma = plan.hs.qdsega.learning.gamma;
    let shaped = TerminalShaped {
        inner: hs.clone(),
        weight: k,
    };
    let pose = |l: &[u8]| Pose::new(l);
    // A path from hanging (0, 9) up to the handstand (18, 9) through (9, 9).
    let path: Vec<Vec<u8>> = vec![vec![0, 9], vec![9, 9], vec![18, 9]];
    assert!(hs.reached(&path[2]) && !hs.reached(&path[1]));
    let start = k * hs.potential(&path[0]);
    let mut to_goal = 0.0;
    for (t, w) in path.windows(2).enumerate() {
        let r = Task::reward(&shaped, &pose(&w[0]), &pose(&w[1]), &w[1]);
        to_goal += qdsega::math::pow(gamma, t as f64) * r.shaping;
        if t == 0 {
            assert_eq!(r, Task::reward(&hs, &pose(&w[0]), &pose(&w[1]), &w[1]));
        }
    }
    assert!((to_goal + start).abs() < 1e-12, "{to_goal} vs {}", -start);
    // One move up, then a penalty: γ⁰ F(s₀, s₁) + γ¹ (−k Φ(s₁)).
    let first = Task::reward(&shaped, &pose(&path[0]), &pose(&path[1]), &path[1]).shaping;
    let penalty = shaped.penalty_shaping(&pose(&path[1]), &path[1]);
    assert!((first + gamma * penalty + start).abs() < 1e-12);
    assert_eq!(Task::penalty_shaping(&hs, &pose(&path[1]), &path[1]), 0.0);
    // A shipped run's spec does not name a variant; a variant's row is labelled with it; a
    // variant that does not apply is refused.
    let shipped = plan.learner_run(0, 2, LearnerKind::BodyImage, 100);
    assert!(!ron::to_string(&shipped).unwrap().contains("variant"));
    let mut run = shipped.clone();
    run.variant = ArmVariant::TerminalShaping;
    assert!(ron::to_string(&run).unwrap().contains("variant:TerminalShaping"));
    assert_eq!(run.run(None).unwrap().learner, "body-image/terminal-shaping");
    run.variant = ArmVariant::QdsegaUniformFirst;
    assert!(run.run(None).is_err());
}

/// One joint, three levels: every move is penalised.
struct Wall;
impl Body for Wall {
    type Physical = ();
    fn n_joints(&self) -> usize {
        1
    }
    fn levels(&self) -> usize {
        3
    }
    fn initial(&self) -> (Levels, ()) {
        (vec![0], ())
    }
    fn try_move(&mut self, _c: &[u8], _p: &(), _d: &[u8]) -> MoveResult<()> {
        MoveResult::Penalty
    }
}

/// A task whose penalties are shaped by `extra`.
struct Shaped {
    extra: f64,
}
impl Task<Wall> for Shaped {
    fn reward(&self, _f: &(), _t: &(), _l: &[u8]) -> Reward {
        Reward::default()
    }
    fn is_goal(&self, _l: &[u8], _p: &()) -> bool {
        false
    }
    fn penalty_shaping(&self, _from: &(), _from_levels: &[u8]) -> f64 {
        self.extra
    }
}

#[test]
fn the_engine_adds_the_tasks_penalty_shaping() {
    // BI.R27: with α = 1 every action QDSEGA tried from the initial state is worth exactly
    // penalty + the task's penalty shaping (−1 − 0.25); with the default shaping (0) the
    // penalty alone.
    let params: QdsegaParams = qdsega_runset::config::parse(
        "t",
        "(learning: (alpha: 1.0, episodes: 30), ga: (population: 3, initial: Uniform))",
    )
    .unwrap();
    for (extra, expected) in [(-0.25, -1.25), (0.0, -1.0)] {
        let mut q = Qdsega::new(Wall, Shaped { extra }, params.clone(), 1).unwrap();
        let out = q.generation();
        let tried: Vec<f64> = out.q.row(0).iter().copied().filter(|&v| v != 0.0).collect();
        assert!(!tried.is_empty());
        assert!(tried.iter().all(|&v| v == expected), "{tried:?}");
    }
}

mod common;

/// A small round-2 run set: the 2-link arm, 2 development seeds, every variant, every snake
/// arm on the 3-link snake with a sliver of the budget.
const SMALL_ROUND2: &str = r#"(links: [2], budget: 2000, stage: Development, dev_seeds: (first: 100, count: 2),
    tasks: [(name: "handstand", goal_height: 0.95)],
    claims: (bi3_links: 2, steps_tasks: ["handstand"]),
    witness: (planner: (max_expansions: 2000), joints: [2], margins: [1.0]),
    round2: Some((
        snake_links: [3],
        snake_arms: [
            (name: "snake-qdsega", learner: Qdsega),
            (name: "torque", learner: Torque),
            (name: "torque-tuned", learner: Torque, alpha: Some(0.02), epsilon: Some(0.1)),
            (name: "torque-ga", learner: TorqueGa),
            (name: "torque-random", learner: TorqueRandom),
        ],
        torque: (interval: 0.05, dt: 0.005, angle_bins: (count: 3, limit: 90.0), rate_bins: (count: 2, limit: 1.0)),
        success_progress: 0.1,
        budget_factor: 0.002,
        variants: [(BodyImage, BodyImageQdsegaPrior), (Qdsega, QdsegaUniformFirst), (RawJoints, TerminalShaping)],
        claims: (rate: 0.5, by_links: 9, qdsega: "snake-qdsega", torque: "torque", torque_tuned: "torque-tuned", torque_ga: "torque-ga"),
    )),
)"#;

#[test]
#[ignore = "runs QDSEGA on the 3-link snake for its full 10 generations (about 10 s in release, minutes in a debug build); cargo test --release --test bodyimage_torque -- --ignored round_two"]
fn round_two_is_wired_verified_and_sharded() {
    // BI.R28: with a `round2` section, `reproduce bodyimage` writes snake.csv (one row per
    // snake arm, N and seed, the arm's name in the learner column), snake_summary.csv, the
    // variants' rows in bodyimage.csv, summary.csv and fits.csv; it judges exactly BI4, BI4-tuned, BI5, BI3-prior and
    // BI3-uniform; `verify` re-judges them from the files; two shards merge to the whole run.
    let root = tempfile::tempdir().unwrap();
    let whole = root.path().join("whole");
    common::reproduce("bodyimage", &common::options(SMALL_ROUND2, &whole)).unwrap();
    let dir = whole.join("bodyimage");
    let snake: Vec<SnakeRunRow> = qdsega_runset::read_csv(&dir.join("snake.csv")).unwrap();
    assert_eq!(snake.len(), 5 * 2);
    assert!(snake.iter().all(|r| r.wall_s == 0.0 && r.n_links == 3));
    assert_eq!(snake.iter().filter(|r| r.learner == "torque-tuned").count(), 2);
    let rows: Vec<qdsega_harness::runs::learner::LearnerRow> =
        qdsega_runset::read_csv(&dir.join("bodyimage.csv")).unwrap();
    for label in [
        "qdsega",
        "body-image/qdsega-prior",
        "qdsega/uniform-first",
        "raw-joints/terminal-shaping",
    ] {
        assert_eq!(rows.iter().filter(|r| r.learner == label).count(), 2, "{label}");
    }
    assert!(dir.join("snake_summary.csv").exists());
    // summary.csv and fits.csv cover the variants too, after the shipped learners.
    // (task, n_links, learner, runs, … in summary.csv; task, learner, runs, … in fits.csv)
    let column = |file: &str, k: usize| -> Vec<String> {
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').nth(k).unwrap().to_owned())
            .collect()
    };
    let (summary, fits) = (column("summary.csv", 2), column("fits.csv", 1));
    for label in [
        "body-image/qdsega-prior",
        "qdsega/uniform-first",
        "raw-joints/terminal-shaping",
    ] {
        assert_eq!(summary.iter().filter(|l| *l == label).count(), 1, "{label}");
        assert_eq!(fits.iter().filter(|l| *l == label).count(), 1, "{label}");
    }
    assert_eq!(fits.last().unwrap(), "raw-joints/terminal-shaping");
    let written = qdsega_runset::claims::read(&dir.join("claims.csv")).unwrap();
    let ids: Vec<&str> = written.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids, ["BI4", "BI4-tuned", "BI5", "BI3-prior", "BI3-uniform"]);
    match common::verify("bodyimage", &whole) {
        qdsega_runset::Verified::Claims(c) => assert_eq!(c, written),
        qdsega_runset::Verified::Broken(why) => panic!("{why}"),
    }
    let shards = common::shards("bodyimage", root.path(), 2, SMALL_ROUND2);
    let merged = root.path().join("merged");
    qdsega_harness::cli::merge(&merged, &shards).unwrap();
    assert_eq!(common::files(&merged.join("bodyimage")), common::files(&dir));
}

#[test]
fn the_round_two_config_is_the_pre_registered_one() {
    // BI.R29: reproductions/bodyimage/variants/round2.ron, laid onto the shipped config,
    // holds what spec/bodyimage.md *Round 2* registers: held-out seeds 2000–2019, N = 3, 5,
    // 7, 9, the five snake arms, Δt 0.05 s, 5-ms steps, 3 × ±90° and 2 × ±1 rad/s bins, γ
    // per second, success at 0.1 m, the full budget, the five variants and the claims'
    // thresholds; it plans 20 × 4 × 5 snake runs.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/reproductions/bodyimage/variants/round2.ron"
    ))
    .unwrap();
    let cfg: BodyImageConfig = qdsega_runset::config::parse_onto("round2.ron", &text, DEFAULT_CONFIG).unwrap();
    assert_eq!(cfg.seeds(), (2000..2020).collect::<Vec<u64>>());
    let r2 = cfg.round2.clone().unwrap();
    assert_eq!(r2.snake_links, [3, 5, 7, 9]);
    let arms: Vec<(&str, SnakeLearner, Option<f64>, Option<f64>)> = r2
        .snake_arms
        .iter()
        .map(|a| (a.name.as_str(), a.learner, a.alpha, a.epsilon))
        .collect();
    assert_eq!(
        arms,
        [
            ("snake-qdsega", SnakeLearner::Qdsega, None, None),
            ("torque", SnakeLearner::Torque, None, None),
            ("torque-tuned", SnakeLearner::Torque, Some(0.02), Some(0.1)),
            ("torque-ga", SnakeLearner::TorqueGa, None, None),
            ("torque-random", SnakeLearner::TorqueRandom, None, None),
        ]
    );
    let t = &r2.torque;
    assert_eq!((t.interval, t.dt), (0.05, 0.005));
    assert_eq!(
        (t.angle_bins, t.rate_bins),
        (Bins { count: 3, limit: 90.0 }, Bins { count: 2, limit: 1.0 })
    );
    assert_eq!(t.discount, qdsega_robots::bodyimage::snake::Discount::SamePerSecond);
    assert_eq!((r2.success_progress, r2.budget_factor), (0.1, 1.0));
    assert_eq!(r2.variants.len(), 5);
    assert_eq!((r2.claims.rate, r2.claims.by_links), (0.5, 9));
    assert_eq!((cfg.claims.bi3_gap, cfg.claims.bi3_links), (0.3, 10));
    let plan = BodyImagePlan::new(cfg).unwrap();
    let round2 = plan.round2.as_ref().unwrap();
    assert_eq!(round2.snake.len(), 20 * 4 * 5);
    assert_eq!(plan.runs.len() + round2.variants.len(), 7 * 20 * (4 + 5));
    assert!(round2
        .snake
        .specs()
        .all(|r| r.setup.base == shipped_snake() && r.setup.budget_factor == 1.0));
}
