//! Parameters of the upper agent: Q-learning (§4.8), fitness (§4.9) and the GA (§4.10),
//! gathered in [`QdsegaParams`].
//!
//! Every field documents its meaning, unit and default; the defaults are our choices where
//! the paper gives none (see `spec/engine.md` and REPORT.md, *Deviations and
//! interpretations*). The defaults of α, γ, p and k_f are the equations' named constants
//! ([`DEFAULT_ALPHA`], [`DEFAULT_GAMMA`], [`DEFAULT_P`], [`DEFAULT_K_F`]).

use serde::{Deserialize, Serialize};

use super::state::QState;
use crate::config::{
    at_least, in_closed, in_closed_open, in_open, in_open_closed, non_negative, require, RangeError, Validate,
};
use crate::equations::eq1_update::{DEFAULT_ALPHA, DEFAULT_GAMMA};
use crate::equations::eq23_normalise::DEFAULT_P;
use crate::equations::eq4_fit_q::WeightScheme;
use crate::equations::eq6_fitness::DEFAULT_K_F;

/// Everything the upper agent is configured by.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct QdsegaParams {
    /// Q-learning and fitness.
    pub learning: LearningParams,
    /// Genetic algorithm.
    pub ga: GaParams,
}

impl Validate for QdsegaParams {
    /// Each part's ranges, then whether a `LastTwo` table fits the population
    /// ([`QState::check`]).
    fn validate(&self) -> Result<(), RangeError> {
        self.learning.validate().map_err(|e| e.within("learning"))?;
        self.ga.validate().map_err(|e| e.within("ga"))?;
        self.learning
            .state
            .check(self.ga.population)
            .map_err(|e| e.within("learning"))
    }
}

/// How the learner explores during the generation's episodes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Exploration {
    /// With probability `epsilon` a uniformly random action, otherwise a greedy one (ties
    /// broken uniformly at random).
    EpsilonGreedy {
        /// Probability of a random action, in [0, 1].
        epsilon: f64,
    },
    /// Boltzmann (softmax) selection with temperature `temperature` (> 0), in units of Q.
    Boltzmann {
        /// Softmax temperature.
        temperature: f64,
    },
}

/// How each generation's Q-table starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum QInit {
    /// All zeros: knowledge passes between generations only through the population (our
    /// reading of Fig. 3). Default.
    #[default]
    Fresh,
    /// Every entry (s, a) whose state and action (as level vectors) were both in the previous
    /// generation's table starts from the value learned there; the others from zero. A
    /// departure from the fresh table, not from eqs. (1)–(6).
    Inherit,
}

/// Q-learning and fitness parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearningParams {
    /// Learning rate α of eq. (1), in (0, 1]. Default 0.5 ([`DEFAULT_ALPHA`]).
    pub alpha: f64,
    /// Discount rate γ of eq. (1), in [0, 1). Default 0.9 ([`DEFAULT_GAMMA`]).
    pub gamma: f64,
    /// Exploration policy. Default ε-greedy with ε = 0.2.
    pub exploration: Exploration,
    /// Learning episodes (trials) per generation, ≥ 1. Default 200.
    pub episodes: usize,
    /// Steps (actions) at most per episode, ≥ 1. Default 20.
    pub max_steps: usize,
    /// Reward of a penalty (a move the lower agents cannot realise); ends the trial. < 0.
    /// Default −1.
    pub penalty: f64,
    /// Ratio p of eqs. (2)–(3): where a zero Q-value lands in [0, 1], in (0, 1). Default 0.5
    /// ([`DEFAULT_P`]).
    pub p: f64,
    /// Weights w_j of eq. (4). Default: see [`WeightScheme::default`].
    pub weights: WeightScheme,
    /// k_f of eq. (6), ≥ 0: weight of the usage fitness. Default 1 ([`DEFAULT_K_F`]).
    pub k_f: f64,
    /// How each generation's Q-table starts. Default [`QInit::Fresh`].
    pub q_init: QInit,
    /// What a state of the Q-table is. Default [`QState::Reached`] (the levels reached;
    /// left out of the serialised config when default).
    #[serde(skip_serializing_if = "QState::is_reached")]
    pub state: QState,
}

impl Default for LearningParams {
    fn default() -> Self {
        Self {
            alpha: DEFAULT_ALPHA,
            gamma: DEFAULT_GAMMA,
            exploration: Exploration::EpsilonGreedy { epsilon: 0.2 },
            episodes: 200,
            max_steps: 20,
            penalty: -1.0,
            p: DEFAULT_P,
            weights: WeightScheme::default(),
            k_f: DEFAULT_K_F,
            q_init: QInit::Fresh,
            state: QState::Reached,
        }
    }
}

