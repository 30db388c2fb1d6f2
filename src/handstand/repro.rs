//! `qdsega reproduce handstand`: the paper's §6 (Figs. 6–7), on one figure seed, on many
//! seeds, and over a sweep of the torque limit, as one run set ([`crate::runset`]).
//!
//! Runs, in order: the figure seed (checkpointed after every generation), the seeds of the
//! rates, then per sweep limit a feasibility witness ([`crate::reachable::witness`]) and the
//! sweep seeds. Outputs under `<out>/handstand/`: `generations.csv` (per-generation records
//! of the figure seed, with the lens's subset columns), `behaviour.ron` (the acquired pose
//! sequence), `fig6.svg`, `fig7.svg`, `runs.csv` (one summary row per run: what every claim
//! is judged from), `seeds.csv` (every seed's verdicts and diagnosis), `fig7_seeds.svg`
//! (median and interquartile band across seeds), `sweep.csv` and `sweep.svg` (success and
//! witness against the torque limit), `claims.csv` and the manifest `run.ron`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::arm::{Arm, ArmParams, ReferencePose};
use super::body::{ArmBody, Handstand, TaskParams};
use super::run::{judge_row, run_one, RunRecord, RunRow};
use crate::claims::Claim;
use crate::config::{at_least, in_closed, positive, require, RangeError, Validate};
use crate::engine::{Behaviour, GenerationRecord, QdsegaParams};
use crate::plot::{self, Axis, Band, Frame, Series, Style};
use crate::reachable::witness::{find_witness, lower_bound, WitnessParams};
use crate::repro::{
    gain_size_bands, load_config, rate_claims, read_csv, write_claims, write_csv, write_ron, write_text, ReproError,
    RunOptions, SeedRange,
};
use crate::runset::{self, Plan};
use crate::stats::Rate;

/// The embedded default configuration.
pub const DEFAULT_CONFIG: &str = include_str!("../../reproductions/handstand/config.ron");
const NAME: &str = "handstand";

/// The torque-limit sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sweep {
    /// Reference poses, weak to strong; each gives one torque limit.
    pub references: Vec<ReferencePose>,
    /// Seeds per reference pose (the first ones of the seed range), ≥ 1.
    pub seeds: usize,
}

impl Default for Sweep {
    fn default() -> Self {
        Self {
            references: [1, 2, 3, 4, 5, 6, 8, 10]
                .into_iter()
                .map(|k| ReferencePose::FirstKHorizontal { k })
                .collect(),
            seeds: 10,
        }
    }
}

/// Claim thresholds, fixed before the run (each with its reason in the config file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClaimThresholds {
    /// H2: the Q-table must grow at least this factor between generation 1 and the first
    /// generation that realises the task.
    pub h2_min_growth: f64,
    /// H3: the task must first be realised no later than this generation.
    pub h3_latest_generation: usize,
    /// H4: the final Q-table at most this fraction of the largest.
    pub h4_max_final_size_ratio: f64,
    /// H4: mean gain after the first success at least this fraction of the largest gain.
    pub h4_min_gain_ratio: f64,
    /// H5: the largest Q-table within [lo, hi] entries.
    pub h5_size_range: (f64, f64),
    /// A claim's rate over seeds passes when its Wilson interval's lower end is at least
    /// this.
    pub min_rate: f64,
}

impl Default for ClaimThresholds {
    fn default() -> Self {
        Self {
            h2_min_growth: 1.2,
            h3_latest_generation: 4,
            h4_max_final_size_ratio: 0.7,
            h4_min_gain_ratio: 0.5,
            h5_size_range: (5_000.0, 15_000.0),
            min_rate: 0.5,
        }
    }
}

