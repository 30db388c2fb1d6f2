//! The claims S1–S4 (spec/snake-task.md), judged from the written rows alone (`runs.csv`,
//! `baseline.csv`, `diagnosis.csv`), so that `qdsega verify` re-judges exactly what the
//! run judged.

use std::path::Path;

use super::config::{SnakeClaims, SnakeConfig};
use super::error::SnakeError;
use super::rows::{rule_name, BaselineRow, DiagnosisRow, SnakeRunSummary};
use qdsega_runset::claims::{rate_claims, Claim};
use qdsega_runset::{read_csv, ReproError};

/// S4 over seeds: the median of the seeds' speeds over `best_speed` (`fractions`, one per
/// seed) against `claims.s4_min_fraction`; `ceiling` (m/s), when given, is quoted.
pub fn judge_s4(cfg: &SnakeConfig, fractions: &[f64], best_speed: f64, ceiling: Option<f64>) -> Claim {
    let median = qdsega_runset::stats::quantile(fractions, 0.5).unwrap_or(f64::NAN);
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

/// Claims S1–S3 of one run, judged from its row alone.
pub fn judge_row(row: &SnakeRunSummary, c: &SnakeClaims) -> Vec<Claim> {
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
    rows: &[SnakeRunSummary],
    best_speed: f64,
    best_wave_continuous_m: f64,
) -> Result<Vec<Claim>, ReproError> {
    let c = &cfg.claims;
    let figure = match rows.iter().filter(|r| r.role == "figure").collect::<Vec<_>>()[..] {
        [f] if f.seed == cfg.seed => f,
        _ => return Err(SnakeError::FigureRow { seed: cfg.seed }.into()),
    };
    let rated: Vec<&SnakeRunSummary> = rows.iter().filter(|r| r.rated).collect();
    let mut seeds: Vec<u64> = rated.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    if seeds != cfg.seeds.seeds() {
        return Err(SnakeError::RatedSeeds {
            count: cfg.seeds.count,
            first: cfg.seeds.first,
        }
        .into());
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
    // Beside the claims of `round2`, these are labelled as the study's round 1
    // (spec/snake-study.md).
    if cfg.round2.is_some() {
        for x in &mut claims {
            x.source = format!("{} · round 1", x.source);
        }
    }
    Ok(claims)
}

/// The claims of `round2` (spec/snake-study.md), from the rows of its held-out seeds
/// (`role` `round2` in `runs.csv`) and their rows of `diagnosis.csv`: the rates of S1,
/// S2 and S3 (`S1-rate-r2` …), and `S4-r2`, the median speed over the best undulation
/// under the config's rule (≥ `s4_min_fraction`); if under every rule the best wave cycle
/// is below half the rule's best undulation, S4-r2 is judged against that ceiling (the
/// config's rule's best wave cycle) instead: the median speed ≥ 80% of it. Empty without
/// `round2`.
pub fn judge_round2(
    cfg: &SnakeConfig,
    rows: &[SnakeRunSummary],
    diag: &[DiagnosisRow],
) -> Result<Vec<Claim>, ReproError> {
    let Some(r2) = &cfg.round2 else {
        return Ok(Vec::new());
    };
    let c = &cfg.claims;
    let held: Vec<&SnakeRunSummary> = rows.iter().filter(|r| r.role == "round2").collect();
    let mut seeds: Vec<u64> = held.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    if seeds != r2.seeds.seeds() || held.is_empty() {
        return Err(SnakeError::HeldOutSeeds {
            count: r2.seeds.count,
            first: r2.seeds.first,
        }
        .into());
    }
    let per_seed: Vec<Vec<Claim>> = held.iter().map(|r| judge_row(r, c)).collect();
    let refs: Vec<&[Claim]> = per_seed.iter().map(Vec::as_slice).collect();
    let label = |source: &str| format!("{source} · round 2, seeds {}–{}", seeds[0], seeds[seeds.len() - 1]);
    let mut claims: Vec<Claim> = rate_claims(&per_seed[0], &refs, c.min_rate)
        .into_iter()
        .map(|mut x| {
            x.id = format!("{}-r2", x.id);
            x.source = label(&x.source);
            x
        })
        .collect();
    // Per rule: (best wave cycle continuous, best undulation under the rule), m over the
    // horizon, from any of its held-out rows.
    let per_rule = |name: &str| -> Result<(f64, f64), ReproError> {
        diag.iter()
            .find(|d| d.round == 2 && d.rule == name)
            .map(|d| (d.best_wave_continuous_m, d.undulation_rule_m))
            .ok_or_else(|| SnakeError::NoRuleRow { rule: name.to_owned() }.into())
    };
    let own = rule_name(&cfg.setup.lower.realisation);
    let (own_wave, own_und) = per_rule(&own)?;
    let mut ratios = Vec::new();
    for rule in &r2.rules {
        let name = rule_name(rule);
        let (w, u) = per_rule(&name)?;
        ratios.push((name, w / u));
    }
    let ceiling_form = ratios.iter().all(|(_, x)| *x < 0.5);
    let duration = cfg.duration();
    let und_speed = own_und / duration;
    let fractions: Vec<f64> = held.iter().map(|r| r.speed() / und_speed).collect();
    let median = qdsega_runset::stats::quantile(&fractions, 0.5).unwrap_or(f64::NAN);
    let waves = ratios
        .iter()
        .map(|(n, x)| format!("{n} {:.0}%", 100.0 * x))
        .collect::<Vec<_>>()
        .join(", ");
    let (tolerance, pass) = if ceiling_form {
        let of_ceiling = median * own_und / own_wave;
        (
            format!(
                "median ≥ 80% of the ceiling (best wave cycle under {own}): {:.0}%",
                100.0 * of_ceiling
            ),
            of_ceiling >= 0.8,
        )
    } else {
        (
            format!(
                "median ≥ {:.0}% (the 50% form: some rule's best wave cycle reaches half its undulation)",
                100.0 * c.s4_min_fraction
            ),
            median >= c.s4_min_fraction,
        )
    };
    claims.push(Claim::new(
        "S4-r2",
        &label("Fig. 10 (ours: speed)"),
        "the winding motion accomplishes the locomotion task",
        format!(
            "median speed {:.0}% of the best undulation under {own} ({und_speed:.3} m/s) over {} seeds; best wave cycle of the action set over the rule's undulation: {waves}",
            100.0 * median,
            fractions.len()
        ),
        tolerance,
        pass,
    ));
    Ok(claims)
}

/// The claims again, from the files in `dir` alone.
pub fn rejudge(cfg: &SnakeConfig, dir: &Path) -> Result<Vec<Claim>, ReproError> {
    let rows: Vec<SnakeRunSummary> = read_csv(&dir.join("runs.csv"))?;
    let first = |what: &str| ReproError::from(SnakeError::NoRow(dir.join(what)));
    let baseline: Vec<BaselineRow> = read_csv(&dir.join("baseline.csv"))?;
    let best = baseline.first().ok_or_else(|| first("baseline.csv"))?;
    let diag: Vec<DiagnosisRow> = read_csv(&dir.join("diagnosis.csv"))?;
    let wave = diag
        .iter()
        .find(|d| d.round == 1)
        .ok_or_else(|| first("diagnosis.csv"))?;
    let mut claims = judge(cfg, &rows, best.speed_m_per_s, wave.best_wave_continuous_m)?;
    claims.extend(judge_round2(cfg, &rows, &diag)?);
    Ok(claims)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(index: usize, role: &str, seed: u64, rated: bool, progress_m: f64) -> SnakeRunSummary {
        SnakeRunSummary {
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
        let cfg: SnakeConfig = qdsega_runset::config::parse("t", "(seed: 6, seeds: (first: 5, count: 2))").unwrap();
        let rows = [row(0, "figure", 6, true, 2.0), row(1, "seed", 5, true, 0.5)];
        let claims = judge(&cfg, &rows, 0.1, 1.0).unwrap();
        let ids: Vec<&str> = claims.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["S1", "S2", "S3", "S1-rate", "S2-rate", "S3-rate", "S4"]);
        assert!(claims[3].measured.starts_with("2/2"), "{}", claims[3].measured);
        // Speeds 0.1 and 0.025 m/s against 0.1: median 62.5% ≥ 50%.
        assert_eq!(
            claims[6].verdict,
            qdsega_runset::claims::Verdict::Pass,
            "{}",
            claims[6].measured
        );
        assert!(claims[6].measured.contains("over 2 seeds"), "{}", claims[6].measured);
        let other = [row(0, "figure", 6, true, 2.0), row(1, "seed", 4, true, 0.5)];
        assert!(judge(&cfg, &other, 0.1, 1.0).is_err());
        let no_figure = [row(1, "seed", 5, true, 0.5), row(2, "seed", 6, true, 0.5)];
        assert!(judge(&cfg, &no_figure, 0.1, 1.0).is_err());
    }

    fn diag(rule: &str, wave_m: f64, und_m: f64) -> DiagnosisRow {
        DiagnosisRow {
            round: 2,
            rule: rule.into(),
            seed: 150,
            qdsega_rest_m: 0.0,
            qdsega_continuous_m: 0.0,
            population_beam_rest_m: f64::NAN,
            final_actions: 1,
            best_wave_rest_m: 0.0,
            best_wave_continuous_m: wave_m,
            best_undulation_m: und_m,
            undulation_rule_m: und_m,
            undulation_free_m: 4.0,
        }
    }

    #[test]
    fn round_two_is_judged_on_its_own_rows() {
        // SNT.R14: the claims of `round2` come from its rows alone (ids S1-rate-r2,
        // S2-rate-r2, S3-rate-r2, S4-r2, sources labelled `round 2`, the others `round 1`); S4-r2
        // is the median speed over the best undulation under the config's rule; when under
        // every rule the best wave cycle is below half that rule's undulation, S4-r2 is
        // judged as ≥ 80% of the config's rule's wave cycle instead; held-out rows of other
        // seeds, or a rule without rows, are refused.
        let cfg: SnakeConfig = qdsega_runset::config::parse(
            "t",
            "(seed: 6, seeds: (first: 6, count: 1), round2: Some((seeds: (first: 150, count: 2), rules: [Rest, Converged])))",
        )
        .unwrap();
        // Speeds 0.05 and 0.025 m/s: median 0.0375.
        let rows = [
            row(0, "figure", 6, true, 2.0),
            row(1, "round2", 150, false, 1.0),
            row(2, "round2", 151, false, 0.5),
        ];
        let c = judge(&cfg, &rows, 1.0, 1.0).unwrap();
        assert!(c.iter().all(|x| x.source.ends_with("round 1")));
        // Under rest 1.2 m over 20 s (0.06 m/s: 62.5%), waves at 75% and 40%: the 50% form.
        let form50 = [diag("rest", 0.9, 1.2), diag("converged", 0.8, 2.0)];
        let r2 = judge_round2(&cfg, &rows, &form50).unwrap();
        let ids: Vec<&str> = r2.iter().map(|x| x.id.as_str()).collect();
        assert_eq!(ids, ["S1-rate-r2", "S2-rate-r2", "S3-rate-r2", "S4-r2"]);
        assert!(r2.iter().all(|x| x.source.contains("round 2, seeds 150–151")));
        assert!(r2[0].measured.starts_with("2/2"), "{}", r2[0].measured);
        assert_eq!(
            r2[3].verdict,
            qdsega_runset::claims::Verdict::Pass,
            "{}",
            r2[3].measured
        );
        assert!(r2[3].tolerance.contains("the 50% form"));
        // Under rest 2 m (0.1 m/s: 37.5%): a miss in the 50% form.
        let miss = [diag("rest", 1.6, 2.0), diag("converged", 0.8, 2.0)];
        assert_eq!(
            judge_round2(&cfg, &rows, &miss).unwrap()[3].verdict,
            qdsega_runset::claims::Verdict::Fail
        );
        // Every wave below half its undulation: against 80% of rest's wave (0.9 m: 0.045 m/s),
        // the median 0.0375 is 83%: a pass; with rest's wave at 1 m (0.05 m/s) 75%: a miss.
        let ceiling = [diag("rest", 0.9, 2.0), diag("converged", 0.8, 2.0)];
        let c = judge_round2(&cfg, &rows, &ceiling).unwrap();
        assert!(c[3].tolerance.contains("80% of the ceiling"), "{}", c[3].tolerance);
        assert_eq!(c[3].verdict, qdsega_runset::claims::Verdict::Pass, "{}", c[3].tolerance);
        let low = [diag("rest", 0.99, 2.0), diag("converged", 0.8, 2.0)];
        assert_eq!(
            judge_round2(&cfg, &rows, &low).unwrap()[3].verdict,
            qdsega_runset::claims::Verdict::Fail
        );
        assert!(judge_round2(&cfg, &rows, &form50[..1]).is_err());
        let other = [row(0, "figure", 6, true, 2.0), row(1, "round2", 152, false, 1.0)];
        assert!(judge_round2(&cfg, &other, &form50).is_err());
    }
}
