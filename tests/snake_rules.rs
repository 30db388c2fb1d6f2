//! The snake under each realisation rule (spec/snake-task.md §Realisation rules): the rule
//! body, its reset model and memo, the judged re-simulation, the rule run.

use qdsega::engine::{Body, Levels, MoveResult, QState};
use qdsega_harness::reproductions::snake::plan::seed_run;
use qdsega_harness::reproductions::snake::rows::SnakeRunSummary;
use qdsega_harness::reproductions::snake::rule_run::{run_rule_seed, RuleRunOptions};
use qdsega_harness::reproductions::snake::{SnakeConfig, DEFAULT_CONFIG};
use qdsega_robots::snake::body::SnakeBody as Body0;
use qdsega_robots::snake::body::{transform, Locomotion, MoveExecution, SnakeBody};
use qdsega_robots::snake::diagnosis::{repeat, rollout, wave_cycle};
use qdsega_robots::snake::lower::{execute_move_from, LowerAgentParams, Realisation, RefPoint};
use qdsega_robots::snake::rule::{moving_state, rule_body_of, rule_replay, RuleBody};

fn streamed(tol_deg: f64, via_slope: f64) -> Realisation {
    Realisation::Streamed {
        tracking_tolerance: tol_deg.to_radians(),
        via_slope,
    }
}

fn with_rule(cfg: &SnakeConfig, realisation: Realisation) -> SnakeConfig {
    let mut c = cfg.clone();
    c.setup.lower.realisation = realisation;
    c
}

/// A wave cycle (period 5, 60°, 90° offset) and a few odd moves, `n` moves in all.
fn sequence(cfg: &SnakeConfig, n: usize) -> Vec<Levels> {
    let mut s = repeat(
        &wave_cycle(&cfg.setup.levels, 4, 5, 3, std::f64::consts::FRAC_PI_2, 1),
        n,
    );
    s[2] = vec![2, 4, 3, 3];
    s
}

/// Every move of `seq` by `body`, or the first penalty.
fn moves<B: Body>(body: &mut B, seq: &[Levels]) -> Vec<Option<B::Physical>> {
    let (mut cur, mut p) = body.initial();
    let mut out = Vec::new();
    for a in seq {
        match body.try_move(&cur, &p, a) {
            MoveResult::Realised(n) => {
                out.push(Some(n.clone()));
                p = n;
                cur.clone_from(a);
            }
            MoveResult::Penalty => {
                out.push(None);
                break;
            }
        }
    }
    out
}

#[test]
fn rule_a_is_the_snake_body_bit_for_bit() {
    // RULE.B1: under rule (a) the rule body's moves are `SnakeBody`'s, bit for bit, in both
    // executions, and its judged re-simulation is the reproduction's (`runs::snake::replay`).
    let cfg = SnakeConfig::default();
    let seq = sequence(&cfg, 12);
    for execution in [MoveExecution::RestToRest, MoveExecution::Continuous] {
        let mut old: SnakeBody = make_body(&cfg, execution).unwrap();
        let mut new: RuleBody = rule_body_of(&old);
        let a = moves(&mut old, &seq);
        let b = moves(&mut new, &seq);
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.as_ref(), y.as_ref().map(|p| &p.state), "{execution:?}");
        }
        assert_eq!(old.distinct_moves(), new.simulated());
    }
    let body = rule_body_of(&make_body(&cfg, MoveExecution::Continuous).unwrap());
    let task = Locomotion::new(&cfg.setup.goal);
    let mut states = vec![body.initial().0];
    states.extend(seq);
    let cont = make_body(&cfg, MoveExecution::Continuous).unwrap();
    let old = qdsega_harness::runs::snake::replay(&cfg.setup, &cont, &states, None).unwrap();
    let new = rule_replay(&body, &task, &states, None).unwrap();
    assert_eq!(
        (&old.desired_deg, &old.realised, &old.end_error_deg, &old.com),
        (&new.desired_deg, &new.realised, &new.end_error_deg, &new.com)
    );
    assert_eq!((old.progress, old.duration), (new.progress, new.duration));
    assert_eq!(old.sign_changes, new.sign_changes);
}