/// The whole reproduction's configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HandstandConfig {
    /// Seed of the figure run.
    pub seed: u64,
    /// The arm.
    pub arm: ArmParams,
    /// The pose whose joint-1 torque is every joint's limit (Fig. 5c).
    pub reference: ReferencePose,
    /// Largest angle between checked samples of a move, degrees, in (0, 1].
    pub max_step_deg: f64,
    /// Goal and reward.
    pub task: TaskParams,
    /// The upper agent.
    pub qdsega: QdsegaParams,
    /// Seeds for the rates.
    pub seeds: SeedRange,
    /// Torque-limit sweep.
    pub sweep: Sweep,
    /// The feasibility witness searched at every sweep limit.
    pub witness: WitnessParams,
    /// Claim thresholds.
    pub claims: ClaimThresholds,
}

/// The paper-literal configuration (`reproductions/handstand/variants/paper_literal.ron`);
/// the shipped `config.ron` is the study's best one (spec/study.md).
impl Default for HandstandConfig {
    fn default() -> Self {
        Self {
            seed: 1000,
            arm: ArmParams::default(),
            reference: ReferencePose::FirstKHorizontal { k: 3 },
            max_step_deg: 1.0,
            task: TaskParams::default(),
            qdsega: QdsegaParams::default(),
            seeds: SeedRange { first: 1000, count: 40 },
            sweep: Sweep::default(),
            witness: WitnessParams::default(),
            claims: ClaimThresholds::default(),
        }
    }
}

impl Validate for HandstandConfig {
    fn validate(&self) -> Result<(), RangeError> {
        self.arm.validate().map_err(|e| e.within("arm"))?;
        let most = crate::reachable::witness::MAX_PLANNER_LINKS;
        require(
            self.arm.n_links <= most,
            "arm.n_links",
            self.arm.n_links,
            &format!("at most {most} (the witness planner packs a configuration into 64 bits)"),
        )?;
        require(
            self.arm.levels <= 32,
            "arm.levels",
            self.arm.levels,
            "at most 32 (the witness planner packs a level into 5 bits)",
        )?;
        check_reference("reference", &self.reference, &self.arm)?;
        in_closed("max_step_deg", self.max_step_deg, f64::MIN_POSITIVE, 1.0)?;
        self.task.validate().map_err(|e| e.within("task"))?;
        self.qdsega.validate().map_err(|e| e.within("qdsega"))?;
        self.seeds.validate().map_err(|e| e.within("seeds"))?;
        at_least("sweep.seeds", self.sweep.seeds, 1)?;
        for (i, r) in self.sweep.references.iter().enumerate() {
            check_reference(&format!("sweep.references[{i}]"), r, &self.arm)?;
        }
        self.witness.validate().map_err(|e| e.within("witness"))?;
        let c = &self.claims;
        positive("claims.h2_min_growth", c.h2_min_growth)?;
        at_least("claims.h3_latest_generation", c.h3_latest_generation, 1)?;
        in_closed("claims.h4_max_final_size_ratio", c.h4_max_final_size_ratio, 0.0, 1.0)?;
        in_closed("claims.h4_min_gain_ratio", c.h4_min_gain_ratio, 0.0, 1.0)?;
        let (lo, hi) = c.h5_size_range;
        require(
            lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi,
            "claims.h5_size_range",
            c.h5_size_range,
            "finite, 0 <= lo <= hi",
        )?;
        in_closed("claims.min_rate", c.min_rate, 0.0, 1.0)
    }
}

fn check_reference(field: &str, r: &ReferencePose, arm: &ArmParams) -> Result<(), RangeError> {
    check_reference_shape(field, r, arm)?;
    let limit = Arm::new(arm).try_torque_limit(r).map_err(|e| e.within(field))?;
    require(
        limit.is_finite() && limit > 1e-9 * arm.link_mass * arm.gravity * arm.link_length,
        field,
        r,
        &format!("a pose whose joint-1 torque is > 0 (this one needs {limit} m g l: every move would be penalised)"),
    )
}

