//! The 10-link arm checked independently: [`CrossCheckRun`] (a handstand run's visited
//! poses and moves against the LP, and its tips against the SOCP bound) and [`OneMoveRun`]
//! (how common one-move stepping stones are among random configurations).

use std::collections::BTreeSet;
use std::path::Path;

use rand::seq::IteratorRandom;
use rand::Rng as _;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::arm::ArmRun;
use qdsega::engine::{GaParams, InitialPopulation};
use qdsega::rng;
use qdsega_robots::crosscheck::lp::{cross_check_move, cross_check_pose, CrossCheck};
use qdsega_robots::crosscheck::socp::{inside, tip_bound, BoundPoint};
use qdsega_robots::handstand::arm::{Arm, ArmParams, MoveCheck};
use qdsega_robots::handstand::body::{Handstand, TaskParams};
use qdsega_robots::handstand::work;
use qdsega_runset::{ReproError, Run, RunCost};

/// A handstand run cross-checked: every configuration it visited and every move of its
/// acquired behaviour, with a seeded sample of its other visited moves, checked by the LP
/// (every sample of each move at `max_step_deg`); the SOCP outer bound of the holdable tips
/// in `directions` directions, against random holdable poses and the behaviour's tip path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossCheckRun {
    /// The run checked (not checkpointed).
    pub run: ArmRun,
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// Visited moves checked besides the behaviour's (`None`: every one).
    pub move_sample: Option<usize>,
    /// Directions of the SOCP bound.
    pub directions: usize,
    /// Random holdable poses tested against the bound.
    pub tip_samples: usize,
    /// Seed of the samples.
    pub sample_seed: u64,
}

/// The cross-check and the bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossCheckRecord {
    /// LP tally over visited configurations and moves.
    pub tally: CrossCheck,
    /// Distinct configurations and moves visited, and moves cross-checked.
    pub visited: (usize, usize, usize),
    /// The bound.
    pub bound: Vec<BoundPoint>,
    /// Random holdable tips tested against it.
    pub samples: Vec<[f64; 2]>,
    /// The acquired behaviour's tip path.
    pub path: Vec<[f64; 2]>,
    /// Poses tested, and outside the bound.
    pub bound_tested: (usize, usize),
}

impl Run for CrossCheckRun {
    type Record = CrossCheckRecord;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<CrossCheckRecord, ReproError> {
        let (run, body) = self.run.run_with_body(None)?;
        let arm = body.arm.clone();
        let limit = body.limit;
        let h = self.max_step_deg;
        let visited = body.visited();
        let configs: BTreeSet<&Vec<u8>> = visited.keys().flat_map(|(a, b)| [a, b]).collect();
        let mut tally = CrossCheck::default();
        for c in &configs {
            cross_check_pose(&arm, &arm.angles(c), limit, &mut tally);
        }
        let mut moves: Vec<(Vec<u8>, Vec<u8>)> = run
            .behaviour
            .states
            .windows(2)
            .map(|w| (w[0].clone(), w[1].clone()))
            .collect();
        let others = visited.keys().filter(|k| !moves.contains(k));
        let mut sample_rng = rng::stream(self.sample_seed, 0);
        let chosen: Vec<&(Vec<u8>, Vec<u8>)> = match self.move_sample {
            Some(n) => others.choose_multiple(&mut sample_rng, n),
            None => others.collect(),
        };
        moves.extend(chosen.into_iter().cloned());
        let parts: Vec<CrossCheck> = moves
            .par_iter()
            .map(|(a, b)| {
                let mut t = CrossCheck::default();
                cross_check_move(&arm, a, b, limit, h, &mut t);
                t
            })
            .collect();
        for p in parts {
            tally.merge(p);
        }
        let bound = tip_bound(&arm, limit, self.directions).map_err(ReproError::domain)?;
        let mut samples = Vec::new();
        let mut tries = 0usize;
        while samples.len() < self.tip_samples && tries < self.tip_samples * 1000 {
            tries += 1;
            let c: Vec<u8> = (0..arm.n_links())
                .map(|_| sample_rng.random_range(0..arm.levels() as u8))
                .collect();
            let q = arm.angles(&c);
            if arm.holds(&q, limit) {
                samples.push(arm.tip(&q));
            }
        }
        let path: Vec<[f64; 2]> = run
            .behaviour
            .states
            .windows(2)
            .flat_map(|w| arm.move_samples(&w[0], &w[1], h))
            .map(|q| arm.tip(&q))
            .collect();
        let tested: Vec<[f64; 2]> = samples.iter().chain(&path).copied().collect();
        let outside = tested.iter().filter(|p| !inside(&bound, **p, 1e-6)).count();
        Ok(CrossCheckRecord {
            tally,
            visited: (configs.len(), visited.len(), moves.len()),
            bound,
            samples,
            path,
            bound_tested: (tested.len(), outside),
        })
    }

