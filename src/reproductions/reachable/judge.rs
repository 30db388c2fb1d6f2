//! The claims R1–R5 (spec/reachable.md), judged from `summary.ron` alone: what every run
//! measured, summarised.

use std::path::Path;

use super::config::ReachableConfig;
use super::error::ReachableError;
use super::rows::Summary;
use crate::runs::reduced::SeedTally;
use qdsega_runset::claims::Claim;
use qdsega_runset::ReproError;

/// Claims from the summary alone.
pub fn judge(cfg: &ReachableConfig, s: &Summary) -> Vec<Claim> {
    let reduced_lp_bad: usize = s
        .reduced
        .iter()
        .map(|r| r.lp_disagreements + r.lp_unresolved as usize)
        .sum();
    let reduced_poses: u64 = s.reduced.iter().map(|r| r.lp_poses).sum();
    let t = &s.handstand_cross_check;
    let (configs, _, moves) = s.handstand_visited;
    let (tested, outside) = s.bound_tested;
    let mut claims = vec![
        Claim::new(
            "R1",
            "§4.3, §6.1",
            "lower agents reject exactly the desired states the actuators cannot hold",
            format!(
                "{} poses checked by LP ({} reduced-arm configurations, {} 10-link poses of {} configurations and {} moves): {} disagreements, {} unresolved",
                reduced_poses + t.poses,
                reduced_poses,
                t.poses,
                configs,
                moves,
                reduced_lp_bad + t.disagreements.len(),
                t.unresolved
            ),
            "0 disagreements, 0 unresolved".into(),
            reduced_lp_bad == 0 && t.is_clean(),
        ),
        Claim::new(
            "R2",
            "§6.1",
            "the torque limit bounds where the arm can hold its tip",
            format!(
                "{outside} of {tested} accepted poses outside the SOCP bound ({} directions)",
                s.bound.len()
            ),
            "0 outside (tolerance 1e-6)".into(),
            outside == 0 && tested > 0,
        ),
    ];
    for r in &s.reduced {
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
        // Judged from the per-seed records, not from the row's aggregates.
        let t = SeedTally::of(s.reduced_seeds.iter().filter(|x| x.n_links == r.n_links), r.optimum);
        let (successes, median_ratio) = (t.successes, t.median_ratio);
        let rate = successes as f64 / t.runs.max(1) as f64;
        claims.push(Claim::new(
            &format!("R4-{}", r.n_links),
            "Fig. 6 (ours: quality)",
            "QDSEGA acquires a handstand behaviour of realisable moves",
            format!(
                "{successes}/{} seeds reach the handstand; median moves/optimum {}",
                t.runs,
                median_ratio.map_or("-".into(), |m| format!("{m:.2}"))
            ),
            format!(
                "success rate ≥ {}, median ratio ≤ {}",
                cfg.min_success_rate, cfg.max_median_ratio
            ),
            rate >= cfg.min_success_rate && median_ratio.is_some_and(|m| m <= cfg.max_median_ratio),
        ));
    }
    let w = &s.witness;
    claims.push(Claim::new(
        "R5",
        "§6.1",
        "a realisable handstand exists at the paper's limit",
        match (w.moves, w.peak_torque) {
            (Some(m), Some(p)) => format!(
                "witness of {m} moves at {:.4} m g l: peak torque {p:.4}, every move realised: {}; LP on {} samples: {} disagreements, {} unresolved",
                w.limit, w.realised, w.lp_poses, w.lp_disagreements, w.lp_unresolved
            ),
            _ => format!("no witness found at {:.4} m g l", w.limit),
        },
        "a witness, every sample within the limit, 0 LP disagreements".into(),
        w.found
            && w.realised
            && w.peak_torque.is_some_and(|p| p <= w.limit * (1.0 + qdsega_robots::handstand::arm::LIMIT_REL_TOL))
            && w.lp_disagreements == 0
            && w.lp_unresolved == 0
            && w.lp_poses > 0,
    ));
    claims
}

/// The claims again, from `summary.ron` in `dir` alone.
pub fn rejudge(cfg: &ReachableConfig, dir: &Path) -> Result<Vec<Claim>, ReproError> {
    let path = dir.join("summary.ron");
    let text = qdsega::io::read_text(&path)?;
    let s: Summary =
        ron::from_str(&text).map_err(|source| ReproError::domain(ReachableError::Unreadable { path, source }))?;
    Ok(judge(cfg, &s))
}
