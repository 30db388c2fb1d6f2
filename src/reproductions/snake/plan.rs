//! The snake's run set: the figure seed (checkpointed after every generation, its
//! re-simulation traced for Figs. 9–10; it is also one of the seeds of the rates when the
//! seed range holds it), the other seeds of the rates, the wave cycles of the action set,
//! the beam search over every wave shape (only when `diagnosis.pool_beam_continuous > 0`),
//! one run per gait of the lateral-undulation baseline grid, then, with `round2`, one run
//! per held-out seed (its behaviour also executed under every other rule of
//! `round2.rules`) and the diagnosis under each of its rules. Every run is a function of
//! its spec alone; the plan runs nothing.

use super::config::SnakeConfig;
use crate::runs::snake::{GaitRun, PoolBeamRun, RuleDiagnosisRun, SnakeSeedRun, WaveCycleRun};
use qdsega_runset::{Order, Runs, Shared};

/// The snake reproduction as a run set.
pub struct SnakePlan {
    /// The effective config.
    pub cfg: SnakeConfig,
    /// The figure run (Figs. 9–10).
    pub figure: Runs<SnakeSeedRun>,
    /// The other seeds of the rates.
    pub seeds: Runs<SnakeSeedRun>,
    /// The wave cycles of the action set.
    pub waves: Runs<WaveCycleRun>,
    /// The beam over every wave shape (empty when its width is 0).
    pub pool: Runs<PoolBeamRun>,
    /// One run per gait of the baseline grid, in grid order.
    pub baseline: Runs<GaitRun>,
    /// One seed run per held-out seed of `round2` (empty without it).
    pub round2: Runs<SnakeSeedRun>,
    /// The diagnosis under each of `round2.rules`.
    pub rules: Runs<RuleDiagnosisRun>,
}

/// The seed `seed` of `cfg`, run as a seed of the rates.
pub fn seed_run(cfg: &SnakeConfig, seed: u64) -> SnakeSeedRun {
    SnakeSeedRun::rated(&cfg.setup(), seed, cfg.diagnosis.population_beam)
}