fn check_reference_shape(field: &str, r: &ReferencePose, arm: &ArmParams) -> Result<(), RangeError> {
    match r {
        ReferencePose::FirstKHorizontal { k } => require(
            *k >= 1 && *k <= arm.n_links,
            &format!("{field}.k"),
            k,
            &format!("in 1..={}", arm.n_links),
        ),
        ReferencePose::Angles(a) => require(
            a.len() == arm.n_links && a.iter().all(|x| x.is_finite()),
            field,
            a,
            &format!("{} finite angles (degrees)", arm.n_links),
        ),
        ReferencePose::Limit(t) => require(
            t.is_finite() && *t > 0.0,
            &format!("{field}.Limit"),
            t,
            "a finite limit > 0 (m g l); a zero limit penalises every move",
        ),
    }
}

/// The arm, its torque limit, the body and the task of a config, for `reference`.
pub fn setup(cfg: &HandstandConfig, reference: &ReferencePose) -> (ArmBody, Handstand, f64) {
    let arm = Arm::new(&cfg.arm);
    let limit = arm.torque_limit(reference);
    let body = ArmBody::new(arm.clone(), limit, cfg.max_step_deg);
    let task = Handstand::new(arm, cfg.task.clone(), cfg.qdsega.learning.gamma);
    (body, task, limit)
}

/// One run of the handstand run set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum HandstandSpec {
    /// The figure seed (Figs. 6–7), checkpointed after every generation.
    Figure {
        /// The seed.
        seed: u64,
    },
    /// A seed of the rates.
    Seed {
        /// The seed.
        seed: u64,
    },
    /// The feasibility witness at sweep limit `reference`.
    Witness {
        /// Index into `sweep.references`.
        reference: usize,
    },
    /// A seed at sweep limit `reference`.
    Sweep {
        /// Index into `sweep.references`.
        reference: usize,
        /// The seed.
        seed: u64,
    },
}

/// What a witness run found (a row of `sweep.csv`'s witness columns).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WitnessRecord {
    /// Fewest moves of the witness, if one was found.
    pub moves: Option<usize>,
    /// Its peak static torque, m g l.
    pub peak_torque: Option<f64>,
    /// Planner expansions spent.
    pub expansions: usize,
}

/// What one run of the handstand run set returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum HandstandRecord {
    /// A QDSEGA run.
    Run(Box<RunRecord>),
    /// A witness search.
    Witness(WitnessRecord),
}

/// The handstand reproduction as a run set.
pub struct HandstandPlan {
    /// The effective config.
    pub cfg: HandstandConfig,
}

impl HandstandPlan {
    fn reference(&self, spec: &HandstandSpec) -> &ReferencePose {
        match spec {
            HandstandSpec::Figure { .. } | HandstandSpec::Seed { .. } => &self.cfg.reference,
            HandstandSpec::Witness { reference } | HandstandSpec::Sweep { reference, .. } => {
                &self.cfg.sweep.references[*reference]
            }
        }
    }

    fn limit(&self, spec: &HandstandSpec) -> f64 {
        Arm::new(&self.cfg.arm).torque_limit(self.reference(spec))
    }

    fn role(spec: &HandstandSpec) -> &'static str {
        match spec {
            HandstandSpec::Figure { .. } => "figure",
            HandstandSpec::Seed { .. } => "seed",
            HandstandSpec::Witness { .. } => "witness",
            HandstandSpec::Sweep { .. } => "sweep",
        }
    }

    /// The summary rows of every QDSEGA run, in run-set order.
    fn rows(&self, specs: &[HandstandSpec], records: &[HandstandRecord]) -> Vec<RunRow> {
        specs
            .iter()
            .zip(records)
            .enumerate()
            .filter_map(|(i, (spec, rec))| match (spec, rec) {
                (
                    HandstandSpec::Figure { seed } | HandstandSpec::Seed { seed } | HandstandSpec::Sweep { seed, .. },
                    HandstandRecord::Run(r),
                ) => Some(RunRow::of(i, Self::role(spec), *seed, self.limit(spec), r)),
                _ => None,
            })
            .collect()
    }

    /// Claims from the summary rows: the figure run's H1–H6, then each one's rate over the
    /// seeds.
    pub fn judge(&self, rows: &[RunRow]) -> Result<Vec<Claim>, ReproError> {
        let c = &self.cfg.claims;
        let figure = rows
            .iter()
            .find(|r| r.role == "figure")
            .ok_or_else(|| ReproError::Other("runs.csv has no figure run".into()))?;
        let mut claims = judge_row(figure, c);
        let per_seed: Vec<Vec<Claim>> = rows
            .iter()
            .filter(|r| r.role == "seed")
            .map(|r| judge_row(r, c))
            .collect();
        let refs: Vec<&[Claim]> = per_seed.iter().map(Vec::as_slice).collect();
        claims.extend(rate_claims(&claims.clone(), &refs, c.min_rate));
        Ok(claims)
    }
}

