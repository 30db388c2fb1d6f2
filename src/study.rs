//! `qdsega reproduce study`: the pre-registered study of the paper's open choices
//! (`spec/study.md`) as one run set.
//!
//! Every arm is the paper-literal handstand config (`reproductions/handstand/variants/
//! paper_literal.ron`: what the paper states, our readings where it is silent) with the
//! changes the arm names merged onto it ([`crate::ronmerge`]). Screening arms run on the
//! development seeds, judged arms on the held-out seeds; the claims come only from the
//! judged arms. Besides the arms: the best arm's success rate against the torque limit
//! (with the planner's witness at each limit), the 3-link reduced arm under the best arm's
//! learner (R4-3), and the planner's fewest moves at the handstand's limit.
//!
//! Outputs under `<out>/study/`: `runs.csv` (one summary row per QDSEGA run: what every
//! claim is judged from), `study.csv` (one row per arm), `curve.csv`, `reduced.csv`,
//! `study.svg` (success rate per arm with 95% intervals), `curve.svg`, `claims.csv` and the
//! manifest `run.ron`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::claims::Claim;
use crate::config::{in_closed, require, RangeError, Validate};
use crate::handstand::arm::{Arm, ArmParams, ReferencePose};
use crate::handstand::repro::HandstandConfig;
use crate::handstand::run::{judge_row, run_one, RunRow};
use crate::plot::{self, Axis, IntervalRow, Series, Style};
use crate::reachable::graph::{explore_with, reduced_limit, ExploreOptions};
use crate::reachable::repro::{ReducedSeed, SeedTally};
use crate::reachable::witness::{find_witness, lower_bound, WitnessParams};
use crate::repro::{load_config, read_csv, write_claims, write_csv, write_text, ReproError, RunOptions, SeedRange};
use crate::runset::{self, Plan};
use crate::stats::{quantile, Rate};

/// The embedded study config.
pub const DEFAULT_CONFIG: &str = include_str!("../reproductions/study/config.ron");
/// The paper-literal handstand config every arm starts from.
pub const PAPER_LITERAL: &str = include_str!("../reproductions/handstand/variants/paper_literal.ron");
const NAME: &str = "study";

/// Where an arm's runs go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Stage {
    /// Development seeds; reported, never judged.
    Screening,
    /// Held-out seeds; the claims.
    Judged,
}

/// One arm: the paper-literal config with `changes` merged onto it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyArm {
    /// A short unique name.
    pub name: String,
    /// The date the arm was added to the protocol (YYYY-MM-DD).
    pub added: String,
    /// Development or held-out seeds.
    pub stage: Stage,
    /// A partial handstand config (RON), merged onto the paper-literal one.
    pub changes: String,
    /// What the arm tests, and why.
    pub why: String,
}

/// The best arm's success rate against the limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Curve {
    /// The arm (a judged one).
    pub arm: String,
    /// Torque limits, m g l, strong to weak.
    pub limits: Vec<f64>,
    /// Seeds per limit (held-out).
    pub seeds: SeedRange,
}

impl Default for Curve {
    fn default() -> Self {
        Self {
            arm: "best".into(),
            limits: vec![25.5, 20.0, 15.0, 10.0],
            seeds: SeedRange { first: 1000, count: 20 },
        }
    }
}

/// The 3-link reduced arm under an arm's learner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReducedArmStudy {
    /// The arm whose `qdsega` and `task` (but the exact-handstand goal) are used.
    pub arm: String,
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l; `None` = the reduced-arm rule (2.5 for 3 links).
    pub limit: Option<f64>,
    /// Seeds (held-out).
    pub seeds: SeedRange,
    /// Claim: success rate at least this (the reachable config's R4 threshold).
    pub min_success_rate: f64,
    /// Claim: median moves / BFS optimum at most this (R4's).
    pub max_median_ratio: f64,
}

impl Default for ReducedArmStudy {
    fn default() -> Self {
        Self {
            arm: "best".into(),
            n_links: 3,
            limit: None,
            seeds: SeedRange { first: 1000, count: 20 },
            min_success_rate: 0.5,
            max_median_ratio: 2.0,
        }
    }
}

/// The study config (`reproductions/study/config.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StudyConfig {
    /// Development seeds (screening arms).
    pub dev_seeds: SeedRange,
    /// Held-out seeds (judged arms).
    pub heldout_seeds: SeedRange,
    /// The arms, in order.
    pub arms: Vec<StudyArm>,
    /// The paper-literal arm's name.
    pub literal: String,
    /// The best arm's name.
    pub best: String,
    /// The best arm against the limit.
    pub curve: Curve,
    /// The reduced arm.
    pub reduced: ReducedArmStudy,
    /// The planner that gives the fewest moves at the handstand's limit (and the curve's
    /// witnesses).
    pub witness: WitnessParams,
    /// Claim: median moves of the best arm's acquired handstand at most this multiple of
    /// the planner's fewest.
    pub max_moves_ratio: f64,
}

