//! The body-image configuration (`reproductions/bodyimage/config.ron`), pre-registered in
//! `spec/bodyimage.md`: arms, tasks, learners, the budget, the seeds and the claims'
//! thresholds. QDSEGA's parameters, the reward's goal reward and shaping weight and the
//! path resolution come from the shipped handstand config
//! ([`crate::runs::arm_config::HANDSTAND_CONFIG`]), so that (a) is QDSEGA as shipped and
//! (b)–(d) share its Q-learning parameters and reward.

use serde::{Deserialize, Serialize};

use super::round2::BodyImageRound2Config;
use super::round3::BodyImageRound3Config;
use qdsega::config::{at_least, in_closed, in_open, require, RangeError, Validate};
use qdsega_robots::bodyimage::learner::LearnerKind;
use qdsega_robots::handstand::planner::WitnessParams;
use qdsega_runset::config::SeedRange;

/// The embedded configuration.
pub const DEFAULT_CONFIG: &str = include_str!("../../../reproductions/bodyimage/config.ron");

/// Most learning runs a run set may hold (a larger one is a typo, not a plan).
pub const MAX_RUNS: usize = 1_000_000;

/// Most links an arm of the run set may have (state and action codes fit in `u64`, the
/// witness planner packs 12 joints).
pub const MAX_LINKS: usize = 12;

/// One task: the handstand's reward with the goal "tip height ≥ `goal_height` × n l".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// A short unique name (file names use it).
    pub name: String,
    /// Goal: tip height at least this fraction of the arm's length, in (0, 1].
    pub goal_height: f64,
}

/// Episode length of a learner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Episodes {
    /// Most steps per episode and per evaluation rollout, ≥ 1.
    pub episode_steps: usize,
}

impl Default for Episodes {
    fn default() -> Self {
        Self { episode_steps: 20 }
    }
}

/// Which seeds the run set uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SeedStage {
    /// The development seeds: for choosing h, budgets and episode lengths; never judged.
    Development,
    /// The held-out seeds: the judged runs.
    Heldout,
}

impl SeedStage {
    /// How the claims name the seeds (a development run says it is not a verdict).
    pub fn seeds_text(self) -> &'static str {
        match self {
            SeedStage::Heldout => "held-out seeds",
            SeedStage::Development => "DEVELOPMENT seeds (not a verdict)",
        }
    }
}

/// The claims' thresholds, fixed before any judged run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Thresholds {
    /// The task BI1 and BI3 are judged on.
    pub handstand_task: String,
    /// The tasks BI2 is judged on, one claim `BI2-<task>` each.
    pub steps_tasks: Vec<String>,
    /// BI1: the success rate (point estimate) that separates holding the task from losing it.
    pub bi1_rate: f64,
    /// BI1: (c) must fall below `bi1_rate` at some n ≤ this.
    pub bi1_raw_by: usize,
    /// BI2: (c)'s slope of ln(steps to success) against n must exceed this multiple of (a)'s.
    pub bi2_k: f64,
    /// BI3: at `bi3_links`, (a)'s success rate must exceed (b)'s by at least this.
    pub bi3_gap: f64,
    /// BI3: the arm it is judged on.
    pub bi3_links: usize,
}

impl Default for Thresholds {
    fn default() -> Self {
        Self {
            handstand_task: "handstand".into(),
            steps_tasks: vec!["lift".into(), "handstand".into()],
            bi1_rate: 0.5,
            bi1_raw_by: 6,
            bi2_k: 2.0,
            bi3_gap: 0.3,
            bi3_links: 10,
        }
    }
}

/// The whole configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BodyImageConfig {
    /// Numbers of links, ascending, each in 1..=12.
    pub links: Vec<usize>,
    /// The torque limit's share of the straight swing-up's peak ½ n² m g l, in (0, 1).
    pub limit_share: f64,
    /// The tasks.
    pub tasks: Vec<TaskSpec>,
    /// The learners, in table order.
    pub learners: Vec<LearnerKind>,
    /// Environment steps per run, ≥ 1.
    pub budget: u64,
    /// (b)'s episode length.
    pub body_image: Episodes,
    /// (c)'s episode length.
    pub raw_joints: Episodes,
    /// (d)'s episode length.
    pub random: Episodes,
    /// (b) and (c) evaluate their greedy policy at least every this many steps, ≥ 1.
    pub eval_every: u64,
    /// BFS fewest moves are computed for arms of at most this many links (0 = none).
    pub bfs_max_links: usize,
    /// The planner that shows each arm's handstand is realisable.
    pub witness: WitnessParams,
    /// Development seeds.
    pub dev_seeds: SeedRange,
    /// Held-out seeds (disjoint from the development seeds).
    pub heldout_seeds: SeedRange,
    /// Which of the two the run set uses.
    pub stage: SeedStage,
    /// The claims' thresholds.
    pub claims: Thresholds,
    /// Round 2 (spec/bodyimage.md, *Round 2*): the snake runs, the arm variants and their
    /// claims. `None` (the shipped config): no such runs, and nothing of it written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub round2: Option<BodyImageRound2Config>,
    /// Round 3 (spec/bodyimage.md, *Round 3*): the policy learners against QDSEGA with a
    /// chance control. A run set with it runs round 3 only, none of the arm runs. `None` (the
    /// shipped config): nothing of it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub round3: Option<BodyImageRound3Config>,
}