#[test]
fn the_reset_model_is_memoised_exactly() {
    // RULE.B4: under rule (c) a reset move is keyed by (previous, current, desired): from a
    // rotated and translated pose it equals the direct simulation from the canonical
    // streamed start carried by the same rigid motion (1e-9); asked again it is a memo hit;
    // after another previous state it is another move (the levels alone are not a Markov
    // state under (c)), while under (a) the previous state does not matter.
    let cfg = with_rule(&SnakeConfig::default(), streamed(3.0, 0.5));
    let mut body = rule_body_of(&make_body(&cfg, MoveExecution::RestToRest).unwrap());
    let (prev, cur, to) = (vec![3u8, 4, 3, 2], vec![4u8, 3, 2, 3], vec![3u8, 2, 3, 4]);
    let lv = &cfg.setup.levels;
    let slope: Vec<f64> = lv
        .angles(&cur)
        .iter()
        .zip(lv.angles(&prev))
        .map(|(c, p)| 0.5 * (c - p) / cfg.setup.lower.step_time)
        .collect();
    let (psi, pos) = (0.7, [1.5, -2.0]);
    let start = transform(&moving_state(&lv.angles(&cur), &slope), psi, pos);
    let physical = qdsega_robots::snake::rule::RulePhysical {
        state: start.clone(),
        reference: RefPoint {
            value: lv.angles(&cur),
            slope: slope.clone(),
        },
        previous: prev.clone(),
    };
    let MoveResult::Realised(via_memo) = body.try_move(&cur, &physical, &to) else {
        panic!("penalised")
    };
    let mut direct = start;
    let rep = execute_move_from(
        &body.model,
        &body.lower,
        &mut direct,
        &RefPoint {
            value: lv.angles(&cur),
            slope,
        },
        &lv.angles(&to),
        0.0,
        None,
    )
    .unwrap();
    assert!(rep.outcome.is_realised());
    for (x, y) in via_memo.state.theta.iter().zip(&direct.theta) {
        assert!((x - y).abs() < 1e-9);
    }
    for k in 0..2 {
        assert!((via_memo.state.p[k] - direct.p[k]).abs() < 1e-9);
        assert!((via_memo.state.p_dot[k] - direct.p_dot[k]).abs() < 1e-9);
    }
    assert_eq!(via_memo.reference, rep.end);
    let n = body.simulated();
    let _ = body.try_move(&cur, &physical, &to);
    assert_eq!(body.simulated(), n, "the same key must be a memo hit");
    let other = qdsega_robots::snake::rule::RulePhysical {
        previous: cur.clone(),
        ..physical.clone()
    };
    let MoveResult::Realised(b) = body.try_move(&cur, &other, &to) else {
        panic!("penalised")
    };
    assert_eq!(body.simulated(), n + 1);
    assert_ne!(b.state, via_memo.state);
    // Rule (a): the previous state is not part of the key.
    let mut rest = rule_body_of(&make_body(&SnakeConfig::default(), MoveExecution::RestToRest).unwrap());
    let _ = rest.try_move(&cur, &physical, &to);
    let _ = rest.try_move(&cur, &other, &to);
    assert_eq!(rest.simulated(), 1);
}

#[test]
fn continuous_learning_moves_are_the_judged_replay() {
    // RULE.B5: under each rule a sequence executed by the continuous rule body (as learning
    // then does) realises the moves and reaches the progress of the judged re-simulation
    // under that rule, which carries the reference itself.
    let base = SnakeConfig::default();
    for rule in [
        Realisation::Rest,
        Realisation::Converged,
        streamed(3.0, 0.5),
        streamed(5.0, 1.0),
    ] {
        let cfg = with_rule(&base, rule);
        let mut body = rule_body_of(&make_body(&cfg, MoveExecution::Continuous).unwrap());
        let task = Locomotion::new(&cfg.setup.goal);
        let seq = sequence(&cfg, 8);
        let r = rollout(&mut body, &task, &seq);
        let mut states = vec![body.initial().0];
        states.extend(seq);
        let replay = rule_replay(&body, &task, &states, None).unwrap();
        let realised = replay.realised.iter().take_while(|x| **x).count();
        assert_eq!(r.realised, realised, "{rule:?}");
        if !r.penalised {
            assert_eq!(r.progress, replay.progress, "{rule:?}");
        }
    }
}

