//! [`LearnerRun`]: one learner of the body-image measurement (spec/bodyimage.md) on an arm
//! of `n` links within a budget of environment steps: QDSEGA, tabular Q-learning over all
//! desired states (body image, no GA), tabular Q-learning over raw joint steps (no body
//! image) or random search ([`qdsega_robots::bodyimage`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use qdsega::engine::{Body, Exploration, QdsegaParams, Task};
use qdsega_robots::bodyimage::confounds::{
    first_population_prior, uniform_first_population, ArmVariant, TerminalShaped,
};
use qdsega_robots::bodyimage::env::{Env, TaskProgress};
use qdsega_robots::bodyimage::learner::{Learner, LearnerKind, LearnerOutcome, QParams};
use qdsega_robots::bodyimage::limit;
use qdsega_robots::bodyimage::qdsega::QdsegaLearner;
use qdsega_robots::bodyimage::random::RandomSearch;
use qdsega_robots::bodyimage::tabular::{DesiredStates, Tabular, UnitSteps};
use qdsega_robots::handstand::body::{ArmBody, Handstand, TaskParams};
use qdsega_runset::stats::round9;
use qdsega_runset::{ReproError, Run, RunCost, Shared};

/// What every learning run of one config shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerSetup {
    /// The limit's share of the straight swing-up's peak torque.
    pub limit_share: f64,
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// Environment steps, at most.
    pub budget: u64,
    /// (b) and (c) evaluate their greedy policy at least every this many steps.
    pub eval_every: u64,
    /// QDSEGA's parameters: (a) runs them, (b) and (c) share their Q-learning's.
    pub qdsega: QdsegaParams,
}

/// Why a [`LearnerRun`] could not run.
#[derive(Debug, thiserror::Error)]
pub enum LearnerRunError {
    /// The run's variant is not one of its learner's.
    #[error("{variant:?} does not apply to {learner:?}")]
    VariantDoesNotApply {
        /// The variant.
        variant: ArmVariant,
        /// The learner.
        learner: LearnerKind,
    },
}

/// One learning run: `learner` with `seed` on the `n_links`-link arm under the share rule's
/// limit, on task `task`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerRun {
    /// The config's shared part.
    pub setup: Shared<LearnerSetup>,
    /// The task's name.
    pub task: String,
    /// The task: its goal height (a fraction of the arm's length), goal reward and shaping.
    pub goal: TaskParams,
    /// Links.
    pub n_links: usize,
    /// The learner.
    pub learner: LearnerKind,
    /// The seed.
    pub seed: u64,
    /// Most steps per episode and evaluation rollout ((b)–(d); 0 for QDSEGA, whose
    /// parameters say).
    pub episode_steps: usize,
    /// The learner's variant ([`qdsega_robots::bodyimage::confounds`]); the shipped learner is not
    /// written, so a shipped run's spec names no variant.
    #[serde(default, skip_serializing_if = "ArmVariant::is_shipped")]
    pub variant: ArmVariant,
}

