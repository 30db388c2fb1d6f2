//! Instruction counts (iai-callgrind) of the hot kernels: the regression gate, with
//! `process.rs`'s small whole reproduction.
//!
//! Callgrind counts the instructions of each benchmark function alone (its inputs are built
//! before the count starts), so the counts do not depend on what else the machine does.
//! `run.sh` (this folder) runs this bench and `process.rs` and compares every count with
//! `baseline.txt`: a count more than 3% above its baseline fails, and a renewed baseline
//! needs a line in REPORT.md saying why.
//!
//! | benchmark | what one call does |
//! |---|---|
//! | `handstand::generation_first` | generation 1 of the shipped handstand config's figure run (fresh memo, no lens) |
//! | `handstand::figure_run` | that figure run's 60 generations, no lens |
//! | `handstand::check_move` | `Arm::check_move` of the 10-link arm: joints 2–3 to +90° (blocked); joint 1 up, 91 samples (realised) |
//! | `equations::eq4` | eq. (4) `fit_q` on a normalised 101 × 100 table |
//! | `snake::rk4_step` | one `SnakeModel::rk4_step_in` of 1 ms at N = 5 and N = 9 links |
//!
use std::hint::black_box;

use iai_callgrind::{library_benchmark, library_benchmark_group, main};
use qdsega::engine::Qdsega;
use qdsega::equations::eq23_normalise::normalise;
use qdsega::equations::eq4_fit_q::{fit_q, weights, WeightScheme};
use qdsega::math;
use qdsega::qtable::QTable;
use qdsega_harness::reproductions::handstand::{HandstandConfig, DEFAULT_CONFIG};
use qdsega_robots::handstand::arm::{Arm, MoveCheck};
use qdsega_robots::handstand::body::{ArmBody, Handstand};
use qdsega_robots::snake::dynamics::{SnakeModel, SnakeParams, SnakeState, Workspace};
use rand::Rng as _;

fn shipped() -> HandstandConfig {
    qdsega_runset::config::parse("config.ron", DEFAULT_CONFIG).expect("the shipped config")
}

/// A fresh run of the shipped config's figure seed.
fn fresh_run() -> Qdsega<ArmBody, Handstand> {
    let cfg = shipped();
    let (body, task, _) = cfg.setup().parts(&cfg.reference);
    Qdsega::new(body, task, cfg.qdsega.clone(), cfg.seed).expect("the shipped config is valid")
}

#[library_benchmark]
#[bench::fresh(fresh_run())]
fn generation_first(mut q: Qdsega<ArmBody, Handstand>) -> usize {
    black_box(q.generation().record.q_size)
}

#[library_benchmark]
#[bench::fresh(fresh_run())]
fn figure_run(mut q: Qdsega<ArmBody, Handstand>) -> usize {
    let outcome = q.run(&mut []).expect("no observer to fail");
    black_box(outcome.map_or(0, |o| o.record.q_size))
}

/// The 10-link arm, its limit and the two moves of the criterion bench, with the arm's
/// tables warmed up by one check of each.
fn arm_move(realised: bool) -> (Arm, Vec<u8>, Vec<u8>, f64) {
    let cfg = shipped();
    let (body, _, limit) = cfg.setup().parts(&cfg.reference);
    let arm = body.arm;
    let from = arm.hanging();
    let mut to = arm.hanging();
    if realised {
        to[0] = 9;
        to[1] = 0;
        assert_eq!(arm.move_sample_count(&from, &to, 1.0), 91);
        assert!(arm.check_move(&from, &to, limit, 1.0).is_realised());
    } else {
        to[1] = 18;
        to[2] = 18;
        assert!(matches!(
            arm.check_move(&from, &to, limit, 1.0),
            MoveCheck::Blocked { .. }
        ));
    }
    (arm, from, to, limit)
}

#[library_benchmark]
#[bench::blocked(arm_move(false))]
#[bench::realised(arm_move(true))]
fn check_move((arm, from, to, limit): (Arm, Vec<u8>, Vec<u8>, f64)) -> bool {
    black_box(
        arm.check_move(black_box(&from), black_box(&to), limit, 1.0)
            .is_realised(),
    )
}

/// The equations bench's table, normalised (a quarter of its entries never tried), and the
/// default weights.
fn eq4_input() -> (QTable, Vec<f64>) {
    let mut rng = qdsega::rng::stream(20_240_101, 0);
    let mut t = QTable::zeros(101, 100);
    for s in 0..101 {
        for a in 0..100 {
            if rng.random_range(0..4) != 0 {
                t.set(s, a, rng.random_range(-10.0..10.0));
            }
        }
    }
    (normalise(&t, 0.5), weights(WeightScheme::default(), 101))
}

#[library_benchmark]
#[bench::table_101x100(eq4_input())]
fn eq4((q, w): (QTable, Vec<f64>)) -> Vec<f64> {
    black_box(fit_q(black_box(&q), black_box(&w)))
}

/// The snake bench's state and torques for `n` links, with a workspace.
fn snake(n: usize) -> (SnakeModel, Workspace, SnakeState, Vec<f64>) {
    let model = SnakeModel::new(&SnakeParams {
        n_links: n,
        ..SnakeParams::default()
    })
    .expect("valid parameters");
    let phi: Vec<f64> = (0..n - 1).map(|i| 0.4 * math::sin(i as f64)).collect();
    let u: Vec<f64> = (0..n - 1).map(|i| 0.1 * math::cos(i as f64)).collect();
    let mut s = SnakeState::at_rest(&phi, 0.0, [0.0, 0.0]);
    s.theta_dot = (0..n).map(|i| 0.5 * math::cos(i as f64)).collect();
    let ws = model.workspace();
    (model, ws, s, u)
}

#[library_benchmark]
#[bench::n5(snake(5))]
#[bench::n9(snake(9))]
fn rk4_step((model, mut ws, mut s, u): (SnakeModel, Workspace, SnakeState, Vec<f64>)) -> SnakeState {
    model.rk4_step_in(&mut ws, black_box(&mut s), black_box(&u), 1e-3);
    black_box(s)
}

library_benchmark_group!(name = handstand; benchmarks = generation_first, figure_run, check_move);
library_benchmark_group!(name = equations; benchmarks = eq4);
library_benchmark_group!(name = snake_dynamics; benchmarks = rk4_step);

main!(library_benchmark_groups = handstand, equations, snake_dynamics);