impl Default for BodyImageConfig {
    fn default() -> Self {
        Self {
            links: vec![2, 3, 4, 5, 6, 8, 10],
            limit_share: 0.8,
            tasks: vec![
                TaskSpec {
                    name: "handstand".into(),
                    goal_height: 0.95,
                },
                TaskSpec {
                    name: "lift".into(),
                    goal_height: 0.5,
                },
            ],
            learners: LearnerKind::ALL.to_vec(),
            budget: 241_200,
            body_image: Episodes::default(),
            raw_joints: Episodes { episode_steps: 200 },
            random: Episodes::default(),
            eval_every: 1000,
            bfs_max_links: 3,
            witness: WitnessParams::default(),
            dev_seeds: SeedRange { first: 100, count: 100 },
            heldout_seeds: SeedRange { first: 1000, count: 20 },
            stage: SeedStage::Heldout,
            claims: Thresholds::default(),
            round2: None,
            round3: None,
        }
    }
}

impl BodyImageConfig {
    /// The seeds of the run set.
    pub fn seeds(&self) -> Vec<u64> {
        match self.stage {
            SeedStage::Development => self.dev_seeds.seeds(),
            SeedStage::Heldout => self.heldout_seeds.seeds(),
        }
    }

    /// The index of the task called `name`.
    pub fn task_index(&self, name: &str) -> Option<usize> {
        self.tasks.iter().position(|t| t.name == name)
    }
}

impl Validate for BodyImageConfig {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            !self.links.is_empty()
                && self.links.iter().all(|n| (1..=MAX_LINKS).contains(n))
                && self.links.windows(2).all(|w| w[0] < w[1]),
            "links",
            &self.links,
            &format!("a non-empty, strictly ascending list of values in 1..={MAX_LINKS}"),
        )?;
        in_open("limit_share", self.limit_share, 0.0, 1.0)?;
        require(!self.tasks.is_empty(), "tasks", &self.tasks, "at least one task")?;
        for (i, t) in self.tasks.iter().enumerate() {
            require(
                !t.name.is_empty()
                    && t.name
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
                    && self.tasks.iter().filter(|u| u.name == t.name).count() == 1,
                &format!("tasks[{i}].name"),
                &t.name,
                "a unique, non-empty name of letters, digits, '-' and '_'",
            )?;
            require(
                t.goal_height > 0.0 && t.goal_height <= 1.0,
                &format!("tasks[{i}].goal_height"),
                t.goal_height,
                "in (0, 1]",
            )?;
        }
        require(
            !self.learners.is_empty()
                && self
                    .learners
                    .iter()
                    .all(|l| self.learners.iter().filter(|m| *m == l).count() == 1),
            "learners",
            &self.learners,
            "a non-empty list without repeats",
        )?;
        require(self.budget >= 1, "budget", self.budget, ">= 1")?;
        at_least("body_image.episode_steps", self.body_image.episode_steps, 1)?;
        at_least("raw_joints.episode_steps", self.raw_joints.episode_steps, 1)?;
        at_least("random.episode_steps", self.random.episode_steps, 1)?;
        require(self.eval_every >= 1, "eval_every", self.eval_every, ">= 1")?;
        require(
            self.bfs_max_links <= 3,
            "bfs_max_links",
            self.bfs_max_links,
            "<= 3 (the BFS of a 4-link arm takes minutes)",
        )?;
        self.witness.validate().map_err(|e| e.within("witness"))?;
        self.dev_seeds.validate().map_err(|e| e.within("dev_seeds"))?;
        self.heldout_seeds.validate().map_err(|e| e.within("heldout_seeds"))?;
        let (d, h) = (&self.dev_seeds, &self.heldout_seeds);
        let overlap = d.first < h.first + h.count as u64 && h.first < d.first + d.count as u64;
        require(!overlap, "heldout_seeds", h, "disjoint from dev_seeds")?;
        let (field, seeds) = match self.stage {
            SeedStage::Development => ("dev_seeds.count", self.dev_seeds.count),
            SeedStage::Heldout => ("heldout_seeds.count", self.heldout_seeds.count),
        };
        let runs = self
            .tasks
            .len()
            .saturating_mul(self.links.len())
            .saturating_mul(self.learners.len())
            .saturating_mul(seeds);
        require(
            runs <= MAX_RUNS,
            field,
            seeds,
            &format!("small enough that tasks × links × learners × seeds ({runs}) is at most {MAX_RUNS}"),
        )?;
        let c = &self.claims;
        let named = std::iter::once(("claims.handstand_task".to_owned(), &c.handstand_task)).chain(
            c.steps_tasks
                .iter()
                .enumerate()
                .map(|(i, t)| (format!("claims.steps_tasks[{i}]"), t)),
        );
        for (field, name) in named {
            require(
                self.task_index(name).is_some(),
                &field,
                name,
                "the name of one of `tasks`",
            )?;
        }
        in_closed("claims.bi1_rate", c.bi1_rate, 0.0, 1.0)?;
        at_least("claims.bi1_raw_by", c.bi1_raw_by, 1)?;
        require(
            c.bi2_k.is_finite() && c.bi2_k > 0.0,
            "claims.bi2_k",
            c.bi2_k,
            "finite and > 0",
        )?;
        in_closed("claims.bi3_gap", c.bi3_gap, 0.0, 1.0)?;
        require(
            self.links.contains(&c.bi3_links),
            "claims.bi3_links",
            c.bi3_links,
            "one of `links`",
        )?;
        if let Some(r) = &self.round2 {
            r.validate()?;
        }
        if let Some(r) = &self.round3 {
            require(
                self.round2.is_none(),
                "round3",
                "Some(..)",
                "None when `round2` is set: one round per run set",
            )?;
            r.validate()?;
        }
        Ok(())
    }
}
