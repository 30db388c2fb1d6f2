//! `qdsega reproduce reachable`: the lower agents' torque rule checked independently.
//!
//! 1. Reduced arms (2 and 3 links by default): every configuration, its holdability and the
//!    graph of realisable stepping-motor moves; BFS gives the exact fewest moves from
//!    hanging to handstand. Every configuration is cross-checked by the LP.
//! 2. QDSEGA on the same reduced arms (goal: exactly the handstand configuration), scored
//!    by its acquired behaviour's move count divided by the BFS optimum, over seeds.
//! 3. The 10-link handstand figure run: every configuration it visited, every move of its
//!    acquired behaviour and a seeded sample of its other visited moves are cross-checked
//!    by the LP (all samples of each move). A disagreement fails the run.
//! 4. The SOCP outer bound of the holdable tips of the 10-link arm; every holdable pose
//!    sampled and every pose of the acquired behaviour must lie inside it.
//!
//! Outputs under `<out>/reachable/`: `summary.ron`, `reduced.csv`, `reachable.svg`,
//! `claims.csv`.

use std::collections::BTreeSet;
use std::time::Instant;

use rand::seq::IteratorRandom;
use rand::Rng as _;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::graph::{cross_check_configs, explore, reduced_limit};
use super::lp::{cross_check_move, cross_check_pose, CrossCheck};
use super::socp::{inside, tip_bound, BoundPoint};
use crate::claims::Claim;
use crate::config::{at_least, in_closed, RangeError, Validate};
use crate::engine::{Qdsega, QdsegaParams};
use crate::handstand::arm::{Arm, ArmParams};
use crate::handstand::body::{ArmBody, Handstand, TaskParams};
use crate::handstand::repro::{self as hs, HandstandConfig};
use crate::plot;
use crate::repro::{load_config, write_claims, write_csv, write_ron, write_text, ReproError, RunOptions, SeedRange};
use crate::rng;

/// The embedded default configuration.
pub const DEFAULT_CONFIG: &str = include_str!("../../reproductions/reachable/config.ron");
const NAME: &str = "reachable";

/// One reduced arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reduced {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l; `None` = the reduced-arm rule (first round(3n/10) links
    /// horizontal, spec/reachable.md).
    pub limit: Option<f64>,
}

/// Configuration of the reachable reproduction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReachableConfig {
    /// Largest angle between checked samples of a move, degrees.
    pub max_step_deg: f64,
    /// The reduced arms.
    pub reduced: Vec<Reduced>,
    /// QDSEGA on the reduced arms.
    pub qdsega: QdsegaParams,
    /// Seeds for QDSEGA on each reduced arm.
    pub seeds: SeedRange,
    /// Visited 10-link moves cross-checked besides those of the acquired behaviour
    /// (seeded sample; `None` = every visited move, several minutes).
    pub move_sample: Option<usize>,
    /// Directions of the SOCP bound.
    pub directions: usize,
    /// Random holdable 10-link poses tested against the bound.
    pub tip_samples: usize,
    /// Seed of the samples.
    pub sample_seed: u64,
    /// Claim: QDSEGA's success rate on each reduced arm at least this.
    pub min_success_rate: f64,
    /// Claim: median (moves / optimum) over successful seeds at most this.
    pub max_median_ratio: f64,
}

impl Default for ReachableConfig {
    fn default() -> Self {
        Self {
            max_step_deg: 1.0,
            reduced: vec![
                Reduced {
                    n_links: 2,
                    limit: Some(1.6),
                },
                Reduced {
                    n_links: 3,
                    limit: None,
                },
            ],
            qdsega: QdsegaParams::default(),
            seeds: SeedRange { first: 1, count: 10 },
            move_sample: Some(300),
            directions: 180,
            tip_samples: 2000,
            sample_seed: 1,
            min_success_rate: 0.5,
            max_median_ratio: 2.0,
        }
    }
}

