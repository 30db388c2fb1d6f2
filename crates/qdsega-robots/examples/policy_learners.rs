//! One run of a policy learner without a body image (ARS or CMA-ES) on the N-link snake driven
//! by torques, with its cost: CPU seconds of the learning run (this process's, single
//! thread), RK4 steps, and the outcome.
//!
//! ```text
//! cargo run --release -p qdsega-robots --example policy_learners -- ars 5 [budget_s] [seed] [clock]
//! cargo run --release -p qdsega-robots --example policy_learners -- sensitivity 5 [budget_s] [seed]
//! ```
//!
//! `sensitivity` learns with ARS, then runs the learned policy θ and θ + εu for three random
//! unit-variance directions u and ε from 10⁻⁸ to 10⁻¹: how far the return moves under a tiny
//! change of the parameters (a smooth return moves by O(ε)).
//!
//! The snake is the round-2 one: the shipped robot and goal, τ_max(N) by the per-N rule,
//! Δt 0.05 s, RK4 steps of 5 ms, 20-s episodes. Default budget 40 200 s, seed 100 (a
//! development seed).

use std::time::Instant;

use qdsega::config::RangeError;
use qdsega_robots::bodyimage::ars::{fill_standard_normal, Ars, ArsParams};
use qdsega_robots::bodyimage::cma::{Cma, CmaParams};
use qdsega_robots::bodyimage::policy::{run_episode, Inputs, LinearPolicy};
use qdsega_robots::bodyimage::policy_run::{PolicyBudget, QDSEGA_SECONDS};
use qdsega_robots::snake::body::GoalParams;
use qdsega_robots::snake::dynamics::{SnakeModel, SnakeParams};
use qdsega_robots::snake::links::torque_limit;
use qdsega_robots::snake::torque_env::{TorqueEnvParams, TorqueSnake};

/// CPU seconds this process has used (user + system), from `/proc/self/stat`.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    // The kernel's USER_HZ is 100 on Linux.
    Some(ticks / 100.0)
}

fn main() -> Result<(), RangeError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let learner = args.first().map(String::as_str).unwrap_or("ars");
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let budget: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(QDSEGA_SECONDS);
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(100);
    let inputs = if args.get(4).map(String::as_str) == Some("clock") {
        Inputs::StateAndClock
    } else {
        Inputs::State
    };
    let model = SnakeModel::new(&SnakeParams {
        n_links: n,
        ..SnakeParams::default()
    })?;
    let params = TorqueEnvParams {
        torque_limit: torque_limit(n)?,
        interval: 0.05,
        dt: 0.005,
        ..TorqueEnvParams::default()
    };
    let mut env = TorqueSnake::new(model, params, &GoalParams::default())?;
    let budget = PolicyBudget {
        seconds: budget,
        ..PolicyBudget::default()
    };
    let (cpu0, wall0) = (cpu_seconds(), Instant::now());
    let out = match learner {
        "ars" => Ars {
            params: ArsParams {
                inputs,
                budget,
                ..ArsParams::default()
            },
        }
        .learn_seeded(&mut env, seed)?,
        "cma" => Cma {
            params: CmaParams {
                inputs,
                budget,
                ..CmaParams::default()
            },
        }
        .learn_seeded(&mut env, seed)?,
        "sensitivity" => {
            let out = Ars {
                params: ArsParams {
                    inputs,
                    budget,
                    ..ArsParams::default()
                },
            }
            .learn_seeded(&mut env, seed)?;
            return sensitivity(&mut env, &out.policy, seed);
        }
        other => return Err(RangeError::new("learner", other, "ars, cma or sensitivity")),
    };
    let cpu = cpu_seconds().zip(cpu0).map(|(a, b)| a - b);
    let wall = wall0.elapsed().as_secs_f64();
    println!(
        "learner {} N {n} inputs {} seed {seed} tau_max {:.3} N·m",
        out.learner,
        out.inputs.label(),
        out.torque_limit_nm
    );
    println!(
        "budget {:.0} s used {:.0} s, {} episodes, {} iterations of {}, diverged {}, flat {}, terminated {:?}",
        budget.seconds,
        out.learning_s,
        out.learning_episodes,
        out.iterations,
        out.episodes_per_iteration,
        out.diverged_episodes,
        out.flat_iterations,
        out.terminated
    );
    println!(
        "rk4 steps: learning {} evaluation {}",
        out.learning_rk4_steps, out.evaluation_rk4_steps
    );
    println!(
        "cost: cpu {} s, wall {wall:.1} s",
        cpu.map_or("?".to_owned(), |c| format!("{c:.1}"))
    );
    println!(
        "judged: progress {:.4} m speed {:.5} m/s max |tau| {:.3} N·m (run {:.3}) max |phi| {:.1} deg",
        out.behaviour.progress_m,
        out.behaviour.speed_m_per_s,
        out.behaviour.max_torque_nm,
        out.max_torque_nm,
        out.behaviour.max_angle_deg
    );
    let curve: Vec<String> = out.curve.iter().map(|c| format!("{:.3}", c.progress_m)).collect();
    println!(
        "curve (m, at 1/10 … 10/10 of the budget): {} (initial {:.3})",
        curve.join(" "),
        out.initial_progress_m
    );
    Ok(())
}

/// The return of `policy` and of `policy` + εu along three random directions u.
fn sensitivity(env: &mut TorqueSnake, policy: &LinearPolicy, seed: u64) -> Result<(), RangeError> {
    let mut rng = qdsega::rng::stream(seed, 99);
    let mut u = vec![0.0; policy.theta.len()];
    for k in 0..3 {
        fill_standard_normal(&mut rng, &mut u);
        for eps in [0.0, 1e-8, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1] {
            let mut p = policy.clone();
            for (t, x) in p.theta.iter_mut().zip(&u) {
                *t += eps * x;
            }
            let p = LinearPolicy::new(p.joints, p.inputs, p.theta, p.shift, p.scale)?;
            let e = run_episode(env, &p, None);
            println!(
                "direction {k} eps {eps:.0e}: progress {:.4} m, max |phi| {:.0} deg",
                e.progress, e.max_angle_deg
            );
        }
    }
    Ok(())
}
