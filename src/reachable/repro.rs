//! `qdsega reproduce reachable`: the lower agents' torque rule checked independently, and
//! whether the handstand is possible at all — one run set ([`crate::runset`]).
//!
//! 1. Reduced arms (2 and 3 links by default): every configuration, its holdability and the
//!    graph of realisable stepping-motor moves; BFS gives the exact fewest moves from
//!    hanging to handstand. Every configuration is cross-checked by the LP.
//! 2. QDSEGA on the same reduced arms (goal: exactly the handstand configuration), scored
//!    by its acquired behaviour's move count divided by the BFS optimum, over seeds, each
//!    run diagnosed by the lens (where it lost the task).
//! 3. The 10-link handstand figure run: every configuration it visited, every move of its
//!    acquired behaviour and a seeded sample of its other visited moves are cross-checked
//!    by the LP (all samples of each move). A disagreement fails the run.
//! 4. The SOCP outer bound of the holdable tips of the 10-link arm; every holdable pose
//!    sampled and every pose of the acquired behaviour must lie inside it.
//! 5. The feasibility witness of the 10-link arm at the handstand's limit
//!    ([`super::witness`]): a realisable path merged into the fewest moves it allows, every
//!    sample re-checked by `check_move` and by the LP; bounds on the critical limit (the
//!    planner's bisection from above, the pose every path passes through from below).
//!
//! Outputs under `<out>/reachable/`: `summary.ron` (everything measured; the claims are
//! judged from it), `reduced.csv`, `witness.csv`, `reachable.svg`, `claims.csv` and the
//! manifest `run.ron`.

use std::collections::BTreeSet;
use std::path::Path;

use rand::seq::IteratorRandom;
use rand::Rng as _;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::graph::{cross_check_configs, explore, reduced_limit};
use super::lp::{cross_check_move, cross_check_pose, CrossCheck};
use super::socp::{inside, tip_bound, BoundPoint};
use super::witness::{self, find_witness, lower_bound, PlannerParams, Witness, WitnessParams};
use crate::claims::Claim;
use crate::config::{at_least, in_closed, RangeError, Validate};
use crate::engine::{Qdsega, QdsegaParams, RunDiagnosis};
use crate::handstand::arm::{Arm, ArmParams, MoveCheck};
use crate::handstand::body::{ArmBody, Handstand, TaskParams};
use crate::handstand::lens::ArmLens;
use crate::handstand::repro::{self as hs, HandstandConfig};
use crate::plot;
use crate::repro::{load_config, write_claims, write_csv, write_ron, write_text, ReproError, RunOptions, SeedRange};
use crate::rng;
use crate::runset::{self, Plan};

/// The embedded default configuration.
pub const DEFAULT_CONFIG: &str = include_str!("../../reproductions/reachable/config.ron");
const NAME: &str = "reachable";

/// One reduced arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reduced {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l; `None` = the reduced-arm rule (first round(3n/10) links
    /// horizontal, spec/reachable.md).
    pub limit: Option<f64>,
}

/// Configuration of the reachable reproduction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReachableConfig {
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// The reduced arms.
    pub reduced: Vec<Reduced>,
    /// QDSEGA on the reduced arms.
    pub qdsega: QdsegaParams,
    /// Reward and shaping of the reduced-arm task (its goal is always the exact handstand:
    /// `goal_height` is ignored and taken as 1).
    pub task: TaskParams,
    /// Seeds for QDSEGA on each reduced arm.
    pub seeds: SeedRange,
    /// Visited 10-link moves cross-checked besides those of the acquired behaviour
    /// (seeded sample; `None` = every visited move, several minutes).
    pub move_sample: Option<usize>,
    /// Directions of the SOCP bound.
    pub directions: usize,
    /// Random holdable 10-link poses tested against the bound.
    pub tip_samples: usize,
    /// Seed of the samples.
    pub sample_seed: u64,
    /// Claim: QDSEGA's success rate on each reduced arm at least this.
    pub min_success_rate: f64,
    /// Claim: median (moves / optimum) over successful seeds at most this.
    pub max_median_ratio: f64,
    /// The 10-link feasibility witness.
    pub witness: WitnessParams,
    /// Bisection of the critical limit from above.
    pub bisect: Bisect,
    /// Absolute width to which the lower bound on the critical limit is bisected, m g l.
    pub lower_bound_tolerance: f64,
    /// Random configurations of the one-move measurement ([`OneMove`]).
    pub one_move_samples: usize,
}

/// Bisection of the smallest limit at which the planner still finds a handstand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Bisect {
    /// Planner limits of each call.
    pub planner: PlannerParams,
    /// Joints per unit step tried at each limit (found if any finds a path).
    pub joints: Vec<usize>,
    /// Absolute width of the final bracket, m g l, > 0.
    pub tolerance: f64,
}

impl Default for Bisect {
    fn default() -> Self {
        Self {
            planner: PlannerParams::default(),
            joints: vec![2, 3],
            tolerance: 0.05,
        }
    }
}

