//! The claims S1–S4 (spec/snake-task.md), judged from the written rows alone (`runs.csv`,
//! `baseline.csv`, `diagnosis.csv`), so that `qdsega verify` re-judges exactly what the
//! run judged.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::config::{SnakeClaims, SnakeConfig};
use crate::claims::{rate_claims, Claim};
use crate::runs::snake::SeedResult;
use crate::runset::{read_csv, ReproError};

/// S4 over seeds: the median of the seeds' speeds over `best_speed` (`fractions`, one per
/// seed) against `claims.s4_min_fraction`; `ceiling` (m/s), when given, is quoted.
pub fn judge_s4(cfg: &SnakeConfig, fractions: &[f64], best_speed: f64, ceiling: Option<f64>) -> Claim {
    let median = crate::stats::quantile(fractions, 0.5).unwrap_or(f64::NAN);
    let ceiling = ceiling.map_or(String::new(), |c| {
        format!("; best wave cycle of the action set {:.0}%", 100.0 * c / best_speed)
    });
    Claim::new(
        "S4",
        "Fig. 10 (ours: speed)",
        "the winding motion accomplishes the locomotion task",
        format!(
            "median speed {:.0}% of the best undulation ({best_speed:.3} m/s) over {} seeds{ceiling}",
            100.0 * median,
            fractions.len()
        ),
        format!("median ≥ {:.0}%", 100.0 * cfg.claims.s4_min_fraction),
        median >= cfg.claims.s4_min_fraction,
    )
}

/// The summary of one QDSEGA run that `runs.csv` keeps: everything S1–S4 and the rates are
/// judged from ([`judge_row`], [`judge`]), so that `qdsega verify` re-judges
/// from the written rows exactly what the run judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Position in the run set.
    pub index: usize,
    /// What the run is for: `figure` or `seed`.
    pub role: String,
    /// The seed.
    pub seed: u64,
    /// Counted in the rates and S4 (a seed of the rates; the figure run when its seed is
    /// one of them).
    pub rated: bool,
    /// Generations run.
    pub generations: usize,
    /// Gain of the last generation.
    pub final_gain: f64,
    /// Moves simulated while learning.
    pub distinct_moves: usize,
    /// Moves of the re-simulated behaviour.
    pub moves: usize,
    /// Of them, realised in the continuous re-simulation.
    pub realised_moves: usize,
    /// Largest |joint error| at the end of a move of the re-simulation, degrees (0 without
    /// moves).
    pub max_end_error_deg: f64,
    /// Progress toward the goal over the re-simulation, m.
    pub progress_m: f64,
    /// Its simulated time, s.
    pub duration_s: f64,
    /// Fewest sign changes of a joint's desired angle.
    pub fewest_sign_changes: usize,
    /// The greedy rollout ended in a penalty.
    pub penalised: bool,
}

impl RunRow {
    /// The row of `r`.
    pub fn of(index: usize, role: &str, rated: bool, r: &SeedResult) -> Self {
        let p = &r.replay;
        Self {
            index,
            role: role.to_owned(),
            seed: r.seed,
            rated,
            generations: r.records.len(),
            final_gain: r.records.last().map_or(0.0, |x| x.gain),
            distinct_moves: r.distinct_moves,
            moves: p.realised.len(),
            realised_moves: p.realised.iter().filter(|x| **x).count(),
            max_end_error_deg: p.end_error_deg.iter().copied().fold(0.0, f64::max),
            progress_m: p.progress,
            duration_s: p.duration,
            fewest_sign_changes: p.sign_changes.iter().copied().min().unwrap_or(0),
            penalised: r.behaviour.penalised.is_some(),
        }
    }

    /// Speed of the continuous re-simulation toward the goal, m/s.
    pub fn speed(&self) -> f64 {
        self.progress_m / self.duration_s.max(f64::MIN_POSITIVE)
    }
}