impl Validate for LearningParams {
    fn validate(&self) -> Result<(), RangeError> {
        in_open_closed("alpha", self.alpha, 0.0, 1.0)?;
        in_closed_open("gamma", self.gamma, 0.0, 1.0)?;
        match self.exploration {
            Exploration::EpsilonGreedy { epsilon } => in_closed("exploration.epsilon", epsilon, 0.0, 1.0)?,
            Exploration::Boltzmann { temperature } => require(
                temperature.is_finite() && temperature > 0.0,
                "exploration.temperature",
                temperature,
                "finite and > 0",
            )?,
        }
        at_least("episodes", self.episodes, 1)?;
        at_least("max_steps", self.max_steps, 1)?;
        require(
            self.penalty.is_finite() && self.penalty < 0.0,
            "penalty",
            self.penalty,
            "finite and < 0",
        )?;
        in_open("p", self.p, 0.0, 1.0)?;
        if let WeightScheme::Blend { special } = self.weights {
            in_closed("weights.special", special, 0.0, 1.0)?;
        }
        non_negative("k_f", self.k_f)
    }
}

/// How the first generation's population is drawn ("structured randomly", §4.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum InitialPopulation {
    /// Every gene uniformly random over its levels.
    Uniform,
    /// The body's initial state with every gene mutated with probability `gene_rate` (by the
    /// configured mutation): random actions the body can take from where it starts.
    AroundInitial {
        /// Per-gene probability of a mutation, in [0, 1].
        gene_rate: f64,
    },
    /// A share `uniform` of the population (rounded to whole individuals) drawn
    /// [`InitialPopulation::Uniform`], the rest [`InitialPopulation::AroundInitial`] with
    /// `gene_rate`: random actions from where the body starts beside random actions anywhere.
    Mixed {
        /// Share of uniformly drawn individuals, in [0, 1].
        uniform: f64,
        /// Per-gene mutation probability of the others, in [0, 1].
        gene_rate: f64,
    },
    /// `distinct` individuals drawn [`InitialPopulation::Uniform`] (at most the population),
    /// repeated in turn until the population is full: a few random actions, each held by
    /// several individuals (another reading of "structured randomly").
    Repeated {
        /// Distinct individuals drawn, ≥ 1.
        distinct: usize,
    },
}

/// How a gene mutates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Mutation {
    /// Replace the level by a uniformly random *other* level.
    Uniform,
    /// Replace the level by a uniformly random other level at most `max` away (within the
    /// range of levels).
    Step {
        /// Largest step, in levels, ≥ 1.
        max: u8,
    },
}

/// Selection scheme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Selection {
    /// Tournament: the fittest of `size` individuals drawn uniformly with replacement
    /// (ties: the one drawn first).
    Tournament {
        /// Tournament size, ≥ 1.
        size: usize,
    },
    /// Fitness-proportional (roulette wheel); all-zero fitness falls back to uniform.
    Roulette,
}

/// Genetic-algorithm parameters (§4.6, §4.10).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaParams {
    /// Population size (individuals = selectable actions), ≥ 1. Default 100.
    pub population: usize,
    /// Generations to run, ≥ 1. Default 60.
    pub generations: usize,
    /// How the first population is drawn.
    pub initial: InitialPopulation,
    /// Selection scheme. Default tournament of 2.
    pub selection: Selection,
    /// Individuals copied unchanged into the next generation, fittest first (distinct
    /// phenotypes), ≤ population. Default 2.
    pub elite: usize,
    /// Probability that a child is a uniform crossover of two parents, in [0, 1].
    /// Default 0.5.
    pub crossover: f64,
    /// Per-gene mutation probability, in [0, 1]. Default 0.05.
    pub mutation_rate: f64,
    /// Mutation operator. Default uniform (any other level).
    pub mutation: Mutation,
    /// Copy the actions of the generation's greedy behaviour (the desired states it
    /// realised) unchanged into the next population, before the elites. Default false.
    pub keep_greedy: bool,
    /// Share of every next population (rounded to whole individuals, after protected and
    /// elite ones) drawn afresh as the first population is ("random immigrants"), in
    /// [0, 1]. Default 0.
    pub immigrants: f64,
    /// How the immigrants are drawn when not as the first population (`None`, the default,
    /// draws them as `initial` says): e.g. a first population around the initial state with
    /// immigrants drawn uniformly.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub immigrant_initial: Option<InitialPopulation>,
    /// The population's growth while the gain is 0 (`None`, the default: its size is
    /// always `population`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grow: Option<Growth>,
}