impl Default for ReachableConfig {
    fn default() -> Self {
        Self {
            max_step_deg: 1.0,
            reduced: vec![
                Reduced {
                    n_links: 2,
                    limit: Some(1.6),
                },
                Reduced {
                    n_links: 3,
                    limit: None,
                },
            ],
            qdsega: QdsegaParams::default(),
            task: TaskParams::default(),
            seeds: SeedRange { first: 1, count: 10 },
            move_sample: Some(300),
            directions: 180,
            tip_samples: 2000,
            sample_seed: 1,
            min_success_rate: 0.5,
            max_median_ratio: 2.0,
            witness: WitnessParams::default(),
            bisect: Bisect::default(),
            lower_bound_tolerance: 1e-3,
            one_move_samples: 100_000,
        }
    }
}

impl Validate for ReachableConfig {
    fn validate(&self) -> Result<(), RangeError> {
        in_closed("max_step_deg", self.max_step_deg, f64::MIN_POSITIVE, 1.0)?;
        for (i, r) in self.reduced.iter().enumerate() {
            crate::config::require(
                (1..=4).contains(&r.n_links),
                &format!("reduced[{i}].n_links"),
                r.n_links,
                "in 1..=4",
            )?;
            if let Some(l) = r.limit {
                crate::config::positive(&format!("reduced[{i}].limit"), l)?;
            }
        }
        self.qdsega.validate().map_err(|e| e.within("qdsega"))?;
        self.task.validate().map_err(|e| e.within("task"))?;
        self.seeds.validate().map_err(|e| e.within("seeds"))?;
        at_least("directions", self.directions, 3)?;
        in_closed("min_success_rate", self.min_success_rate, 0.0, 1.0)?;
        crate::config::require(
            self.max_median_ratio >= 1.0,
            "max_median_ratio",
            self.max_median_ratio,
            ">= 1",
        )?;
        self.witness.validate().map_err(|e| e.within("witness"))?;
        self.bisect.planner.validate().map_err(|e| e.within("bisect.planner"))?;
        crate::config::require(
            !self.bisect.joints.is_empty() && self.bisect.joints.iter().all(|j| (1..=3).contains(j)),
            "bisect.joints",
            &self.bisect.joints,
            "a non-empty list of values in 1..=3",
        )?;
        crate::config::positive("bisect.tolerance", self.bisect.tolerance)?;
        crate::config::positive("lower_bound_tolerance", self.lower_bound_tolerance)?;
        crate::config::require(
            (1..=10_000_000).contains(&self.one_move_samples),
            "one_move_samples",
            self.one_move_samples,
            "in 1..=10000000",
        )
    }
}

/// One run of the reachable run set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ReachableSpec {
    /// Reduced arm `arm`: BFS over every configuration and the LP on each.
    Reduced {
        /// Index into `reduced`.
        arm: usize,
    },
    /// QDSEGA on reduced arm `arm` with `seed`.
    ReducedSeed {
        /// Index into `reduced`.
        arm: usize,
        /// The seed.
        seed: u64,
    },
    /// The 10-link figure run cross-checked by the LP, and the SOCP bound.
    Handstand,
    /// The 10-link feasibility witness at the handstand's limit, every sample re-checked.
    Witness,
    /// The planner's bisection of the critical limit (an upper bound).
    Bisect,
    /// The proven lower bound on the critical limit.
    LowerBound,
    /// How common one-move stepping stones are among random configurations.
    OneMove,
}

/// A reduced arm's BFS and LP results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReducedArm {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l.
    pub limit: f64,
    /// Configurations.
    pub configs: usize,
    /// Holdable configurations.
    pub holdable: usize,
    /// Reachable from hanging.
    pub reachable: usize,
    /// BFS fewest moves, if reachable.
    pub optimum: Option<usize>,
    /// One optimal behaviour.
    pub optimal_path: Vec<Vec<u8>>,
    /// LP cross-check of every configuration.
    pub lp: CrossCheck,
}

/// One QDSEGA run on a reduced arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReducedSeed {
    /// Links.
    pub n_links: usize,
    /// The seed.
    pub seed: u64,
    /// Moves of the acquired behaviour when it reaches the handstand with realisable moves.
    pub moves: Option<usize>,
    /// Where the run lost the task (the lens).
    pub diagnosis: RunDiagnosis,
    /// First generation whose closed subset was solvable.
    pub first_solvable: Option<usize>,
    /// First generation with a goal episode.
    pub first_success: Option<usize>,
}

/// What a set of reduced-arm runs gives: the counts, the median of moves / BFS optimum over
/// the runs that reach the handstand, and the lens's diagnoses. One tally for the summary
/// rows and the R4 claims of reachable and of the study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedTally {
    /// Runs.
    pub runs: usize,
    /// Runs whose acquired behaviour reached the handstand with realisable moves.
    pub successes: usize,
    /// Median moves / optimum over the successes (none without successes or optimum).
    pub median_ratio: Option<f64>,
    /// Runs whose subset never held a solution.
    pub never_in_subset: usize,
    /// Runs whose subset held one that was not learned.
    pub in_subset_not_learned: usize,
    /// Runs that learned the task and lost it.
    pub learned_then_lost: usize,
    /// Runs that kept it.
    pub kept: usize,
}