impl Validate for ReachableConfig {
    fn validate(&self) -> Result<(), RangeError> {
        in_closed("max_step_deg", self.max_step_deg, f64::MIN_POSITIVE, 1.0)?;
        for (i, r) in self.reduced.iter().enumerate() {
            crate::config::require(
                (1..=4).contains(&r.n_links),
                &format!("reduced[{i}].n_links"),
                r.n_links,
                "in 1..=4",
            )?;
            if let Some(l) = r.limit {
                crate::config::positive(&format!("reduced[{i}].limit"), l)?;
            }
        }
        self.qdsega.validate().map_err(|e| e.within("qdsega"))?;
        at_least("seeds.count", self.seeds.count, 1)?;
        at_least("directions", self.directions, 3)?;
        in_closed("min_success_rate", self.min_success_rate, 0.0, 1.0)?;
        crate::config::require(
            self.max_median_ratio >= 1.0,
            "max_median_ratio",
            self.max_median_ratio,
            ">= 1",
        )
    }
}

/// One reduced arm's results (a row of `reduced.csv`).
#[derive(Debug, Clone, Serialize)]
pub struct ReducedRow {
    /// Links.
    pub n_links: usize,
    /// Torque limit, m g l.
    pub limit: f64,
    /// Configurations.
    pub configs: usize,
    /// Holdable configurations.
    pub holdable: usize,
    /// Reachable from hanging.
    pub reachable: usize,
    /// BFS fewest moves, if reachable.
    pub optimum: Option<usize>,
    /// QDSEGA seeds whose acquired behaviour reached the handstand.
    pub qdsega_successes: usize,
    /// QDSEGA seeds run.
    pub qdsega_runs: usize,
    /// Median over successful seeds of moves / optimum.
    pub median_ratio: Option<f64>,
    /// LP cross-check of every configuration: poses, disagreements, unresolved.
    pub lp_poses: u64,
    /// Disagreements.
    pub lp_disagreements: usize,
    /// Unresolved LPs.
    pub lp_unresolved: u64,
}

/// Everything measured (`summary.ron`).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Reduced arms.
    pub reduced: Vec<ReducedRow>,
    /// LP cross-check of the 10-link handstand run.
    pub handstand_cross_check: CrossCheck,
    /// Distinct configurations and moves the handstand run visited, and moves checked.
    pub handstand_visited: (usize, usize, usize),
    /// SOCP bound.
    pub bound: Vec<BoundPoint>,
    /// Poses tested against the bound, and how many were outside.
    pub bound_tested: (usize, usize),
}

