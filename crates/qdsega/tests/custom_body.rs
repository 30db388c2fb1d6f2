//! The example body (`examples/custom_body.rs`) run as a test: QDSEGA on a robot defined
//! outside the crate through its public API alone (spec/engine.md, *The example body*).

#[path = "../examples/custom_body.rs"]
#[allow(dead_code)]
mod custom_body;

use custom_body::{angles, in_target, path_is_free, ArmOutcome, PlanarArm};
use qdsega::engine::Body;

/// Generations of the test run and its seed. Seed 100's greedy behaviour first reaches the
/// box at generation 7 and keeps reaching it to generation 30 (examples/data/custom_body/
/// example.csv); 10 generations leave a margin of 3 while keeping the test short.
const BUDGET: usize = 10;
const SEED: u64 = 100;

/// Why `outcome` is not an acquired behaviour that reaches the box with every move
/// realised, checked afresh: the tip of the last state in the box, and every move's path
/// free of collisions at a resolution ten times finer than the lower agents' (0.1°).
fn check(outcome: &ArmOutcome) -> Result<(), String> {
    let b = &outcome.behaviour;
    let (initial, _) = PlanarArm.initial();
    if b.states.first() != Some(&initial) {
        return Err(format!("does not start from the initial state: {:?}", b.states.first()));
    }
    if let Some(p) = &b.penalised {
        return Err(format!("ends in a penalty at {p:?}"));
    }
    for w in b.states.windows(2) {
        if !path_is_free(angles(&w[0]), angles(&w[1]), 0.1) {
            return Err(format!("the move {:?} → {:?} collides", w[0], w[1]));
        }
    }
    let last = b.states.last().ok_or("no state")?;
    if !in_target(angles(last)) {
        return Err(format!("the tip at {last:?} is not in the box"));
    }
    if !b.reached_goal {
        return Err("the engine reports no goal".to_owned());
    }
    Ok(())
}

#[test]
fn the_example_reaches_the_box_on_a_small_budget() {
    // ENG.R14: the example's run on seed 100 for 10 generations acquires a behaviour whose
    // last state puts the tip in the box, every move realised (re-checked at 0.1°), and
    // the same seed gives the same records and behaviour (those of the committed rows).
    let a = custom_body::run(BUDGET, SEED).unwrap();
    assert_eq!(a.records.len(), BUDGET);
    check(&a).unwrap();
    assert!(a.behaviour.states.len() >= 3, "a detour takes at least two moves");
    // The committed development rows are this code's: the same greedy outcome per generation.
    let rows = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/data/custom_body/example.csv"
    ));
    let row = rows
        .unwrap()
        .lines()
        .find(|l| l.starts_with("example,100,"))
        .map(str::to_owned);
    let committed = row.and_then(|r| r.rsplit(',').next().map(|g| g[..BUDGET].to_owned()));
    let goals: String = a
        .records
        .iter()
        .map(|r| if r.greedy_goal { '1' } else { '0' })
        .collect();
    assert_eq!(Some(goals), committed, "regenerate example.csv (spec/engine.md)");
    let b = custom_body::run(BUDGET, SEED).unwrap();
    assert_eq!((&a.records, &a.behaviour), (&b.records, &b.behaviour));
    assert_eq!(
        custom_body::behaviour_csv(&a.behaviour),
        custom_body::behaviour_csv(&b.behaviour)
    );
}

#[test]
fn a_budget_too_small_misses_the_box() {
    // ENG.R14: the check can fail: after 1 generation the same seed's greedy behaviour does
    // not reach the box (after 1 or 2 generations no development seed's does;
    // examples/data/custom_body/example.csv).
    let short = custom_body::run(1, SEED).unwrap();
    let err = check(&short).unwrap_err();
    assert!(!short.behaviour.reached_goal, "{err}");
}