impl SnakePlan {
    /// The run set of `cfg`.
    pub fn new(cfg: SnakeConfig) -> Self {
        let setup = cfg.setup();
        let rated = |seed: u64| SnakeSeedRun::rated(&setup, seed, cfg.diagnosis.population_beam);
        let mut order = Order::default();
        let mut figure = Runs::new("figure");
        figure.push(
            &mut order,
            SnakeSeedRun {
                continuous_beam: cfg.diagnosis.population_beam_continuous,
                traced: true,
                checkpointed: true,
                ..rated(cfg.seed)
            },
        );
        let mut seeds = Runs::new("seeds of the rates");
        for seed in cfg.seeds.seeds().into_iter().filter(|&s| s != cfg.seed) {
            seeds.push(&mut order, rated(seed));
        }
        let diagnosis = cfg.diagnosis.clone();
        let mut waves = Runs::new("diagnosis");
        waves.push(
            &mut order,
            WaveCycleRun {
                setup: setup.clone(),
                diagnosis: diagnosis.clone(),
            },
        );
        let mut pool = Runs::new("diagnosis");
        if cfg.diagnosis.pool_beam_continuous > 0 {
            pool.push(
                &mut order,
                PoolBeamRun {
                    setup: setup.clone(),
                    diagnosis: diagnosis.clone(),
                },
            );
        }
        let mut baseline = Runs::new("baseline gait");
        let gait = Shared::new(cfg.gait_setup());
        for point in 0..cfg.baseline.len() {
            if let Some(undulation) = cfg.baseline.gait(point) {
                baseline.push(
                    &mut order,
                    GaitRun {
                        setup: gait.clone(),
                        undulation,
                    },
                );
            }
        }
        // The held-out set's runs come last, so that every other run keeps its index with
        // or without `round2`.
        let mut round2 = Runs::new("round 2 held-out seeds");
        let mut rules = Runs::new("round 2 diagnosis under a rule");
        if let Some(r2) = &cfg.round2 {
            let own = cfg.setup.lower.realisation;
            let other_rules: Vec<_> = r2.rules.iter().copied().filter(|r| *r != own).collect();
            for seed in r2.seeds.seeds() {
                round2.push(
                    &mut order,
                    SnakeSeedRun {
                        other_rules: other_rules.clone(),
                        ..rated(seed)
                    },
                );
            }
            for rule in &r2.rules {
                rules.push(
                    &mut order,
                    RuleDiagnosisRun {
                        setup: setup.clone(),
                        diagnosis: diagnosis.clone(),
                        gait: gait.clone(),
                        grid: cfg.baseline.clone(),
                        rule: *rule,
                    },
                );
            }
        }
        Self {
            cfg,
            figure,
            seeds,
            waves,
            pool,
            baseline,
            round2,
            rules,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use qdsega_robots::snake::gait::GaitGrid;

    fn small(text: &str) -> SnakePlan {
        SnakePlan::new(qdsega_runset::config::parse("t", text).unwrap())
    }

    #[test]
    fn the_plan_lists_figure_seeds_diagnosis_and_gaits() {
        // SNT.R12: run-set order: the figure seed, the other seeds of the rates (the figure
        // seed is not run twice), the wave cycles, the beam over the wave shapes when it is
        // on, one run per baseline gait, then (with `round2`) its held-out seeds and the
        // diagnosis under each rule, after every other run; only the figure run is traced,
        // and only the held-out seeds are executed under the other rules.
        let plan = small(
            "(seed: 6, seeds: (first: 5, count: 3), diagnosis: (pool_beam_continuous: 2),
              baseline: (amplitude: (min: 0.5, max: 0.5, points: 1), phase_offset: (min: 1.0, max: 1.0, points: 1),
                         frequency: (min: 1.0, max: 2.0, points: 2)),
              round2: Some((seeds: (first: 150, count: 2), rules: [Rest, Converged])))",
        );
        let labels = qdsega_runset::labels(&plan).unwrap();
        assert_eq!(
            labels[..5],
            [
                "figure, seed 6",
                "seeds of the rates, seed 5",
                "seeds of the rates, seed 7",
                "diagnosis, every wave cycle of the action set",
                "diagnosis, every wave shape, continuously",
            ]
        );
        assert_eq!(labels.len(), 11);
        assert!(labels[5].starts_with("baseline gait, α 28.6°") && labels[5].ends_with("ω 1 rad/s"));
        assert!(labels[6].ends_with("ω 2 rad/s"), "{}", labels[6]);
        assert_eq!(
            labels[7..],
            [
                "round 2 held-out seeds, seed 150",
                "round 2 held-out seeds, seed 151",
                "round 2 diagnosis under a rule, the diagnosis under rule rest",
                "round 2 diagnosis under a rule, the diagnosis under rule converged",
            ]
        );
        let figure = plan.figure.get(0).unwrap();
        assert!(figure.checkpointed && figure.traced);
        assert!(figure.continuous_beam == plan.cfg.diagnosis.population_beam_continuous);
        assert!(plan
            .seeds
            .specs()
            .all(|s| !s.checkpointed && !s.traced && s.continuous_beam == 0 && s.other_rules.is_empty()));
        assert!(plan
            .round2
            .specs()
            .all(|s| !s.traced && s.other_rules == [qdsega_robots::snake::lower::Realisation::Converged]));
        let off = small("(seed: 9, seeds: (first: 5, count: 1), round2: None)");
        assert_eq!(
            qdsega_runset::labels(&off).unwrap()[..3],
            [
                "figure, seed 9",
                "seeds of the rates, seed 5",
                "diagnosis, every wave cycle of the action set"
            ]
        );
        assert_eq!(qdsega_runset::order(&off).unwrap().len(), 3 + GaitGrid::default().len());
    }
}
