//! The body-image reproduction as a run set ([`crate::runset`]).
//!
//! Runs, in order: per arm, its witness (limit, straight swing-up blocked, BFS fewest moves
//! on small arms, the planner's witness); then per task, per arm, per learner, per seed, one
//! learning run. Every run is seeded from its own spec. Outputs under `<out>/bodyimage/`:
//! see [`super::writers`], plus `claims.csv` and the manifest `run.ron` (the wall time is
//! there and on stderr only: the other files are byte-identical for the same config).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::config::BodyImageConfig;
use super::diagnosis;
use super::env::{Env, Progress};
use super::learner::{Learner, LearnerKind, Outcome, QParams};
use super::limit;
use super::qdsega::QdsegaLearner;
use super::random::RandomSearch;
use super::tabular::{DesiredStates, Tabular, UnitSteps};
use super::writers::{self, round9, RunRow, WitnessRow};
use crate::claims::Claim;
use crate::engine::Exploration;
use crate::handstand::body::{Handstand, TaskParams};
use crate::handstand::repro::HandstandConfig;
use crate::reachable::graph::{explore_with, ExploreOptions};
use crate::reachable::witness::{find_witness, lower_bound};
use crate::repro::{load_config, read_csv, write_claims, write_csv, write_text, ReproError, RunOptions};
use crate::runset::{self, Plan};

/// The embedded configuration.
pub const DEFAULT_CONFIG: &str = include_str!("../../reproductions/bodyimage/config.ron");
const NAME: &str = "bodyimage";
const BASE_MARK: &str = "\n// handstand base\n";

/// One run of the set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum BodyImageSpec {
    /// The arm's limit and fewest moves.
    Witness {
        /// Links.
        n_links: usize,
    },
    /// One learning run.
    Run {
        /// Index into `tasks`.
        task: usize,
        /// Links.
        n_links: usize,
        /// The learner.
        learner: LearnerKind,
        /// The seed.
        seed: u64,
    },
}

/// What one run returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum BodyImageRecord {
    /// A witness.
    Witness(WitnessRow),
    /// A learning run's row.
    Run(Box<RunRow>),
}

/// The run set of a config, with the shipped handstand config it borrows from.
pub struct BodyImagePlan {
    /// The effective config.
    pub cfg: BodyImageConfig,
    /// The shipped handstand config (QDSEGA's parameters, the reward, the path resolution).
    pub hs: HandstandConfig,
}

impl BodyImagePlan {
    /// The plan of `cfg` on this build's shipped handstand config.
    pub fn new(cfg: BodyImageConfig) -> Result<Self, ReproError> {
        let hs: HandstandConfig = crate::config::parse(
            "reproductions/handstand/config.ron (built in)",
            crate::handstand::repro::DEFAULT_CONFIG,
        )?;
        if !matches!(hs.qdsega.learning.exploration, Exploration::EpsilonGreedy { .. }) {
            return Err(ReproError::Other(
                "the handstand config's exploration must be EpsilonGreedy: learners (b) and (c) share its ε".into(),
            ));
        }
        Ok(Self { cfg, hs })
    }

    /// The Q-learning parameters (b) and (c) share with QDSEGA.
    pub fn qparams(&self) -> QParams {
        let lp = &self.hs.qdsega.learning;
        let epsilon = match lp.exploration {
            Exploration::EpsilonGreedy { epsilon } => epsilon,
            Exploration::Boltzmann { .. } => 0.0,
        };
        QParams {
            alpha: lp.alpha,
            gamma: lp.gamma,
            epsilon,
            penalty: lp.penalty,
        }
    }

    /// The task `task` of the config on `arm`.
    pub fn task(&self, task: usize, arm: &crate::handstand::arm::Arm) -> Handstand {
        let params = TaskParams {
            goal_height: self.cfg.tasks[task].goal_height,
            goal_reward: self.hs.task.goal_reward,
            shaping: self.hs.task.shaping,
        };
        Handstand::new(arm.clone(), params, self.hs.qdsega.learning.gamma)
    }