impl Plan for HandstandPlan {
    type Spec = HandstandSpec;
    type Record = HandstandRecord;

    fn name(&self) -> &'static str {
        NAME
    }

    fn config_ron(&self) -> String {
        crate::repro::config_text(&self.cfg)
    }

    fn specs(&self) -> Vec<HandstandSpec> {
        let mut v = vec![HandstandSpec::Figure { seed: self.cfg.seed }];
        let seeds = self.cfg.seeds.seeds();
        v.extend(seeds.iter().map(|&seed| HandstandSpec::Seed { seed }));
        for reference in 0..self.cfg.sweep.references.len() {
            v.push(HandstandSpec::Witness { reference });
            v.extend(
                seeds
                    .iter()
                    .take(self.cfg.sweep.seeds)
                    .map(|&seed| HandstandSpec::Sweep { reference, seed }),
            );
        }
        v
    }

    fn cost(&self, spec: &HandstandSpec) -> runset::RunCost {
        match spec {
            HandstandSpec::Witness { .. } => runset::RunCost {
                seconds: 2.0,
                bytes: 1e8,
            },
            _ => super::run::cost(&self.cfg),
        }
    }

    fn checkpointed(&self, spec: &HandstandSpec) -> bool {
        matches!(spec, HandstandSpec::Figure { .. })
    }

    fn label(&self, spec: &HandstandSpec) -> String {
        match spec {
            HandstandSpec::Figure { seed } => format!("figure seed {seed}"),
            HandstandSpec::Seed { seed } => format!("seed {seed}"),
            HandstandSpec::Witness { reference } => {
                format!("witness at {}", reference_label(self.reference(spec))) + &format!(" (sweep {reference})")
            }
            HandstandSpec::Sweep { reference, seed } => {
                format!(
                    "sweep {reference} ({}), seed {seed}",
                    reference_label(self.reference(spec))
                )
            }
        }
    }

    fn run(&self, spec: &HandstandSpec, checkpoint: &Path) -> Result<HandstandRecord, ReproError> {
        let reference = self.reference(spec);
        match spec {
            HandstandSpec::Witness { .. } => {
                let arm = Arm::new(&self.cfg.arm);
                let limit = arm.torque_limit(reference);
                let floor = lower_bound(&arm, limit, 1e-3);
                let (w, expansions) = find_witness(&arm, limit, self.cfg.max_step_deg, &self.cfg.witness, floor);
                Ok(HandstandRecord::Witness(WitnessRecord {
                    moves: w.as_ref().map(|w| w.moves.len() - 1),
                    peak_torque: w.as_ref().map(|w| w.peak_torque),
                    expansions,
                }))
            }
            HandstandSpec::Figure { seed } | HandstandSpec::Seed { seed } | HandstandSpec::Sweep { seed, .. } => {
                let cp = self.checkpointed(spec).then_some(checkpoint);
                let (record, _) = run_one(&self.cfg, reference, *seed, cp)?;
                Ok(HandstandRecord::Run(Box::new(record)))
            }
        }
    }

    fn outputs(&self) -> Vec<String> {
        [
            "generations.csv",
            "behaviour.ron",
            "fig6.svg",
            "fig7.svg",
            "runs.csv",
            "seeds.csv",
            "fig7_seeds.svg",
            "sweep.csv",
            "sweep.svg",
            "claims.csv",
        ]
        .map(String::from)
        .to_vec()
    }

    fn write(
        &self,
        specs: &[HandstandSpec],
        records: &[HandstandRecord],
        dir: &Path,
    ) -> Result<Vec<Claim>, ReproError> {
        let arm = Arm::new(&self.cfg.arm);
        let run_of = |want: fn(&HandstandSpec) -> bool| {
            specs
                .iter()
                .zip(records)
                .filter(move |(s, _)| want(s))
                .filter_map(|(_, r)| match r {
                    HandstandRecord::Run(r) => Some(r.as_ref()),
                    HandstandRecord::Witness(_) => None,
                })
        };
        let figure = run_of(|s| matches!(s, HandstandSpec::Figure { .. }))
            .next()
            .ok_or_else(|| ReproError::Other("the run set has no figure run".into()))?;
        write_figure(&arm, figure, dir)?;

        let rows = self.rows(specs, records);
        write_csv(&dir.join("runs.csv"), &rows)?;
        let c = &self.cfg.claims;
        let seed_rows: Vec<SeedRow> = rows
            .iter()
            .filter(|r| r.role == "seed")
            .map(|r| SeedRow::of(r, &judge_row(r, c)))
            .collect();
        write_csv(&dir.join("seeds.csv"), &seed_rows)?;
        let seed_runs: Vec<&[GenerationRecord]> = run_of(|s| matches!(s, HandstandSpec::Seed { .. }))
            .map(|r| r.records.as_slice())
            .collect();
        write_text(
            &dir.join("fig7_seeds.svg"),
            &gain_size_bands(&format!("Fig. 7 across {} seeds", seed_runs.len()), &seed_runs)?,
        )?;

        let mut sweep_rows = Vec::new();
        for (k, reference) in self.cfg.sweep.references.iter().enumerate() {
            let limit = arm.torque_limit(reference);
            let witness = specs.iter().zip(records).find_map(|(s, r)| match (s, r) {
                (HandstandSpec::Witness { reference }, HandstandRecord::Witness(w)) if *reference == k => Some(w),
                _ => None,
            });
            let sweep: Vec<&RunRow> = rows
                .iter()
                .filter(|r| matches!(&specs[r.index], HandstandSpec::Sweep { reference, .. } if *reference == k))
                .collect();
            let successes = sweep.iter().filter(|r| r.success()).count();
            let rate = Rate::wilson(successes, sweep.len());
            let straight = arm.check_move(&arm.hanging(), &arm.handstand(), limit, self.cfg.max_step_deg)
                == super::arm::MoveCheck::Realised;
            sweep_rows.push(SweepRow {
                reference: reference_label(reference),
                torque_limit: limit,
                straight_swing_possible: straight,
                witness_found: witness.is_some_and(|w| w.moves.is_some()),
                witness_moves: witness.and_then(|w| w.moves),
                witness_peak_torque: witness.and_then(|w| w.peak_torque),
                runs: sweep.len(),
                successes,
                rate: rate.rate,
                ci_lo: rate.lo,
                ci_hi: rate.hi,
            });
        }
        write_csv(&dir.join("sweep.csv"), &sweep_rows)?;
        write_text(&dir.join("sweep.svg"), &sweep_figure(&sweep_rows)?)?;
        write_claims(dir, self.judge(&rows)?)
    }

    fn rejudge(&self, dir: &Path) -> Result<Vec<Claim>, ReproError> {
        self.judge(&read_csv(&dir.join("runs.csv"))?)
    }
}