/// Claims S1–S3 of one run, judged from its row alone.
pub fn judge_row(row: &RunRow, c: &SnakeClaims) -> Vec<Claim> {
    let max_err = row.max_end_error_deg;
    let moves = row.moves;
    let min_changes = row.fewest_sign_changes;
    vec![
        Claim::new(
            "S1",
            "Fig. 9",
            "joint angles converge to the desired values the upper agent acquired",
            format!("largest end-of-move error {max_err:.3}° over {moves} moves"),
            format!("≤ {}° at the end of every move, ≥ 1 move", c.s1_max_error_deg),
            moves > 0 && max_err <= c.s1_max_error_deg,
        ),
        Claim::new(
            "S2",
            "Fig. 10",
            "a winding motion is realised and the robot gets closer to the goal",
            format!(
                "progress {:.3} m in {:.0} s; fewest sign changes of a joint {min_changes}",
                row.progress_m, row.duration_s
            ),
            format!(
                "progress ≥ {} m and every joint changes sign ≥ {} times",
                c.s2_min_progress, c.s2_min_sign_changes
            ),
            row.progress_m >= c.s2_min_progress && min_changes >= c.s2_min_sign_changes,
        ),
        Claim::new(
            "S3",
            "§7.2",
            "the acquired behaviour consists only of realisable actions",
            format!(
                "{} of {moves} moves realised in the continuous re-simulation{}",
                row.realised_moves,
                if row.penalised {
                    "; the greedy rollout ended in a penalty"
                } else {
                    ""
                }
            ),
            "every move realised, no penalty".into(),
            moves > 0 && row.realised_moves == moves && !row.penalised,
        ),
    ]
}

/// Claims from the summary rows, the best undulation's speed (m/s) and the best wave
/// cycle's continuous progress (m): the figure run's S1–S3, their rates over the rated
/// runs, and S4.
pub fn judge(
    cfg: &SnakeConfig,
    rows: &[RunRow],
    best_speed: f64,
    best_wave_continuous_m: f64,
) -> Result<Vec<Claim>, ReproError> {
    let c = &cfg.claims;
    let figure = match rows.iter().filter(|r| r.role == "figure").collect::<Vec<_>>()[..] {
        [f] if f.seed == cfg.seed => f,
        _ => {
            return Err(ReproError::Other(format!(
                "runs.csv does not hold exactly one figure run of seed {}",
                cfg.seed
            )))
        }
    };
    let rated: Vec<&RunRow> = rows.iter().filter(|r| r.rated).collect();
    let mut seeds: Vec<u64> = rated.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    if seeds != cfg.seeds.seeds() {
        return Err(ReproError::Other(format!(
            "runs.csv: the rated runs are not the config's {} seeds from {}",
            cfg.seeds.count, cfg.seeds.first
        )));
    }
    let mut claims = judge_row(figure, c);
    let per_seed: Vec<Vec<Claim>> = rated.iter().map(|r| judge_row(r, c)).collect();
    let refs: Vec<&[Claim]> = per_seed.iter().map(Vec::as_slice).collect();
    claims.extend(rate_claims(&claims.clone(), &refs, c.min_rate));
    let fractions: Vec<f64> = rated.iter().map(|r| r.speed() / best_speed).collect();
    claims.push(judge_s4(
        cfg,
        &fractions,
        best_speed,
        Some(best_wave_continuous_m / cfg.duration()),
    ));
    Ok(claims)
}

/// Claims S1–S3 on one seed (judged from its summary row, as `runs.csv` keeps it).
pub fn seed_claims(r: &SeedResult, c: &SnakeClaims) -> Vec<Claim> {
    judge_row(&RunRow::of(0, "seed", true, r), c)
}

/// The row of `baseline.csv`: the best undulation and the figure run against it.
#[derive(Debug, Serialize, Deserialize)]
pub struct BaselineRow {
    pub amplitude_deg: f64,
    pub phase_offset_deg: f64,
    pub frequency_rad_s: f64,
    pub speed_m_per_s: f64,
    pub max_tracking_error_deg: f64,
    pub qdsega_speed_m_per_s: f64,
    pub qdsega_fraction_of_best: f64,
}