    /// One learning run: its row of `bodyimage.csv`.
    pub fn run_one(&self, task: usize, n: usize, learner: LearnerKind, seed: u64) -> RunRow {
        let body = limit::body(n, self.cfg.limit_share, self.hs.max_step_deg);
        let arm = body.arm.clone();
        let lim = body.limit;
        let handstand = self.task(task, &arm);
        let length = n as f64 * arm.params().link_length;
        let watch = handstand.clone();
        let progress: Progress = Box::new(move |l: &[u8]| watch.tip_height(l) / length);
        let mut env = Env::new(body, handstand, progress, self.cfg.budget);
        let out = self.learn(learner, n, arm.levels(), &mut env, seed);
        let inner = env.body.inner();
        RunRow {
            task: self.cfg.tasks[task].name.clone(),
            goal_height: self.cfg.tasks[task].goal_height,
            n_links: n,
            limit: round9(lim),
            learner: learner.label().into(),
            seed,
            success: env.first_goal().is_some(),
            steps_to_success: env.first_goal(),
            greedy_success: out.greedy_success_at.is_some(),
            steps_to_greedy: out.greedy_success_at,
            greedy_moves: out.greedy_moves,
            steps: env.steps(),
            eval_moves: env.eval_moves(),
            episodes: out.episodes,
            penalties: out.penalties,
            entries: out.entries,
            move_checks: inner.visited().len() as u64,
            moves_asked: inner.asked,
            generations: out.generations,
            eval_end: out.last_eval.map(|e| e.end.label().to_owned()),
            eval_untried: out.last_eval.map(|e| e.untried),
            best_tip: round9(env.best_progress()),
        }
    }

    /// Runs `learner` on `env`.
    pub fn learn<B: crate::engine::Body, T: crate::engine::Task<B>>(
        &self,
        learner: LearnerKind,
        n: usize,
        levels: usize,
        env: &mut Env<B, T>,
        seed: u64,
    ) -> Outcome {
        let q = self.qparams();
        let c = &self.cfg;
        match learner {
            LearnerKind::Qdsega => QdsegaLearner {
                params: self.hs.qdsega.clone(),
            }
            .learn(env, seed),
            LearnerKind::BodyImage => Tabular {
                space: DesiredStates { n, levels },
                q,
                episode_steps: c.body_image.episode_steps,
                eval_every: c.eval_every,
                stream: learner.stream(),
            }
            .learn(env, seed),
            LearnerKind::RawJoints => Tabular {
                space: UnitSteps { n, levels },
                q,
                episode_steps: c.raw_joints.episode_steps,
                eval_every: c.eval_every,
                stream: learner.stream(),
            }
            .learn(env, seed),
            LearnerKind::Random => RandomSearch {
                episode_steps: c.random.episode_steps,
                stream: learner.stream(),
            }
            .learn(env, seed),
        }
    }