/// The figure run's files: `generations.csv`, `behaviour.ron`, `fig6.svg`, `fig7.svg`.
pub fn write_figure(arm: &Arm, figure: &RunRecord, dir: &Path) -> Result<(), ReproError> {
    let gen_rows: Vec<GenerationRow> = figure.records.iter().map(GenerationRow::from).collect();
    write_csv(&dir.join("generations.csv"), &gen_rows)?;
    write_behaviour(&dir.join("behaviour.ron"), arm, &figure.behaviour)?;
    write_text(&dir.join("fig6.svg"), &fig6(arm, &figure.behaviour)?)?;
    write_text(&dir.join("fig7.svg"), &fig7(&figure.records)?)
}

/// The configuration `opts` asks for (file or built-in, with the seed overrides).
pub fn config(opts: &RunOptions) -> Result<HandstandConfig, ReproError> {
    let mut cfg: HandstandConfig = load_config(opts, "reproductions/handstand/config.ron (built in)", DEFAULT_CONFIG)?;
    if let Some(s) = opts.seed {
        cfg.seed = s;
    }
    if let Some(r) = &opts.seeds {
        cfg.seeds = SeedRange::from_range(r);
    }
    Ok(cfg)
}

/// The plan of a config text (a manifest's or a shard's).
pub fn plan_of(config: &str) -> Result<HandstandPlan, ReproError> {
    Ok(HandstandPlan {
        cfg: crate::config::parse("the recorded handstand config", config)?,
    })
}