impl Default for StudyConfig {
    fn default() -> Self {
        Self {
            dev_seeds: SeedRange { first: 100, count: 20 },
            heldout_seeds: SeedRange { first: 1000, count: 40 },
            arms: Vec::new(),
            literal: "paper-literal".into(),
            best: "best".into(),
            curve: Curve::default(),
            reduced: ReducedArmStudy::default(),
            witness: WitnessParams::default(),
            max_moves_ratio: 2.0,
        }
    }
}

impl Validate for StudyConfig {
    fn validate(&self) -> Result<(), RangeError> {
        self.dev_seeds.validate().map_err(|e| e.within("dev_seeds"))?;
        self.heldout_seeds.validate().map_err(|e| e.within("heldout_seeds"))?;
        let overlap = self.dev_seeds.first < self.heldout_seeds.first + self.heldout_seeds.count as u64
            && self.heldout_seeds.first < self.dev_seeds.first + self.dev_seeds.count as u64;
        require(
            !overlap,
            "heldout_seeds",
            &self.heldout_seeds,
            "disjoint from dev_seeds",
        )?;
        let disjoint = |a: &SeedRange, b: &SeedRange| {
            a.first.saturating_add(a.count as u64) <= b.first || b.first.saturating_add(b.count as u64) <= a.first
        };
        require(
            disjoint(&self.curve.seeds, &self.dev_seeds),
            "curve.seeds",
            &self.curve.seeds,
            "disjoint from dev_seeds (the curve is judged on held-out seeds)",
        )?;
        require(
            disjoint(&self.reduced.seeds, &self.dev_seeds),
            "reduced.seeds",
            &self.reduced.seeds,
            "disjoint from dev_seeds (the reduced arm is judged on held-out seeds)",
        )?;
        let base: Option<HandstandConfig> = crate::config::parse("paper_literal.ron", PAPER_LITERAL).ok();
        for (i, a) in self.arms.iter().enumerate() {
            require(
                a.name != "curve",
                &format!("arms[{i}].name"),
                &a.name,
                "not `curve` (the name of the curve's rows)",
            )?;
            if let (Some(base), Ok(cfg)) = (&base, arm_config(&a.changes)) {
                require(
                    cfg.claims == base.claims,
                    &format!("arms[{i}].changes"),
                    &a.changes,
                    "changes that leave the claim thresholds as pre-registered (no `claims`)",
                )?;
            }
            require(
                !a.name.is_empty() && self.arms.iter().filter(|b| b.name == a.name).count() == 1,
                &format!("arms[{i}].name"),
                &a.name,
                "a unique, non-empty name",
            )?;
            require(
                a.added.len() == 10 && a.added.as_bytes()[4] == b'-' && a.added.as_bytes()[7] == b'-',
                &format!("arms[{i}].added"),
                &a.added,
                "a date YYYY-MM-DD",
            )?;
            if let Err(e) = arm_config(&a.changes) {
                return Err(RangeError::new(
                    format!("arms[{i}].changes"),
                    &a.changes,
                    format!("a partial handstand config that loads onto the paper-literal one ({e})"),
                ));
            }
        }
        for (field, name) in [
            ("literal", &self.literal),
            ("best", &self.best),
            ("curve.arm", &self.curve.arm),
            ("reduced.arm", &self.reduced.arm),
        ] {
            require(
                self.arms.iter().any(|a| &a.name == name && a.stage == Stage::Judged),
                field,
                name,
                "the name of a judged arm",
            )?;
        }
        require(
            !self.curve.limits.is_empty()
                && self.curve.limits.iter().all(|l| l.is_finite() && *l > 0.0)
                && self
                    .curve
                    .limits
                    .iter()
                    .enumerate()
                    .all(|(i, l)| !self.curve.limits[..i].contains(l)),
            "curve.limits",
            &self.curve.limits,
            "a non-empty list of distinct limits > 0",
        )?;
        self.curve.seeds.validate().map_err(|e| e.within("curve.seeds"))?;
        require(
            (2..=4).contains(&self.reduced.n_links),
            "reduced.n_links",
            self.reduced.n_links,
            "in 2..=4",
        )?;
        self.reduced.seeds.validate().map_err(|e| e.within("reduced.seeds"))?;
        in_closed("reduced.min_success_rate", self.reduced.min_success_rate, 0.0, 1.0)?;
        require(
            self.reduced.max_median_ratio >= 1.0,
            "reduced.max_median_ratio",
            self.reduced.max_median_ratio,
            ">= 1",
        )?;
        self.witness.validate().map_err(|e| e.within("witness"))?;
        require(
            self.max_moves_ratio >= 1.0,
            "max_moves_ratio",
            self.max_moves_ratio,
            ">= 1",
        )
    }
}