/// One row of `diagnosis.csv`: where each seed's gait stands (progress over the horizon, m).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DiagnosisRow {
    /// The seed.
    pub seed: u64,
    /// The acquired behaviour executed rest-to-rest (the learner's model).
    pub qdsega_rest_m: f64,
    /// The same behaviour executed continuously (the judged re-simulation).
    pub qdsega_continuous_m: f64,
    /// The best sequence over the final generation's actions (beam, rest-to-rest).
    pub population_beam_rest_m: f64,
    /// Distinct actions of the final generation.
    pub final_actions: usize,
    /// The best wave cycle of the action set, rest-to-rest.
    pub best_wave_rest_m: f64,
    /// The best wave cycle of the action set, continuous.
    pub best_wave_continuous_m: f64,
    /// The best undulation's speed times the behaviour's duration.
    pub best_undulation_m: f64,
}

/// The claims again, from the files in `dir` alone.
pub fn rejudge(cfg: &SnakeConfig, dir: &Path) -> Result<Vec<Claim>, ReproError> {
    let rows: Vec<RunRow> = read_csv(&dir.join("runs.csv"))?;
    let first = |what: &str| ReproError::Other(format!("{}: no row", dir.join(what).display()));
    let baseline: Vec<BaselineRow> = read_csv(&dir.join("baseline.csv"))?;
    let best = baseline.first().ok_or_else(|| first("baseline.csv"))?;
    let diag: Vec<DiagnosisRow> = read_csv(&dir.join("diagnosis.csv"))?;
    let wave = diag.first().ok_or_else(|| first("diagnosis.csv"))?;
    judge(cfg, &rows, best.speed_m_per_s, wave.best_wave_continuous_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(index: usize, role: &str, seed: u64, rated: bool, progress_m: f64) -> RunRow {
        RunRow {
            index,
            role: role.into(),
            seed,
            rated,
            generations: 2,
            final_gain: 0.0,
            distinct_moves: 10,
            moves: 20,
            realised_moves: 20,
            max_end_error_deg: 0.5,
            progress_m,
            duration_s: 20.0,
            fewest_sign_changes: 3,
            penalised: false,
        }
    }

    #[test]
    fn claims_are_judged_from_the_rows_of_the_configs_seeds() {
        // SNT.R13: S1–S3 of the figure row, their rates over the rated rows (the figure row
        // counts when its seed is one of them) and S4's median of speed / best speed; rows
        // whose rated seeds are not the config's, or without the figure run, are refused.
        let cfg: SnakeConfig = crate::config::parse("t", "(seed: 6, seeds: (first: 5, count: 2))").unwrap();
        let rows = [row(0, "figure", 6, true, 2.0), row(1, "seed", 5, true, 0.5)];
        let claims = judge(&cfg, &rows, 0.1, 1.0).unwrap();
        let ids: Vec<&str> = claims.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["S1", "S2", "S3", "S1-rate", "S2-rate", "S3-rate", "S4"]);
        assert!(claims[3].measured.starts_with("2/2"), "{}", claims[3].measured);
        // Speeds 0.1 and 0.025 m/s against 0.1: median 62.5% ≥ 50%.
        assert_eq!(
            claims[6].verdict,
            crate::claims::Verdict::Pass,
            "{}",
            claims[6].measured
        );
        assert!(claims[6].measured.contains("over 2 seeds"), "{}", claims[6].measured);
        let other = [row(0, "figure", 6, true, 2.0), row(1, "seed", 4, true, 0.5)];
        assert!(judge(&cfg, &other, 0.1, 1.0).is_err());
        let no_figure = [row(1, "seed", 5, true, 0.5), row(2, "seed", 6, true, 0.5)];
        assert!(judge(&cfg, &no_figure, 0.1, 1.0).is_err());
    }
}