    fn cost(&self) -> RunCost {
        self.run.cost()
    }

    fn label(&self) -> String {
        format!("the run of seed {} cross-checked", self.run.seed)
    }
}

/// `samples` uniform random configurations of `arm` at `limit` as stepping stones, and as
/// many drawn around the hanging pose (as the GA's initial population is), both tested
/// against the goal of `task`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OneMoveRun {
    /// The arm.
    pub arm: ArmParams,
    /// The torque limit, m g l.
    pub limit: f64,
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// The task whose goal region is counted.
    pub task: TaskParams,
    /// Its discount.
    pub gamma: f64,
    /// Configurations drawn.
    pub samples: usize,
    /// Seed of the draws.
    pub sample_seed: u64,
}

/// Random 10-link configurations as stepping stones at the handstand's limit: how many are
/// held, reached from hanging in one move, lead to the handstand in one move, or both (a
/// two-move handstand through them); and how often a random action is a goal action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OneMove {
    /// Uniform random configurations drawn.
    pub samples: usize,
    /// Of them, held under the limit.
    pub holdable: usize,
    /// Reached from hanging in one realised move.
    pub from_hanging: usize,
    /// From which the straight-up handstand is reached in one realised move.
    pub to_handstand: usize,
    /// Both: a two-move handstand hanging → c → handstand.
    pub both: usize,
    /// Uniform configurations in the goal region (tip ≥ `goal_height` × length).
    pub goal_uniform: usize,
    /// Draws around the hanging pose (every gene mutated with probability 0.1, uniformly to
    /// another level, as `AroundInitial { gene_rate: 0.1 }`) in the goal region.
    pub goal_around_hanging: usize,
}

impl Run for OneMoveRun {
    type Record = OneMove;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<OneMove, ReproError> {
        let arm = Arm::new(&self.arm);
        let (limit, h) = (self.limit, self.max_step_deg);
        let (hang, up) = (arm.hanging(), arm.handstand());
        let task = Handstand::new(arm.clone(), self.task.clone(), self.gamma);
        let mut rng = rng::stream(self.sample_seed, 1);
        let n = arm.n_links();
        let levels = arm.levels();
        let mut o = OneMove {
            samples: self.samples,
            holdable: 0,
            from_hanging: 0,
            to_handstand: 0,
            both: 0,
            goal_uniform: 0,
            goal_around_hanging: 0,
        };
        let ok = |a: &[u8], b: &[u8]| work::check_move(&arm, a, b, limit, h) == MoveCheck::Realised;
        for _ in 0..self.samples {
            let c: Vec<u8> = (0..n).map(|_| rng.random_range(0..levels as u8)).collect();
            o.goal_uniform += usize::from(task.reached(&c));
            if !arm.holds(&arm.angles(&c), limit) {
                continue;
            }
            o.holdable += 1;
            let (a, b) = (ok(&hang, &c), ok(&c, &up));
            o.from_hanging += usize::from(a);
            o.to_handstand += usize::from(b);
            o.both += usize::from(a && b);
        }
        let around = GaParams {
            population: self.samples,
            initial: InitialPopulation::AroundInitial { gene_rate: 0.1 },
            ..Default::default()
        };
        o.goal_around_hanging = qdsega::engine::ga::initial_population(&around, &hang, levels, &mut rng)
            .iter()
            .filter(|c| task.reached(c))
            .count();
        Ok(o)
    }

    fn cost(&self) -> RunCost {
        RunCost {
            seconds: 1.0,
            bytes: 0.0,
        }
    }

    fn label(&self) -> String {
        format!("{} one-move stepping stones", self.samples)
    }
}