/// Runs the reproduction as `opts` says; its claims (none for a shard).
pub fn reproduce(opts: &RunOptions) -> Result<runset::Outcome, ReproError> {
    let plan = HandstandPlan { cfg: config(opts)? };
    runset::execute(&plan, &opts.out, &opts.execution())
}

/// One row of `generations.csv`: the engine's record with the lens's columns.
#[derive(Debug, Serialize)]
pub struct GenerationRow {
    generation: usize,
    gain: f64,
    greedy_gain: f64,
    greedy_goal: bool,
    greedy_steps: usize,
    q_states: usize,
    q_actions: usize,
    q_size: usize,
    steps: u64,
    penalties: u64,
    goal_episodes: u64,
    best_fitness: f64,
    mean_fitness: f64,
    subset_solvable: Option<bool>,
    subset_fewest_moves: Option<u32>,
    subset_reachable: Option<u32>,
    subset_best_tip: Option<f64>,
    lens_checks: Option<u64>,
}

impl From<&GenerationRecord> for GenerationRow {
    fn from(r: &GenerationRecord) -> Self {
        Self {
            generation: r.generation,
            gain: r.gain,
            greedy_gain: r.greedy_gain,
            greedy_goal: r.greedy_goal,
            greedy_steps: r.greedy_steps,
            q_states: r.q_states,
            q_actions: r.q_actions,
            q_size: r.q_size,
            steps: r.steps,
            penalties: r.penalties,
            goal_episodes: r.goal_episodes,
            best_fitness: r.best_fitness,
            mean_fitness: r.mean_fitness,
            subset_solvable: r.subset.map(|d| d.subset_solvable),
            subset_fewest_moves: r.subset.map(|d| d.subset_fewest_moves),
            subset_reachable: r.subset.map(|d| d.subset_reachable),
            subset_best_tip: r.subset.map(|d| d.subset_best_progress),
            lens_checks: r.subset.map(|d| d.lens_checks),
        }
    }
}

/// Per-seed row of `seeds.csv`: verdicts and where the run lost the task.
#[derive(Debug, Serialize)]
struct SeedRow {
    seed: u64,
    first_success: Option<usize>,
    first_solvable: Option<usize>,
    solvable_generations: usize,
    diagnosis: &'static str,
    peak_q_size: usize,
    final_q_size: usize,
    behaviour_moves: usize,
    h1: bool,
    h2: bool,
    h3: bool,
    h4: bool,
    h5: bool,
    h6: bool,
}

impl SeedRow {
    fn of(r: &RunRow, claims: &[Claim]) -> Self {
        let pass = |i: usize| claims.get(i).is_some_and(|c| c.verdict == crate::claims::Verdict::Pass);
        Self {
            seed: r.seed,
            first_success: r.first_success,
            first_solvable: r.first_solvable,
            solvable_generations: r.solvable_generations,
            diagnosis: r.diagnosis.label(),
            peak_q_size: r.peak_q_size,
            final_q_size: r.final_q_size,
            behaviour_moves: r.moves,
            h1: pass(0),
            h2: pass(1),
            h3: pass(2),
            h4: pass(3),
            h5: pass(4),
            h6: pass(5),
        }
    }
}