/// An arm's handstand config: its `changes` merged onto the paper-literal config.
pub fn arm_config(changes: &str) -> Result<HandstandConfig, ReproError> {
    Ok(crate::config::parse_onto("an arm's changes", changes, PAPER_LITERAL)?)
}

/// One run of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum StudySpec {
    /// Arm `arm` with `seed`.
    Arm {
        /// Index into `arms`.
        arm: usize,
        /// The seed.
        seed: u64,
    },
    /// The curve arm at `curve.limits[limit]`.
    Curve {
        /// Index into `curve.limits`.
        limit: usize,
        /// The seed.
        seed: u64,
    },
    /// The planner's witness at `curve.limits[limit]`.
    CurveWitness {
        /// Index into `curve.limits`.
        limit: usize,
    },
    /// The planner's fewest moves at the paper-literal limit.
    Witness,
    /// Bounds on the critical limit (for the curve's figure).
    Bounds,
    /// The reduced arm's BFS optimum.
    ReducedOptimum,
    /// The reduced arm under the reduced study's arm, with `seed`.
    Reduced {
        /// The seed.
        seed: u64,
    },
}

/// What one study run returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum StudyRecord {
    /// A QDSEGA run's summary row.
    Run(Box<RunRow>),
    /// A witness search: its fewest moves if found.
    Witness(Option<usize>),
    /// The reduced arm's BFS optimum.
    Optimum(Option<usize>),
    /// The proven lower bound and the planner's upper bound on the critical limit, m g l.
    Bounds(f64, Option<f64>),
    /// A reduced-arm QDSEGA run.
    Reduced(ReducedSeed),
}

/// The study as a run set.
pub struct StudyPlan {
    /// The effective config.
    pub cfg: StudyConfig,
    /// Each arm's handstand config, in arm order.
    pub arms: Vec<HandstandConfig>,
}

impl StudyPlan {
    /// The plan of a config (loads every arm's config).
    pub fn new(cfg: StudyConfig) -> Result<Self, ReproError> {
        let arms = cfg
            .arms
            .iter()
            .map(|a| arm_config(&a.changes))
            .collect::<Result<_, _>>()?;
        Ok(Self { cfg, arms })
    }

    fn arm_index(&self, name: &str) -> usize {
        self.cfg.arms.iter().position(|a| a.name == name).unwrap_or(0)
    }

    fn seeds_of(&self, arm: usize) -> Vec<u64> {
        match self.cfg.arms[arm].stage {
            Stage::Screening => self.cfg.dev_seeds.seeds(),
            Stage::Judged => self.cfg.heldout_seeds.seeds(),
        }
    }

    /// The reduced arm's summary from its runs and its BFS optimum.
    fn reduced_summary(&self, optimum: Option<usize>, reduced: &[ReducedSeed]) -> ReducedSummary {
        let r = &self.cfg.reduced;
        let arm = Arm::new(&ArmParams::with_links(r.n_links));
        let t = SeedTally::of(reduced, optimum);
        ReducedSummary {
            n_links: r.n_links,
            limit: r.limit.unwrap_or_else(|| reduced_limit(&arm)),
            optimum,
            runs: t.runs,
            successes: t.successes,
            median_ratio: t.median_ratio,
            never_in_subset: t.never_in_subset,
            in_subset_not_learned: t.in_subset_not_learned,
            learned_then_lost: t.learned_then_lost,
            kept: t.kept,
        }
    }

