//! The development runs behind `examples/custom_body.rs`: its parameters and its test's
//! budget were chosen from these rows (spec/engine.md, *The example body*).
//!
//! ```text
//! cargo run --release --example custom_body_pilot -- --seeds 100..120 --out FILE.csv [ARM...]
//! ```
//!
//! Runs every named arm (all when none is named) for 30 generations on every seed and writes
//! one CSV row per (arm, seed), and the arms' parameters to FILE.ron beside it. Only the
//! development seeds 100–199 are accepted. A run of G generations is the first G generations
//! of a longer one (the loop reads the number of generations only to stop), so
//! `goal_by_generation` gives the outcome of every shorter budget too.

#[path = "custom_body.rs"]
#[allow(dead_code)]
mod custom_body;

use custom_body::PlanarArm;
use qdsega::engine::{
    GaParams, InitialPopulation, LearningParams, QInit, Qdsega, QdsegaParams, Reward, Selection, Task, WeightScheme,
};
use qdsega::math;

const GENERATIONS: usize = 30;

/// The shaping reward an arm's task adds (the task reward is the example's either way).
#[derive(Debug, Clone, Copy, serde::Serialize)]
enum Shaping {
    /// None: the sparse goal reward only.
    Sparse,
    /// The example's: k (γ Φ' − Φ) with Φ = 1 − d/6 ∈ [0, 1] (d: tip to box centre).
    Positive { k: f64 },
    /// The first draft's: the same with Φ = −d/3 ≤ 0, which pays k (1 − γ) d/3 for
    /// standing still.
    Negative { k: f64 },
}

/// The example's task with an arm's shaping.
struct Shaped {
    shaping: Shaping,
    gamma: f64,
}

fn distance_potential(q: [f64; 3]) -> f64 {
    let [x, y] = custom_body::points(q)[3];
    let t = custom_body::TARGET;
    -math::hypot(x - (t[0] + t[1]) / 2.0, y - (t[2] + t[3]) / 2.0) / 3.0
}

impl Task<PlanarArm> for Shaped {
    fn reward(&self, from: &[f64; 3], to: &[f64; 3], _to_levels: &[u8]) -> Reward {
        let (k, phi): (f64, fn([f64; 3]) -> f64) = match self.shaping {
            Shaping::Sparse => (0.0, custom_body::potential),
            Shaping::Positive { k } => (k, custom_body::potential),
            Shaping::Negative { k } => (k, distance_potential),
        };
        let task = if custom_body::in_target(*to) { 1.0 } else { 0.0 };
        Reward {
            task,
            shaping: k * (self.gamma * phi(*to) - phi(*from)),
        }
    }
    fn is_goal(&self, _levels: &[u8], q: &[f64; 3]) -> bool {
        custom_body::in_target(*q)
    }
}

#[derive(Debug, Clone, serde::Serialize)]
struct Arm {
    name: String,
    shaping: Shaping,
    params: QdsegaParams,
}

/// The first draft's parameters: 30 individuals drawn uniformly, 100 trials of 10 moves.
fn draft() -> QdsegaParams {
    QdsegaParams {
        learning: LearningParams {
            episodes: 100,
            max_steps: 10,
            ..LearningParams::default()
        },
        ga: GaParams {
            population: 30,
            generations: GENERATIONS,
            initial: InitialPopulation::Uniform,
            ..GaParams::default()
        },
    }
}

/// The handstand study's best GA and learning choices (reproductions/handstand/config.ron)
/// on a population of `population`, `episodes` trials of 10 moves and `elite` elites.
fn study(population: usize, episodes: usize, elite: usize) -> QdsegaParams {
    let mut p = draft();
    p.learning.q_init = QInit::Inherit;
    p.learning.weights = WeightScheme::Blend { special: 0.5 };
    p.learning.episodes = episodes;
    p.ga = GaParams {
        population,
        initial: InitialPopulation::Mixed {
            uniform: 0.3,
            gene_rate: 0.1,
        },
        selection: Selection::Tournament { size: 8 },
        elite,
        mutation_rate: 0.02,
        keep_greedy: true,
        immigrants: 0.5,
        ..p.ga
    };
    p
}

