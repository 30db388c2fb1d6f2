//! QDSEGA on a robot of your own: a 3-link planar arm that must put its tip into a target
//! box on a table without touching a round obstacle above it.
//!
//! ```text
//! cargo run --release --example custom_body -- [--seed N] [--generations G] [OUT.csv]
//! cargo run --release --example custom_body -- --help
//! ```
//!
//! The crate guide (`cargo doc --open`, module `guide`) explains every step; in short, a
//! body needs two things from you: a [`Body`] (the lower agents: try to reach a desired
//! joint state, answer `Realised` or `Penalty`) and a [`Task`] (reward and goal). The
//! engine [`Qdsega`] does the rest: the GA picks a few desired states as actions, Q-learning
//! learns on the closed subset they span, and the fitness (eqs. 2–6) chooses the next ones.
//! The arm starts straight along the table; swinging it over straight hits the obstacle, so
//! it has to fold, swing under the obstacle and unfold: a detour the upper agent must find.

use std::error::Error;
use std::process::ExitCode;

// Everything a body of your own needs (the crate guide: `cargo doc --open`).
use qdsega::prelude::*;

/// The target box the tip must reach: x in [−2.6, −1.6], y in [0, 0.8].
pub const TARGET: [f64; 4] = [-2.6, -1.6, 0.0, 0.8];
/// The obstacle: a disc of radius 0.5 centred 2 above the base.
pub const OBSTACLE: ([f64; 2], f64) = ([0.0, 2.0], 0.5);
/// Weight k of the shaping reward (see [`ReachBox`]).
pub const K: f64 = 5.0;

/// Joint angles (radians) of a level vector: joint 1 turns 0°..180° from the table in
/// 22.5° steps, joints 2 and 3 bend −120°..120° in 30° steps (9 levels each).
pub fn angles(l: &[u8]) -> [f64; 3] {
    let deg = |j: usize| match j {
        0 => 22.5 * f64::from(l[0]),
        _ => 30.0 * (f64::from(l[j]) - 4.0),
    };
    [0, 1, 2].map(|j| deg(j).to_radians())
}

/// Base, elbows and tip at joint angles `q` (each relative to the last link; links are 1
/// long, the base sits on the table at the origin).
pub fn points(q: [f64; 3]) -> [[f64; 2]; 4] {
    let (mut p, mut heading) = ([[0.0; 2]; 4], 0.0);
    for j in 0..3 {
        heading += q[j];
        // Elementary functions come from `qdsega::math`: the same bits on every platform.
        let (s, c) = math::sin_cos(heading);
        p[j + 1] = [p[j][0] + c, p[j][1] + s];
    }
    p
}

