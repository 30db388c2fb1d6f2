//! The learners without a body image on the torque-driven snake: the linear torque policy
//! (`bodyimage::policy`), ARS V2-t (`bodyimage::ars`) and CMA-ES (`bodyimage::cma`), with their
//! budget and learning curve (`bodyimage::policy_run`).
//!
//! Every test says what it guards against.

use proptest::prelude::*;
use qdsega_robots::bodyimage::ars::{ars_update, Ars, ArsParams, Direction};
use qdsega_robots::bodyimage::cma::{Cma, CmaParams, CmaSearch};
use qdsega_robots::bodyimage::policy::{run_episode, Inputs, LinearPolicy, PolicyError};
use qdsega_robots::bodyimage::policy_run::{PolicyBudget, PolicyOutcome};
use qdsega_robots::snake::body::GoalParams;
use qdsega_robots::snake::dynamics::{SnakeModel, SnakeParams, SnakeState};
use qdsega_robots::snake::torque_env::{TorqueEnvParams, TorqueSnake};

/// The round-2 torque snake on `n` links under `limit` (Δt 0.05 s, 5-ms RK4 steps, 20-s
/// episodes, the shipped robot and goal).
fn snake(n: usize, limit: f64) -> TorqueSnake {
    let model = SnakeModel::new(&SnakeParams {
        n_links: n,
        ..SnakeParams::default()
    })
    .unwrap();
    let params = TorqueEnvParams {
        torque_limit: limit,
        interval: 0.05,
        dt: 0.005,
        ..TorqueEnvParams::default()
    };
    TorqueSnake::new(model, params, &GoalParams::default()).unwrap()
}

fn budget(seconds: f64) -> PolicyBudget {
    PolicyBudget {
        seconds,
        curve_points: 10,
    }
}

fn ars(seconds: f64) -> Ars {
    Ars {
        params: ArsParams {
            budget: budget(seconds),
            ..ArsParams::default()
        },
    }
}

fn cma(seconds: f64) -> Cma {
    Cma {
        params: CmaParams {
            budget: budget(seconds),
            ..CmaParams::default()
        },
    }
}

/// A parameter: mostly moderate, sometimes huge, sometimes NaN or infinite.
fn parameter() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -5.0..5.0f64,
        2 => prop_oneof![Just(1e300), Just(-1e300), Just(1e200), Just(-7e305)],
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    ]
}