#[test]
fn the_box_takes_a_detour() {
    // ENG.R15: of the 9³ states, 398 are free of collisions and 22 of those put the tip in
    // the box; a breadth-first search over the moves the lower agents realise finds none of
    // the 22 one move from the start (the straight swing over hits the obstacle) and 14 two
    // moves away. A bug that let the arm pass through the obstacle or the table would make
    // the box one move away.
    let all: Vec<Vec<u8>> = (0..9u8)
        .flat_map(|a| (0..9u8).flat_map(move |b| (0..9u8).map(move |c| vec![a, b, c])))
        .collect();
    let free: Vec<&Vec<u8>> = all.iter().filter(|l| !custom_body::collides(angles(l))).collect();
    let goals: Vec<&Vec<u8>> = free.iter().copied().filter(|l| in_target(angles(l))).collect();
    assert_eq!((free.len(), goals.len()), (398, 22));
    let (start, _) = PlanarArm.initial();
    assert!(
        !path_is_free(angles(&start), angles(&[8, 4, 4]), 1.0),
        "the straight swing is free"
    );
    let mut moves = std::collections::BTreeMap::from([(start.clone(), 0usize)]);
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(s) = queue.pop_front() {
        let d = moves[&s];
        for t in &free {
            if !moves.contains_key(*t) && path_is_free(angles(&s), angles(t), 1.0) {
                moves.insert((*t).clone(), d + 1);
                queue.push_back((*t).clone());
            }
        }
    }
    let at = |n: usize| goals.iter().filter(|g| moves.get(**g) == Some(&n)).count();
    assert_eq!((at(1), at(2)), (0, 14));
}

#[test]
fn the_command_line_takes_its_options_or_says_why_not() {
    // ENG.R27: `--help` and `-h` ask for the usage text (so nothing is written to a file
    // of that name); the options and one output path parse; an unknown option, a missing
    // or malformed value and a second output path are errors naming the argument.
    use custom_body::{parse_args, Invocation};
    let args = |a: &[&str]| parse_args(a.iter().map(|s| (*s).to_owned()));
    assert_eq!(args(&["--help"]), Ok(Invocation::Help));
    assert_eq!(args(&["out.csv", "-h"]), Ok(Invocation::Help));
    assert_eq!(
        args(&["--seed", "7", "--generations", "3", "b.csv"]),
        Ok(Invocation::Run {
            seed: 7,
            generations: 3,
            out: Some("b.csv".into())
        })
    );
    assert_eq!(
        args(&[]),
        Ok(Invocation::Run {
            seed: 100,
            generations: 30,
            out: None
        })
    );
    assert_eq!(
        args(&["--", "--help"]),
        Ok(Invocation::Run {
            seed: 100,
            generations: 30,
            out: Some("--help".into())
        })
    );
    for (bad, says) in [
        (&["--out", "a.csv"][..], "unknown option --out"),
        (&["-x"][..], "unknown option -x"),
        (&["--seed"][..], "--seed needs a value"),
        (&["--seed", "x"][..], "--seed x: invalid digit"),
        (&["a.csv", "b.csv"][..], "not also b.csv"),
    ] {
        let err = args(bad).unwrap_err();
        assert!(err.contains(says), "{bad:?}: {err}");
    }
}

#[test]
fn errors_print_as_their_messages_and_causes() {
    // ENG.R27: an error prints as its message (Display, not Debug) and each cause beneath
    // it that the message does not already show.
    #[derive(Debug, thiserror::Error)]
    #[error("writing the behaviour")]
    struct Outer(#[source] std::io::Error);
    let e = Outer(std::io::Error::other("disk full"));
    assert_eq!(
        custom_body::error_chain(&e),
        "error: writing the behaviour\n  caused by: disk full"
    );
    let observer = qdsega::engine::ObserverError(Box::new(std::io::Error::other("disk full")));
    assert_eq!(custom_body::error_chain(&observer), "error: observer failed: disk full");
}