/// Whether the arm at `q` touches the table (a point below y = 0) or the obstacle (a link
/// closer than the radius to its centre).
pub fn collides(q: [f64; 3]) -> bool {
    let (p, ([cx, cy], r)) = (points(q), OBSTACLE);
    let near = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let t = (((cx - a[0]) * dx + (cy - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        let (ex, ey) = (a[0] + t * dx - cx, a[1] + t * dy - cy);
        ex * ex + ey * ey < r * r
    };
    p.iter().any(|pt| pt[1] < -1e-9) || p.windows(2).any(|w| near(w[0], w[1]))
}

/// Whether the joints can move together, at proportional speeds, from `from` to `to`
/// without a collision, checked at poses at most `max_step_deg` apart on every joint.
pub fn path_is_free(from: [f64; 3], to: [f64; 3], max_step_deg: f64) -> bool {
    let widest = (0..3).map(|j| (to[j] - from[j]).abs()).fold(0.0, f64::max);
    let n = (widest.to_degrees() / max_step_deg).ceil().max(1.0) as usize;
    (0..=n).all(|i| !collides([0, 1, 2].map(|j| from[j] + (to[j] - from[j]) * i as f64 / n as f64)))
}

/// The body. Its lower agents servo each joint to its desired angle; a desired state whose
/// path collides (checked every 1°) is refused with a penalty, which ends the trial (§4.3).
pub struct PlanarArm;

impl Body for PlanarArm {
    // The arm moves slowly (quasi-statically): its physical state is its joint angles.
    type Physical = [f64; 3];
    fn n_joints(&self) -> usize {
        3
    }
    fn levels(&self) -> usize {
        9
    }
    fn initial(&self) -> (Levels, [f64; 3]) {
        let straight = vec![0, 4, 4]; // lying straight along the table, pointing to +x
        (straight.clone(), angles(&straight))
    }
    fn try_move(&mut self, _current: &[u8], q: &[f64; 3], desired: &[u8]) -> MoveResult<[f64; 3]> {
        let to = angles(desired);
        if path_is_free(*q, to, 1.0) {
            MoveResult::Realised(to)
        } else {
            MoveResult::Penalty
        }
    }
}

/// Whether the tip at joint angles `q` is inside the target box.
pub fn in_target(q: [f64; 3]) -> bool {
    let [x, y] = points(q)[3];
    (TARGET[0]..=TARGET[1]).contains(&x) && (TARGET[2]..=TARGET[3]).contains(&y)
}

/// The shaping potential Φ in [0, 1]: 1 at the box centre, falling with the tip's distance.
/// (Kept ≥ 0: a negative Φ would pay k (1 − γ) |Φ| for standing still.)
pub fn potential(q: [f64; 3]) -> f64 {
    let [x, y] = points(q)[3];
    1.0 - math::hypot(x - (TARGET[0] + TARGET[1]) / 2.0, y - (TARGET[2] + TARGET[3]) / 2.0) / 6.0
}

/// The task: reward 1, and the trial ends, when the tip enters the box. The learner also
/// gets the shaping k (γ Φ(to) − Φ(from)), which leaves the optimal policy unchanged (Ng,
/// Harada & Russell 1999); the gain counts only the task reward.
pub struct ReachBox {
    /// The learner's discount γ.
    pub gamma: f64,
}

impl Task<PlanarArm> for ReachBox {
    fn reward(&self, from: &[f64; 3], to: &[f64; 3], _to_levels: &[u8]) -> Reward {
        let task = if in_target(*to) { 1.0 } else { 0.0 };
        let shaping = K * (self.gamma * potential(*to) - potential(*from));
        Reward { task, shaping }
    }
    fn is_goal(&self, _levels: &[u8], q: &[f64; 3]) -> bool {
        in_target(*q)
    }
}

/// The parameters, in code. The paper fixes eqs. (1)–(6), not these values: all are ours
/// (the engine's defaults and why: spec/engine.md; this choice: its *The example body*).
pub fn params(generations: usize) -> QdsegaParams {
    QdsegaParams {
        // α 0.5, γ 0.9, ε-greedy with ε 0.2, 200 trials of at most 20 moves per generation.
        learning: LearningParams::default(),
        ga: GaParams {
            generations,
            keep_greedy: true,     // the greedy policy's actions survive into the next population
            ..GaParams::default()  // 100 individuals around the initial state, tournament of 2
        },
    }
}

/// An observer: prints each generation's gain and Q-table size (the loop prints nothing).
pub struct Log;

impl Observer<PlanarArm> for Log {
    fn observe(&mut self, outcome: &GenerationOutcome, _next: &RunState) -> Result<(), ObserverError> {
        let r = &outcome.record;
        let (g, gain, n_s, n_a, goal) = (r.generation, r.gain, r.q_states, r.q_actions, r.greedy_goal);
        eprintln!(
            "generation {g:3}: gain {gain:.4}  Q-table {n_s}×{n_a} = {}  greedy in box: {goal}",
            r.q_size
        );
        Ok(())
    }
}

/// What a run acquired.
pub struct ArmOutcome {
    /// One record per generation.
    pub records: Vec<GenerationRecord>,
    /// The greedy behaviour of the last generation.
    pub behaviour: Behaviour,
}

/// Runs QDSEGA on the arm for `generations` generations from `seed`.
pub fn run(generations: usize, seed: u64) -> Result<ArmOutcome, Box<dyn Error>> {
    let params = params(generations);
    let task = ReachBox {
        gamma: params.learning.gamma,
    };
    // Every random draw comes from ChaCha streams of `seed` (`qdsega::rng`): same seed, same
    // run. `new` checks the parameters (a bad value names its field and allowed range) and
    // the body's contract.
    let mut qdsega = Qdsega::new(PlanarArm, task, params, seed)?;
    qdsega.run(&mut [&mut Log])?;
    let behaviour = qdsega.final_behaviour().ok_or("no generation ran")?;
    Ok(ArmOutcome {
        records: qdsega.state().records.clone(),
        behaviour,
    })
}

/// The behaviour as CSV: one row per state visited, joint angles in degrees and the tip.
pub fn behaviour_csv(b: &Behaviour) -> String {
    let mut out = String::from("step,q1_deg,q2_deg,q3_deg,tip_x,tip_y\n");
    for (i, l) in b.states.iter().enumerate() {
        let q = angles(l);
        let [x, y] = points(q)[3];
        let [a, b, c] = q.map(f64::to_degrees);
        out += &format!("{i},{a:.1},{b:.1},{c:.1},{x:.4},{y:.4}\n");
    }
    out
}

/// The command line's usage text.
pub const USAGE: &str = "\
usage: custom_body [--seed N] [--generations G] [OUT.csv]

QDSEGA on a 3-link planar arm that must reach a box past an obstacle. Prints one line per
generation to stderr and the acquired behaviour as CSV (one row per state: joint angles in
degrees and the tip) to OUT.csv, or to stdout without it.

options:
  --seed N          the run's seed (default 100)
  --generations G   generations to run (default 30)
  -h, --help        print this text and exit
";

/// What the command line asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Invocation {
    /// Print the usage text.
    Help,
    /// Run on `seed` for `generations` generations; write the behaviour to `out` (stdout
    /// without it).
    Run {
        /// The seed.
        seed: u64,
        /// Generations.
        generations: usize,
        /// The CSV file.
        out: Option<std::path::PathBuf>,
    },
}

/// The command of `args` (without the program's name); an unknown option, a missing or
/// malformed value or a second output path is an error in words.
pub fn parse_args(args: impl IntoIterator<Item = String>) -> Result<Invocation, String> {
    let (mut seed, mut generations, mut out) = (100, 30, None);
    let mut args = args.into_iter();
    let mut options = true;
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "-h" | "--help" if options => return Ok(Invocation::Help),
            "--seed" if options => {
                let v = value("--seed")?;
                seed = v.parse().map_err(|e| format!("--seed {v}: {e}"))?;
            }
            "--generations" if options => {
                let v = value("--generations")?;
                generations = v.parse().map_err(|e| format!("--generations {v}: {e}"))?;
            }
            "--" if options => options = false,
            _ if options && a.starts_with('-') => return Err(format!("unknown option {a}")),
            _ if out.is_some() => return Err(format!("one output file only, not also {a}")),
            _ => out = Some(std::path::PathBuf::from(a)),
        }
    }
    Ok(Invocation::Run { seed, generations, out })
}