/// A moving 5-link snake: any pose within ±90° per joint, link rates within ±20 rad/s, any
/// heading, velocity within ±2 m/s.
fn state() -> impl Strategy<Value = SnakeState> {
    (
        prop::collection::vec(-1.6..1.6f64, 4),
        -10.0..10.0f64,
        prop::collection::vec(-20.0..20.0f64, 5),
        (-2.0..2.0f64, -2.0..2.0f64),
    )
        .prop_map(|(phi, heading, rates, (vx, vy))| {
            let mut s = SnakeState::at_rest(&phi, heading, [0.3, -0.2]);
            s.theta_dot = rates;
            s.p_dot = [vx, vy];
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    /// The torque limit always holds: for any parameters, normalisation, state, time and
    /// limit, a policy either is refused at construction (a non-finite parameter, named) or
    /// gives torques within ±τ_max, never NaN, or refuses to act with a clear error (huge
    /// weights overflowing to ∞ − ∞), leaving zero torques; and the snake, driven by what it
    /// gives for one interval, never applies more than τ_max. A sign or scale slip in the
    /// clip, or a NaN passed through, fails it.
    #[test]
    fn the_torque_limit_always_holds(
        theta in prop::collection::vec(parameter(), LinearPolicy::parameter_count(4, Inputs::StateAndClock)),
        shift in prop::collection::vec(-3.0..3.0f64, Inputs::StateAndClock.len(4)),
        scale in prop::collection::vec(prop_oneof![3 => 0.0..10.0f64, 1 => Just(0.0)], Inputs::StateAndClock.len(4)),
        s in state(),
        t in 0.0..20.0f64,
        limit in 0.05..2.0f64,
    ) {
        let bad = theta.iter().position(|x| !x.is_finite());
        let policy = LinearPolicy::new(4, Inputs::StateAndClock, theta, shift, scale);
        let policy = match (policy, bad) {
            (Err(e), Some(i)) => {
                prop_assert_eq!(e.field, format!("theta[{i}]"));
                return Ok(());
            }
            (Ok(p), None) => p,
            (r, b) => return Err(TestCaseError::fail(format!("{r:?} with non-finite parameter {b:?}"))),
        };
        let mut o = Vec::new();
        qdsega_robots::bodyimage::policy::observe(&s, t, Inputs::StateAndClock, &mut o);
        let mut tau = vec![f64::NAN; 4];
        match policy.act(&o, limit, &mut tau) {
            Ok(()) => prop_assert!(tau.iter().all(|x| !x.is_nan() && x.abs() <= limit), "{:?}", tau),
            Err(PolicyError::NanTorque { .. }) => prop_assert!(tau.iter().all(|&x| x == 0.0)),
        }
        let mut env = snake(5, limit);
        let mut s2 = s.clone();
        env.step_torques(&mut s2, &tau);
        prop_assert!(env.max_torque_applied() <= limit);
    }
}

/// BI.R32: The snake applies at most τ_max whatever torque it is asked for (the clamp of
/// `TorqueSnake::step_torques`), and whole episodes of huge random policies never apply more:
/// the limit holds at the motor, not only in the policy.
#[test]
fn the_snake_clamps_every_torque_to_the_limit() {
    let mut env = snake(5, 0.5);
    let mut s = env.initial();
    env.step_torques(&mut s, &[3.0, -1e300, f64::INFINITY, 0.2]);
    assert_eq!(env.max_torque_applied(), 0.5);
    let p = LinearPolicy::parameter_count(4, Inputs::State);
    for k in 0..4 {
        let theta: Vec<f64> = (0..p).map(|i| 1e3 * (((i * 7 + k * 13) % 11) as f64 - 5.0)).collect();
        let policy = LinearPolicy::unnormalised(4, Inputs::State, theta).unwrap();
        let e = run_episode(&mut env, &policy, None);
        assert!(e.finite && e.intervals == 400, "{e:?}");
        assert!(e.max_torque <= 0.5 && env.max_torque_applied() <= 0.5, "{e:?}");
    }
}

/// The physics of the continuous torques is the tabular torque learner's: holding
/// (+τ_max, −τ_max, 0, +τ_max) with `step_torques` gives, bit for bit, the state and reward of
/// the levels (2, 1, 0, 2) with `step`, interval after interval. A different step count,
/// hold or integrator would differ.
#[test]
fn continuous_torques_integrate_as_the_levels_do() {
    let (mut a, mut b) = (snake(5, 0.5), snake(5, 0.5));
    let (mut sa, mut sb) = (a.initial(), b.initial());
    for k in 0..40 {
        let sign = if k % 10 < 5 { 1.0 } else { -1.0 };
        let levels: [u8; 4] = if sign > 0.0 { [2, 1, 0, 2] } else { [1, 2, 0, 1] };
        let tau = [0.5 * sign, -0.5 * sign, 0.0, 0.5 * sign];
        let ra = a.step(&mut sa, &levels);
        let rb = b.step_torques(&mut sb, &tau);
        assert_eq!(ra, rb);
        assert_eq!(sa, sb);
    }
    assert_eq!(a.intervals(), b.intervals());
}

fn ron(o: &PolicyOutcome) -> String {
    ron::to_string(o).unwrap()
}

/// BI.R33: The same seed gives the same run, bit for bit (every field of the outcome, compared as
/// values and as their serialised text), for ARS and CMA-ES; another seed gives another
/// policy. A draw from an unseeded or shared generator, or an order that depends on anything
/// but the seed, breaks the first; a stream that ignores the seed breaks the second.
#[test]
fn the_same_seed_gives_the_same_run() {
    let run_ars = |seed| ars(400.0).learn_seeded(&mut snake(5, 0.5), seed).unwrap();
    let run_cma = |seed| cma(600.0).learn_seeded(&mut snake(5, 0.5), seed).unwrap();
    for run in [&run_ars as &dyn Fn(u64) -> PolicyOutcome, &run_cma] {
        let (a, b, c) = (run(7), run(7), run(8));
        assert_eq!(a, b);
        assert_eq!(ron(&a), ron(&b));
        assert_ne!(a.policy.theta, c.policy.theta);
        assert!(a.learning_episodes > 0);
    }
}

/// BI.R34: ARS's update equals a hand-computed step on a 2-parameter quadratic.
///
/// Objective (a return, to be maximised): R(θ) = −(θ₁ − 1)² − 2θ₂², from θ = (0, 0) with
/// ν = 0.1, α = 0.05 and two fixed directions, drawn in this order:
/// - δ_a = (0.6, 0.8): θ + νδ_a = (0.06, 0.08), r₊ = −0.94² − 2·0.08² = −0.8836 − 0.0128 =
///   −0.8964; θ − νδ_a = (−0.06, −0.08), r₋ = −1.06² − 0.0128 = −1.1364.
/// - δ_b = (1, 0): θ + νδ_b = (0.1, 0), r₊ = −0.81; θ − νδ_b = (−0.1, 0), r₋ = −1.21.
///
/// Maxima: −0.8964 (a) and −0.81 (b), so b ranks first.
/// - **b = 1**: kept {δ_b}; returns −0.81, −1.21: mean −1.01, σ_R = 0.2 (population std);
///   θ' = θ + α/(1·0.2)·(−0.81 + 1.21)·δ_b = 0.25·0.4·(1, 0) = (0.1, 0).
/// - **b = 2**: kept {δ_b, δ_a}; returns −0.81, −1.21, −0.8964, −1.1364: mean −1.0132,
///   deviations 0.2032, −0.1968, 0.1168, −0.1232, squares summing to 0.10884096, variance
///   0.02721024, σ_R = √0.02721024 ≈ 0.1649553, α/(2σ_R) ≈ 0.1515562;
///   θ' = α/(2σ_R)·(0.4·δ_b + 0.24·δ_a) = α/(2σ_R)·(0.544, 0.192) ≈ (0.0824466, 0.0290988).
///
/// A wrong ranking, σ_R over the wrong returns or with n − 1, a missing 1/b, or a step along
/// r₋ − r₊ gives other numbers.
#[test]
fn ars_update_equals_a_hand_computed_step() {
    let r = |t: [f64; 2]| -(t[0] - 1.0) * (t[0] - 1.0) - 2.0 * t[1] * t[1];
    let (nu, alpha) = (0.1, 0.05);
    let dir = |d: [f64; 2]| Direction {
        delta: d.to_vec(),
        plus: r([nu * d[0], nu * d[1]]),
        minus: r([-nu * d[0], -nu * d[1]]),
    };
    let dirs = vec![dir([0.6, 0.8]), dir([1.0, 0.0])];
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(dirs[0].plus, -0.8964) && close(dirs[0].minus, -1.1364));
    assert!(close(dirs[1].plus, -0.81) && close(dirs[1].minus, -1.21));

    let mut theta = [0.0, 0.0];
    let s = ars_update(&mut theta, &dirs, 1, alpha);
    assert_eq!(s.kept, vec![1]);
    assert!(close(s.sigma_r, 0.2), "{s:?}");
    assert!(close(theta[0], 0.1) && close(theta[1], 0.0), "{theta:?}");

    let mut theta = [0.0, 0.0];
    let s = ars_update(&mut theta, &dirs, 2, alpha);
    let sigma = 0.02721024f64.sqrt();
    assert_eq!(s.kept, vec![1, 0]);
    assert!(close(s.sigma_r, sigma), "{s:?}");
    let c = 0.05 / (2.0 * sigma);
    assert!(close(theta[0], c * 0.544) && close(theta[1], c * 0.192), "{theta:?}");
    assert!((theta[0] - 0.0824466).abs() < 1e-7 && (theta[1] - 0.0290988).abs() < 1e-7);
}

/// BI.R35: CMA-ES minimises a 10-dimensional sphere f(x) = Σ xᵢ² from x₀ = (3, …, 3), σ₀ = 1, the
/// crate's λ = 10: on each of seeds 1–5, the best value falls below 10⁻¹⁰ within 3 000
/// evaluations and the mean ends within 10⁻⁴ of the optimum. A broken wrapper (wrong sign,
/// objective not reaching the crate, a mean not read back) cannot get there.
#[test]
fn cma_minimises_a_ten_dimensional_sphere() {
    for seed in 1..=5u64 {
        let sphere = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
        let mut s = CmaSearch::new(vec![3.0; 10], 1.0, None, seed, sphere).unwrap();
        assert_eq!(s.population(), 10);
        while s.best().is_none_or(|b| b.1 >= 1e-10) && s.evaluations() < 3000 {
            assert_eq!(s.generation(), None, "seed {seed}: stopped early");
        }
        let (_, best) = s.best().unwrap();
        let norm = s.mean().iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(
            best < 1e-10,
            "seed {seed}: {best} after {} evaluations",
            s.evaluations()
        );
        assert!(norm < 1e-4, "seed {seed}: |mean| {norm}");
    }
}

/// BI.R36: The learning curve has its 10 points at jB/10 of the budget, each taken once the learning
/// seconds reach it (or, for the points a whole iteration cannot reach, at the stop with the
/// final policy); the judged behaviour is the final policy's episode, equal to the last point;
/// the budget is spent in whole iterations and never exceeded; RK4 steps are 10 per interval
/// of 400-interval episodes. Wrong bookkeeping of any of these fails it.
#[test]
fn learning_curves_and_the_budget_are_kept() {
    // CMA-ES at 5 links: λ = 15, 300 s a generation; 1 000 s holds 3 generations (900 s),
    // so the curve's points at 1 000 s and beyond are taken at the stop.
    for (out, budget_s, per_iteration) in [
        (ars(1000.0).learn_seeded(&mut snake(5, 0.5), 3).unwrap(), 1000.0, 2u64),
        (cma(1000.0).learn_seeded(&mut snake(5, 0.5), 3).unwrap(), 1000.0, 15),
    ] {
        let it_s = per_iteration as f64 * 20.0;
        assert_eq!(out.episodes_per_iteration, per_iteration);
        assert_eq!(out.learning_episodes, out.iterations * per_iteration);
        assert!(
            out.learning_s <= budget_s && budget_s - out.learning_s < it_s,
            "{}",
            out.learning_s
        );
        assert_eq!(out.diverged_episodes, 0);
        assert_eq!(out.learning_rk4_steps, out.learning_episodes * 4000);
        assert_eq!(out.curve.len(), 10);
        for (j, c) in out.curve.iter().enumerate() {
            let target = budget_s * (j + 1) as f64 / 10.0;
            assert!((c.target_s - target).abs() < 1e-9);
            if target <= out.learning_s {
                // Taken after the first iteration reaching it.
                assert!(c.used_s >= target && c.used_s < target + it_s, "{c:?}");
            } else {
                assert_eq!(c.used_s, out.learning_s, "{c:?}");
            }
        }
        let last = out.curve.last().unwrap();
        assert_eq!(last.progress_m, out.behaviour.progress_m);
        assert_eq!(out.behaviour.intervals, 400);
        assert!((out.behaviour.speed_m_per_s - out.behaviour.progress_m / 20.0).abs() < 1e-15);
        assert!(out.behaviour.max_torque_nm <= 0.5 && out.max_torque_nm <= 0.5);
        // Each measurement is one 400-interval episode: the initial policy's, and one per
        // distinct evaluation moment.
        assert_eq!(out.evaluation_rk4_steps % 4000, 0);
    }
}

/// BI.R37: Measurements are not learning: with 1 curve point or 10, the same seed learns the same
/// policy in the same number of episodes (the evaluation episodes neither count toward the
/// budget nor feed ARS's state statistics nor CMA-ES's search).
#[test]
fn evaluations_change_nothing_the_learner_does() {
    let few = |p: &mut PolicyBudget| p.curve_points = 1;
    let mut a1 = ars(600.0);
    few(&mut a1.params.budget);
    let mut c1 = cma(900.0);
    few(&mut c1.params.budget);
    let pairs = [
        (
            ars(600.0).learn_seeded(&mut snake(5, 0.5), 11).unwrap(),
            a1.learn_seeded(&mut snake(5, 0.5), 11).unwrap(),
        ),
        (
            cma(900.0).learn_seeded(&mut snake(5, 0.5), 11).unwrap(),
            c1.learn_seeded(&mut snake(5, 0.5), 11).unwrap(),
        ),
    ];
    for (ten, one) in pairs {
        assert_eq!(ten.policy, one.policy);
        assert_eq!(ten.learning_episodes, one.learning_episodes);
        assert_eq!(ten.behaviour, one.behaviour);
        assert_eq!(one.curve.len(), 1);
        assert!(ten.evaluation_rk4_steps > one.evaluation_rk4_steps);
    }
}