/// A sweep row of `sweep.csv`.
#[derive(Debug, Serialize)]
struct SweepRow {
    reference: String,
    torque_limit: f64,
    straight_swing_possible: bool,
    witness_found: bool,
    witness_moves: Option<usize>,
    witness_peak_torque: Option<f64>,
    runs: usize,
    successes: usize,
    rate: f64,
    ci_lo: f64,
    ci_hi: f64,
}

/// A short label of a reference pose.
pub fn reference_label(r: &ReferencePose) -> String {
    match r {
        ReferencePose::FirstKHorizontal { k } => format!("first {k} horizontal"),
        ReferencePose::Angles(a) => format!("angles {a:?}"),
        ReferencePose::Limit(t) => format!("limit {t}"),
    }
}

/// One pose of the acquired behaviour, as written to `behaviour.ron`.
#[derive(Debug, Serialize)]
struct Pose {
    levels: Vec<u8>,
    degrees: Vec<f64>,
    tip: [f64; 2],
    max_torque: f64,
}

fn write_behaviour(path: &Path, arm: &Arm, b: &Behaviour) -> Result<(), ReproError> {
    #[derive(Serialize)]
    struct Out<'a> {
        reached_goal: bool,
        penalised: &'a Option<Vec<u8>>,
        poses: Vec<Pose>,
    }
    let poses = b
        .states
        .iter()
        .map(|l| {
            let q = arm.angles(l);
            Pose {
                levels: l.clone(),
                degrees: q.iter().map(|x| (x.to_degrees() * 1e6).round() / 1e6).collect(),
                tip: arm.tip(&q).map(|x| (x * 1e9).round() / 1e9),
                max_torque: (arm.max_abs_torque(&q) * 1e9).round() / 1e9,
            }
        })
        .collect();
    write_ron(
        path,
        &Out {
            reached_goal: b.reached_goal,
            penalised: &b.penalised,
            poses,
        },
    )
}

/// Fig. 6: the poses of the acquired behaviour as stick figures, in order.
pub fn fig6(arm: &Arm, b: &Behaviour) -> Result<String, ReproError> {
    let frames: Vec<Frame> = b
        .states
        .iter()
        .enumerate()
        .map(|(i, l)| Frame {
            label: if i == 0 { "start".into() } else { format!("move {i}") },
            polyline: arm.joint_positions(&arm.angles(l)),
            highlight: None,
        })
        .collect();
    let title = format!(
        "Fig. 6 — acquired behaviour ({})",
        if b.reached_goal {
            "handstand reached"
        } else {
            "goal NOT reached"
        }
    );
    Ok(plot::stick_figures(&title, &frames, frames.len().clamp(1, 6))?)
}

/// Fig. 7: gain and Q-table size against generation, over a band marking the generations
/// whose closed subset was solvable (the lens).
pub fn fig7(records: &[GenerationRecord]) -> Result<String, ReproError> {
    let top = records.iter().map(|r| r.gain).fold(0.0, f64::max).max(0.01);
    let mut band = Band {
        name: "closed subset solvable (lens)".into(),
        x: Vec::new(),
        lo: Vec::new(),
        hi: Vec::new(),
    };
    for r in records {
        let h = if r.subset.is_some_and(|d| d.subset_solvable) {
            top
        } else {
            0.0
        };
        for x in [r.generation as f64 - 0.5, r.generation as f64 + 0.5] {
            band.x.push(x);
            band.lo.push(0.0);
            band.hi.push(h);
        }
    }
    crate::repro::gain_size_chart_over("Fig. 7 — gain and size of the exploration subset", records, &[band])
}