/// The shipped config with `over` merged in.
fn merged(over: &str) -> SnakeConfig {
    ron::from_str(&qdsega_runset::ronmerge::merge(DEFAULT_CONFIG, over).unwrap()).unwrap()
}

const SHORT: &str = "(seeds: (first: 100, count: 1), \
    qdsega: (learning: (episodes: 30), ga: (population: 12, generations: 3)))";

#[test]
fn a_rule_a_run_is_the_reproductions_run() {
    // RULE.B3: under rule (a) with the reset model, a rule run (lens on) equals the
    // reproduction's run of the same seed: records, behaviour, re-simulation, moves
    // simulated, the learner's rollout and the beam over the final actions.
    let cfg = merged(SHORT);
    let old = seed_run(&cfg, 100).run_seed(None).unwrap();
    let opts = RuleRunOptions {
        lens: true,
        beam_width: cfg.diagnosis.population_beam,
    };
    let new = run_rule_seed(&cfg, 100, &opts).unwrap();
    assert_eq!(old.records, new.records);
    assert_eq!(old.behaviour, new.behaviour);
    assert_eq!(
        (old.replay.progress, &old.replay.sign_changes),
        (new.replay.progress, &new.replay.sign_changes)
    );
    assert_eq!(old.replay.end_error_deg, new.replay.end_error_deg);
    assert_eq!(old.distinct_moves, new.simulated);
    assert_eq!(old.rest, new.model_rollout);
    assert_eq!(Some(old.population_beam.clone()), new.beam);
    assert_eq!(new.lens.len(), 3);
    assert_eq!(SnakeRunSummary::of(0, "seed", true, &old), new.row());
}

#[test]
fn last_two_states_run_under_every_rule() {
    // RULE.B6: a run with the last two levels as the Q-table's state has (N_s)² table states
    // and a behaviour whose re-simulation is judged as any other, under each rule.
    let base = merged(SHORT);
    for rule in [Realisation::Rest, Realisation::Converged, streamed(3.0, 0.5)] {
        let mut cfg = with_rule(&base, rule);
        cfg.setup.qdsega.learning.state = QState::LastTwo;
        let r = run_rule_seed(
            &cfg,
            101,
            &RuleRunOptions {
                lens: false,
                beam_width: 0,
            },
        )
        .unwrap();
        for rec in &r.records {
            let n = (rec.q_states as f64).sqrt() as usize;
            assert_eq!(n * n, rec.q_states, "{rule:?}");
            assert!(n >= 2);
        }
        assert_eq!(r.replay.realised.len() + 1, r.behaviour.states.len());
    }
}

#[test]
fn streamed_rule_params_reach_the_body() {
    // RULE.B7: the config's rule is the rule body's (a `lower.realisation` field in a config
    // file), and a default config has rule (a).
    let cfg = merged("(lower: (realisation: Streamed(tracking_tolerance: 0.05, via_slope: 0.5)))");
    assert_eq!(
        cfg.setup.lower.realisation,
        Realisation::Streamed {
            tracking_tolerance: 0.05,
            via_slope: 0.5
        }
    );
    let body = qdsega_harness::reproductions::snake::rule_run::rule_body(&cfg).unwrap();
    assert_eq!(body.lower.realisation, cfg.setup.lower.realisation);
    assert_eq!(SnakeConfig::default().setup.lower, LowerAgentParams::default());
}

/// The reproduction's snake body of `cfg`, executing as `execution`.
fn make_body(cfg: &SnakeConfig, execution: MoveExecution) -> Result<Body0, qdsega::config::RangeError> {
    cfg.setup.body_executing(execution)
}