impl SeedTally {
    /// The tally of `seeds` against the BFS `optimum`.
    pub fn of<'a>(seeds: impl IntoIterator<Item = &'a ReducedSeed>, optimum: Option<usize>) -> Self {
        let seeds: Vec<&ReducedSeed> = seeds.into_iter().collect();
        let ratios: Vec<f64> = match optimum {
            Some(opt) if opt > 0 => seeds
                .iter()
                .filter_map(|s| s.moves)
                .map(|m| m as f64 / opt as f64)
                .collect(),
            _ => Vec::new(),
        };
        let count = |d: RunDiagnosis| seeds.iter().filter(|s| s.diagnosis == d).count();
        Self {
            runs: seeds.len(),
            successes: seeds.iter().filter(|s| s.moves.is_some()).count(),
            median_ratio: crate::stats::quantile(&ratios, 0.5),
            never_in_subset: count(RunDiagnosis::NeverInSubset),
            in_subset_not_learned: count(RunDiagnosis::InSubsetNotLearned),
            learned_then_lost: count(RunDiagnosis::LearnedThenLost),
            kept: count(RunDiagnosis::Kept),
        }
    }
}

/// The 10-link figure run's cross-check and the SOCP bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandstandCheck {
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

/// The witness at the handstand's limit, re-checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WitnessCheck {
    /// The handstand's limit, m g l.
    pub limit: f64,
    /// The witness found, if any.
    pub witness: Option<Witness>,
    /// Every move re-checked by `check_move` is realised.
    pub realised: bool,
    /// LP tally over every sample of every move.
    pub lp: CrossCheck,
}

/// The bisection's calls: (limit, path found), in order; and the bracket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BisectRecord {
    /// Every limit tried and whether the planner found a path.
    pub calls: Vec<(f64, bool)>,
    /// The smallest limit at which a path was found (an upper bound on the critical limit).
    pub upper_bound: Option<f64>,
    /// Its witness's moves (merged at that limit).
    pub upper_bound_moves: Option<usize>,
}

/// What one reachable run returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ReachableRecord {
    /// [`ReachableSpec::Reduced`].
    Reduced(ReducedArm),
    /// [`ReachableSpec::ReducedSeed`].
    ReducedSeed(ReducedSeed),
    /// [`ReachableSpec::Handstand`].
    Handstand(Box<HandstandCheck>),
    /// [`ReachableSpec::Witness`].
    Witness(Box<WitnessCheck>),
    /// [`ReachableSpec::Bisect`].
    Bisect(BisectRecord),
    /// [`ReachableSpec::LowerBound`]: the bound, m g l.
    LowerBound(f64),
    /// [`ReachableSpec::OneMove`].
    OneMove(OneMove),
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

/// One reduced arm's results (a row of `reduced.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReducedRow {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l.
    pub limit: f64,
    /// Configurations.
    pub configs: usize,
    /// Holdable configurations.
    pub holdable: usize,
    /// Reachable from hanging.
    pub reachable: usize,
    /// BFS fewest moves, if reachable.
    pub optimum: Option<usize>,
    /// QDSEGA seeds whose acquired behaviour reached the handstand.
    pub qdsega_successes: usize,
    /// QDSEGA seeds run.
    pub qdsega_runs: usize,
    /// Median over successful seeds of moves / optimum.
    pub median_ratio: Option<f64>,
    /// Seeds whose subset never held a solution (lens diagnosis).
    pub never_in_subset: usize,
    /// Seeds whose subset held one that Q-learning did not learn.
    pub in_subset_not_learned: usize,
    /// Seeds that learned it and lost it to selection.
    pub learned_then_lost: usize,
    /// Seeds that kept it.
    pub kept: usize,
    /// LP cross-check of every configuration: poses.
    pub lp_poses: u64,
    /// Disagreements.
    pub lp_disagreements: usize,
    /// Unresolved LPs.
    pub lp_unresolved: u64,
}

/// The critical limit: the smallest torque limit under which the handstand is realisable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalLimit {
    /// Proven: no grid configuration with the first link horizontal (a pose every path
    /// passes through) is held below this, m g l.
    pub lower_bound: f64,
    /// Found: the planner realises a handstand at this limit, m g l.
    pub upper_bound: Option<f64>,
    /// Moves of the witness at the upper bound.
    pub upper_bound_moves: Option<usize>,
    /// The bisection's calls (limit, found).
    pub bisection: Vec<(f64, bool)>,
}

