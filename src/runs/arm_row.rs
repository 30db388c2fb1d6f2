//! One QDSEGA run of the arm summarised ([`ArmRunRow`]: a row of the handstand's and the
//! study's `runs.csv`) and its claims H1–H6 under the handstand's thresholds
//! ([`arm_claims`], spec/handstand.md), judged from the row alone so that `qdsega verify`
//! re-judges them from the written rows.

use serde::{Deserialize, Serialize};

use super::arm::{first_success, ArmRecord};
use super::arm_config::ClaimThresholds;
use qdsega::engine::{GenerationRecord, RunDiagnosis};
use qdsega::math;
use qdsega_runset::claims::{Claim, Verdict};

/// The summary of one QDSEGA run of the arm that `runs.csv` keeps (the handstand's and the
/// study's): everything its claims are judged from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmRunRow {
    /// Position in the run set.
    pub index: usize,
    /// What the run is for (`figure`, `seed`, `sweep`, or a study arm's name).
    pub role: String,
    /// The seed.
    pub seed: u64,
    /// Torque limit, m g l.
    pub limit: f64,
    /// Generations run.
    pub generations: usize,
    /// Generation 1: gain.
    pub first_gain: f64,
    /// Generation 1: episodes that reached the goal.
    pub first_goal_episodes: u64,
    /// Generation 1: Q-table size.
    pub first_q_size: usize,
    /// First generation with a goal episode.
    pub first_success: Option<usize>,
    /// Largest Q-table before the first success (all generations if none).
    pub peak_before_success: usize,
    /// Largest Q-table.
    pub peak_q_size: usize,
    /// Last Q-table.
    pub final_q_size: usize,
    /// Largest gain.
    pub max_gain: f64,
    /// Mean gain of the generations after the first success.
    pub mean_gain_after: Option<f64>,
    /// The final greedy behaviour reaches the goal.
    pub reached_goal: bool,
    /// It ended in a penalty.
    pub penalised: bool,
    /// Its moves.
    pub moves: usize,
    /// Its moves re-checked from scratch are all realised.
    pub moves_realisable: bool,
    /// First generation whose closed subset was solvable (the lens).
    pub first_solvable: Option<usize>,
    /// Generations whose subset was solvable.
    pub solvable_generations: usize,
    /// Generations whose greedy behaviour reached the goal.
    pub greedy_goal_generations: usize,
    /// Where the run lost the task ([`RunDiagnosis`]).
    pub diagnosis: RunDiagnosis,
    /// Learning steps taken over the run (a move the lower agents try counts as one).
    pub learning_steps: u64,
    /// Move tests the lens asked (not learning steps).
    pub lens_checks: u64,
}

impl ArmRunRow {
    /// The row of `record`.
    pub fn of(index: usize, role: &str, seed: u64, limit: f64, record: &ArmRecord) -> Self {
        let r = &record.records;
        let first = r.first();
        let success = first_success(r);
        let upto = success.unwrap_or(r.len());
        let after: Vec<f64> = success.map_or(Vec::new(), |g| {
            r.iter().filter(|x| x.generation > g).map(|x| x.gain).collect()
        });
        let solvable = |x: &GenerationRecord| x.subset.is_some_and(|d| d.subset_solvable);
        let per_gen: Vec<(bool, bool)> = r.iter().map(|x| (solvable(x), x.greedy_goal)).collect();
        let b = &record.behaviour;
        Self {
            index,
            role: role.to_owned(),
            seed,
            limit,
            generations: r.len(),
            first_gain: first.map_or(0.0, |x| x.gain),
            first_goal_episodes: first.map_or(0, |x| x.goal_episodes),
            first_q_size: first.map_or(0, |x| x.q_size),
            first_success: success,
            peak_before_success: r[..upto].iter().map(|x| x.q_size).max().unwrap_or(0),
            peak_q_size: r.iter().map(|x| x.q_size).max().unwrap_or(0),
            final_q_size: r.last().map_or(0, |x| x.q_size),
            max_gain: r.iter().map(|x| x.gain).fold(0.0, f64::max),
            mean_gain_after: (!after.is_empty()).then(|| after.iter().sum::<f64>() / after.len() as f64),
            reached_goal: b.reached_goal,
            penalised: b.penalised.is_some(),
            moves: b.states.len().saturating_sub(1),
            moves_realisable: record.moves_realisable,
            first_solvable: r.iter().find(|x| solvable(x)).map(|x| x.generation),
            solvable_generations: r.iter().filter(|x| solvable(x)).count(),
            greedy_goal_generations: r.iter().filter(|x| x.greedy_goal).count(),
            diagnosis: RunDiagnosis::of(&per_gen),
            learning_steps: r.iter().map(|x| x.steps).sum(),
            lens_checks: r.iter().filter_map(|x| x.subset.map(|d| d.lens_checks)).sum(),
        }
    }

