//! The snake diagnosis (spec/snake-task.md §Diagnosis): executions, searches and S4.

use qdsega::engine::{Body, Levels, MoveResult};
use qdsega::math;
use qdsega_harness::reproductions::snake::judge::judge_s4;
use qdsega_harness::reproductions::snake::write::{fig10, fig9};
use qdsega_harness::reproductions::snake::SnakeConfig;
use qdsega_harness::runs::snake::seed::CENTRE_EVERY;
use qdsega_harness::runs::snake::{replay, ReplayTrace};
use qdsega_robots::snake::body::{Locomotion, MoveExecution, SnakeBody};
use qdsega_robots::snake::diagnosis::{beam_search, repeat, rollout, wave_cycle};
use qdsega_robots::snake::lower::MoveTrace;

fn bodies() -> (SnakeConfig, SnakeBody, SnakeBody, Locomotion) {
    let cfg = SnakeConfig::default();
    let rest = cfg.setup.body_executing(MoveExecution::RestToRest).unwrap();
    let cont = cfg.setup.body_executing(MoveExecution::Continuous).unwrap();
    let task = Locomotion::new(&cfg.setup.goal);
    (cfg, rest, cont, task)
}

/// A 5-move wave cycle of 60° amplitude and 90° phase offset, repeated over `n` moves.
fn wave(cfg: &SnakeConfig, n: usize) -> Vec<Levels> {
    repeat(
        &wave_cycle(&cfg.setup.levels, 4, 5, 3, std::f64::consts::FRAC_PI_2, 1),
        n,
    )
}

#[test]
fn continuous_execution_is_the_judged_replay() {
    // SNT.D4: a sequence executed by the continuous body (as learning then does) reaches
    // exactly the progress of the judged re-simulation (`runs::snake::replay`), an independent
    // loop over the lower agents.
    let (cfg, _, mut cont, task) = bodies();
    let seq = wave(&cfg, 6);
    let r = rollout(&mut cont, &task, &seq);
    let mut states = vec![cont.initial().0];
    states.extend(seq);
    let replay = replay(&cfg.setup, &cont, &states, None).unwrap();
    assert!(!r.penalised);
    assert_eq!(r.progress, replay.progress);
}

#[test]
fn first_move_from_rest_is_the_same_in_both_executions() {
    // SNT.D5: from the initial rest state the continuous move and the memoised
    // rest-to-rest move are the same simulation (to 1e-12): the executions differ only in
    // what later moves start from.
    let (cfg, mut rest, mut cont, _) = bodies();
    let (l0, s0) = rest.initial();
    let to = wave(&cfg, 1).remove(0);
    let (MoveResult::Realised(a), MoveResult::Realised(b)) =
        (rest.try_move(&l0, &s0, &to), cont.try_move(&l0, &s0, &to))
    else {
        panic!("the first wave move is penalised")
    };
    for (x, y) in a.theta.iter().zip(&b.theta).chain(a.theta_dot.iter().zip(&b.theta_dot)) {
        assert!((x - y).abs() < 1e-12, "{x} vs {y}");
    }
    for k in 0..2 {
        assert!((a.p[k] - b.p[k]).abs() < 1e-12 && (a.p_dot[k] - b.p_dot[k]).abs() < 1e-12);
    }
}

#[test]
fn the_reset_drops_the_momentum_a_move_leaves() {
    // SNT.D6: after a wave move the body still slides (its tangential drag has time
    // constant m/c_t = 2 s), which rest-to-rest execution discards: over 10 moves of the
    // wave the continuous execution gets farther. A reset that kept the momentum, or a
    // continuous mode that dropped it, would make the two equal.
    let (cfg, mut rest, mut cont, task) = bodies();
    let seq = wave(&cfg, 10);
    let (r, c) = (rollout(&mut rest, &task, &seq), rollout(&mut cont, &task, &seq));
    assert!(!r.penalised && !c.penalised);
    assert!(
        c.progress > r.progress + 0.05,
        "continuous {} vs rest {}",
        c.progress,
        r.progress
    );
    let (l0, s0) = rest.initial();
    let MoveResult::Realised(after) = rest.try_move(&l0, &s0, &seq[0]) else {
        panic!("penalised")
    };
    assert!(
        math::hypot(after.p_dot[0], after.p_dot[1]) > 1e-3,
        "the body rests: {:?}",
        after.p_dot
    );
}

#[test]
fn exhaustive_beam_equals_brute_force() {
    // SNT.D7: with a width covering every sequence, beam search over 3 actions and 2 moves
    // returns the best of the 9 sequences by direct rollout (ties: lexicographic).
    let (cfg, mut rest, _, task) = bodies();
    let pool: Vec<Levels> = wave_cycle(&cfg.setup.levels, 4, 3, 2, 2.0, 1);
    let beam = beam_search(&mut rest, &task, &pool, 9, 2);
    let mut best: Option<(f64, Vec<Levels>)> = None;
    for a in &pool {
        for b in &pool {
            let seq = vec![a.clone(), b.clone()];
            let r = rollout(&mut rest, &task, &seq);
            if !r.penalised
                && best
                    .as_ref()
                    .is_none_or(|(p, s)| r.progress > *p || (r.progress == *p && seq < *s))
            {
                best = Some((r.progress, seq));
            }
        }
    }
    let (p, seq) = best.unwrap();
    assert_eq!(beam.sequence, seq);
    assert_eq!(beam.progress, p);
    // Its progress is what its sequence achieves.
    assert_eq!(rollout(&mut rest, &task, &beam.sequence).progress, beam.progress);
}

#[test]
fn s4_is_the_median_against_the_threshold() {
    // SNT.D8: S4 passes iff the median fraction is at least `s4_min_fraction` (0.5).
    let cfg = SnakeConfig::default();
    let pass = judge_s4(&cfg, &[0.4, 0.6, 0.7], 0.2, None);
    assert_eq!(pass.verdict, qdsega_runset::claims::Verdict::Pass);
    let fail = judge_s4(&cfg, &[0.4, 0.45, 0.9], 0.2, Some(0.05));
    assert_eq!(fail.verdict, qdsega_runset::claims::Verdict::Fail);
    assert!(
        fail.measured.contains("45%") && fail.measured.contains("25%"),
        "{}",
        fail.measured
    );
}

#[test]
fn bad_diagnosis_config_names_file_line_and_field() {
    // SNT.D9: an out-of-range diagnosis field is an error naming the file, line and field.
    let text = "(\n    diagnosis: (\n        max_period: 1,\n    ),\n)";
    let err = qdsega_runset::config::parse::<SnakeConfig>("bad.ron", text)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("bad.ron:3:") && err.contains("diagnosis.max_period"),
        "{err}"
    );
}

#[test]
fn a_behaviour_without_moves_still_gets_its_figures() {
    // SNT.R7: a greedy rollout penalised at its first move (held-out seed 1007 of the
    // paper-literal config) leaves no move to re-simulate; Figs. 9 and 10 are still drawn,
    // one (empty) panel per joint, instead of the run failing.
    let (cfg, _, cont, _) = bodies();
    let mut samples = MoveTrace::new(CENTRE_EVERY);
    let r = replay(&cfg.setup, &cont, &[cont.initial().0], Some(&mut samples)).unwrap();
    assert!(r.realised.is_empty());
    let trace = ReplayTrace::of(&samples);
    let svg = fig9(&cfg, &r, &trace).unwrap();
    assert!(svg.contains("joint 1") && svg.contains("joint 4"), "{svg}");
    fig10(&cfg, &r, &trace).unwrap();
}