/// `e` and the errors beneath it, one a line (a cause its message already shows is not
/// repeated).
pub fn error_chain(e: &dyn Error) -> String {
    let mut text = format!("error: {e}");
    let (mut shown, mut source) = (e.to_string(), e.source());
    while let Some(s) = source {
        let message = s.to_string();
        if !shown.contains(&message) {
            text += &format!("\n  caused by: {message}");
        }
        (shown, source) = (message, s.source());
    }
    text
}

fn main() -> ExitCode {
    let (seed, generations, out) = match parse_args(std::env::args().skip(1)) {
        Ok(Invocation::Help) => {
            print!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Ok(Invocation::Run { seed, generations, out }) => (seed, generations, out),
        Err(e) => {
            eprintln!("error: {e}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let written = run(generations, seed).and_then(|outcome| {
        let csv = behaviour_csv(&outcome.behaviour);
        match &out {
            // Written to a temporary file and renamed: never half-written.
            Some(path) => qdsega::io::write_atomic(path, csv.as_bytes())?,
            None => print!("{csv}"),
        }
        Ok(outcome)
    });
    match written {
        Ok(outcome) => {
            let b = &outcome.behaviour;
            eprintln!("reached the box: {} in {} moves", b.reached_goal, b.states.len() - 1);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{}", error_chain(e.as_ref()));
            ExitCode::FAILURE
        }
    }
}
