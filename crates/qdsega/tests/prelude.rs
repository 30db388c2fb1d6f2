//! A body of one's own written against `qdsega::prelude` alone (spec/engine.md ENG.R18): the
//! pan–tilt head of the crate guide (`src/guide.rs`), its rate over seeds, the shipped
//! observers through the prelude, and the arms its parameters were chosen from.

// The only import from the crate: everything below must come from the prelude.
use qdsega::prelude::*;

/// The guide's body: two servos of five levels; a servo turns at most `limit` levels per
/// move (the guide's: 2), asked for more it refuses.
struct PanTilt {
    limit: u8,
}

impl Body for PanTilt {
    type Physical = [u8; 2];
    fn n_joints(&self) -> usize {
        2
    }
    fn levels(&self) -> usize {
        5
    }
    fn initial(&self) -> (Levels, [u8; 2]) {
        (vec![0, 0], [0, 0])
    }
    fn try_move(&mut self, _current: &[u8], now: &[u8; 2], desired: &[u8]) -> MoveResult<[u8; 2]> {
        if now.iter().zip(desired).all(|(&a, &b)| a.abs_diff(b) <= self.limit) {
            MoveResult::Realised([desired[0], desired[1]])
        } else {
            MoveResult::Penalty
        }
    }
}

/// The guide's task (reward 1 at `[4, 4]`), with an optional potential-based shaping
/// `k (γ Φ(to) − Φ(from))`, Φ = 1 − (levels to go) / 8 ∈ [0, 1] (the guide's: k = 0).
struct LookAt {
    k: f64,
    gamma: f64,
}

fn potential(p: &[u8; 2]) -> f64 {
    1.0 - f64::from((4 - p[0]) + (4 - p[1])) / 8.0
}

impl Task<PanTilt> for LookAt {
    fn reward(&self, from: &[u8; 2], to: &[u8; 2], _to_levels: &[u8]) -> Reward {
        Reward {
            task: if *to == [4, 4] { 1.0 } else { 0.0 },
            shaping: self.k * (self.gamma * potential(to) - potential(from)),
        }
    }
    fn is_goal(&self, _levels: &[u8], now: &[u8; 2]) -> bool {
        *now == [4, 4]
    }
}

/// One arm of the choice: what differs from the engine's defaults besides 100 trials of at
/// most 10 moves and a uniform first population of `population`.
#[derive(Debug, Clone, Copy)]
struct Arm {
    name: &'static str,
    limit: u8,
    k: f64,
    population: usize,
    around_initial: bool,
    episodes: usize,
    generations: usize,
    keep_greedy: bool,
    immigrants: f64,
    mutation_rate: f64,
    inherit: bool,
}

/// The guide's arm.
const GUIDE: Arm = Arm {
    name: "guide: 20, keep, immigrants 0.25",
    limit: 2,
    k: 0.0,
    population: 20,
    around_initial: false,
    episodes: 100,
    generations: 10,
    keep_greedy: true,
    immigrants: 0.25,
    mutation_rate: 0.05,
    inherit: false,
};

fn params(a: &Arm) -> QdsegaParams {
    QdsegaParams {
        learning: LearningParams {
            episodes: a.episodes,
            max_steps: 10,
            q_init: if a.inherit { QInit::Inherit } else { QInit::Fresh },
            ..LearningParams::default()
        },
        ga: GaParams {
            population: a.population,
            generations: a.generations,
            initial: if a.around_initial {
                GaParams::default().initial
            } else {
                InitialPopulation::Uniform
            },
            keep_greedy: a.keep_greedy,
            immigrants: a.immigrants,
            mutation_rate: a.mutation_rate,
            ..GaParams::default()
        },
    }
}

/// The run of `arm` from `seed`.
fn run(arm: &Arm, seed: u64) -> Qdsega<PanTilt, LookAt> {
    let p = params(arm);
    p.validate().unwrap();
    let task = LookAt {
        k: arm.k,
        gamma: p.learning.gamma,
    };
    let mut q = Qdsega::new(PanTilt { limit: arm.limit }, task, p, seed).unwrap();
    q.run(&mut []).unwrap();
    q
}

/// Seeds whose last greedy behaviour reaches the goal, of seeds 1–20.
fn reached(arm: &Arm) -> usize {
    (1..=20u64)
        .filter(|&s| run(arm, s).final_behaviour().is_some_and(|b| b.reached_goal))
        .count()
}