/// A population that grows while the gain is 0: one reading of §6.3's "the number of
/// individuals means the size of the subset" and "the size of subset increase
/// automatically". After a generation with gain 0 and no goal episode the next population
/// has ⌈`factor` × the current size⌉ individuals, at most `max`; after any other generation
/// it has the current size (`keep`) or `population`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Growth {
    /// The factor on the size after a generation with gain 0, > 1.
    pub factor: f64,
    /// The largest size, ≥ `population`.
    pub max: usize,
    /// Whether the size reached is kept once the gain is not 0 (else back to `population`).
    pub keep: bool,
}

impl Growth {
    /// The next population's size after a generation of `current` individuals, gain
    /// `gain` and `goals` goal episodes, with base size `population`.
    pub fn next_size(&self, current: usize, population: usize, gain: f64, goals: u64) -> usize {
        if gain == 0.0 && goals == 0 {
            ((current as f64 * self.factor).ceil() as usize).clamp(population, self.max)
        } else if self.keep {
            current
        } else {
            population
        }
    }
}

impl Default for GaParams {
    fn default() -> Self {
        Self {
            population: 100,
            generations: 60,
            initial: InitialPopulation::AroundInitial { gene_rate: 0.1 },
            selection: Selection::Tournament { size: 2 },
            elite: 2,
            crossover: 0.5,
            mutation_rate: 0.05,
            mutation: Mutation::Uniform,
            keep_greedy: false,
            immigrants: 0.0,
            immigrant_initial: None,
            grow: None,
        }
    }
}

impl Validate for GaParams {
    fn validate(&self) -> Result<(), RangeError> {
        at_least("population", self.population, 1)?;
        at_least("generations", self.generations, 1)?;
        let initial = |field: &str, i: InitialPopulation| -> Result<(), RangeError> {
            match i {
                InitialPopulation::Uniform => Ok(()),
                InitialPopulation::AroundInitial { gene_rate } => {
                    in_closed(&format!("{field}.gene_rate"), gene_rate, 0.0, 1.0)
                }
                InitialPopulation::Mixed { uniform, gene_rate } => {
                    in_closed(&format!("{field}.uniform"), uniform, 0.0, 1.0)?;
                    in_closed(&format!("{field}.gene_rate"), gene_rate, 0.0, 1.0)
                }
                InitialPopulation::Repeated { distinct } => at_least(&format!("{field}.distinct"), distinct, 1),
            }
        };
        initial("initial", self.initial)?;
        if let Some(i) = self.immigrant_initial {
            initial("immigrant_initial", i)?;
        }
        if let Selection::Tournament { size } = self.selection {
            at_least("selection.size", size, 1)?;
        }
        require(self.elite <= self.population, "elite", self.elite, "<= population")?;
        in_closed("crossover", self.crossover, 0.0, 1.0)?;
        in_closed("immigrants", self.immigrants, 0.0, 1.0)?;
        in_closed("mutation_rate", self.mutation_rate, 0.0, 1.0)?;
        if let Mutation::Step { max } = self.mutation {
            require(max >= 1, "mutation.max", max, ">= 1")?;
        }
        if let Some(g) = self.grow {
            require(
                g.factor.is_finite() && g.factor > 1.0,
                "grow.factor",
                g.factor,
                "> 1 and finite",
            )?;
            require(g.max >= self.population, "grow.max", g.max, ">= population")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        LearningParams::default().validate().unwrap();
        GaParams::default().validate().unwrap();
    }

    #[test]
    fn the_defaults_are_the_named_constants() {
        // ENG.R24: α, γ, p and k_f default to the equations' constants, which have the
        // values spec/equations.md's table gives; a default typed again as another
        // literal fails here.
        let d = LearningParams::default();
        assert_eq!(
            (d.alpha, d.gamma, d.p, d.k_f, d.weights),
            (
                DEFAULT_ALPHA,
                DEFAULT_GAMMA,
                DEFAULT_P,
                DEFAULT_K_F,
                WeightScheme::default()
            )
        );
        assert_eq!(
            (DEFAULT_ALPHA, DEFAULT_GAMMA, DEFAULT_P, DEFAULT_K_F),
            (0.5, 0.9, 0.5, 1.0)
        );
        assert_eq!(QdsegaParams::default().learning, d);
    }

    #[test]
    fn an_oversized_last_two_table_names_learning_state() {
        // ENG.R23: through the parameters, the field is `learning.state`.
        let mut p = QdsegaParams::default();
        p.learning.state = QState::LastTwo;
        assert!(p.validate().is_ok());
        p.ga.population = 1000;
        assert_eq!(p.validate().unwrap_err().field, "learning.state");
    }

    #[test]
    fn out_of_range_names_the_field() {
        let bad = LearningParams {
            gamma: 1.0,
            ..Default::default()
        };
        assert_eq!(bad.validate().unwrap_err().field, "gamma");
        let bad = GaParams {
            elite: 101,
            ..Default::default()
        };
        assert_eq!(bad.validate().unwrap_err().field, "elite");
    }
}