    /// The witness row of the `n`-link arm.
    pub fn witness(&self, n: usize) -> Result<WitnessRow, ReproError> {
        let arm = limit::arm(n);
        let lim = limit::limit(&arm, self.cfg.limit_share);
        let h = self.hs.max_step_deg;
        let bfs = if n <= self.cfg.bfs_max_links {
            explore_with(
                &arm,
                lim,
                h,
                ExploreOptions {
                    count_edges: false,
                    stop_at_goal: true,
                },
            )
            .map_err(|e| ReproError::Other(e.to_string()))?
            .optimum
        } else {
            None
        };
        let floor = lower_bound(&arm, lim, 1e-3);
        let (w, _) = find_witness(&arm, lim, h, &self.cfg.witness, floor);
        let task = self.task(self.cfg.task_index(&self.cfg.claims.handstand_task).unwrap_or(0), &arm);
        let lp = &self.hs.qdsega.learning;
        let along = |path: &[Vec<u8>]| diagnosis::returns(&task, path, lp.gamma, lp.penalty);
        let unit = w.as_ref().map(|w| along(&w.path));
        let moves = w.as_ref().map(|w| along(&w.moves));
        Ok(WitnessRow {
            n_links: n,
            limit: round9(lim),
            share: self.cfg.limit_share,
            straight_swing_up_blocked: limit::straight_swing_up_blocked(&arm, lim, h),
            bfs_fewest_moves: bfs,
            witness_moves: w.as_ref().map(|w| w.moves.len() - 1),
            witness_unit_steps: w.as_ref().map(|w| w.path.len() - 1),
            witness_peak_torque: w.as_ref().map(|w| round9(w.peak_torque)),
            unit_steps_to_goal: unit.map(|r| r.moves),
            unit_return_to_goal: unit.map(|r| round9(r.to_goal)),
            unit_best_penalty_return: unit.map(|r| round9(r.best_penalty)),
            unit_penalty_after: unit.map(|r| r.penalty_after),
            moves_return_to_goal: moves.map(|r| round9(r.to_goal)),
            moves_best_penalty_return: moves.map(|r| round9(r.best_penalty)),
        })
    }

    fn task_outputs(&self) -> Vec<String> {
        self.cfg
            .tasks
            .iter()
            .flat_map(|t| ["success", "steps", "entries"].map(|k| format!("{k}_{}.svg", t.name)))
            .collect()
    }
}

impl Plan for BodyImagePlan {
    type Spec = BodyImageSpec;
    type Record = BodyImageRecord;

    fn name(&self) -> &'static str {
        NAME
    }

    fn config_ron(&self) -> String {
        // The handstand config is part of what the learners mean.
        format!(
            "{}{BASE_MARK}{}",
            crate::repro::config_text(&self.cfg),
            crate::handstand::repro::DEFAULT_CONFIG
        )
    }

    fn specs(&self) -> Vec<BodyImageSpec> {
        let mut v: Vec<BodyImageSpec> = self
            .cfg
            .links
            .iter()
            .map(|&n_links| BodyImageSpec::Witness { n_links })
            .collect();
        let seeds = self.cfg.seeds();
        for task in 0..self.cfg.tasks.len() {
            for &n_links in &self.cfg.links {
                for &learner in &self.cfg.learners {
                    v.extend(seeds.iter().map(|&seed| BodyImageSpec::Run {
                        task,
                        n_links,
                        learner,
                        seed,
                    }));
                }
            }
        }
        v
    }

    fn cost(&self, spec: &BodyImageSpec) -> runset::RunCost {
        match spec {
            BodyImageSpec::Witness { n_links } => runset::RunCost {
                seconds: 0.2 * *n_links as f64,
                bytes: 1e8,
            },
            BodyImageSpec::Run { n_links, learner, .. } => {
                let steps = match learner {
                    LearnerKind::Qdsega => {
                        let lp = &self.hs.qdsega.learning;
                        (self.hs.qdsega.ga.generations * lp.episodes * lp.max_steps) as f64 * 0.1
                    }
                    _ => self.cfg.budget as f64,
                };
                runset::RunCost {
                    seconds: steps * 0.6e-6 * *n_links as f64,
                    bytes: 600.0 * self.cfg.budget as f64,
                }
            }
        }
    }

    fn label(&self, spec: &BodyImageSpec) -> String {
        match spec {
            BodyImageSpec::Witness { n_links } => format!("witness of the {n_links}-link arm"),
            BodyImageSpec::Run {
                task,
                n_links,
                learner,
                seed,
            } => format!(
                "{} on {n_links} links, {}, seed {seed}",
                learner.label(),
                self.cfg.tasks[*task].name
            ),
        }
    }

    fn run(&self, spec: &BodyImageSpec, _checkpoint: &Path) -> Result<BodyImageRecord, ReproError> {
        match spec {
            BodyImageSpec::Witness { n_links } => Ok(BodyImageRecord::Witness(self.witness(*n_links)?)),
            BodyImageSpec::Run {
                task,
                n_links,
                learner,
                seed,
            } => Ok(BodyImageRecord::Run(Box::new(
                self.run_one(*task, *n_links, *learner, *seed),
            ))),
        }
    }

    fn outputs(&self) -> Vec<String> {
        let mut v: Vec<String> = ["bodyimage.csv", "summary.csv", "fits.csv", "witness.csv", "claims.csv"]
            .map(String::from)
            .to_vec();
        v.extend(self.task_outputs());
        v
    }

    fn write(
        &self,
        specs: &[BodyImageSpec],
        records: &[BodyImageRecord],
        dir: &Path,
    ) -> Result<Vec<Claim>, ReproError> {
        let mut rows = Vec::new();
        let mut witness = Vec::new();
        for (i, (spec, rec)) in specs.iter().zip(records).enumerate() {
            match (spec, rec) {
                (BodyImageSpec::Witness { .. }, BodyImageRecord::Witness(w)) => witness.push(w.clone()),
                (BodyImageSpec::Run { .. }, BodyImageRecord::Run(r)) => rows.push(r.as_ref().clone()),
                _ => return Err(ReproError::Other(format!("run {i}: record of the wrong kind"))),
            }
        }
        write_csv(&dir.join("bodyimage.csv"), &rows)?;
        write_csv(&dir.join("witness.csv"), &witness)?;
        let summary = writers::summary(&self.cfg, &rows, &witness);
        write_csv(&dir.join("summary.csv"), &summary)?;
        write_csv(&dir.join("fits.csv"), &writers::fits(&self.cfg, &rows))?;
        for t in &self.cfg.tasks {
            for (name, svg) in writers::figures(&self.cfg, &t.name, &summary)? {
                write_text(&dir.join(name), &svg)?;
            }
        }
        write_claims(dir, super::judge::claims(&self.cfg, &rows))
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        let rows: Vec<RunRow> = read_csv(&dir.join("bodyimage.csv"))?;
        Ok(super::judge::claims(&self.cfg, &rows))
    }
}

