//! The rows of the snake's files, what the writer writes and the judge reads back:
//! `runs.csv` ([`SnakeRunSummary`], one per QDSEGA run: everything S1–S4 and the rates are
//! judged from), `seeds.csv` and `seeds-r2.csv` ([`SnakeSeedRow`]), `baseline.csv`
//! ([`BaselineRow`]), `cycles.csv` ([`WaveCycleRow`]), `diagnosis.csv` ([`DiagnosisRow`]),
//! `rules.csv` ([`RuleCeilingRow`]) and `diagnosis.ron` ([`DiagnosisSummary`]).

use serde::{Deserialize, Serialize};

use crate::runs::snake::SeedResult;
use qdsega_robots::snake::diagnosis::{BeamResult, WaveResult};
use qdsega_robots::snake::lower::Realisation;

/// The summary of one QDSEGA run that `runs.csv` keeps: everything S1–S4 and the rates are
/// judged from, so that `qdsega verify` re-judges from the written rows exactly what the
/// run judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnakeRunSummary {
    /// Position in the run set.
    pub index: usize,
    /// What the run is for: `figure`, `seed` or `round2` (a held-out seed of `round2`).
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

impl SnakeRunSummary {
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

/// One row of `seeds.csv` (and `seeds-r2.csv`).
#[derive(Debug, Clone, Serialize)]
pub struct SnakeSeedRow {
    /// The seed.
    pub seed: u64,
    /// Moves simulated while learning.
    pub distinct_moves: usize,
    /// Gain of the last generation.
    pub final_gain: f64,
    /// Progress of the continuous re-simulation, m.
    pub progress_m: f64,
    /// Its speed, m/s.
    pub speed_m_per_s: f64,
    /// Speed over the best undulation's.
    pub fraction_of_best_undulation: f64,
    /// Fewest sign changes of a joint's desired angle.
    pub fewest_sign_changes: usize,
    /// S1 on this seed.
    pub s1: bool,
    /// S2 on this seed.
    pub s2: bool,
    /// S3 on this seed.
    pub s3: bool,
}

/// The row of `baseline.csv`: the best undulation and the figure run against it.
#[derive(Debug, Serialize, Deserialize)]
pub struct BaselineRow {
    /// Amplitude of the best undulation of the grid, degrees.
    pub amplitude_deg: f64,
    /// Its phase offset between neighbouring joints, degrees.
    pub phase_offset_deg: f64,
    /// Its angular frequency, rad/s.
    pub frequency_rad_s: f64,
    /// Its speed toward the goal direction after the transient, m/s.
    pub speed_m_per_s: f64,
    /// Its largest joint tracking error after the transient, degrees.
    pub max_tracking_error_deg: f64,
    /// Speed of the figure run's acquired behaviour, re-simulated continuously, m/s.
    pub qdsega_speed_m_per_s: f64,
    /// That speed as a share of the best undulation's.
    pub qdsega_fraction_of_best: f64,
}

/// One row of `cycles.csv`: one wave cycle of the action set in both executions.
#[derive(Debug, Clone, Serialize)]
pub struct WaveCycleRow {
    /// Moves per cycle.
    pub period: usize,
    /// Amplitude, degrees.
    pub amplitude_deg: f64,
    /// Phase offset between neighbouring joints, degrees.
    pub phase_deg: f64,
    /// Direction of travel of the wave, ±1.
    pub direction: i8,
    /// Progress rest-to-rest, m.
    pub rest_progress_m: f64,
    /// Moves realised rest-to-rest.
    pub rest_realised: usize,
    /// Progress continuously (the best `continuous_top` only), m.
    pub continuous_progress_m: Option<f64>,
    /// Moves realised continuously.
    pub continuous_realised: Option<usize>,
}

/// One row of `diagnosis.csv`: where each seed's gait stands under one realisation rule
/// (progress over the horizon, m). The seeds of the rates under rule (a) come first
/// (`round` 1); then every held-out seed of `round2` under every rule of `round2.rules`
/// (`round` 2).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DiagnosisRow {
    /// 1: a seed of the rates; 2: a held-out seed of `round2`.
    pub round: u8,
    /// The realisation rule the row's executions are judged under ([`rule_name`]).
    pub rule: String,
    /// The seed.
    pub seed: u64,
    /// The acquired behaviour executed on the rule's reset model (under rule (a): the
    /// learner's own model).
    pub qdsega_rest_m: f64,
    /// The same behaviour executed continuously under the rule (under the config's rule:
    /// the judged re-simulation).
    pub qdsega_continuous_m: f64,
    /// The best sequence over the final generation's actions (beam on the reset model; the
    /// config's rule only, NaN under the others).
    pub population_beam_rest_m: f64,
    /// Distinct actions of the final generation.
    pub final_actions: usize,
    /// The best wave cycle of the action set on the rule's reset model.
    pub best_wave_rest_m: f64,
    /// The best wave cycle of the action set, continuous under the rule.
    pub best_wave_continuous_m: f64,
    /// S4's denominator for the row's seeds, times the behaviour's duration: for the seeds
    /// of the rates the best unconstrained undulation (S4), for the held-out seeds the best
    /// undulation under the row's rule (S4-r2 on the config's rule's rows).
    pub best_undulation_m: f64,
    /// The best undulation sampled as moves and realised under the row's rule, times the
    /// duration (NaN without the diagnosis under the rule).
    pub undulation_rule_m: f64,
    /// The best unconstrained undulation (continuous reference, no verdict), times the
    /// duration.
    pub undulation_free_m: f64,
}