/// Runs the reproduction.
pub fn reproduce(opts: &RunOptions) -> Result<Vec<Claim>, ReproError> {
    let started = Instant::now();
    let mut cfg: ReachableConfig = load_config(opts, "reproductions/reachable/config.ron (built in)", DEFAULT_CONFIG)?;
    if let Some(r) = &opts.seeds {
        cfg.seeds = SeedRange::from_range(r);
    }
    let dir = opts.dir(NAME);
    let bad = |e: &dyn std::fmt::Display| ReproError::Other(e.to_string());

    // 1–2. Reduced arms: BFS, LP over every configuration, QDSEGA against the optimum.
    let mut rows = Vec::new();
    for r in &cfg.reduced {
        let arm = Arm::new(&ArmParams::with_links(r.n_links));
        let limit = r.limit.unwrap_or_else(|| reduced_limit(&arm));
        let set = explore(&arm, limit, cfg.max_step_deg).map_err(|e| bad(&e))?;
        let tally = cross_check_configs(&arm, limit).map_err(|e| bad(&e))?;
        let seeds = cfg.seeds.seeds();
        let moves: Vec<Option<usize>> = seeds
            .par_iter()
            .map(|&seed| {
                let body = ArmBody::new(arm.clone(), limit, cfg.max_step_deg);
                // The BFS goal is the handstand configuration itself: tip at full height.
                let task = Handstand::new(
                    arm.clone(),
                    TaskParams {
                        goal_height: 1.0,
                        ..TaskParams::default()
                    },
                    cfg.qdsega.learning.gamma,
                );
                let mut q = Qdsega::new(body, task, cfg.qdsega.clone(), seed);
                let last = q.run(&mut []).ok().flatten()?;
                let b = last.behaviour;
                (b.reached_goal && b.penalised.is_none()).then(|| b.states.len() - 1)
            })
            .collect();
        let ratios: Vec<f64> = match set.optimum {
            Some(opt) if opt > 0 => moves.iter().flatten().map(|&m| m as f64 / opt as f64).collect(),
            _ => Vec::new(),
        };
        rows.push(ReducedRow {
            n_links: r.n_links,
            limit,
            configs: set.configs,
            holdable: set.holdable_count,
            reachable: set.reachable,
            optimum: set.optimum,
            qdsega_successes: moves.iter().flatten().count(),
            qdsega_runs: moves.len(),
            median_ratio: crate::stats::quantile(&ratios, 0.5),
            lp_poses: tally.poses,
            lp_disagreements: tally.disagreements.len(),
            lp_unresolved: tally.unresolved,
        });
    }
    write_csv(&dir.join("reduced.csv"), &rows)?;

    // 3. The 10-link handstand figure run, cross-checked.
    let hcfg: HandstandConfig = hs::config(&RunOptions {
        config: None,
        ..opts.clone()
    })?;
    let (run, body) = crate::handstand::run::run_one(&hcfg, &hcfg.reference, hcfg.seed, None)?;
    let arm = body.arm.clone();
    let limit = body.limit;
    let visited = body.visited();
    let configs: BTreeSet<&Vec<u8>> = visited.keys().flat_map(|(a, b)| [a, b]).collect();
    let mut tally = CrossCheck::default();
    for c in &configs {
        cross_check_pose(&arm, &arm.angles(c), limit, &mut tally);
    }
    let mut moves: Vec<(Vec<u8>, Vec<u8>)> = run
        .behaviour
        .states
        .windows(2)
        .map(|w| (w[0].clone(), w[1].clone()))
        .collect();
    let others = visited.keys().filter(|k| !moves.contains(k));
    let mut sample_rng = rng::stream(cfg.sample_seed, 0);
    let chosen: Vec<&(Vec<u8>, Vec<u8>)> = match cfg.move_sample {
        Some(n) => others.choose_multiple(&mut sample_rng, n),
        None => others.collect(),
    };
    moves.extend(chosen.into_iter().cloned());
    let parts: Vec<CrossCheck> = moves
        .par_iter()
        .map(|(a, b)| {
            let mut t = CrossCheck::default();
            cross_check_move(&arm, a, b, limit, cfg.max_step_deg, &mut t);
            t
        })
        .collect();
    for p in parts {
        tally.merge(p);
    }

    // 4. SOCP outer bound, holdable samples, and the behaviour's tip path.
    let bound = tip_bound(&arm, limit, cfg.directions).map_err(|e| bad(&e))?;
    let mut samples = Vec::new();
    let mut tries = 0usize;
    while samples.len() < cfg.tip_samples && tries < cfg.tip_samples * 1000 {
        tries += 1;
        let c: Vec<u8> = (0..arm.n_links())
            .map(|_| sample_rng.random_range(0..arm.levels() as u8))
            .collect();
        let q = arm.angles(&c);
        if arm.holds(&q, limit) {
            samples.push(arm.tip(&q));
        }
    }
    let path: Vec<[f64; 2]> = run
        .behaviour
        .states
        .windows(2)
        .flat_map(|w| arm.move_samples(&w[0], &w[1], cfg.max_step_deg))
        .map(|q| arm.tip(&q))
        .collect();
    let tested: Vec<[f64; 2]> = samples.iter().chain(&path).copied().collect();
    let outside = tested.iter().filter(|p| !inside(&bound, **p, 1e-6)).count();
    write_text(&dir.join("reachable.svg"), &figure(&bound, &samples, &path, limit)?)?;

    let summary = Summary {
        reduced: rows.clone(),
        handstand_cross_check: tally.clone(),
        handstand_visited: (configs.len(), visited.len(), moves.len()),
        bound: bound.clone(),
        bound_tested: (tested.len(), outside),
    };
    write_ron(&dir.join("summary.ron"), &summary)?;

    // Claims.
    let reduced_lp_bad: usize = rows.iter().map(|r| r.lp_disagreements + r.lp_unresolved as usize).sum();
    let reduced_poses: u64 = rows.iter().map(|r| r.lp_poses).sum();
    let mut claims = vec![
        Claim::new(
            "R1",
            "§4.3, §6.1",
            "lower agents reject exactly the desired states the actuators cannot hold",
            format!(
                "{} poses checked by LP ({} reduced-arm configurations, {} 10-link poses of {} configurations and {} moves): {} disagreements, {} unresolved",
                reduced_poses + tally.poses,
                reduced_poses,
                tally.poses,
                configs.len(),
                moves.len(),
                reduced_lp_bad + tally.disagreements.len(),
                tally.unresolved
            ),
            "0 disagreements, 0 unresolved".into(),
            reduced_lp_bad == 0 && tally.is_clean(),
        ),
        Claim::new(
            "R2",
            "§6.1",
            "the torque limit bounds where the arm can hold its tip",
            format!("{} of {} accepted poses outside the SOCP bound ({} directions)", outside, tested.len(), cfg.directions),
            "0 outside (tolerance 1e-6)".into(),
            outside == 0 && !tested.is_empty(),
        ),
    ];
    for r in &rows {
        claims.push(Claim::new(
            &format!("R3-{}", r.n_links),
            "§6.1",
            "actuators too weak to swing the straight arm up, yet the handstand is possible",
            format!(
                "{}-link arm, limit {:.4}: fewest moves {}",
                r.n_links,
                r.limit,
                r.optimum.map_or("none (unreachable)".into(), |o| o.to_string())
            ),
            "fewest moves exists and is ≥ 2".into(),
            r.optimum.is_some_and(|o| o >= 2),
        ));
        let rate = r.qdsega_successes as f64 / r.qdsega_runs as f64;
        claims.push(Claim::new(
            &format!("R4-{}", r.n_links),
            "Fig. 6 (ours: quality)",
            "QDSEGA acquires a handstand behaviour of realisable moves",
            format!(
                "{}/{} seeds reach the handstand; median moves/optimum {}",
                r.qdsega_successes,
                r.qdsega_runs,
                r.median_ratio.map_or("-".into(), |m| format!("{m:.2}"))
            ),
            format!(
                "success rate ≥ {}, median ratio ≤ {}",
                cfg.min_success_rate, cfg.max_median_ratio
            ),
            rate >= cfg.min_success_rate && r.median_ratio.is_some_and(|m| m <= cfg.max_median_ratio),
        ));
    }
    let claims = write_claims(&dir, claims)?;
    if !opts.quiet {
        eprintln!(
            "reachable: {} reduced arms, {} LP poses, bound of {} directions, {} tips tested; total {:.2} s",
            rows.len(),
            reduced_poses + tally.poses,
            cfg.directions,
            tested.len(),
            started.elapsed().as_secs_f64()
        );
    }
    if !(reduced_lp_bad == 0 && tally.disagreements.is_empty()) {
        return Err(ReproError::CrossCheck(format!(
            "the LP and the lower agents disagree on {} poses (see {})",
            reduced_lp_bad + tally.disagreements.len(),
            dir.join("summary.ron").display()
        )));
    }
    Ok(claims)
}

/// The bound polygon (intersections of consecutive support lines), holdable tips and the
/// acquired behaviour's tip path.
fn figure(bound: &[BoundPoint], samples: &[[f64; 2]], path: &[[f64; 2]], limit: f64) -> Result<String, ReproError> {
    let n = bound.len();
    let polygon: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let (a, b) = (&bound[i], &bound[(i + 1) % n]);
            let det = a.d[0] * b.d[1] - a.d[1] * b.d[0];
            if det.abs() < 1e-12 {
                a.tip
            } else {
                [(a.h * b.d[1] - b.h * a.d[1]) / det, (a.d[0] * b.h - b.d[0] * a.h) / det]
            }
        })
        .collect();
    Ok(plot::plane(
        &format!("10-link tips, |τ| ≤ {limit} m g l: SOCP bound, holdable samples, acquired path"),
        &[],
        path,
        &[("base".into(), [0.0, 0.0])],
        Some(&polygon),
        samples,
    )?)
}