/// The witness at the handstand's limit (`summary.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WitnessSummary {
    /// The handstand's limit, m g l.
    pub limit: f64,
    /// A witness was found.
    pub found: bool,
    /// Its fewest moves.
    pub moves: Option<usize>,
    /// Its unit-step path's length.
    pub path_steps: Option<usize>,
    /// Largest static torque over every sample, m g l.
    pub peak_torque: Option<f64>,
    /// The limit its path was planned at, and the joints per unit step.
    pub planned_at: Option<(f64, usize)>,
    /// Every move realised by `check_move`.
    pub realised: bool,
    /// LP poses checked.
    pub lp_poses: u64,
    /// LP disagreements.
    pub lp_disagreements: usize,
    /// LP unresolved.
    pub lp_unresolved: u64,
    /// Planner expansions.
    pub expansions: usize,
}

/// Everything measured (`summary.ron`): what the claims are judged from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Reduced arms.
    pub reduced: Vec<ReducedRow>,
    /// Every QDSEGA seed on the reduced arms.
    pub reduced_seeds: Vec<ReducedSeed>,
    /// LP cross-check of the 10-link handstand run.
    pub handstand_cross_check: CrossCheck,
    /// Distinct configurations and moves the handstand run visited, and moves checked.
    pub handstand_visited: (usize, usize, usize),
    /// SOCP bound.
    pub bound: Vec<BoundPoint>,
    /// Poses tested against the bound, and how many were outside.
    pub bound_tested: (usize, usize),
    /// The witness at the handstand's limit.
    pub witness: WitnessSummary,
    /// Bounds on the critical limit.
    pub critical_limit: CriticalLimit,
    /// Random configurations as one-move stepping stones.
    pub one_move: OneMove,
}

/// The reachable reproduction as a run set.
pub struct ReachablePlan {
    /// The effective config.
    pub cfg: ReachableConfig,
    /// The handstand config whose 10-link arm, limit and figure run are checked.
    pub handstand: HandstandConfig,
}

impl ReachablePlan {
    fn reduced_arm(&self, i: usize) -> (Arm, f64) {
        let r = &self.cfg.reduced[i];
        let arm = Arm::new(&ArmParams::with_links(r.n_links));
        let limit = r.limit.unwrap_or_else(|| reduced_limit(&arm));
        (arm, limit)
    }

    fn handstand_arm(&self) -> (Arm, f64) {
        let arm = Arm::new(&self.handstand.arm);
        let limit = arm.torque_limit(&self.handstand.reference);
        (arm, limit)
    }

    /// QDSEGA on reduced arm `i` with `seed`, diagnosed by the lens.
    pub fn reduced_seed(&self, i: usize, seed: u64) -> ReducedSeed {
        let (arm, limit) = self.reduced_arm(i);
        let body = ArmBody::new(arm.clone(), limit, self.cfg.max_step_deg);
        // The BFS goal is the handstand configuration itself: tip at full height.
        let task = Handstand::new(
            arm.clone(),
            TaskParams {
                goal_height: 1.0,
                ..self.cfg.task.clone()
            },
            self.cfg.qdsega.learning.gamma,
        );
        let lens = ArmLens::new(arm, limit, self.cfg.max_step_deg, task.clone());
        let mut q = Qdsega::new(body, task, self.cfg.qdsega.clone(), seed).with_lens(Box::new(lens));
        let _ = q.run(&mut []);
        let records = &q.state().records;
        let per_gen: Vec<(bool, bool)> = records
            .iter()
            .map(|r| (r.subset.is_some_and(|d| d.subset_solvable), r.greedy_goal))
            .collect();
        let moves = q
            .final_behaviour()
            .filter(|b| b.reached_goal && b.penalised.is_none())
            .map(|b| b.states.len() - 1);
        ReducedSeed {
            n_links: self.cfg.reduced[i].n_links,
            seed,
            moves,
            diagnosis: RunDiagnosis::of(&per_gen),
            first_solvable: records
                .iter()
                .find(|r| r.subset.is_some_and(|d| d.subset_solvable))
                .map(|r| r.generation),
            first_success: crate::handstand::run::first_success(records),
        }
    }