    /// The claims, from `runs.csv`'s rows (role = the arm's name; `curve` for the curve),
    /// the planner's fewest moves and the reduced arm's summary.
    pub fn claims(&self, rows: &[RunRow], fewest: Option<usize>, reduced: &ReducedSummary) -> Vec<Claim> {
        // Every arm is judged by the paper-literal base's thresholds (arms may not change
        // them: the config is refused otherwise).
        let thresholds = &self.arms[self.arm_index(&self.cfg.literal)].claims;
        let min_rate = thresholds.min_rate;
        let mut out = Vec::new();
        for (which, name) in [("literal", &self.cfg.literal), ("best", &self.cfg.best)] {
            let judged: Vec<&RunRow> = rows.iter().filter(|r| r.role == *name).collect();
            let per: Vec<Vec<Claim>> = judged.iter().map(|r| judge_row(r, thresholds)).collect();
            for i in 0..6 {
                let passed = per
                    .iter()
                    .filter(|c| c[i].verdict == crate::claims::Verdict::Pass)
                    .count();
                let rate = Rate::wilson(passed, per.len());
                let base = per.first().map(|c| c[i].clone());
                let (source, paper) = base.map_or((String::new(), String::new()), |b| (b.source, b.paper));
                out.push(Claim::new(
                    &format!("H{}-{which}", i + 1),
                    &source,
                    &paper,
                    format!("{name}, held-out seeds: {rate}"),
                    format!("95% CI lower end ≥ {min_rate}"),
                    rate.lo >= min_rate,
                ));
            }
        }
        let best: Vec<&RunRow> = rows.iter().filter(|r| r.role == self.cfg.best && r.success()).collect();
        let moves: Vec<f64> = best.iter().map(|r| r.moves as f64).collect();
        let median = quantile(&moves, 0.5);
        out.push(Claim::new(
            "M-best",
            "Fig. 6 (ours: quality)",
            "the acquired behaviour is a short handstand",
            format!(
                "median moves {} over {} successful held-out runs; planner's fewest {}",
                median.map_or("-".into(), |m| format!("{m}")),
                moves.len(),
                fewest.map_or("-".into(), |f| f.to_string())
            ),
            format!("median ≤ {} × the planner's fewest", self.cfg.max_moves_ratio),
            matches!((median, fewest), (Some(m), Some(f)) if m <= self.cfg.max_moves_ratio * f as f64),
        ));
        let r = &self.cfg.reduced;
        out.push(Claim::new(
            &format!("R4-{}-best", r.n_links),
            "Fig. 6 (ours: quality)",
            "QDSEGA acquires a handstand behaviour of realisable moves",
            format!(
                "{}-link arm, limit {:.4}, learner of `{}`: {}/{} held-out seeds reach the handstand; median moves/optimum {}",
                r.n_links,
                reduced.limit,
                r.arm,
                reduced.successes,
                reduced.runs,
                reduced.median_ratio.map_or("-".into(), |m| format!("{m:.2}"))
            ),
            format!("success rate ≥ {}, median ratio ≤ {}", r.min_success_rate, r.max_median_ratio),
            reduced.runs > 0
                && reduced.successes as f64 / reduced.runs as f64 >= r.min_success_rate
                && reduced.median_ratio.is_some_and(|m| m <= r.max_median_ratio),
        ));
        out
    }
}

/// The reduced arm's results (a row of `reduced.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReducedSummary {
    /// Links.
    pub n_links: usize,
    /// Limit, m g l.
    pub limit: f64,
    /// BFS optimum.
    pub optimum: Option<usize>,
    /// Runs.
    pub runs: usize,
    /// Runs whose acquired behaviour reached the handstand.
    pub successes: usize,
    /// Median moves / optimum over the successful runs.
    pub median_ratio: Option<f64>,
    /// Runs never in subset (lens).
    pub never_in_subset: usize,
    /// In subset, not learned.
    pub in_subset_not_learned: usize,
    /// Learned, then lost.
    pub learned_then_lost: usize,
    /// Kept.
    pub kept: usize,
}

/// One row of `study.csv`.
#[derive(Debug, Clone, Serialize)]
struct ArmRow {
    arm: String,
    added: String,
    stage: Stage,
    seeds: String,
    runs: usize,
    success_rate: f64,
    success_lo: f64,
    success_hi: f64,
    h1_rate: f64,
    h2_rate: f64,
    h3_rate: f64,
    h3_lo: f64,
    h4_rate: f64,
    h4_lo: f64,
    h5_rate: f64,
    h6_rate: f64,
    h6_lo: f64,
    first_success_median: Option<f64>,
    ever_solvable: usize,
    solvable_generation_share: f64,
    never_in_subset: usize,
    in_subset_not_learned: usize,
    learned_then_lost: usize,
    kept: usize,
    moves_median: Option<f64>,
    planner_fewest: Option<usize>,
    learning_steps_per_run: f64,
    lens_tests_per_run: f64,
}

/// One row of `curve.csv`.
#[derive(Debug, Clone, Serialize)]
struct CurveRow {
    torque_limit: f64,
    runs: usize,
    successes: usize,
    rate: f64,
    ci_lo: f64,
    ci_hi: f64,
    witness_found: bool,
    witness_moves: Option<usize>,
}