/// The configuration `opts` asks for: a file merged onto the built-in one, or the built-in.
pub fn config(opts: &RunOptions) -> Result<BodyImageConfig, ReproError> {
    Ok(load_config(
        opts,
        "reproductions/bodyimage/config.ron (built in)",
        DEFAULT_CONFIG,
    )?)
}

/// The plan of a recorded config text (a manifest's or a shard's).
pub fn plan_of(config: &str) -> Result<BodyImagePlan, ReproError> {
    let (mine, base) = config
        .split_once(BASE_MARK)
        .ok_or_else(|| ReproError::Other("the recorded bodyimage config lacks its handstand base".into()))?;
    let parse = |what: &str, text: &str| -> Result<crate::handstand::repro::HandstandConfig, ReproError> {
        Ok(crate::config::parse(what, text)?)
    };
    if parse("the recorded handstand base", base)? != parse("config.ron", crate::handstand::repro::DEFAULT_CONFIG)? {
        return Err(ReproError::Other(
            "the recorded bodyimage run used another handstand config than this build's".into(),
        ));
    }
    BodyImagePlan::new(crate::config::parse("the recorded bodyimage config", mine)?)
}

/// Runs the reproduction as `opts` says.
pub fn reproduce(opts: &RunOptions) -> Result<runset::Outcome, ReproError> {
    if opts.seed.is_some() || opts.seeds.is_some() {
        return Err(ReproError::Other(
            "the bodyimage seeds are pre-registered in its config (dev_seeds, heldout_seeds, stage); --seed and --seeds do not apply".into(),
        ));
    }
    runset::execute(&BodyImagePlan::new(config(opts)?)?, &opts.out, &opts.execution())
}