impl LearnerRun {
    /// The Q-learning parameters (b) and (c) share with QDSEGA.
    pub fn qparams(&self) -> QParams {
        let lp = &self.setup.qdsega.learning;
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

    /// Runs the learner on `env`, an arm of `self.n_links` links with `levels` levels, in
    /// its variant.
    pub fn learn<B: Body, T: Task<B>>(&self, env: &mut Env<B, T>, levels: usize) -> LearnerOutcome {
        let n = self.n_links;
        let (q, seed, stream) = (self.qparams(), self.seed, self.learner.stream());
        let tabular_b = Tabular {
            space: DesiredStates { n, levels },
            q,
            episode_steps: self.episode_steps,
            eval_every: self.setup.eval_every,
            stream,
        };
        match (self.learner, self.variant) {
            (LearnerKind::Qdsega, ArmVariant::QdsegaUniformFirst) => QdsegaLearner {
                params: uniform_first_population(&self.setup.qdsega),
            }
            .learn(env, seed),
            (LearnerKind::BodyImage, ArmVariant::BodyImageQdsegaPrior) => {
                let (initial, _) = env.body.initial();
                let mut prior = first_population_prior(&self.setup.qdsega.ga, &initial, levels);
                tabular_b.learn_exploring(env, seed, Some(&mut prior))
            }
            (LearnerKind::Qdsega, _) => QdsegaLearner {
                params: self.setup.qdsega.clone(),
            }
            .learn(env, seed),
            (LearnerKind::BodyImage, _) => tabular_b.learn(env, seed),
            (LearnerKind::RawJoints, _) => Tabular {
                space: UnitSteps { n, levels },
                q,
                episode_steps: self.episode_steps,
                eval_every: self.setup.eval_every,
                stream,
            }
            .learn(env, seed),
            (LearnerKind::Random, _) => RandomSearch {
                episode_steps: self.episode_steps,
                stream,
            }
            .learn(env, seed),
        }
    }

    /// The row of a finished run on `env` (limit `lim`).
    fn row<T: Task<ArmBody>>(&self, env: &Env<ArmBody, T>, out: &LearnerOutcome, lim: f64) -> LearnerRow {
        let inner = env.body.inner();
        LearnerRow {
            task: self.task.clone(),
            goal_height: self.goal.goal_height,
            n_links: self.n_links,
            limit: round9(lim),
            learner: self.label(),
            seed: self.seed,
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

    /// The learner's label in `bodyimage.csv`: the learner's, with `/variant` for a variant.
    pub fn label(&self) -> String {
        if self.variant.is_shipped() {
            self.learner.label().to_owned()
        } else {
            format!("{}/{}", self.learner.label(), self.variant.label())
        }
    }
}

impl Run for LearnerRun {
    type Record = LearnerRow;

    fn run(&self, _checkpoint: Option<&Path>) -> Result<LearnerRow, ReproError> {
        let n = self.n_links;
        let s = &self.setup;
        let body = limit::body(n, s.limit_share, s.max_step_deg);
        let arm = body.arm.clone();
        let lim = body.limit;
        let handstand = Handstand::new(arm.clone(), self.goal.clone(), s.qdsega.learning.gamma);
        let length = n as f64 * arm.params().link_length;
        let watch = handstand.clone();
        let progress: TaskProgress = Box::new(move |l: &[u8]| watch.tip_height(l) / length);
        if !self.variant.applies_to(self.learner) {
            return Err(ReproError::domain(LearnerRunError::VariantDoesNotApply {
                variant: self.variant,
                learner: self.learner,
            }));
        }
        if self.variant == ArmVariant::TerminalShaping {
            let shaped = TerminalShaped {
                inner: handstand,
                weight: self.goal.shaping,
            };
            let mut env = Env::new(body, shaped, progress, s.budget);
            let out = self.learn(&mut env, arm.levels());
            return Ok(self.row(&env, &out, lim));
        }
        let mut env = Env::new(body, handstand, progress, s.budget);
        let out = self.learn(&mut env, arm.levels());
        Ok(self.row(&env, &out, lim))
    }

    fn cost(&self) -> RunCost {
        let s = &self.setup;
        let steps = match self.learner {
            LearnerKind::Qdsega => {
                let lp = &s.qdsega.learning;
                (s.qdsega.ga.generations * lp.episodes * lp.max_steps) as f64 * 0.1
            }
            _ => s.budget as f64,
        };
        RunCost {
            seconds: steps * 0.6e-6 * self.n_links as f64,
            bytes: 600.0 * s.budget as f64,
        }
    }

    fn label(&self) -> String {
        format!(
            "{} on {} links, {}, seed {}",
            self.learner.label(),
            self.n_links,
            self.task,
            self.seed
        )
    }
}

/// One run: a row of `bodyimage.csv` (what every claim is judged from).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerRow {
    /// The task's name.
    pub task: String,
    /// Its goal: tip height ≥ this × n l.
    pub goal_height: f64,
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l.
    pub limit: f64,
    /// The learner's label.
    pub learner: String,
    /// The seed.
    pub seed: u64,
    /// A rollout (learning episode or evaluation) reached the goal within the budget.
    pub success: bool,
    /// Environment steps taken when the goal was first reached.
    pub steps_to_success: Option<u64>,
    /// An evaluated greedy policy reached the goal.
    pub greedy_success: bool,
    /// Environment steps taken at the first such evaluation.
    pub steps_to_greedy: Option<u64>,
    /// Moves of that greedy policy.
    pub greedy_moves: Option<usize>,
    /// Environment steps taken in all (≤ the budget).
    pub steps: u64,
    /// Moves tried by evaluations (not steps).
    pub eval_moves: u64,
    /// Learning episodes.
    pub episodes: u64,
    /// Episodes ended by a penalty.
    pub penalties: u64,
    /// Q-table entries stored.
    pub entries: u64,
    /// Distinct moves the lower agents checked (`Arm::check_move` calls: the deterministic
    /// cost).
    pub move_checks: u64,
    /// Moves asked of the lower agents in all (steps and evaluation moves).
    pub moves_asked: u64,
    /// Generations run (QDSEGA).
    pub generations: Option<usize>,
    /// How the last greedy evaluation ended (`goal`, `penalty`, `horizon`; (b) and (c)).
    pub eval_end: Option<String>,
    /// Moves of the last greedy evaluation whose action was never tried in its state.
    pub eval_untried: Option<usize>,
    /// Highest tip height of any state reached, over the arm's length.
    pub best_tip: f64,
}