impl Plan for StudyPlan {
    type Spec = StudySpec;
    type Record = StudyRecord;

    fn name(&self) -> &'static str {
        NAME
    }

    fn config_ron(&self) -> String {
        // The paper-literal base is part of what the arms mean.
        format!(
            "{}\n// paper-literal base\n{}",
            crate::repro::config_text(&self.cfg),
            PAPER_LITERAL
        )
    }

    fn specs(&self) -> Vec<StudySpec> {
        let mut v = Vec::new();
        for arm in 0..self.cfg.arms.len() {
            v.extend(self.seeds_of(arm).into_iter().map(|seed| StudySpec::Arm { arm, seed }));
        }
        for limit in 0..self.cfg.curve.limits.len() {
            v.push(StudySpec::CurveWitness { limit });
            v.extend(
                self.cfg
                    .curve
                    .seeds
                    .seeds()
                    .into_iter()
                    .map(|seed| StudySpec::Curve { limit, seed }),
            );
        }
        v.push(StudySpec::Witness);
        v.push(StudySpec::Bounds);
        v.push(StudySpec::ReducedOptimum);
        v.extend(
            self.cfg
                .reduced
                .seeds
                .seeds()
                .into_iter()
                .map(|seed| StudySpec::Reduced { seed }),
        );
        v
    }

    fn cost(&self, spec: &StudySpec) -> runset::RunCost {
        match spec {
            StudySpec::Arm { arm, .. } => crate::handstand::run::cost(&self.arms[*arm]),
            StudySpec::Curve { .. } | StudySpec::Reduced { .. } => {
                crate::handstand::run::cost(&self.arms[self.arm_index(&self.cfg.curve.arm)])
            }
            _ => runset::RunCost {
                seconds: 2.0,
                bytes: 1e8,
            },
        }
    }

    fn label(&self, spec: &StudySpec) -> String {
        match spec {
            StudySpec::Arm { arm, seed } => format!("arm {} seed {seed}", self.cfg.arms[*arm].name),
            StudySpec::Curve { limit, seed } => format!("curve at {} seed {seed}", self.cfg.curve.limits[*limit]),
            StudySpec::CurveWitness { limit } => format!("witness at {}", self.cfg.curve.limits[*limit]),
            StudySpec::Witness => "witness at the handstand's limit".into(),
            StudySpec::Bounds => "bounds on the critical limit".into(),
            StudySpec::ReducedOptimum => "reduced-arm BFS".into(),
            StudySpec::Reduced { seed } => format!("reduced arm seed {seed}"),
        }
    }

    fn run(&self, spec: &StudySpec, _checkpoint: &Path) -> Result<StudyRecord, ReproError> {
        let curve_cfg = || &self.arms[self.arm_index(&self.cfg.curve.arm)];
        match spec {
            StudySpec::Arm { arm, seed } => {
                let cfg = &self.arms[*arm];
                let (rec, body) = run_one(cfg, &cfg.reference, *seed, None)?;
                Ok(StudyRecord::Run(Box::new(RunRow::of(
                    0,
                    &self.cfg.arms[*arm].name,
                    *seed,
                    body.limit,
                    &rec,
                ))))
            }
            StudySpec::Curve { limit, seed } => {
                let cfg = curve_cfg();
                let r = ReferencePose::Limit(self.cfg.curve.limits[*limit]);
                let (rec, body) = run_one(cfg, &r, *seed, None)?;
                Ok(StudyRecord::Run(Box::new(RunRow::of(
                    0,
                    &self.cfg.curve.arm,
                    *seed,
                    body.limit,
                    &rec,
                ))))
            }
            StudySpec::CurveWitness { limit } => {
                let cfg = curve_cfg();
                let arm = Arm::new(&cfg.arm);
                let l = self.cfg.curve.limits[*limit];
                let floor = lower_bound(&arm, l, 1e-3);
                let (w, _) = find_witness(&arm, l, cfg.max_step_deg, &self.cfg.witness, floor);
                Ok(StudyRecord::Witness(w.map(|w| w.moves.len() - 1)))
            }
            StudySpec::Witness => {
                let cfg = &self.arms[self.arm_index(&self.cfg.literal)];
                let arm = Arm::new(&cfg.arm);
                let l = arm.torque_limit(&cfg.reference);
                let floor = lower_bound(&arm, l, 1e-3);
                let (w, _) = find_witness(&arm, l, cfg.max_step_deg, &self.cfg.witness, floor);
                Ok(StudyRecord::Witness(w.map(|w| w.moves.len() - 1)))
            }
            StudySpec::Bounds => {
                let cfg = &self.arms[self.arm_index(&self.cfg.literal)];
                let arm = Arm::new(&cfg.arm);
                let l = arm.torque_limit(&cfg.reference);
                let lower = lower_bound(&arm, l, 1e-3);
                let b = crate::reachable::repro::critical_upper_bound(
                    &arm,
                    l,
                    lower,
                    cfg.max_step_deg,
                    &crate::reachable::repro::Bisect::default(),
                );
                Ok(StudyRecord::Bounds(lower, b.upper_bound))
            }
            StudySpec::ReducedOptimum => {
                let r = &self.cfg.reduced;
                let arm = Arm::new(&ArmParams::with_links(r.n_links));
                let limit = r.limit.unwrap_or_else(|| reduced_limit(&arm));
                let set = explore_with(
                    &arm,
                    limit,
                    self.arms[self.arm_index(&r.arm)].max_step_deg,
                    ExploreOptions {
                        count_edges: false,
                        stop_at_goal: true,
                    },
                )
                .map_err(|e| ReproError::Other(e.to_string()))?;
                Ok(StudyRecord::Optimum(set.optimum))
            }
            StudySpec::Reduced { seed } => {
                let r = &self.cfg.reduced;
                let a = &self.arms[self.arm_index(&r.arm)];
                let rcfg = crate::reachable::repro::ReachableConfig {
                    max_step_deg: a.max_step_deg,
                    reduced: vec![crate::reachable::repro::Reduced {
                        n_links: r.n_links,
                        limit: r.limit,
                    }],
                    qdsega: a.qdsega.clone(),
                    task: a.task.clone(),
                    ..Default::default()
                };
                let plan = crate::reachable::repro::ReachablePlan {
                    cfg: rcfg,
                    handstand: a.clone(),
                };
                Ok(StudyRecord::Reduced(plan.reduced_seed(0, *seed)))
            }
        }
    }

    fn outputs(&self) -> Vec<String> {
        [
            "runs.csv",
            "study.csv",
            "curve.csv",
            "reduced.csv",
            "reduced_runs.csv",
            "study.svg",
            "curve.svg",
            "claims.csv",
        ]
        .map(String::from)
        .to_vec()
    }

    fn write(&self, specs: &[StudySpec], records: &[StudyRecord], dir: &Path) -> Result<Vec<Claim>, ReproError> {
        let mut rows = Vec::new();
        let mut fewest = None;
        let mut optimum = None;
        let mut reduced = Vec::new();
        let mut curve_witness = vec![None; self.cfg.curve.limits.len()];
        let mut bounds = (0.0, None);
        for (i, (spec, rec)) in specs.iter().zip(records).enumerate() {
            match (spec, rec) {
                (StudySpec::Arm { .. }, StudyRecord::Run(r)) => rows.push(RunRow {
                    index: i,
                    ..r.as_ref().clone()
                }),
                (StudySpec::Curve { .. }, StudyRecord::Run(r)) => rows.push(RunRow {
                    index: i,
                    role: "curve".into(),
                    ..r.as_ref().clone()
                }),
                (StudySpec::CurveWitness { limit }, StudyRecord::Witness(w)) => curve_witness[*limit] = Some(*w),
                (StudySpec::Witness, StudyRecord::Witness(w)) => fewest = *w,
                (StudySpec::Bounds, StudyRecord::Bounds(lo, hi)) => bounds = (*lo, *hi),
                (StudySpec::ReducedOptimum, StudyRecord::Optimum(o)) => optimum = *o,
                (StudySpec::Reduced { .. }, StudyRecord::Reduced(r)) => reduced.push(r.clone()),
                _ => return Err(ReproError::Other(format!("run {i}: record of the wrong kind"))),
            }
        }
        write_csv(&dir.join("runs.csv"), &rows)?;

        let arm_rows: Vec<ArmRow> = self
            .cfg
            .arms
            .iter()
            .enumerate()
            .map(|(a, arm)| {
                let mine: Vec<&RunRow> = rows.iter().filter(|r| r.role == arm.name).collect();
                let verdicts: Vec<Vec<bool>> = mine
                    .iter()
                    .map(|r| {
                        judge_row(r, &self.arms[a].claims)
                            .iter()
                            .map(|c| c.verdict == crate::claims::Verdict::Pass)
                            .collect()
                    })
                    .collect();
                let rate = |i: usize| Rate::wilson(verdicts.iter().filter(|v| v[i]).count(), verdicts.len());
                let n = mine.len().max(1) as f64;
                let firsts: Vec<f64> = mine.iter().filter_map(|r| r.first_success).map(|g| g as f64).collect();
                let moves: Vec<f64> = mine.iter().filter(|r| r.success()).map(|r| r.moves as f64).collect();
                let count = |d: crate::engine::RunDiagnosis| mine.iter().filter(|r| r.diagnosis == d).count();
                let success = Rate::wilson(mine.iter().filter(|r| r.success()).count(), mine.len());
                ArmRow {
                    arm: arm.name.clone(),
                    added: arm.added.clone(),
                    stage: arm.stage,
                    seeds: match arm.stage {
                        Stage::Screening => format!(
                            "dev {}..={}",
                            self.cfg.dev_seeds.first,
                            self.cfg.dev_seeds.first + self.cfg.dev_seeds.count as u64 - 1
                        ),
                        Stage::Judged => format!(
                            "heldout {}..={}",
                            self.cfg.heldout_seeds.first,
                            self.cfg.heldout_seeds.first + self.cfg.heldout_seeds.count as u64 - 1
                        ),
                    },
                    runs: mine.len(),
                    success_rate: success.rate,
                    success_lo: success.lo,
                    success_hi: success.hi,
                    h1_rate: rate(0).rate,
                    h2_rate: rate(1).rate,
                    h3_rate: rate(2).rate,
                    h3_lo: rate(2).lo,
                    h4_rate: rate(3).rate,
                    h4_lo: rate(3).lo,
                    h5_rate: rate(4).rate,
                    h6_rate: rate(5).rate,
                    h6_lo: rate(5).lo,
                    first_success_median: quantile(&firsts, 0.5),
                    ever_solvable: mine.iter().filter(|r| r.first_solvable.is_some()).count(),
                    solvable_generation_share: mine
                        .iter()
                        .map(|r| r.solvable_generations as f64 / r.generations.max(1) as f64)
                        .sum::<f64>()
                        / n,
                    never_in_subset: count(crate::engine::RunDiagnosis::NeverInSubset),
                    in_subset_not_learned: count(crate::engine::RunDiagnosis::InSubsetNotLearned),
                    learned_then_lost: count(crate::engine::RunDiagnosis::LearnedThenLost),
                    kept: count(crate::engine::RunDiagnosis::Kept),
                    moves_median: quantile(&moves, 0.5),
                    planner_fewest: fewest,
                    learning_steps_per_run: mine.iter().map(|r| r.learning_steps as f64).sum::<f64>() / n,
                    lens_tests_per_run: mine.iter().map(|r| r.lens_checks as f64).sum::<f64>() / n,
                }
            })
            .collect();
        write_csv(&dir.join("study.csv"), &arm_rows)?;
        let chart_rows: Vec<IntervalRow> = arm_rows
            .iter()
            .map(|r| IntervalRow {
                label: format!(
                    "{} ({})",
                    r.arm,
                    if r.stage == Stage::Judged { "held-out" } else { "dev" }
                ),
                value: r.success_rate,
                lo: r.success_lo,
                hi: r.success_hi,
                group: usize::from(r.stage == Stage::Judged),
            })
            .collect();
        let literal = &self.arms[self.arm_index(&self.cfg.literal)];
        let limit = Arm::new(&literal.arm).torque_limit(&literal.reference);
        write_text(
            &dir.join("study.svg"),
            &plot::interval_chart(
                "Handstand study: the acquired behaviour reaches the handstand (H6), per arm",
                &format!("success rate at {limit} m g l, with 95% Wilson interval"),
                &chart_rows,
                &["development seeds (screening)", "held-out seeds (judged)"],
                0.5,
            )?,
        )?;

        let curve_rows: Vec<CurveRow> = self
            .cfg
            .curve
            .limits
            .iter()
            .enumerate()
            .map(|(k, &limit)| {
                let mine: Vec<&RunRow> = rows
                    .iter()
                    .filter(|r| r.role == "curve" && (r.limit - limit).abs() < 1e-12)
                    .collect();
                let s = mine.iter().filter(|r| r.success()).count();
                let rate = Rate::wilson(s, mine.len());
                let w = curve_witness[k].flatten();
                CurveRow {
                    torque_limit: limit,
                    runs: mine.len(),
                    successes: s,
                    rate: rate.rate,
                    ci_lo: rate.lo,
                    ci_hi: rate.hi,
                    witness_found: w.is_some(),
                    witness_moves: w,
                }
            })
            .collect();
        write_csv(&dir.join("curve.csv"), &curve_rows)?;
        write_text(
            &dir.join("curve.svg"),
            &curve_figure(&self.cfg.curve.arm, &curve_rows, bounds)?,
        )?;

        let summary = self.reduced_summary(optimum, &reduced);
        write_csv(&dir.join("reduced_runs.csv"), &reduced)?;
        write_csv(&dir.join("reduced.csv"), std::slice::from_ref(&summary))?;
        write_claims(dir, self.claims(&rows, fewest, &summary))
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        let rows: Vec<RunRow> = read_csv(&dir.join("runs.csv"))?;
        let bfs: Vec<ReducedSummary> = read_csv(&dir.join("reduced.csv"))?;
        let optimum = bfs
            .first()
            .ok_or_else(|| ReproError::Other("reduced.csv has no row".into()))?
            .optimum;
        // The reduced arm's claim from its per-seed rows, not from the summary's aggregates.
        let runs: Vec<ReducedSeed> = read_csv(&dir.join("reduced_runs.csv"))?;
        let arms: Vec<ArmFewest> = read_csv(&dir.join("study.csv"))?;
        let fewest = arms.first().and_then(|a| a.planner_fewest);
        Ok(self.claims(&rows, fewest, &self.reduced_summary(optimum, &runs)))
    }
}

