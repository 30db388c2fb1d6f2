//! The confounds of round 1 (issue 18, item 3), as opt-in variants of the arm learners; the
//! shipped run set uses none of them.
//!
//! * **Exploration prior** ([`ArmVariant::BodyImageQdsegaPrior`]). QDSEGA's first
//!   population and immigrants are drawn around the hanging pose (the handstand's shipped
//!   `Mixed { uniform: 0.3, gene_rate: 0.1 }`), while the body-image learner (b) explores all
//!   $19^n$ desired states uniformly. This variant of (b) draws every exploring action — the
//!   ε-random one and the unvisited action of a greedy tie — from QDSEGA's first-population
//!   distribution ([`first_population_prior`]: per draw, uniform with probability `uniform`,
//!   else the hanging pose with every gene mutated with probability `gene_rate` by the GA's
//!   own [`ga::mutate_gene`]). [`ArmVariant::QdsegaUniformFirst`] is the converse: QDSEGA
//!   with a uniform first population (and so uniform immigrants).
//! * **Shaping of terminal transitions** ([`ArmVariant::TerminalShaping`], audit item 23).
//!   Potential-based shaping leaves the optimal policy unchanged only when every terminal
//!   transition is shaped alike; the shipped reward shapes a goal transition by
//!   $k(\gamma\Phi(s') - \Phi(s))$ but ends a penalised trial with −1 and no shaping term,
//!   so a penalty part way up can pay more than the goal. [`TerminalShaped`] gives every
//!   terminal state the potential 0: the goal transition's shaping is $-k\Phi(s)$ and the
//!   penalty's $-1 - k\Phi(s)$ (through [`Task::penalty_shaping`]). Along any trial the
//!   shaping then telescopes to $-k\Phi(s_0)$ whatever its end, so the shaped and unshaped
//!   tasks rank policies alike.

use rand::Rng as _;

use super::env::{Env, Progress};
use super::learner::{Learner, LearnerKind, Outcome};
use super::limit;
use super::plan::BodyImagePlan;
use super::qdsega::QdsegaLearner;
use super::random::RandomSearch;
use super::tabular::{code, DesiredStates, Tabular, UnitSteps};
use super::writers::{round9, RunRow};
use crate::engine::{ga, Body, GaParams, InitialPopulation, Levels, QdsegaParams, Reward, Task};
use crate::handstand::body::{ArmBody, Handstand, Pose};
use crate::rng::Rng;

/// A variant of an arm learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum ArmVariant {
    /// As shipped.
    Shipped,
    /// (b) exploring with QDSEGA's first-population distribution.
    BodyImageQdsegaPrior,
    /// (a) with a uniform first population.
    QdsegaUniformFirst,
    /// Every terminal transition shaped alike ([`TerminalShaped`]).
    TerminalShaping,
}

impl ArmVariant {
    /// The label of the CSV files.
    pub fn label(self) -> &'static str {
        match self {
            Self::Shipped => "shipped",
            Self::BodyImageQdsegaPrior => "qdsega-prior",
            Self::QdsegaUniformFirst => "uniform-first",
            Self::TerminalShaping => "terminal-shaping",
        }
    }

    /// Whether the variant applies to `learner`.
    pub fn applies_to(self, learner: LearnerKind) -> bool {
        match self {
            Self::Shipped => true,
            Self::BodyImageQdsegaPrior => learner == LearnerKind::BodyImage,
            Self::QdsegaUniformFirst => learner == LearnerKind::Qdsega,
            Self::TerminalShaping => learner != LearnerKind::Random,
        }
    }
}

/// One draw from the first-population distribution of `ga` around `initial` (levels
/// `0..levels`): [`InitialPopulation::Uniform`] uniform; `AroundInitial { gene_rate }`
/// every gene of `initial` mutated with probability `gene_rate` by `ga.mutation`;
/// `Mixed { uniform, gene_rate }` uniform with probability `uniform`, else around `initial`
/// (the population's exact split, as a probability per draw).
pub fn first_population_draw(ga: &GaParams, initial: &[u8], levels: usize, rng: &mut Rng) -> Levels {
    let uniform = |rng: &mut Rng| -> Levels { initial.iter().map(|_| rng.random_range(0..levels) as u8).collect() };
    let around = |gene_rate: f64, rng: &mut Rng| -> Levels {
        initial
            .iter()
            .map(|&g| {
                if rng.random_bool(gene_rate) {
                    ga::mutate_gene(g, levels, ga.mutation, rng)
                } else {
                    g
                }
            })
            .collect()
    };
    match ga.initial {
        InitialPopulation::Uniform => uniform(rng),
        InitialPopulation::AroundInitial { gene_rate } => around(gene_rate, rng),
        InitialPopulation::Mixed {
            uniform: share,
            gene_rate,
        } => {
            if rng.random_bool(share) {
                uniform(rng)
            } else {
                around(gene_rate, rng)
            }
        }
    }
}

/// [`first_population_draw`] as a prior over desired-state codes (base `levels`).
pub fn first_population_prior(ga: &GaParams, initial: &[u8], levels: usize) -> impl FnMut(&mut Rng) -> u64 {
    let (ga, initial) = (ga.clone(), initial.to_vec());
    move |rng: &mut Rng| code(&first_population_draw(&ga, &initial, levels, rng), levels as u64)
}