#[test]
fn a_body_written_against_the_prelude_alone_runs_and_is_observed() {
    // ENG.R18: the guide's body compiles against `qdsega::prelude` alone and runs; on seeds
    // 1–20 its last greedy behaviour reaches the goal on all 20, every move realised, in
    // two moves or more; `Progress` logs one line per generation with that generation's
    // gain and Q-table size; a `Checkpoint` from the prelude resumes to the same state.
    assert_eq!(reached(&GUIDE), 20, "re-measure the arms (spec/engine.md ENG.R18)");
    let b = run(&GUIDE, 7).final_behaviour().unwrap();
    assert!(b.reached_goal && b.penalised.is_none() && b.states.len() >= 3, "{b:?}");

    let mut log = Progress::new(Vec::new());
    let mut q = Qdsega::new(PanTilt { limit: 2 }, LookAt { k: 0.0, gamma: 0.9 }, params(&GUIDE), 7).unwrap();
    q.run(&mut [&mut log]).unwrap();
    let text = String::from_utf8(log.into_inner()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), GUIDE.generations);
    for (line, r) in lines.iter().zip(&q.state().records) {
        let expected = format!(
            "generation {:3}: gain {:.4}  Q-table {} × {} = {}",
            r.generation, r.gain, r.q_states, r.q_actions, r.q_size
        );
        assert!(line.starts_with(&expected), "{line:?} vs {expected:?}");
    }

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cp.ron");
    let mut save = Checkpoint::new(&path, "guide", 5, |_: &PanTilt| ());
    let mut whole = Qdsega::new(PanTilt { limit: 2 }, LookAt { k: 0.0, gamma: 0.9 }, params(&GUIDE), 7).unwrap();
    whole.run(&mut [&mut save]).unwrap();
    let saved: Saved<()> = save.load().unwrap().unwrap();
    let mut resumed = Qdsega::resume(
        PanTilt { limit: 2 },
        LookAt { k: 0.0, gamma: 0.9 },
        params(&GUIDE),
        saved.state,
    )
    .unwrap();
    resumed.run(&mut []).unwrap();
    assert_eq!(resumed.state(), whole.state());
    assert_eq!(whole.state(), q.state(), "observers change no result");
}

#[test]
#[ignore = "the guide body's arms, for the record: cargo test --release --test prelude -- --ignored --nocapture"]
fn the_guide_body_arms() {
    // ENG.R18: the arms the guide's parameters were chosen from (seeds 1–20), printed.
    let arm = |name, f: &dyn Fn(&mut Arm)| {
        let mut a = Arm {
            name,
            keep_greedy: false,
            immigrants: 0.0,
            ..GUIDE
        };
        f(&mut a);
        a
    };
    let arms = [
        arm("20", &|_| {}),
        arm("20, keep", &|a| a.keep_greedy = true),
        arm("20, shaped k 1", &|a| a.k = 1.0),
        arm("20, shaped k 1, keep", &|a| (a.k, a.keep_greedy) = (1.0, true)),
        arm("10, keep", &|a| (a.population, a.keep_greedy) = (10, true)),
        arm("10, shaped k 1, keep", &|a| {
            (a.population, a.k, a.keep_greedy) = (10, 1.0, true)
        }),
        arm("20, keep, around the initial state", &|a| {
            (a.keep_greedy, a.around_initial) = (true, true)
        }),
        arm("30, keep", &|a| (a.population, a.keep_greedy) = (30, true)),
        arm("40, keep", &|a| (a.population, a.keep_greedy) = (40, true)),
        arm("30, shaped k 1, keep", &|a| {
            (a.population, a.k, a.keep_greedy) = (30, 1.0, true)
        }),
        arm("20, shaped k 1, keep, 200 trials", &|a| {
            (a.k, a.keep_greedy, a.episodes) = (1.0, true, 200)
        }),
        arm("20, keep, inherit", &|a| (a.keep_greedy, a.inherit) = (true, true)),
        arm("20, shaped k 1, keep, inherit", &|a| {
            (a.k, a.keep_greedy, a.inherit) = (1.0, true, true)
        }),
        arm("30, keep, inherit", &|a| {
            (a.population, a.keep_greedy, a.inherit) = (30, true, true)
        }),
        arm("20, keep, 20 generations", &|a| {
            (a.keep_greedy, a.generations) = (true, 20)
        }),
        arm("servo limit 3: 10", &|a| (a.limit, a.population) = (3, 10)),
        arm("servo limit 3: 10, keep", &|a| {
            (a.limit, a.population, a.keep_greedy) = (3, 10, true)
        }),
        arm("servo limit 3: 15, keep", &|a| {
            (a.limit, a.population, a.keep_greedy) = (3, 15, true)
        }),
        arm("servo limit 3: 20", &|a| a.limit = 3),
        arm("servo limit 3: 20, keep", &|a| (a.limit, a.keep_greedy) = (3, true)),
        arm("servo limit 3: 10, shaped k 1, keep", &|a| {
            (a.limit, a.population, a.k, a.keep_greedy) = (3, 10, 1.0, true)
        }),
        arm("servo limit 3: 20, shaped k 1, keep", &|a| {
            (a.limit, a.k, a.keep_greedy) = (3, 1.0, true)
        }),
        arm("20, immigrants 0.25", &|a| a.immigrants = 0.25),
        GUIDE,
        arm("20, keep, immigrants 0.5", &|a| {
            (a.keep_greedy, a.immigrants) = (true, 0.5)
        }),
        arm("20, keep, mutation 0.2", &|a| {
            (a.keep_greedy, a.mutation_rate) = (true, 0.2)
        }),
        arm("20, keep, immigrants 0.25, 20 generations", &|a| {
            (a.keep_greedy, a.immigrants, a.generations) = (true, 0.25, 20)
        }),
        arm("20, shaped k 1, keep, immigrants 0.25", &|a| {
            (a.k, a.keep_greedy, a.immigrants) = (1.0, true, 0.25)
        }),
    ];
    for a in &arms {
        println!("| {} | {} / 20 |", a.name, reached(a));
    }
}
