//! Reduced arms of 2–4 links, where everything can be counted: [`BfsRun`] (breadth-first
//! search over every configuration: the exact fewest moves to the handstand) and
//! [`ReducedArmRun`] (QDSEGA on the same arm, scored against that optimum), with the
//! [`SeedTally`] of a set of such runs.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::arm::first_success;
use qdsega::engine::{Qdsega, QdsegaParams, RunDiagnosis};
use qdsega_robots::crosscheck::lp::{cross_check_configs, CrossCheck};
use qdsega_robots::handstand::arm::{Arm, ArmParams};
use qdsega_robots::handstand::body::{ArmBody, Handstand, TaskParams};
use qdsega_robots::handstand::graph::{explore_with, ExploreOptions};
use qdsega_robots::handstand::lens::ArmLens;
use qdsega_runset::{ReproError, Run, RunCost};

/// The reduced arm of `n_links` links under `limit`: BFS from hanging, every move tested;
/// with `full`, over the whole graph (every realisable move counted) and every
/// configuration cross-checked by the LP; otherwise only until the handstand is reached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BfsRun {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l.
    pub limit: f64,
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// The whole graph and the LP, or only the fewest moves.
    pub full: bool,
}

/// What the BFS found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BfsRecord {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l.
    pub limit: f64,
    /// Configurations.
    pub configs: usize,
    /// Holdable configurations.
    pub holdable: usize,
    /// Reachable from hanging (in the layers searched).
    pub reachable: usize,
    /// Fewest moves from hanging to the handstand, if reachable.
    pub optimum: Option<usize>,
    /// One optimal behaviour.
    pub optimal_path: Vec<Vec<u8>>,
    /// The LP cross-check of every configuration (`full` only).
    pub lp: Option<CrossCheck>,
}

impl Run for BfsRun {
    type Record = BfsRecord;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<BfsRecord, ReproError> {
        let arm = Arm::new(&ArmParams::with_links(self.n_links));
        let options = ExploreOptions {
            count_edges: self.full,
            stop_at_goal: !self.full,
        };
        let set = explore_with(&arm, self.limit, self.max_step_deg, options).map_err(ReproError::domain)?;
        let lp = match self.full {
            true => Some(cross_check_configs(&arm, self.limit).map_err(ReproError::domain)?),
            false => None,
        };
        Ok(BfsRecord {
            n_links: self.n_links,
            limit: self.limit,
            configs: set.configs,
            holdable: set.holdable_count,
            reachable: set.reachable,
            optimum: set.optimum,
            optimal_path: set.optimal_path,
            lp,
        })
    }

    fn cost(&self) -> RunCost {
        RunCost {
            seconds: 2.0,
            bytes: 1e8,
        }
    }

    fn label(&self) -> String {
        format!("BFS of the {}-link arm at {} m g l", self.n_links, self.limit)
    }
}

/// QDSEGA on the reduced arm of `n_links` links under `limit`, its goal the exact handstand
/// (the BFS's), every generation diagnosed by the lens.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReducedArmRun {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l.
    pub limit: f64,
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// Reward and shaping (the goal height is replaced by 1: the exact handstand).
    pub task: TaskParams,
    /// The upper agent.
    pub qdsega: QdsegaParams,
    /// The seed.
    pub seed: u64,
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

impl Run for ReducedArmRun {
    type Record = ReducedSeed;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<ReducedSeed, ReproError> {
        let arm = Arm::new(&ArmParams::with_links(self.n_links));
        let body = ArmBody::new(arm.clone(), self.limit, self.max_step_deg);
        // The BFS goal is the handstand configuration itself: tip at full height.
        let task = Handstand::new(
            arm.clone(),
            TaskParams {
                goal_height: 1.0,
                ..self.task.clone()
            },
            self.qdsega.learning.gamma,
        );
        let lens = ArmLens::new(arm, self.limit, self.max_step_deg, task.clone());
        let mut q = Qdsega::new(body, task, self.qdsega.clone(), self.seed)
            .map_err(ReproError::domain)?
            .with_lens(Box::new(lens));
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
        Ok(ReducedSeed {
            n_links: self.n_links,
            seed: self.seed,
            moves,
            diagnosis: RunDiagnosis::of(&per_gen),
            first_solvable: records
                .iter()
                .find(|r| r.subset.is_some_and(|d| d.subset_solvable))
                .map(|r| r.generation),
            first_success: first_success(records),
        })
    }

    fn cost(&self) -> RunCost {
        super::arm::ArmSetup {
            arm: ArmParams::with_links(self.n_links),
            max_step_deg: self.max_step_deg,
            task: self.task.clone(),
            qdsega: self.qdsega.clone(),
        }
        .cost()
    }

    fn label(&self) -> String {
        format!("{}-link arm, seed {}", self.n_links, self.seed)
    }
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
            median_ratio: qdsega_runset::stats::quantile(&ratios, 0.5),
            never_in_subset: count(RunDiagnosis::NeverInSubset),
            in_subset_not_learned: count(RunDiagnosis::InSubsetNotLearned),
            learned_then_lost: count(RunDiagnosis::LearnedThenLost),
            kept: count(RunDiagnosis::Kept),
        }
    }
}