/// `qdsega` with a uniform first population (and so uniform immigrants).
pub fn uniform_first_population(qdsega: &QdsegaParams) -> QdsegaParams {
    let mut q = qdsega.clone();
    q.ga.initial = InitialPopulation::Uniform;
    q
}

/// The handstand task with every terminal state at potential 0 (module docs).
#[derive(Debug, Clone)]
pub struct TerminalShaped {
    /// The shipped task.
    pub inner: Handstand,
    /// Its shaping weight k.
    pub weight: f64,
}

impl Task<ArmBody> for TerminalShaped {
    fn reward(&self, from: &Pose, to: &Pose, to_levels: &[u8]) -> Reward {
        let r = self.inner.reward(from, to, to_levels);
        if self.inner.reached(to.levels()) {
            Reward {
                task: r.task,
                shaping: -self.weight * self.inner.potential(from.levels()),
            }
        } else {
            r
        }
    }

    fn is_goal(&self, levels: &[u8], physical: &Pose) -> bool {
        self.inner.is_goal(levels, physical)
    }

    fn penalty_shaping(&self, _from: &Pose, from_levels: &[u8]) -> f64 {
        -self.weight * self.inner.potential(from_levels)
    }
}

/// One learning run of `learner` on the `n`-link arm, task `task` of `plan`'s config, as
/// [`BodyImagePlan::run_one`] runs it but in `variant` (which must apply to the learner).
///
/// # Panics
/// If `variant` does not apply to `learner` (a programming error of the caller).
pub fn run_arm(
    plan: &BodyImagePlan,
    task: usize,
    n: usize,
    learner: LearnerKind,
    seed: u64,
    variant: ArmVariant,
) -> RunRow {
    assert!(variant.applies_to(learner), "{variant:?} does not apply to {learner:?}");
    let handstand = plan.task(task, &limit::arm(n));
    if variant == ArmVariant::TerminalShaping {
        let shaped = TerminalShaped {
            inner: handstand.clone(),
            weight: plan.hs.task.shaping,
        };
        run_with(plan, task, n, learner, seed, variant, handstand, shaped)
    } else {
        run_with(plan, task, n, learner, seed, variant, handstand.clone(), handstand)
    }
}

#[allow(clippy::too_many_arguments)]
fn run_with<T: Task<ArmBody>>(
    plan: &BodyImagePlan,
    task: usize,
    n: usize,
    learner: LearnerKind,
    seed: u64,
    variant: ArmVariant,
    handstand: Handstand,
    learned_task: T,
) -> RunRow {
    let body = limit::body(n, plan.cfg.limit_share, plan.hs.max_step_deg);
    let arm = body.arm.clone();
    let lim = body.limit;
    let length = n as f64 * arm.params().link_length;
    let progress: Progress = Box::new(move |l: &[u8]| handstand.tip_height(l) / length);
    let mut env = Env::new(body, learned_task, progress, plan.cfg.budget);
    let out = learn(plan, learner, variant, n, arm.levels(), &mut env, seed);
    let inner = env.body.inner();
    RunRow {
        task: plan.cfg.tasks[task].name.clone(),
        goal_height: plan.cfg.tasks[task].goal_height,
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

fn learn<B: Body, T: Task<B>>(
    plan: &BodyImagePlan,
    learner: LearnerKind,
    variant: ArmVariant,
    n: usize,
    levels: usize,
    env: &mut Env<B, T>,
    seed: u64,
) -> Outcome {
    let q = plan.qparams();
    let c = &plan.cfg;
    match (learner, variant) {
        (LearnerKind::Qdsega, ArmVariant::QdsegaUniformFirst) => QdsegaLearner {
            params: uniform_first_population(&plan.hs.qdsega),
        }
        .learn(env, seed),
        (LearnerKind::BodyImage, ArmVariant::BodyImageQdsegaPrior) => {
            let (initial, _) = env.body.initial();
            let mut prior = first_population_prior(&plan.hs.qdsega.ga, &initial, levels);
            Tabular {
                space: DesiredStates { n, levels },
                q,
                episode_steps: c.body_image.episode_steps,
                eval_every: c.eval_every,
                stream: learner.stream(),
            }
            .learn_exploring(env, seed, Some(&mut prior))
        }
        (LearnerKind::Qdsega, _) => QdsegaLearner {
            params: plan.hs.qdsega.clone(),
        }
        .learn(env, seed),
        (LearnerKind::BodyImage, _) => Tabular {
            space: DesiredStates { n, levels },
            q,
            episode_steps: c.body_image.episode_steps,
            eval_every: c.eval_every,
            stream: learner.stream(),
        }
        .learn(env, seed),
        (LearnerKind::RawJoints, _) => Tabular {
            space: UnitSteps { n, levels },
            q,
            episode_steps: c.raw_joints.episode_steps,
            eval_every: c.eval_every,
            stream: learner.stream(),
        }
        .learn(env, seed),
        (LearnerKind::Random, _) => RandomSearch {
            episode_steps: c.random.episode_steps,
            stream: learner.stream(),
        }
        .learn(env, seed),
    }
}