fn arms() -> Vec<Arm> {
    let mut arms = Vec::new();
    let mut add = |name: String, shaping, params| arms.push(Arm { name, shaping, params });
    let label = |s: Shaping| match s {
        Shaping::Sparse => "sparse".to_owned(),
        Shaping::Positive { k } => format!("pos{k}"),
        Shaping::Negative { k } => format!("neg{k}"),
    };
    // The first draft's parameters, without shaping or with the negative potential.
    for (init, init_name) in [
        (InitialPopulation::Uniform, "uniform"),
        (InitialPopulation::AroundInitial { gene_rate: 0.3 }, "around0.3"),
    ] {
        for keep in [false, true] {
            for s in [
                Shaping::Sparse,
                Shaping::Negative { k: 1.0 },
                Shaping::Negative { k: 5.0 },
                Shaping::Negative { k: 20.0 },
            ] {
                let mut p = draft();
                p.ga.initial = init;
                p.ga.keep_greedy = keep;
                let keep = if keep { "-keep" } else { "" };
                add(format!("draft-{init_name}{keep}-{}", label(s)), s, p);
            }
        }
    }
    // The handstand study's best choices, both potentials.
    for s in [
        Shaping::Sparse,
        Shaping::Negative { k: 1.0 },
        Shaping::Negative { k: 5.0 },
        Shaping::Positive { k: 1.0 },
        Shaping::Positive { k: 5.0 },
    ] {
        add(format!("study-{}", label(s)), s, study(100, 200, 10));
        add(format!("study-pop30-{}", label(s)), s, study(30, 100, 5));
    }
    // The engine's defaults and small departures from them, the positive potential.
    for s in [Shaping::Positive { k: 1.0 }, Shaping::Positive { k: 5.0 }] {
        let defaults = || QdsegaParams {
            ga: GaParams {
                generations: GENERATIONS,
                ..GaParams::default()
            },
            ..QdsegaParams::default()
        };
        add(format!("defaults-{}", label(s)), s, defaults());
        let mut p = defaults();
        p.ga.initial = InitialPopulation::Uniform;
        add(format!("defaults-uniform-{}", label(s)), s, p);
        let mut p = defaults();
        p.ga.keep_greedy = true;
        add(format!("defaults-keep-{}", label(s)), s, p);
        let mut p = draft();
        p.ga.initial = InitialPopulation::AroundInitial { gene_rate: 0.1 };
        add(format!("draft-around0.1-{}", label(s)), s, p.clone());
        p.ga.population = 50;
        p.ga.keep_greedy = true;
        add(format!("draft-around0.1-pop50-keep-{}", label(s)), s, p);
    }
    // Does the example's shaping matter? Its parameters without it.
    let p = custom_body::params(GENERATIONS);
    add("example-sparse".to_owned(), Shaping::Sparse, p.clone());
    add("example".to_owned(), Shaping::Positive { k: custom_body::K }, p);
    arms
}

fn main() -> anyhow::Result<()> {
    let (mut seeds, mut out, mut names) = (100..120u64, None, Vec::new());
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--seeds" => {
                let v = args.next().ok_or_else(|| anyhow::anyhow!("--seeds needs A..B"))?;
                let (a, b) = v
                    .split_once("..")
                    .ok_or_else(|| anyhow::anyhow!("--seeds {v}: want A..B"))?;
                seeds = a.parse()?..b.parse()?;
            }
            "--out" => {
                out = Some(std::path::PathBuf::from(
                    args.next().ok_or_else(|| anyhow::anyhow!("--out needs a file"))?,
                ))
            }
            _ => names.push(a),
        }
    }
    let out = out.ok_or_else(|| anyhow::anyhow!("--out FILE.csv is required"))?;
    anyhow::ensure!(
        seeds.start >= 100 && seeds.end <= 200,
        "development seeds are 100..200, not {seeds:?}"
    );
    let mut arms = arms();
    if !names.is_empty() {
        anyhow::ensure!(
            names.iter().all(|n| arms.iter().any(|a| &a.name == n)),
            "unknown arm in {names:?}"
        );
        arms.retain(|a| names.contains(&a.name));
    }
    let mut csv =
        String::from("arm,seed,first_goal_generation,final_goal,final_moves,idle_moves,penalties,goal_by_generation\n");
    for arm in &arms {
        let mut finals = 0;
        for seed in seeds.clone() {
            let task = Shaped {
                shaping: arm.shaping,
                gamma: arm.params.learning.gamma,
            };
            let mut q = Qdsega::new(PlanarArm, task, arm.params.clone(), seed)?;
            q.run(&mut [])?;
            let records = &q.state().records;
            let first = records
                .iter()
                .find(|r| r.greedy_goal)
                .map_or(String::new(), |r| r.generation.to_string());
            let b = q
                .final_behaviour()
                .ok_or_else(|| anyhow::anyhow!("no generation ran"))?;
            let by_gen: String = records.iter().map(|r| if r.greedy_goal { '1' } else { '0' }).collect();
            let penalties: u64 = records.iter().map(|r| r.penalties).sum();
            let idle = b.states.windows(2).filter(|w| w[0] == w[1]).count();
            finals += usize::from(b.reached_goal);
            csv += &format!(
                "{},{seed},{first},{},{},{idle},{penalties},{by_gen}\n",
                arm.name,
                b.reached_goal,
                b.states.len() - 1
            );
        }
        eprintln!(
            "{}: final behaviour reaches the box for {finals} of {} seeds",
            arm.name,
            seeds.end - seeds.start
        );
    }
    qdsega::io::write_atomic(&out, csv.as_bytes())?;
    let ron = ron::ser::to_string_pretty(&arms, ron::ser::PrettyConfig::default())?;
    qdsega::io::write_atomic(&out.with_extension("ron"), ron.as_bytes())?;
    Ok(())
}
