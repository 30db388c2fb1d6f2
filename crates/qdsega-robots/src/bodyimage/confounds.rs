//! The confounds of the arm learners' comparison, as opt-in variants of the learners; the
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

use super::learner::LearnerKind;
use super::tabular::code;
use crate::handstand::body::{ArmBody, Handstand, Pose};
use qdsega::engine::{ga, GaParams, InitialPopulation, Levels, QdsegaParams, Reward, Task};
use qdsega::rng::Rng;

/// A variant of an arm learner (a learning run carries one: `runs::learner::LearnerRun`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum ArmVariant {
    /// As shipped.
    #[default]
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

    /// Whether this is the shipped learner (no variant).
    pub fn is_shipped(&self) -> bool {
        *self == Self::Shipped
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
/// (the population's exact split, as a probability per draw); `Repeated` uniform (each of
/// its few individuals is a uniform draw).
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
        InitialPopulation::Uniform | InitialPopulation::Repeated { .. } => uniform(rng),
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