/// The one column of `study.csv` the claims read back.
#[derive(Debug, Deserialize)]
struct ArmFewest {
    planner_fewest: Option<usize>,
}

fn curve_figure(arm: &str, rows: &[CurveRow], bounds: (f64, Option<f64>)) -> Result<String, ReproError> {
    let vertical = |x: f64| vec![[x, 0.0], [x, 1.05]];
    let mut extra = vec![Series::new(
        format!("proven lower bound on the critical limit ({:.2})", bounds.0),
        vertical(bounds.0),
        Style::Dotted,
    )];
    if let Some(u) = bounds.1 {
        extra.push(Series::new(
            format!("planner's upper bound on the critical limit ({u:.2})"),
            vertical(u),
            Style::Dashed,
        ));
    }
    let band = plot::Band {
        name: "95% Wilson interval".into(),
        x: rows.iter().map(|r| r.torque_limit).collect(),
        lo: rows.iter().map(|r| r.ci_lo).collect(),
        hi: rows.iter().map(|r| r.ci_hi).collect(),
    };
    Ok(plot::xy_chart(
        &format!("Arm `{arm}`: success rate against the torque limit, beside the planner's witness"),
        &Axis::auto("torque limit (m g l)"),
        &Axis::fixed("success rate / witness found (1 = yes)", 0.0, 1.05),
        &[
            Series::new(
                "acquired behaviour reaches the handstand",
                rows.iter().map(|r| [r.torque_limit, r.rate]).collect(),
                Style::LineWithCircles,
            ),
            Series::new(
                "planner finds a realisable handstand",
                rows.iter()
                    .map(|r| [r.torque_limit, if r.witness_found { 1.0 } else { 0.0 }])
                    .collect(),
                Style::Circles,
            ),
        ]
        .into_iter()
        .chain(extra)
        .collect::<Vec<_>>(),
        &[band],
    )?)
}