fn sweep_figure(rows: &[SweepRow]) -> Result<String, ReproError> {
    let pts: Vec<[f64; 2]> = rows.iter().map(|r| [r.torque_limit, r.rate]).collect();
    let witness: Vec<[f64; 2]> = rows
        .iter()
        .map(|r| [r.torque_limit, if r.witness_found { 1.0 } else { 0.0 }])
        .collect();
    let band = Band {
        name: "95% Wilson interval".into(),
        x: rows.iter().map(|r| r.torque_limit).collect(),
        lo: rows.iter().map(|r| r.ci_lo).collect(),
        hi: rows.iter().map(|r| r.ci_hi).collect(),
    };
    Ok(plot::xy_chart(
        "Success rate against the torque limit, beside the feasibility witness",
        &Axis {
            label: "torque limit (m g l)".into(),
            range: None,
        },
        &Axis {
            label: "success rate / witness found (1 = yes)".into(),
            range: Some((0.0, 1.05)),
        },
        &[
            Series {
                name: "acquired behaviour reaches the handstand".into(),
                points: pts,
                style: Style::LineWithCircles,
            },
            Series {
                name: "planner finds a realisable handstand".into(),
                points: witness,
                style: Style::Circles,
            },
        ],
        &[band],
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(records: &[(usize, f64, usize)], reached: bool) -> RunRow {
        let recs: Vec<GenerationRecord> = records
            .iter()
            .map(|&(generation, gain, q_size)| GenerationRecord {
                generation,
                gain,
                greedy_gain: 0.0,
                greedy_goal: false,
                greedy_steps: 0,
                q_states: 0,
                q_actions: 0,
                q_size,
                steps: 100,
                penalties: 0,
                goal_episodes: u64::from(gain > 0.0),
                best_fitness: 0.0,
                mean_fitness: 0.0,
                subset: None,
            })
            .collect();
        let cfg = HandstandConfig::default();
        let arm = Arm::new(&cfg.arm);
        let record = RunRecord {
            records: recs,
            behaviour: Behaviour {
                states: vec![arm.hanging()],
                rewards: vec![],
                reached_goal: reached,
                penalised: None,
            },
            moves_realisable: true,
        };
        RunRow::of(0, "figure", 1, 25.5, &record)
    }

    fn verdicts(r: &RunRow) -> Vec<bool> {
        judge_row(r, &ClaimThresholds::default())
            .iter()
            .map(|c| c.verdict == crate::claims::Verdict::Pass)
            .collect()
    }

    #[test]
    fn claims_follow_the_paper_shaped_run() {
        // HS.R4: a run shaped like the paper's Fig. 7 — gain 0 and size 4 000 in generation 1,
        // 9 000 and success in generation 2, then the size falls to 5 000 with the gain kept —
        // passes H1–H5; the behaviour decides H6.
        let r = row(
            &[(1, 0.0, 4000), (2, 0.2, 9000), (3, 0.25, 7000), (4, 0.25, 5000)],
            false,
        );
        assert_eq!(verdicts(&r), [true, true, true, true, true, false]);
    }

    #[test]
    fn claims_fail_when_never_solved() {
        // HS.R5: a run that never reaches the goal fails H3, H4 and H6 and keeps H1.
        let r = row(&[(1, 0.0, 4000), (2, 0.0, 9000), (3, 0.0, 9000)], false);
        assert_eq!(verdicts(&r), [true, true, false, false, true, false]);
    }

    #[test]
    fn the_plan_lists_figure_seeds_witnesses_and_sweep() {
        // HS.R12: run-set order: figure, the seeds of the rates, then per sweep limit its
        // witness and its seeds.
        let cfg: HandstandConfig = crate::config::parse(
            "t",
            "(seeds: (first: 5, count: 2), sweep: (references: [FirstKHorizontal(k: 2)], seeds: 1))",
        )
        .unwrap();
        let plan = HandstandPlan { cfg };
        assert_eq!(
            plan.specs(),
            vec![
                HandstandSpec::Figure { seed: 1000 },
                HandstandSpec::Seed { seed: 5 },
                HandstandSpec::Seed { seed: 6 },
                HandstandSpec::Witness { reference: 0 },
                HandstandSpec::Sweep { reference: 0, seed: 5 },
            ]
        );
    }
}