    fn handstand_check(&self) -> Result<HandstandCheck, ReproError> {
        let bad = |e: &dyn std::fmt::Display| ReproError::Other(e.to_string());
        let hcfg = &self.handstand;
        let (run, body) = crate::handstand::run::run_one(hcfg, &hcfg.reference, hcfg.seed, None)?;
        let arm = body.arm.clone();
        let limit = body.limit;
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
        let mut sample_rng = rng::stream(self.cfg.sample_seed, 0);
        let chosen: Vec<&(Vec<u8>, Vec<u8>)> = match self.cfg.move_sample {
            Some(n) => others.choose_multiple(&mut sample_rng, n),
            None => others.collect(),
        };
        moves.extend(chosen.into_iter().cloned());
        let parts: Vec<CrossCheck> = moves
            .par_iter()
            .map(|(a, b)| {
                let mut t = CrossCheck::default();
                cross_check_move(&arm, a, b, limit, self.cfg.max_step_deg, &mut t);
                t
            })
            .collect();
        for p in parts {
            tally.merge(p);
        }
        let bound = tip_bound(&arm, limit, self.cfg.directions).map_err(|e| bad(&e))?;
        let mut samples = Vec::new();
        let mut tries = 0usize;
        while samples.len() < self.cfg.tip_samples && tries < self.cfg.tip_samples * 1000 {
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
            .flat_map(|w| arm.move_samples(&w[0], &w[1], self.cfg.max_step_deg))
            .map(|q| arm.tip(&q))
            .collect();
        let tested: Vec<[f64; 2]> = samples.iter().chain(&path).copied().collect();
        let outside = tested.iter().filter(|p| !inside(&bound, **p, 1e-6)).count();
        Ok(HandstandCheck {
            tally,
            visited: (configs.len(), visited.len(), moves.len()),
            bound,
            samples,
            path,
            bound_tested: (tested.len(), outside),
        })
    }

    fn witness_check(&self) -> WitnessCheck {
        let (arm, limit) = self.handstand_arm();
        let h = self.cfg.max_step_deg;
        let floor = lower_bound(&arm, limit, self.cfg.lower_bound_tolerance);
        let (w, _) = find_witness(&arm, limit, h, &self.cfg.witness, floor);
        let mut lp = CrossCheck::default();
        let mut realised = false;
        if let Some(w) = &w {
            realised = w
                .moves
                .windows(2)
                .all(|m| arm.check_move(&m[0], &m[1], limit, h) == MoveCheck::Realised);
            let parts: Vec<CrossCheck> = w
                .moves
                .windows(2)
                .collect::<Vec<_>>()
                .par_iter()
                .map(|m| {
                    let mut t = CrossCheck::default();
                    cross_check_move(&arm, &m[0], &m[1], limit, h, &mut t);
                    t
                })
                .collect();
            for p in parts {
                lp.merge(p);
            }
        }
        WitnessCheck {
            limit,
            witness: w,
            realised,
            lp,
        }
    }

    fn one_move(&self) -> OneMove {
        let (arm, limit) = self.handstand_arm();
        let h = self.cfg.max_step_deg;
        let (hang, up) = (arm.hanging(), arm.handstand());
        let task = Handstand::new(
            arm.clone(),
            self.handstand.task.clone(),
            self.handstand.qdsega.learning.gamma,
        );
        let mut rng = rng::stream(self.cfg.sample_seed, 1);
        let n = arm.n_links();
        let levels = arm.levels();
        let mut o = OneMove {
            samples: self.cfg.one_move_samples,
            holdable: 0,
            from_hanging: 0,
            to_handstand: 0,
            both: 0,
            goal_uniform: 0,
            goal_around_hanging: 0,
        };
        let ok = |a: &[u8], b: &[u8]| arm.check_move(a, b, limit, h) == MoveCheck::Realised;
        for _ in 0..self.cfg.one_move_samples {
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
        let around = crate::engine::GaParams {
            population: self.cfg.one_move_samples,
            initial: crate::engine::InitialPopulation::AroundInitial { gene_rate: 0.1 },
            ..Default::default()
        };
        o.goal_around_hanging = crate::engine::ga::initial_population(&around, &hang, levels, &mut rng)
            .iter()
            .filter(|c| task.reached(c))
            .count();
        o
    }

    fn bisect(&self) -> BisectRecord {
        let (arm, limit) = self.handstand_arm();
        let lower = lower_bound(&arm, limit, self.cfg.lower_bound_tolerance);
        critical_upper_bound(&arm, limit, lower, self.cfg.max_step_deg, &self.cfg.bisect)
    }

    /// The summary of all records, in run-set order.
    fn summary(&self, specs: &[ReachableSpec], records: &[ReachableRecord]) -> Result<Summary, ReproError> {
        let missing = |what: &str| ReproError::Other(format!("the run set has no {what} run"));
        let mut reduced_arms = Vec::new();
        let mut seeds = Vec::new();
        let (mut check, mut wit, mut bis, mut lb, mut one) = (None, None, None, None, None);
        for (_, r) in specs.iter().zip(records) {
            match r {
                ReachableRecord::Reduced(a) => reduced_arms.push(a.clone()),
                ReachableRecord::ReducedSeed(s) => seeds.push(s.clone()),
                ReachableRecord::Handstand(h) => check = Some(h.as_ref().clone()),
                ReachableRecord::Witness(w) => wit = Some(w.as_ref().clone()),
                ReachableRecord::Bisect(b) => bis = Some(b.clone()),
                ReachableRecord::LowerBound(l) => lb = Some(*l),
                ReachableRecord::OneMove(o) => one = Some(o.clone()),
            }
        }
        let check = check.ok_or_else(|| missing("handstand cross-check"))?;
        let wit = wit.ok_or_else(|| missing("witness"))?;
        let bis = bis.ok_or_else(|| missing("bisection"))?;
        let lb = lb.ok_or_else(|| missing("lower-bound"))?;
        let one = one.ok_or_else(|| missing("one-move"))?;
        let rows = reduced_arms
            .iter()
            .map(|a| {
                let t = SeedTally::of(seeds.iter().filter(|s| s.n_links == a.n_links), a.optimum);
                ReducedRow {
                    n_links: a.n_links,
                    limit: a.limit,
                    configs: a.configs,
                    holdable: a.holdable,
                    reachable: a.reachable,
                    optimum: a.optimum,
                    qdsega_successes: t.successes,
                    qdsega_runs: t.runs,
                    median_ratio: t.median_ratio,
                    never_in_subset: t.never_in_subset,
                    in_subset_not_learned: t.in_subset_not_learned,
                    learned_then_lost: t.learned_then_lost,
                    kept: t.kept,
                    lp_poses: a.lp.poses,
                    lp_disagreements: a.lp.disagreements.len(),
                    lp_unresolved: a.lp.unresolved,
                }
            })
            .collect();
        let w = wit.witness.as_ref();
        Ok(Summary {
            reduced: rows,
            reduced_seeds: seeds,
            handstand_cross_check: check.tally,
            handstand_visited: check.visited,
            bound: check.bound,
            bound_tested: check.bound_tested,
            witness: WitnessSummary {
                limit: wit.limit,
                found: w.is_some(),
                moves: w.map(|w| w.moves.len() - 1),
                path_steps: w.map(|w| w.path.len() - 1),
                peak_torque: w.map(|w| w.peak_torque),
                planned_at: w.map(|w| (w.planned_at, w.joints)),
                realised: wit.realised,
                lp_poses: wit.lp.poses,
                lp_disagreements: wit.lp.disagreements.len(),
                lp_unresolved: wit.lp.unresolved,
                expansions: w.map_or(0, |w| w.expansions),
            },
            critical_limit: CriticalLimit {
                lower_bound: lb,
                upper_bound: bis.upper_bound,
                upper_bound_moves: bis.upper_bound_moves,
                bisection: bis.calls,
            },
            one_move: one,
        })
    }

    /// Claims from the summary alone.
    pub fn judge(&self, s: &Summary) -> Vec<Claim> {
        let cfg = &self.cfg;
        let reduced_lp_bad: usize = s
            .reduced
            .iter()
            .map(|r| r.lp_disagreements + r.lp_unresolved as usize)
            .sum();
        let reduced_poses: u64 = s.reduced.iter().map(|r| r.lp_poses).sum();
        let t = &s.handstand_cross_check;
        let (configs, _, moves) = s.handstand_visited;
        let (tested, outside) = s.bound_tested;
        let mut claims = vec![
            Claim::new(
                "R1",
                "§4.3, §6.1",
                "lower agents reject exactly the desired states the actuators cannot hold",
                format!(
                    "{} poses checked by LP ({} reduced-arm configurations, {} 10-link poses of {} configurations and {} moves): {} disagreements, {} unresolved",
                    reduced_poses + t.poses,
                    reduced_poses,
                    t.poses,
                    configs,
                    moves,
                    reduced_lp_bad + t.disagreements.len(),
                    t.unresolved
                ),
                "0 disagreements, 0 unresolved".into(),
                reduced_lp_bad == 0 && t.is_clean(),
            ),
            Claim::new(
                "R2",
                "§6.1",
                "the torque limit bounds where the arm can hold its tip",
                format!(
                    "{outside} of {tested} accepted poses outside the SOCP bound ({} directions)",
                    s.bound.len()
                ),
                "0 outside (tolerance 1e-6)".into(),
                outside == 0 && tested > 0,
            ),
        ];
        for r in &s.reduced {
            claims.push(Claim::new(
                &format!("R3-{}", r.n_links),
                "§6.1",
                "actuators too weak to swing the straight arm up, yet the handstand is possible",
                format!(
                    "{}-link arm, limit {:.4}: fewest moves {}",
                    r.n_links,
                    r.limit,
                    r.optimum.map_or("none (unreachable)".into(), |o| o.to_string())
                ),
                "fewest moves exists and is ≥ 2".into(),
                r.optimum.is_some_and(|o| o >= 2),
            ));
            // Judged from the per-seed records, not from the row's aggregates.
            let t = SeedTally::of(s.reduced_seeds.iter().filter(|x| x.n_links == r.n_links), r.optimum);
            let (successes, median_ratio) = (t.successes, t.median_ratio);
            let rate = successes as f64 / t.runs.max(1) as f64;
            claims.push(Claim::new(
                &format!("R4-{}", r.n_links),
                "Fig. 6 (ours: quality)",
                "QDSEGA acquires a handstand behaviour of realisable moves",
                format!(
                    "{successes}/{} seeds reach the handstand; median moves/optimum {}",
                    t.runs,
                    median_ratio.map_or("-".into(), |m| format!("{m:.2}"))
                ),
                format!(
                    "success rate ≥ {}, median ratio ≤ {}",
                    cfg.min_success_rate, cfg.max_median_ratio
                ),
                rate >= cfg.min_success_rate && median_ratio.is_some_and(|m| m <= cfg.max_median_ratio),
            ));
        }
        let w = &s.witness;
        claims.push(Claim::new(
            "R5",
            "§6.1",
            "a realisable handstand exists at the paper's limit",
            match (w.moves, w.peak_torque) {
                (Some(m), Some(p)) => format!(
                    "witness of {m} moves at {:.4} m g l: peak torque {p:.4}, every move realised: {}; LP on {} samples: {} disagreements, {} unresolved",
                    w.limit, w.realised, w.lp_poses, w.lp_disagreements, w.lp_unresolved
                ),
                _ => format!("no witness found at {:.4} m g l", w.limit),
            },
            "a witness, every sample within the limit, 0 LP disagreements".into(),
            w.found
                && w.realised
                && w.peak_torque.is_some_and(|p| p <= w.limit * (1.0 + crate::handstand::arm::LIMIT_REL_TOL))
                && w.lp_disagreements == 0
                && w.lp_unresolved == 0
                && w.lp_poses > 0,
        ));
        claims
    }
}

impl Plan for ReachablePlan {
    type Spec = ReachableSpec;
    type Record = ReachableRecord;

    fn name(&self) -> &'static str {
        NAME
    }

    fn config_ron(&self) -> String {
        // The checked handstand config is part of what the results depend on.
        format!(
            "{}\n// handstand\n{}",
            crate::repro::config_text(&self.cfg),
            crate::repro::config_text(&self.handstand)
        )
    }

    fn specs(&self) -> Vec<ReachableSpec> {
        let mut v = Vec::new();
        for arm in 0..self.cfg.reduced.len() {
            v.push(ReachableSpec::Reduced { arm });
            v.extend(
                self.cfg
                    .seeds
                    .seeds()
                    .into_iter()
                    .map(|seed| ReachableSpec::ReducedSeed { arm, seed }),
            );
        }
        v.extend([
            ReachableSpec::Handstand,
            ReachableSpec::Witness,
            ReachableSpec::Bisect,
            ReachableSpec::LowerBound,
            ReachableSpec::OneMove,
        ]);
        v
    }

    fn run(&self, spec: &ReachableSpec, _checkpoint: &Path) -> Result<ReachableRecord, ReproError> {
        let bad = |e: &dyn std::fmt::Display| ReproError::Other(e.to_string());
        Ok(match spec {
            ReachableSpec::Reduced { arm } => {
                let (a, limit) = self.reduced_arm(*arm);
                let set = explore(&a, limit, self.cfg.max_step_deg).map_err(|e| bad(&e))?;
                let lp = cross_check_configs(&a, limit).map_err(|e| bad(&e))?;
                ReachableRecord::Reduced(ReducedArm {
                    n_links: a.n_links(),
                    limit,
                    configs: set.configs,
                    holdable: set.holdable_count,
                    reachable: set.reachable,
                    optimum: set.optimum,
                    optimal_path: set.optimal_path,
                    lp,
                })
            }
            ReachableSpec::ReducedSeed { arm, seed } => ReachableRecord::ReducedSeed(self.reduced_seed(*arm, *seed)),
            ReachableSpec::Handstand => ReachableRecord::Handstand(Box::new(self.handstand_check()?)),
            ReachableSpec::Witness => ReachableRecord::Witness(Box::new(self.witness_check())),
            ReachableSpec::Bisect => ReachableRecord::Bisect(self.bisect()),
            ReachableSpec::LowerBound => {
                let (arm, limit) = self.handstand_arm();
                ReachableRecord::LowerBound(lower_bound(&arm, limit, self.cfg.lower_bound_tolerance))
            }
            ReachableSpec::OneMove => ReachableRecord::OneMove(self.one_move()),
        })
    }

    fn outputs(&self) -> Vec<String> {
        [
            "summary.ron",
            "reduced.csv",
            "witness.csv",
            "reachable.svg",
            "claims.csv",
        ]
        .map(String::from)
        .to_vec()
    }

    fn write(
        &self,
        specs: &[ReachableSpec],
        records: &[ReachableRecord],
        dir: &Path,
    ) -> Result<Vec<Claim>, ReproError> {
        let s = self.summary(specs, records)?;
        write_csv(&dir.join("reduced.csv"), &s.reduced)?;
        let (arm, limit) = self.handstand_arm();
        let witness = records.iter().find_map(|r| match r {
            ReachableRecord::Witness(w) => w.witness.clone(),
            _ => None,
        });
        write_text(&dir.join("witness.csv"), &witness_csv(arm.n_links(), witness.as_ref()))?;
        let check = records.iter().find_map(|r| match r {
            ReachableRecord::Handstand(h) => Some(h.as_ref()),
            _ => None,
        });
        if let Some(h) = check {
            write_text(
                &dir.join("reachable.svg"),
                &figure(&h.bound, &h.samples, &h.path, limit)?,
            )?;
        }
        write_ron(&dir.join("summary.ron"), &s)?;
        let claims = write_claims(dir, self.judge(&s))?;
        let bad = s.reduced.iter().map(|r| r.lp_disagreements).sum::<usize>()
            + s.handstand_cross_check.disagreements.len()
            + s.witness.lp_disagreements;
        if bad > 0 {
            return Err(ReproError::CrossCheck(format!(
                "the LP and the lower agents disagree on {bad} poses (see {})",
                dir.join("summary.ron").display()
            )));
        }
        Ok(claims)
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        let text = crate::io::read_text(&dir.join("summary.ron"))?;
        let s: Summary = ron::from_str(&text)
            .map_err(|e| ReproError::Other(format!("{}: unreadable: {e}", dir.join("summary.ron").display())))?;
        Ok(self.judge(&s))
    }
}

/// Bisects from `limit` down to `lower` (a proven lower bound) for the smallest limit at
/// which the planner finds a handstand: an upper bound on the critical limit. The planner
/// is a heuristic (not monotone in the limit), so every call is recorded and the bound is
/// the smallest limit found.
pub fn critical_upper_bound(arm: &Arm, limit: f64, lower: f64, max_step_deg: f64, b: &Bisect) -> BisectRecord {
    let found = |at: f64| {
        b.joints.iter().find_map(|&joints| {
            let p = witness::plan(
                arm,
                at,
                max_step_deg,
                &PlannerParams {
                    max_joints: joints,
                    ..b.planner
                },
            );
            p.path
                .map(|path| witness::merge(arm, &path, at, max_step_deg).len() - 1)
        })
    };
    let mut calls = Vec::new();
    let (mut lo, mut hi) = (lower, limit);
    let mut best = found(hi).map(|m| (hi, m));
    calls.push((hi, best.is_some()));
    if best.is_some() {
        while hi - lo > b.tolerance {
            let mid = 0.5 * (lo + hi);
            // A tolerance below the float spacing would never close the bracket.
            if mid <= lo || mid >= hi {
                break;
            }
            let f = found(mid);
            calls.push((mid, f.is_some()));
            match f {
                Some(m) => {
                    hi = mid;
                    best = Some((mid, m));
                }
                None => lo = mid,
            }
        }
    }
    BisectRecord {
        calls,
        upper_bound: best.map(|b| b.0),
        upper_bound_moves: best.map(|b| b.1),
    }
}

/// `witness.csv`: `move,q1,…,qn`, one row per configuration from the start (move 0) to the
/// goal, level indices (0 = −90°); only the header when no witness was found.
pub fn witness_csv(n: usize, w: Option<&Witness>) -> String {
    let mut out = String::from("move");
    for i in 1..=n {
        out.push_str(&format!(",q{i}"));
    }
    out.push('\n');
    for (k, c) in w.map_or(&[][..], |w| &w.moves[..]).iter().enumerate() {
        out.push_str(&k.to_string());
        for l in c {
            out.push_str(&format!(",{l}"));
        }
        out.push('\n');
    }
    out
}

/// The effective configs `opts` asks for.
pub fn config(opts: &RunOptions) -> Result<ReachableConfig, ReproError> {
    if opts.seed.is_some() {
        return Err(ReproError::Other(
            "reachable has no figure seed of its own (it checks the handstand config's figure run); --seed does not apply".into(),
        ));
    }
    let mut cfg: ReachableConfig = load_config(opts, "reproductions/reachable/config.ron (built in)", DEFAULT_CONFIG)?;
    if let Some(r) = &opts.seeds {
        cfg.seeds = SeedRange::from_range(r);
    }
    Ok(cfg)
}

/// The plan of a recorded config text (a manifest's or a shard's).
pub fn plan_of(config: &str) -> Result<ReachablePlan, ReproError> {
    let (mine, theirs) = config
        .split_once("\n// handstand\n")
        .ok_or_else(|| ReproError::Other("the recorded reachable config lacks its handstand part".into()))?;
    Ok(ReachablePlan {
        cfg: crate::config::parse("the recorded reachable config", mine)?,
        handstand: crate::config::parse("the recorded handstand config", theirs)?,
    })
}

/// Runs the reproduction as `opts` says.
pub fn reproduce(opts: &RunOptions) -> Result<runset::Outcome, ReproError> {
    let plan = ReachablePlan {
        cfg: config(opts)?,
        handstand: hs::config(&RunOptions {
            config: None,
            seed: None,
            seeds: None,
            ..opts.clone()
        })?,
    };
    runset::execute(&plan, &opts.out, &opts.execution())
}

/// The bound polygon (intersections of consecutive support lines), holdable tips and the
/// acquired behaviour's tip path.
fn figure(bound: &[BoundPoint], samples: &[[f64; 2]], path: &[[f64; 2]], limit: f64) -> Result<String, ReproError> {
    let n = bound.len();
    let polygon: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let (a, b) = (&bound[i], &bound[(i + 1) % n]);
            let det = a.d[0] * b.d[1] - a.d[1] * b.d[0];
            if det.abs() < 1e-12 {
                a.tip
            } else {
                [(a.h * b.d[1] - b.h * a.d[1]) / det, (a.d[0] * b.h - b.d[0] * a.h) / det]
            }
        })
        .collect();
    Ok(plot::plane(
        &format!("10-link tips, |τ| ≤ {limit} m g l: SOCP bound, holdable samples, acquired path"),
        &[],
        path,
        &[("base".into(), [0.0, 0.0])],
        Some(&polygon),
        samples,
    )?)
}