/// One row of `rules.csv`: what caps the gait under one realisation rule, as the
/// reproduction measures it (the wave search's reset pre-screen, the best 40 continuously).
#[derive(Debug, Clone, Serialize)]
pub struct RuleCeilingRow {
    /// The rule ([`rule_name`]).
    pub rule: String,
    /// The best wave cycle on the rule's reset model, m.
    pub best_wave_rest_m: f64,
    /// The best wave cycle continuously under the rule, m.
    pub best_wave_continuous_m: f64,
    /// Its speed, m/s.
    pub best_wave_m_per_s: f64,
    /// That wave cycle: period, amplitude, phase offset, direction.
    pub best_wave: String,
    /// The best undulation under the rule, m/s.
    pub undulation_rule_m_per_s: f64,
    /// That undulation: amplitude, phase offset, frequency.
    pub undulation_rule: String,
    /// Gaits of the grid whose every sampled move is realised under the rule.
    pub undulations_realised: usize,
    /// The best unconstrained undulation, m/s.
    pub undulation_free_m_per_s: f64,
    /// The best wave cycle's speed over the rule's best undulation's.
    pub wave_over_rule_undulation: f64,
    /// Whether the rule is the config's own (S4-r2's denominator).
    pub s4_denominator: bool,
}

/// `diagnosis.ron`: the figure seed's and the action set's best gaits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiagnosisSummary {
    /// The figure seed.
    pub figure_seed: u64,
    /// Moves per gait.
    pub horizon: usize,
    /// The best undulation's speed, m/s.
    pub best_undulation_speed: f64,
    /// The best wave cycle, rest-to-rest.
    pub best_wave_rest: Option<WaveResult>,
    /// The best wave cycle re-simulated continuously.
    pub best_wave_continuous: Option<WaveResult>,
    /// The best sequence over the figure seed's final actions, rest-to-rest.
    pub figure_population_beam_rest: BeamResult,
    /// The same search executed continuously.
    pub figure_population_beam_continuous: Option<BeamResult>,
    /// The best sequence over every wave shape, executed continuously.
    pub pool_beam_continuous: Option<BeamResult>,
}

/// A rule's name in `diagnosis.csv` and `rules.csv`: `rest`, `converged`, or
/// `streamed σ S tol T°`.
pub fn rule_name(rule: &Realisation) -> String {
    match rule {
        Realisation::Streamed {
            tracking_tolerance,
            via_slope,
        } => format!(
            "streamed σ {via_slope} tol {}°",
            (tracking_tolerance.to_degrees() * 1e9).round() / 1e9
        ),
        r => r.label().to_owned(),
    }
}