/// The study config `opts` asks for.
pub fn config(opts: &RunOptions) -> Result<StudyConfig, ReproError> {
    Ok(load_config(
        opts,
        "reproductions/study/config.ron (built in)",
        DEFAULT_CONFIG,
    )?)
}

/// The plan of a recorded config text (a manifest's or a shard's).
pub fn plan_of(config: &str) -> Result<StudyPlan, ReproError> {
    let (mine, base) = config
        .split_once("\n// paper-literal base\n")
        .ok_or_else(|| ReproError::Other("the recorded study config lacks its paper-literal base".into()))?;
    let recorded: HandstandConfig = crate::config::parse("the recorded paper-literal base", base)?;
    let ours: HandstandConfig = crate::config::parse("paper_literal.ron", PAPER_LITERAL)?;
    if recorded != ours {
        return Err(ReproError::Other(
            "the recorded study ran on another paper-literal base than this build's".into(),
        ));
    }
    StudyPlan::new(crate::config::parse("the recorded study config", mine)?)
}

/// Runs the study as `opts` says.
pub fn reproduce(opts: &RunOptions) -> Result<runset::Outcome, ReproError> {
    if opts.seed.is_some() || opts.seeds.is_some() {
        return Err(ReproError::Other(
            "the study's seeds are pre-registered in its config (dev_seeds, heldout_seeds); --seed and --seeds do not apply".into(),
        ));
    }
    runset::execute(&StudyPlan::new(config(opts)?)?, &opts.out, &opts.execution())
}