    /// H6's test: the acquired behaviour reaches the goal with realisable moves only.
    pub fn success(&self) -> bool {
        self.reached_goal && !self.penalised && self.moves_realisable
    }
}

/// Claims H1–H6 of one run, judged from its row alone (spec/handstand.md).
pub fn arm_claims(row: &ArmRunRow, c: &ClaimThresholds) -> Vec<Claim> {
    let mut out = Vec::new();
    out.push(Claim::new(
        "H1",
        "Fig. 7",
        "first generation: gain 0, the task is not realised",
        format!("gain {:.4}, {} goal episodes", row.first_gain, row.first_goal_episodes),
        "gain = 0 and no goal episode".into(),
        row.first_gain == 0.0 && row.first_goal_episodes == 0,
    ));
    let upto = row.first_success.unwrap_or(row.generations);
    let growth = row.peak_before_success as f64 / row.first_q_size.max(1) as f64;
    out.push(Claim::new(
        "H2",
        "Fig. 7",
        "the Q-table grows while the gain is 0",
        format!(
            "{} → {} (×{growth:.2}) by generation {upto}",
            row.first_q_size, row.peak_before_success
        ),
        format!("growth ≥ ×{}", c.h2_min_growth),
        growth >= c.h2_min_growth,
    ));
    out.push(Claim::new(
        "H3",
        "Fig. 7",
        "the task is realised by the 2nd generation",
        row.first_success.map_or("never".into(), |g| format!("generation {g}")),
        format!("≤ generation {}", c.h3_latest_generation),
        row.first_success.is_some_and(|g| g <= c.h3_latest_generation),
    ));
    let size_ratio = row.final_q_size as f64 / row.peak_q_size.max(1) as f64;
    let mean_after = row.mean_gain_after.unwrap_or(0.0);
    let gain_ratio = if row.max_gain > 0.0 {
        mean_after / row.max_gain
    } else {
        0.0
    };
    out.push(Claim::new(
        "H4",
        "Fig. 7",
        "after the 3rd generation the Q-table shrinks while the gain stays high",
        format!("final/peak size {size_ratio:.2}; mean gain after first success / max gain {gain_ratio:.2}"),
        format!(
            "size ratio ≤ {}, gain ratio ≥ {}",
            c.h4_max_final_size_ratio, c.h4_min_gain_ratio
        ),
        row.first_success.is_some() && size_ratio <= c.h4_max_final_size_ratio && gain_ratio >= c.h4_min_gain_ratio,
    ));
    let (lo, hi) = c.h5_size_range;
    out.push(Claim::new(
        "H5",
        "§6.3",
        "the largest Q-table is about 10 000 entries, against 19^20 in all",
        format!(
            "{} entries ({:.1e} of 19^20)",
            row.peak_q_size,
            row.peak_q_size as f64 / math::pow(19.0, 20.0)
        ),
        format!("in [{lo}, {hi}]"),
        (lo..=hi).contains(&(row.peak_q_size as f64)),
    ));
    out.push(Claim::new(
        "H6",
        "Fig. 6",
        "the acquired behaviour reaches the handstand using only realisable moves",
        format!(
            "{} in {} moves; all moves realisable: {}",
            if row.reached_goal {
                "reaches the goal"
            } else {
                "does not reach the goal"
            },
            row.moves,
            row.moves_realisable && !row.penalised
        ),
        "goal reached, every move within the torque limit".into(),
        row.success(),
    ));
    out
}

/// Whether each of H1–H6 passes for `row` ([`arm_claims`]' verdicts).
pub fn arm_verdicts(row: &ArmRunRow, c: &ClaimThresholds) -> [bool; 6] {
    let claims = arm_claims(row, c);
    std::array::from_fn(|i| claims.get(i).is_some_and(|x| x.verdict == Verdict::Pass))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::arm_config::HandstandConfig;

    fn row(records: &[(usize, f64, usize)], reached: bool) -> ArmRunRow {
        let recs: Vec<GenerationRecord> = records
            .iter()
            .map(|&(generation, gain, q_size)| {
                crate::runs::arm::test_generation(generation, gain, q_size, u64::from(gain > 0.0))
            })
            .collect();
        let cfg = HandstandConfig::default();
        let arm = qdsega_robots::handstand::arm::Arm::new(&cfg.arm);
        let record = ArmRecord {
            records: recs,
            behaviour: qdsega::engine::Behaviour {
                states: vec![arm.hanging()],
                rewards: vec![],
                reached_goal: reached,
                penalised: None,
            },
            moves_realisable: true,
        };
        ArmRunRow::of(0, "figure", 1, 25.5, &record)
    }

    fn verdicts(r: &ArmRunRow) -> [bool; 6] {
        arm_verdicts(r, &ClaimThresholds::default())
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
}
